//! CSV renderings of a micelle result and recording, for plots: the averaged layer profiles
//! against the linear shear profile, and the observables over time. Column names end with
//! their unit (`_sigma`, `_tau`, `_kT`, `_sigma_per_tau`, `_per_sigma3`), as Hydra's do.

use super::result::ProfileSummary;
use std::fmt::Write;
use trajectory::micelle::MicelleObservables;

/// Header and rows of the averaged layer profiles (one row per layer; the header alone when
/// the run never reached the averaging window).
pub fn profile(p: Option<&ProfileSummary>) -> String {
    let mut out = String::from(
        "z_sigma,vx_sigma_per_tau,vx_linear_sigma_per_tau,temperature_kT,density_per_sigma3\n",
    );
    let Some(p) = p else { return out };
    for k in 0..p.z.len() {
        let at = |v: &[f64]| v.get(k).copied().unwrap_or(f64::NAN);
        let _ = writeln!(
            out,
            "{},{},{},{},{}",
            p.z[k],
            at(&p.vx),
            at(&p.vx_linear),
            at(&p.temperature),
            at(&p.density)
        );
    }
    out
}

/// Header and rows of the observables over time (the scalar ones; the layer arrays are in
/// the profile).
pub fn observables(series: &[MicelleObservables]) -> String {
    let mut out = String::from(
        "step,time_tau,phase,temperature_kT,potential_per_monomer_kT,frozen,mean_chain_length,two_bonded_fraction,branched_fraction,list_builds\n",
    );
    for o in series {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{}",
            o.step,
            o.time,
            o.phase,
            o.temperature,
            o.potential_per_monomer,
            o.frozen,
            o.mean_chain_length,
            o.two_bonded_fraction,
            o.branched_fraction,
            o.list_builds
        );
    }
    out
}
