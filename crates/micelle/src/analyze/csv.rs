//! CSV renderings of a micelle result and recording, for plots: the averaged layer profiles
//! against the linear shear profile, with the layer stress, the flow curve (local shear rate
//! and shear stress) and the bond measurements per layer, and the observables over time.
//! Column names end with their unit (`_sigma`, `_tau`, `_kT`, `_sigma_per_tau`, `_per_sigma3`,
//! `_per_tau`, `_kT_per_sigma3`, `_deg`), as Hydra's do.

use super::result::{BondSummary, ProfileSummary, StressSummary};
use crate::trajectory::MicelleObservables;
use std::fmt::Write;

/// Header and rows of the averaged layer profiles (one row per layer; the header alone when
/// the run never reached the averaging window). The stress and bond columns are empty when the
/// run has no stress samples (or bonds) in the window.
pub fn profile(
    p: Option<&ProfileSummary>,
    stress: Option<&StressSummary>,
    bonds: Option<&BondSummary>,
) -> String {
    let mut out = String::from(
        "z_sigma,vx_sigma_per_tau,vx_linear_sigma_per_tau,temperature_kT,density_per_sigma3,\
shear_rate_per_tau,shear_stress_kT_per_sigma3,\
p_xx_kT_per_sigma3,p_yy_kT_per_sigma3,p_zz_kT_per_sigma3,p_xy_kT_per_sigma3,p_xz_kT_per_sigma3,p_yz_kT_per_sigma3,\
p_kinetic_xz_kT_per_sigma3,pressure_kT_per_sigma3,\
bonds,bond_length_sigma,bond_p2_x,bond_angle_deg,branched_fraction\n",
    );
    let Some(p) = p else { return out };
    let cell = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
    for k in 0..p.z.len() {
        let at = |v: &[f64]| v.get(k).copied().unwrap_or(f64::NAN);
        let _ = write!(
            out,
            "{},{},{},{},{}",
            p.z[k],
            at(&p.vx),
            at(&p.vx_linear),
            at(&p.temperature),
            at(&p.density)
        );
        let st = stress.filter(|s| s.pressure.len() == p.z.len());
        let tensor = st.map(|s| s.pressure[k]);
        let mut cells = vec![
            cell(st.and_then(|s| s.shear_rate.get(k).copied())),
            cell(st.and_then(|s| s.shear_stress.get(k).copied())),
        ];
        cells.extend((0..6).map(|c| cell(tensor.map(|t| t[c]))));
        cells.push(cell(st.map(|s| s.pressure_kinetic[k][4])));
        cells.push(cell(st.and_then(|s| s.pressure_trace.get(k).copied())));
        let b = bonds.filter(|b| b.layer_bonds.len() == p.z.len());
        for v in [
            b.map(|b| b.layer_bonds[k]),
            b.map(|b| b.layer_length[k]),
            b.map(|b| b.layer_p2_x[k]),
            b.map(|b| b.layer_angle_deg[k]),
            b.map(|b| b.layer_branched_fraction[k]),
        ] {
            cells.push(cell(v));
        }
        let _ = writeln!(out, ",{}", cells.join(","));
    }
    out
}

/// Header and rows of the observables over time (the scalar ones; the layer arrays are in
/// the profile).
pub fn observables(series: &[MicelleObservables]) -> String {
    let mut out = String::from(
        "step,time_tau,phase,temperature_kT,potential_per_monomer_kT,frozen,mean_chain_length,two_bonded_fraction,branched_fraction,list_builds,bonds,mean_bond_length_sigma,bond_p2_x,persistence_length_sigma\n",
    );
    for o in series {
        let _ = writeln!(
            out,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            o.step,
            o.time,
            o.phase,
            o.temperature,
            o.potential_per_monomer,
            o.frozen,
            o.mean_chain_length,
            o.two_bonded_fraction,
            o.branched_fraction,
            o.list_builds,
            o.bonds,
            o.mean_bond_length,
            o.bond_p2_x,
            o.persistence_length
        );
    }
    out
}
