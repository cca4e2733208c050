//! Spec fixtures: every good spec loads and builds; every bad spec fails with an error that names
//! the file, the field and what is allowed (stated in the fixture's `# expect-…` header).

use hydra::spec::HydraSpec;
use micelle::spec::MicelleSpec;
use std::path::{Path, PathBuf};

fn fixtures(kind: &str) -> Vec<PathBuf> {
    let dir = workspace_tests::root()
        .join("tests/fixtures/specs")
        .join(kind);
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(!files.is_empty(), "no fixtures in {}", dir.display());
    files
}

fn header(path: &Path, key: &str) -> String {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    text.lines()
        .find_map(|l| l.strip_prefix(&format!("# {key}: ")))
        .unwrap_or_else(|| panic!("{} has no `# {key}:` line", path.display()))
        .to_string()
}

/// Micelle fixtures are named `micelle_*.toml`; every other fixture is a Hydra spec (one of
/// which, `wrong_kind.toml`, claims another kind).
fn is_micelle(path: &Path) -> bool {
    path.file_name()
        .is_some_and(|n| n.to_string_lossy().starts_with("micelle_"))
}

#[test]
fn good_specs_load_and_build() {
    for path in fixtures("good") {
        if is_micelle(&path) {
            let spec = MicelleSpec::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
            micelle::build::build(&spec).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
            continue;
        }
        let spec = HydraSpec::load(&path, &[]).unwrap_or_else(|e| panic!("{e}"));
        hydra::build::build(&spec).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    }
}

/// How a bad fixture fails: its message and field (`Some("-")` when it loads and builds).
fn failure(path: &Path) -> (String, Option<String>) {
    let shown = path.display().to_string();
    if is_micelle(path) {
        return match MicelleSpec::load(path, &[]) {
            Err(e) => (e.to_string(), e.field().map(String::from)),
            Ok(_) => (String::new(), Some("-".into())),
        };
    }
    match HydraSpec::load(path, &[]) {
        Err(e) => (e.to_string(), e.field().map(String::from)),
        Ok(spec) => match hydra::build::build(&spec) {
            Err(e) => (format!("{shown}: {e}"), e.field().map(String::from)),
            Ok(_) => (String::new(), Some("-".into())),
        },
    }
}

#[test]
fn bad_specs_name_file_field_and_allowed_values() {
    for path in fixtures("bad") {
        let field = header(&path, "expect-field");
        let text = header(&path, "expect-text");
        // (message, field): from loading, or else from building (what depends on the derived
        // time step, such as the planned steps, is checked there; the CLI prefixes the file)
        let (message, failed_on) = failure(&path);
        let message = match failed_on {
            Some(f) if f == "-" => panic!(
                "{} loaded and built but should fail on {field}",
                path.display()
            ),
            _ => message,
        };
        assert!(
            message.contains(&path.display().to_string()),
            "{}: message does not name the file: {message}",
            path.display()
        );
        if field != "-" {
            assert_eq!(
                failed_on.as_deref(),
                Some(field.as_str()),
                "{}: {message}",
                path.display()
            );
        }
        assert!(
            message.contains(&text),
            "{}: message lacks `{text}`: {message}",
            path.display()
        );
    }
}

#[test]
fn overrides_reach_every_field_and_typos_are_refused() {
    let path = workspace_tests::root().join("data/hydra/default.toml");
    let sets = [
        "elasticity.alpha=7".to_string(),
        "environment.floor.sigma=0.25".to_string(),
    ];
    let spec = HydraSpec::load(&path, &sets).expect("overrides");
    assert_eq!(spec.elasticity.alpha, 7.0);
    assert_eq!(spec.environment.floor.sigma, 0.25);
    let err = HydraSpec::load(&path, &["elasticity.alhpa=7".to_string()]).expect_err("typo");
    assert!(
        err.to_string().contains("no field `elasticity.alhpa`"),
        "{err}"
    );
    let err = HydraSpec::load(&path, &["elasticity.alpha=-3".to_string()]).expect_err("range");
    assert_eq!(err.field(), Some("elasticity.alpha"));
}

#[test]
fn resolved_spec_round_trips_through_toml() {
    let spec = workspace_tests::default_spec(&[]);
    let again =
        HydraSpec::from_toml(&spec.to_toml(), "resolved", &[]).expect("resolved spec parses");
    assert_eq!(spec, again);
}
