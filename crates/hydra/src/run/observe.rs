//! Observables computed from a simulation at a recording step.

use super::assemble::{GROUP_BODY, GROUP_SHOULDER, springs_of};
use crate::network::{Network, Region};
use crate::trajectory::Observables;
use integrate::VerletSim;
use integrate::springs::HarmonicSprings;

/// Precomputed index sets for the observables of one network.
pub struct Observer {
    springs: HarmonicSprings,
    junction: Vec<usize>,
    shoulder_beads: Vec<usize>,
    body_beads: Vec<usize>,
    basal_ring: std::ops::Range<usize>,
    last_shoulder_ring: std::ops::Range<usize>,
    first_body_ring: std::ops::Range<usize>,
}

impl Observer {
    /// Index sets for `net`.
    pub fn new(net: &Network) -> Self {
        let junction = net
            .springs
            .iter()
            .enumerate()
            .filter(|(_, s)| s.junction)
            .map(|(k, _)| k)
            .collect();
        let (shoulder_beads, body_beads) =
            (0..net.bead_count()).partition(|&b| net.region_of(b) == Region::Shoulder);
        Self {
            springs: springs_of(net),
            junction,
            shoulder_beads,
            body_beads,
            basal_ring: net.basal_ring(),
            last_shoulder_ring: net.ring_beads(net.shoulder_rings - 1),
            first_body_ring: net.ring_beads(net.shoulder_rings),
        }
    }

    /// One sample at the simulation's current step.
    pub fn sample(&self, sim: &VerletSim, units: &units::Units) -> Observables {
        let x = &sim.state.x;
        let v = &sim.state.v;
        let mut groups = [0.0; 2];
        self.springs.group_energies(x, &mut groups);
        let mut gravity = 0.0;
        let mut floor = 0.0;
        for (name, e) in sim.forces.breakdown(x) {
            match name {
                "gravity" => gravity += e,
                "floor" => floor += e,
                _ => {}
            }
        }
        let tip = mean(x, self.basal_ring.clone());
        // Force of the junction springs on the last shoulder ring (spring's first bead is there).
        let mut fj = [0.0; 3];
        for &s in &self.junction {
            let f = self.springs.force_on_first(x, s);
            for c in 0..3 {
                fj[c] += f[c];
            }
        }
        let a = mean(x, self.last_shoulder_ring.clone());
        let b = mean(x, self.first_body_ring.clone());
        let axis = unit([b[0] - a[0], b[1] - a[1], b[2] - a[2]]);
        let m = sim.integrator.masses();
        let (ps, ms) = momentum(v, m, &self.shoulder_beads);
        let (pb, mb) = momentum(v, m, &self.body_beads);
        Observables {
            step: sim.state.step,
            time: sim.state.time,
            time_ms: units.seconds(sim.state.time) * 1e3,
            kinetic: sim.kinetic_energy(),
            potential: sim.potential_energy(),
            potential_shoulder: groups[GROUP_SHOULDER as usize],
            potential_basal: groups[GROUP_BODY as usize],
            potential_gravity: gravity,
            potential_floor: floor,
            tip_height: tip[2],
            tip_x: tip[0],
            tip_y: tip[1],
            junction_force: norm(fj),
            junction_force_axial: fj[0] * axis[0] + fj[1] * axis[1] + fj[2] * axis[2],
            shoulder_velocity: ps.map(|p| p / ms),
            basal_velocity: pb.map(|p| p / mb),
            momentum_difference_x: pb[0] - ps[0],
            drag_power: sim
                .integrator
                .dissipation()
                .and_then(|d| d.drag_power(x, v))
                .unwrap_or_else(|| {
                    v.iter()
                        .zip(sim.integrator.drag())
                        .map(|(v, g)| g * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]))
                        .sum()
                }),
            dashpot_power: sim
                .integrator
                .dissipation()
                .map_or(0.0, |d| d.dashpot_power(x, v)),
        }
    }
}

fn mean(x: &[[f64; 3]], range: std::ops::Range<usize>) -> [f64; 3] {
    let n = range.len() as f64;
    let mut c = [0.0; 3];
    for p in &x[range] {
        for k in 0..3 {
            c[k] += p[k] / n;
        }
    }
    c
}

fn momentum(v: &[[f64; 3]], m: &[f64], beads: &[usize]) -> ([f64; 3], f64) {
    let mut p = [0.0; 3];
    let mut total = 0.0;
    for &b in beads {
        total += m[b];
        for k in 0..3 {
            p[k] += m[b] * v[b][k];
        }
    }
    (p, total.max(f64::MIN_POSITIVE))
}

fn norm(a: [f64; 3]) -> f64 {
    (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt()
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = norm(a);
    if n > 0.0 { a.map(|c| c / n) } else { a }
}
