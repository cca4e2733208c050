//! `somersault export lammps SPEC --out DIR`: the same model as LAMMPS input files.

use spec::micelle::MicelleSpec;
use std::path::Path;

/// Writes LAMMPS files for a spec into `dir`; `state` takes positions and velocities from the
/// last state of a recorded run instead of the built start.
pub fn lammps(
    spec_path: &Path,
    sets: &[String],
    dir: &Path,
    state: Option<&Path>,
    steps: u64,
) -> Result<(), String> {
    let text = spec::read_text(spec_path).map_err(|e| e.to_string())?;
    let kind = text
        .parse::<toml::Table>()
        .ok()
        .and_then(|t| t.get("kind").and_then(|k| k.as_str().map(String::from)));
    if kind.as_deref() != Some("micelle") {
        return Err(format!(
            "{}: field `kind`: LAMMPS export is available for \"micelle\" specs; the Hydra export is not written yet",
            spec_path.display()
        ));
    }
    let spec = MicelleSpec::load(spec_path, sets).map_err(|e| e.to_string())?;
    let sys =
        model_build::micelle::build(&spec).map_err(|e| format!("{}: {e}", spec_path.display()))?;
    let (x, v) = match state {
        None => (sys.x.clone(), sys.v.clone()),
        Some(p) => {
            let rec = record::reader::read(p).map_err(|e| e.to_string())?;
            let f = rec
                .micelle_states
                .last()
                .ok_or_else(|| format!("{}: no micelle state recorded", p.display()))?;
            if f.x.len() != sys.x.len() {
                return Err(format!(
                    "{}: {} monomers, the spec builds {}",
                    p.display(),
                    f.x.len(),
                    sys.x.len()
                ));
            }
            (f.x.clone(), f.v.clone())
        }
    };
    std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    lammps::write(
        dir,
        "micelle.data",
        &lammps::micelle::data_file(&sys, &x, &v),
    )?;
    lammps::write(dir, "micelle.table", &lammps::micelle::table_file(&sys))?;
    lammps::write(
        dir,
        "in.micelle",
        &lammps::micelle::input_script(&sys, steps, (steps / 10).max(1), sys.seed),
    )?;
    lammps::write(dir, "in.forces", &lammps::micelle::forces_script(&sys))?;
    println!(
        "wrote {}/{{micelle.data, micelle.table, in.micelle, in.forces}}: {} monomers; run with `lmp -in in.micelle` there",
        dir.display(),
        x.len()
    );
    Ok(())
}
