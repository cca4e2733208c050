//! Rings of beads and the spring families of section 2.1.
//!
//! Bead b = ring · n + j sits at angle 2πj/n on its ring. Per ring: n ring springs (j, j+1)
//! and n/2 internal springs (j, j+n/2). Per gap between ring i and i+1: n axial springs
//! (j → j) and 2n diagonals (j → j±1). For 50 × 10 that is 750 + 1470 = 2 220 springs.
//! Rest lengths are those of the unstretched straight tube, so the straight tube is stress-free.

use crate::network::{Family, Region, Spring};
use crate::spec::HydraSpec;

/// Dimensions of the unstretched tube in simulation units.
#[derive(Debug, Clone, PartialEq)]
pub struct Geometry {
    /// Number of rings.
    pub rings: u32,
    /// Beads per ring.
    pub per_ring: u32,
    /// Shoulder rings from the head.
    pub shoulder_rings: u32,
    /// Unstretched length \[su\].
    pub length: f64,
    /// Tube radius \[su\].
    pub radius: f64,
}

impl Geometry {
    /// Geometry of the spec's tube.
    pub fn from_spec(spec: &HydraSpec, units: &units::Units) -> Self {
        Self {
            rings: spec.tube.rings,
            per_ring: spec.tube.beads_per_ring,
            shoulder_rings: spec.tube.shoulder_rings,
            length: spec.units.sim_length,
            radius: units.length_to_sim(spec.tube.radius_m),
        }
    }

    /// Number of beads.
    pub fn bead_count(&self) -> usize {
        (self.rings * self.per_ring) as usize
    }

    /// Axial spacing of rings in the unstretched tube.
    pub fn spacing(&self) -> f64 {
        self.length / f64::from(self.rings - 1)
    }

    /// Chord between neighbouring beads of a ring.
    pub fn chord(&self) -> f64 {
        2.0 * self.radius * (std::f64::consts::PI / f64::from(self.per_ring)).sin()
    }

    /// Number of gaps (segments) in the shoulder; the junction gap belongs to the body.
    pub fn shoulder_gaps(&self) -> u32 {
        self.shoulder_rings - 1
    }

    /// Unstretched length of the shoulder and of the body (junction gap included).
    pub fn region_lengths(&self) -> (f64, f64) {
        let a = self.spacing();
        let ls = a * f64::from(self.shoulder_gaps());
        (ls, self.length - ls)
    }
}

/// All springs with unit body stiffness (k₀ = 1) and α in the shoulder; the family weights of
/// the spec multiply each family.
pub fn springs(g: &Geometry, spec: &HydraSpec) -> Vec<Spring> {
    let n = g.per_ring;
    let alpha = spec.elasticity.alpha;
    let w = &spec.tube.families;
    let a = g.spacing();
    let chord = g.chord();
    let bead = |ring: u32, j: u32| ring * n + (j % n);
    let region_of_ring = |ring: u32| {
        if ring < g.shoulder_rings {
            Region::Shoulder
        } else {
            Region::Body
        }
    };
    let mut out = Vec::with_capacity((g.rings * (n + n / 2) + (g.rings - 1) * 3 * n) as usize);
    let mut push = |i: u32, j: u32, family: Family, rest: f64, region: Region, junction: bool| {
        let weight = match family {
            Family::Ring => w.ring,
            Family::Internal => w.internal,
            Family::Axial => w.axial,
            Family::Diagonal => w.diagonal,
            Family::NextRing => w.next_ring,
        };
        let stiffness = weight
            * if region == Region::Shoulder {
                alpha
            } else {
                1.0
            };
        out.push(Spring {
            i,
            j,
            stiffness,
            rest_length: rest,
            family,
            region,
            junction,
        });
    };
    for ring in 0..g.rings {
        let region = region_of_ring(ring);
        for j in 0..n {
            push(
                bead(ring, j),
                bead(ring, j + 1),
                Family::Ring,
                chord,
                region,
                false,
            );
        }
        for j in 0..n / 2 {
            push(
                bead(ring, j),
                bead(ring, j + n / 2),
                Family::Internal,
                2.0 * g.radius,
                region,
                false,
            );
        }
    }
    let diagonal = (a * a + chord * chord).sqrt();
    for ring in 0..g.rings - 1 {
        // A gap is shoulder only when both rings are; the junction gap counts as body.
        let region = if ring + 1 < g.shoulder_rings {
            Region::Shoulder
        } else {
            Region::Body
        };
        let junction = ring + 1 == g.shoulder_rings;
        for j in 0..n {
            push(
                bead(ring, j),
                bead(ring + 1, j),
                Family::Axial,
                a,
                region,
                junction,
            );
            push(
                bead(ring, j),
                bead(ring + 1, j + 1),
                Family::Diagonal,
                diagonal,
                region,
                junction,
            );
            push(
                bead(ring, j),
                bead(ring + 1, j + n - 1),
                Family::Diagonal,
                diagonal,
                region,
                junction,
            );
        }
    }
    if w.next_ring > 0.0 {
        for ring in 0..g.rings.saturating_sub(2) {
            // shoulder only when all three rings spanned are shoulder rings
            let region = if ring + 2 < g.shoulder_rings {
                Region::Shoulder
            } else {
                Region::Body
            };
            for j in 0..n {
                push(
                    bead(ring, j),
                    bead(ring + 2, j),
                    Family::NextRing,
                    2.0 * a,
                    region,
                    false,
                );
            }
        }
    }
    out
}

/// Stability limit 2/ω_max of the explicit step, with ω_max² bounded (Gershgorin) by
/// max over beads of 2 Σ k / m for the springs on that bead.
pub fn stability_limit(springs: &[Spring], masses: &[f64]) -> f64 {
    let mut sum_k = vec![0.0; masses.len()];
    for s in springs {
        sum_k[s.i as usize] += s.stiffness;
        sum_k[s.j as usize] += s.stiffness;
    }
    let omega2 = sum_k
        .iter()
        .zip(masses)
        .map(|(k, m)| 2.0 * k / m)
        .fold(0.0, f64::max);
    if omega2 > 0.0 {
        2.0 / omega2.sqrt()
    } else {
        f64::INFINITY
    }
}

/// Small-strain axial stiffness per gap, Σ k cos²θ over the springs of one body gap, for k₀.
pub fn gap_axial_stiffness(g: &Geometry, k0: f64, spec: &HydraSpec) -> f64 {
    let a = g.spacing();
    let chord = g.chord();
    let cos2 = a * a / (a * a + chord * chord);
    let w = &spec.tube.families;
    f64::from(g.per_ring) * k0 * (w.axial + 2.0 * w.diagonal * cos2)
}

/// Affine estimate of the body's bending stiffness B = EA r²/2 (thin-walled tube).
pub fn bending_stiffness(g: &Geometry, k0: f64, spec: &HydraSpec) -> f64 {
    let ea = gap_axial_stiffness(g, k0, spec) * g.spacing();
    ea * g.radius * g.radius / 2.0
}
