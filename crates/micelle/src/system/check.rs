//! The check of a decoded [`crate::system::MicelleSystem`] before anything uses it (a file's
//! checksum catches accidental damage; this catches a file that was built wrong or edited and
//! resealed). Ranges mirror the spec's ([`crate::spec`]); each error names the field.

use network::check::{check_positions, finite, in_range};

/// Most cells the neighbour list of a checked micelle system may lay out: 64 per monomer, at
/// least 2²² (≈ 100 MB of cell tables), so that a file's size bounds what it makes us allocate.
fn max_cells(monomers: usize) -> f64 {
    (64.0 * monomers as f64).max(4_194_304.0)
}

impl crate::system::MicelleSystem {
    /// Checks a decoded micelle system: ranges as the spec's (`spec::micelle`), per-monomer
    /// vectors of one length, types A or B, finite positions within a box's length of the box,
    /// and a cell list of bounded size. What passes builds its neighbour list and pair tables
    /// without a panic. The error names the field.
    pub fn check(&self) -> Result<(), String> {
        let n = self.x.len();
        for (name, len) in [("types", self.types.len()), ("v", self.v.len())] {
            if len != n {
                return Err(format!(
                    "{name}: {len} entries, expected one per monomer ({n})"
                ));
            }
        }
        if let Some(k) = self.types.iter().position(|t| *t > crate::system::TYPE_B) {
            return Err(format!(
                "types[{k}]: {}; allowed: 0 (A) or 1 (B)",
                self.types[k]
            ));
        }
        in_range("mass", self.mass, f64::MIN_POSITIVE, 1e6)?;
        in_range("kt", self.kt, f64::MIN_POSITIVE, 1e6)?;
        for (name, t) in [("like", &self.like), ("cross", &self.cross)] {
            in_range(&format!("{name}.lj"), t.lj, 0.0, 1e9)?;
            in_range(&format!("{name}.sigma"), t.sigma, f64::MIN_POSITIVE, 10.0)?;
            in_range(&format!("{name}.yukawa"), t.yukawa, -1e9, 1e9)?;
            in_range(&format!("{name}.range"), t.range, f64::MIN_POSITIVE, 100.0)?;
            in_range(&format!("{name}.cutoff"), t.cutoff, 0.5, 20.0)?;
        }
        let shortest = self.like.cutoff.min(self.cross.cutoff);
        if let Some((inner, split, n1, n2)) = self.table {
            in_range("table.inner", inner, 0.1, shortest)?;
            if !(split > inner && split < shortest) {
                return Err(format!(
                    "table.split: {split} is not between table.inner ({inner}) and the shortest cut-off ({shortest})"
                ));
            }
            for (name, k) in [("table.inner_intervals", n1), ("table.outer_intervals", n2)] {
                if !(16..=1_000_000).contains(&k) {
                    return Err(format!("{name}: {k} is not an integer in [16, 1000000]"));
                }
            }
        }
        let p = &self.plan;
        in_range("plan.dt", p.dt, f64::MIN_POSITIVE, 0.05)?;
        in_range("plan.friction", p.friction, 0.0, 1e3)?;
        in_range("plan.skin", p.skin, 0.05, 5.0)?;
        for (name, steps) in [
            ("plan.equilibration_steps", p.equilibration_steps),
            ("plan.shear_steps", p.shear_steps),
        ] {
            if steps > 1_000_000_000 {
                return Err(format!("{name}: {steps} is not an integer in [0, 1e9]"));
            }
        }
        if p.warmup_steps > p.equilibration_steps {
            return Err(format!(
                "plan.warmup_steps: {} is not in [0, plan.equilibration_steps = {}]",
                p.warmup_steps, p.equilibration_steps
            ));
        }
        in_range(
            "plan.warmup_force_cap",
            p.warmup_force_cap,
            f64::MIN_POSITIVE,
            1e9,
        )?;
        in_range("plan.warmup_friction", p.warmup_friction, 0.0, 1e4)?;
        finite("plan.top_wall_velocity", p.top_wall_velocity)?;
        let s = &self.sampling;
        for (name, every) in [
            ("plan.thermostat_every", p.thermostat_every),
            ("sampling.observables_every", s.observables_every),
            ("sampling.profile_every", s.profile_every),
        ] {
            if every == 0 {
                return Err(format!("{name}: 0 is not an integer of at least 1"));
            }
        }
        in_range(
            "sampling.bond_cutoff",
            s.bond_cutoff,
            f64::MIN_POSITIVE,
            1e3,
        )?;
        let list = self.like.cutoff.max(self.cross.cutoff) + p.skin;
        let mut cells = 1.0;
        for (k, l) in self.box_lengths.iter().enumerate() {
            in_range(&format!("box_lengths[{k}]"), *l, 3.0 * list, 1e4)?;
            cells *= (l / list).floor();
        }
        if cells > max_cells(n) {
            return Err(format!(
                "box_lengths: {:?} make a cell list of {cells} cells for {n} monomers; allowed: at most {}",
                self.box_lengths,
                max_cells(n)
            ));
        }
        let lz = self.box_lengths[2];
        in_range(
            "plan.layer_thickness",
            p.layer_thickness,
            f64::MIN_POSITIVE,
            lz,
        )?;
        in_range(
            "plan.wall_thickness",
            p.wall_thickness,
            0.0,
            0.5 * (lz - p.layer_thickness),
        )?;
        if p.layers == 0 || p.layers as f64 * p.layer_thickness > lz {
            return Err(format!(
                "plan.layers: {}; allowed: at least one layer of plan.layer_thickness = {} within box z = {lz}",
                p.layers, p.layer_thickness
            ));
        }
        check_positions("x", &self.x, self.box_lengths)?;
        for (i, v) in self.v.iter().enumerate() {
            for (k, c) in v.iter().enumerate() {
                finite(&format!("v[{i}][{k}]"), *c)?;
            }
        }
        Ok(())
    }
}
