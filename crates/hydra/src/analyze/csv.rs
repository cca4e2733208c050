//! CSV renderings of recorded series, for plots. Every column name ends with its unit
//! (`_su` simulation units, `_ms` milliseconds, `_per_su` an inverse length), so that a header
//! read by pandas or numpy (`names=True`) says what the numbers are.

use super::bending::BendingSample;
use crate::trajectory::Observables;
use std::fmt::Write;

/// The header line of the observables series (with its newline).
pub const OBSERVABLES_HEADER: &str = "step,time_su,time_ms,kinetic_su,potential_su,potential_shoulder_su,potential_basal_su,potential_gravity_su,potential_floor_su,tip_height_su,tip_x_su,tip_y_su,junction_force_su,junction_force_axial_su,shoulder_vx_su,shoulder_vy_su,shoulder_vz_su,basal_vx_su,basal_vy_su,basal_vz_su,momentum_difference_x_su,drag_power_su\n";

/// Header and rows of the observables series.
pub fn observables(series: &[Observables]) -> String {
    let mut out = String::from(OBSERVABLES_HEADER);
    for s in series {
        out.push_str(&observables_row(s));
    }
    out
}

/// One row of the observables series (with its newline), for writers that stream.
pub fn observables_row(s: &Observables) -> String {
    let row = [
        s.time,
        s.time_ms,
        s.kinetic,
        s.potential,
        s.potential_shoulder,
        s.potential_basal,
        s.potential_gravity,
        s.potential_floor,
        s.tip_height,
        s.tip_x,
        s.tip_y,
        s.junction_force,
        s.junction_force_axial,
        s.shoulder_velocity[0],
        s.shoulder_velocity[1],
        s.shoulder_velocity[2],
        s.basal_velocity[0],
        s.basal_velocity[1],
        s.basal_velocity[2],
        s.momentum_difference_x,
        s.drag_power,
    ];
    let mut out = s.step.to_string();
    for v in row {
        let _ = write!(out, ",{v}");
    }
    out.push('\n');
    out
}

/// Header and rows of the bending-energy series (radius empty for a straight shoulder).
pub fn bending(samples: &[BendingSample]) -> String {
    let mut out = String::from("time_su,radius_su,curvature_per_su,bending_energy_su\n");
    for s in samples {
        let radius = if s.circle.radius.is_finite() {
            s.circle.radius.to_string()
        } else {
            String::new()
        };
        let _ = writeln!(
            out,
            "{},{},{},{}",
            s.time, radius, s.circle.curvature, s.energy
        );
    }
    out
}
