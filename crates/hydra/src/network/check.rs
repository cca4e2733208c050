//! Validation of a decoded [`Network`] before anything uses it.
//!
//! A file's checksum catches accidental damage; this catches a file that was built wrong or
//! edited (and resealed): every index in range, every per-bead vector of the bead count, the
//! spring families joining the rings they name, finite numbers where the physics needs them.
//! What passes here runs without a panic (the integrator, the floor, the geometry check and
//! the analysis index by these fields). Ranges mirror the spec's ([`crate::spec`]) where a
//! field comes straight from one. Each error names the field, the value and what is allowed.

use crate::network::{Family, Network};
use network::check::{at_least, finite};

/// Rings allowed (the spec's `tube.rings`).
const RINGS: std::ops::RangeInclusive<u32> = 3..=10_000;
/// Beads per ring allowed (the spec's `tube.beads_per_ring`, even).
const BEADS_PER_RING: std::ops::RangeInclusive<u32> = 4..=64;

impl Network {
    /// Checks internal consistency: ring layout, array lengths, spring endpoints and families,
    /// finite numbers. The error names the field.
    pub fn check(&self) -> Result<(), String> {
        if !RINGS.contains(&self.rings) {
            return Err(format!("rings: {} is not in [3, 10000]", self.rings));
        }
        let bpr = self.beads_per_ring;
        if !(BEADS_PER_RING.contains(&bpr) && bpr.is_multiple_of(2)) {
            return Err(format!(
                "beads_per_ring: {bpr} is not an even integer in [4, 64]"
            ));
        }
        if !(1..self.rings).contains(&self.shoulder_rings) {
            return Err(format!(
                "shoulder_rings: {} is not in [1, rings - 1 = {}]",
                self.shoulder_rings,
                self.rings - 1
            ));
        }
        let n = self.rings as usize * bpr as usize;
        let lens = [
            ("positions", self.positions.len()),
            ("masses", self.masses.len()),
            ("drag", self.drag.len()),
            ("anchored", self.anchored.len()),
            ("external_force", self.external_force.len()),
        ];
        for (name, len) in lens {
            if len != n {
                return Err(format!(
                    "{name}: {len} entries, expected rings × beads_per_ring = {n}"
                ));
            }
        }
        self.check_springs(n)?;
        self.check_beads()?;
        self.check_damping(n)?;
        self.check_plan()?;
        self.check_numbers()
    }

    fn check_springs(&self, n: usize) -> Result<(), String> {
        let bpr = self.beads_per_ring as usize;
        for (k, s) in self.springs.iter().enumerate() {
            let (i, j) = (s.i as usize, s.j as usize);
            if i >= n || j >= n || i == j {
                return Err(format!(
                    "springs[{k}]: joins beads {i} and {j}; allowed: two different beads of the {n}"
                ));
            }
            // the geometry check and the springs' plan take the ring of `i` and the next one(s)
            let gap = match s.family {
                Family::Ring | Family::Internal => 0,
                Family::Axial | Family::Diagonal => 1,
                Family::NextRing => 2,
            };
            if j / bpr != i / bpr + gap {
                return Err(format!(
                    "springs[{k}]: a {:?} spring from ring {} to ring {}; allowed: ring {} to ring {}",
                    s.family,
                    i / bpr,
                    j / bpr,
                    i / bpr,
                    i / bpr + gap
                ));
            }
            at_least(&format!("springs[{k}].stiffness"), s.stiffness, 0.0, false)?;
            at_least(
                &format!("springs[{k}].rest_length"),
                s.rest_length,
                0.0,
                true,
            )?;
        }
        Ok(())
    }

    fn check_beads(&self) -> Result<(), String> {
        for (b, m) in self.masses.iter().enumerate() {
            at_least(&format!("masses[{b}]"), *m, 0.0, true)?;
        }
        for (b, g) in self.drag.iter().enumerate() {
            at_least(&format!("drag[{b}]"), *g, 0.0, false)?;
        }
        for (name, v) in [
            ("positions", &self.positions),
            ("external_force", &self.external_force),
        ] {
            for (b, p) in v.iter().enumerate() {
                for (k, x) in p.iter().enumerate() {
                    finite(&format!("{name}[{b}][{k}]"), *x)?;
                }
            }
        }
        Ok(())
    }

    fn check_damping(&self, n: usize) -> Result<(), String> {
        let d = &self.damping;
        if !(d.dashpots.is_empty() || d.dashpots.len() == self.springs.len()) {
            return Err(format!(
                "damping.dashpots: {} entries, expected none or one per spring ({})",
                d.dashpots.len(),
                self.springs.len()
            ));
        }
        if !(d.axial_drag.is_empty() || d.axial_drag.len() == n) {
            return Err(format!(
                "damping.axial_drag: {} entries, expected none or one per bead ({n})",
                d.axial_drag.len()
            ));
        }
        for (k, c) in d.dashpots.iter().enumerate() {
            at_least(&format!("damping.dashpots[{k}]"), *c, 0.0, false)?;
        }
        for (b, c) in d.axial_drag.iter().enumerate() {
            for (k, g) in c.iter().enumerate() {
                at_least(&format!("damping.axial_drag[{b}][{k}]"), *g, 0.0, false)?;
            }
        }
        Ok(())
    }

    fn check_plan(&self) -> Result<(), String> {
        let p = &self.plan;
        at_least("plan.time_step", p.time_step, 0.0, true)?;
        at_least("plan.settle_speed", p.settle_speed, 0.0, false)?;
        if p.steps.checked_add(p.relax_steps).is_none() {
            return Err(format!(
                "plan.steps + plan.relax_steps: {} + {} overflows a 64-bit step counter",
                p.steps, p.relax_steps
            ));
        }
        for (name, every) in [
            ("plan.state_every", p.state_every),
            ("plan.observables_every", p.observables_every),
            ("plan.scene_every", p.scene_every),
            ("plan.state_every_early", p.state_every_early),
            ("plan.observables_every_early", p.observables_every_early),
            ("plan.scene_every_early", p.scene_every_early),
        ] {
            if every == 0 {
                return Err(format!("{name}: 0; allowed: an integer >= 1"));
            }
        }
        if let Some(f) = &self.floor {
            finite("floor.height", f.height)?;
            at_least("floor.sigma", f.sigma, 0.0, true)?;
            at_least("floor.epsilon", f.epsilon, 0.0, false)?;
        }
        Ok(())
    }

    /// The derived numbers the run and the analysis print and compute with.
    fn check_numbers(&self) -> Result<(), String> {
        let u = &self.units;
        for (name, x) in [
            ("units.length_m", u.length_m),
            ("units.time_s", u.time_s),
            ("units.energy_j", u.energy_j),
            ("units.mass_kg", u.mass_kg),
        ] {
            at_least(name, x, 0.0, true)?;
        }
        let r = &self.report;
        for (name, x) in [
            ("report.k0", r.k0),
            ("report.alpha", r.alpha),
            ("report.target_energy", r.target_energy),
            ("report.pose_energy", r.pose_energy),
            ("report.pose_energy_shoulder", r.pose_energy_shoulder),
            ("report.strain_shoulder", r.strain_shoulder),
            ("report.strain_body", r.strain_body),
            ("report.length", r.length),
            ("report.radius", r.radius),
            ("report.stability_limit", r.stability_limit),
            ("report.gravity_per_bead", r.gravity_per_bead),
            ("report.elastogravity_body", r.elastogravity_body),
            ("report.dashpot_decay", r.dashpot_decay),
        ] {
            finite(name, x)?;
        }
        let c = &self.criteria;
        for (name, x) in [
            ("criteria.stand_fraction", c.stand_fraction),
            ("criteria.stand_hold", c.stand_hold),
            ("criteria.kink_angle_deg", c.kink_angle_deg),
            (
                "criteria.contraction_speed_fraction",
                c.contraction_speed_fraction,
            ),
            ("criteria.completion_fraction", c.completion_fraction),
            ("criteria.junction_window_ms", c.junction_window_ms),
            ("criteria.min_rise_fraction", c.min_rise_fraction),
        ] {
            finite(name, x)?;
        }
        Ok(())
    }
}
