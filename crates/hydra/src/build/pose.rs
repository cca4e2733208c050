//! The initial stretched, bent pose (sections 2.5 and 3.1).
//!
//! The centre line leaves the clamped head ring at `shoulder_angle_deg` to the substrate and
//! runs straight through the (stiff) shoulder — appendix A: the shoulder is flat at the start and
//! bends during contraction. At the start of the body a circular arc of length `bend_length`
//! turns it down, and the rest of the body runs straight to the floor, where the basal ring
//! rests. The descent angle ψ of the body is solved so that both the head ring and the basal
//! ring touch the floor (lowest bead at the WCA minimum 2^(1/6)σ). Ring planes are normal to the
//! centre line; ring spacing is the unstretched spacing times (1 + strain of the region).

use super::BuildError;
use super::topology::Geometry;
use crate::spec::{HydraSpec, StrainSplit};

/// Strains (shoulder, body) whose length-weighted sum is the spec's strain.
pub fn strain_split(spec: &HydraSpec, g: &Geometry) -> (f64, f64) {
    let eps = spec.elasticity.strain;
    match spec.elasticity.strain_split {
        StrainSplit::Uniform => (eps, eps),
        StrainSplit::Series => {
            // equal tension: EA_s ε_s = EA_b ε_b with EA_s = α EA_b, and ε_s L_s + ε_b L_b = ε L
            let (ls, lb) = g.region_lengths();
            let alpha = spec.elasticity.alpha;
            let es = eps * g.length / (alpha * lb + ls);
            (es, alpha * es)
        }
        StrainSplit::Interpolated => {
            // ε_b = α^p ε_s with ε_s L_s + ε_b L_b = ε L
            let (ls, lb) = g.region_lengths();
            let rho = spec.elasticity.alpha.powf(spec.elasticity.split_exponent);
            let es = eps * g.length / (rho * lb + ls);
            (es, rho * es)
        }
    }
}

/// A centre line: straight, arc, straight, in the x–z plane.
struct CentreLine {
    start: [f64; 3],
    theta: f64,
    straight: f64,
    bend: f64,
    psi: f64,
}

impl CentreLine {
    fn curvature(&self) -> f64 {
        (self.theta + self.psi) / self.bend
    }

    /// Point and tangent angle (from the horizontal, up positive) at arc length s.
    fn at(&self, s: f64) -> ([f64; 3], f64) {
        let [x0, y0, z0] = self.start;
        let (st, ct) = self.theta.sin_cos();
        if s <= self.straight {
            return ([x0 + s * ct, y0, z0 + s * st], self.theta);
        }
        let c1 = [x0 + self.straight * ct, y0, z0 + self.straight * st];
        let (arc_x, arc_z, end_angle) = self.arc(s.min(self.straight + self.bend) - self.straight);
        let c = [c1[0] + arc_x, y0, c1[2] + arc_z];
        if s <= self.straight + self.bend {
            return (c, end_angle);
        }
        let rest = s - self.straight - self.bend;
        let (sp, cp) = self.psi.sin_cos();
        ([c[0] + rest * cp, y0, c[2] - rest * sp], -self.psi)
    }

    /// Displacement (dx, dz) and tangent angle after arc length u of the bend.
    fn arc(&self, u: f64) -> (f64, f64, f64) {
        if self.bend <= 0.0 || u <= 0.0 {
            return (0.0, 0.0, self.theta);
        }
        let kappa = self.curvature();
        let phi = self.theta - kappa * u;
        if kappa.abs() < 1e-12 {
            let (st, ct) = self.theta.sin_cos();
            return (u * ct, u * st, phi);
        }
        (
            (self.theta.sin() - phi.sin()) / kappa,
            (phi.cos() - self.theta.cos()) / kappa,
            phi,
        )
    }
}

/// Bead positions of the initial pose.
pub fn initial_pose(
    spec: &HydraSpec,
    g: &Geometry,
    eps_s: f64,
    eps_b: f64,
) -> Result<Vec<[f64; 3]>, BuildError> {
    let a = g.spacing();
    let r = g.radius;
    let theta = spec.pose.shoulder_angle_deg.to_radians();
    let contact = 2f64.powf(1.0 / 6.0) * spec.environment.floor.sigma;
    let ring_s: Vec<f64> = std::iter::once(0.0)
        .chain((0..g.rings - 1).scan(0.0, |s, gap| {
            *s += a
                * (1.0
                    + if gap < g.shoulder_gaps() {
                        eps_s
                    } else {
                        eps_b
                    });
            Some(*s)
        }))
        .collect();
    let straight = ring_s[(g.shoulder_rings - 1) as usize];
    let total = ring_s[ring_s.len() - 1];
    let bend = spec.pose.bend_length;
    if straight + bend >= total {
        return Err(BuildError::Pose(format!(
            "pose.bend_length = {bend} su leaves no straight body (stretched body length {:.3} su)",
            total - straight
        )));
    }
    let start = [0.0, 0.0, contact + r * theta.cos()];
    // Height mismatch of the basal ring's lowest bead for a descent angle psi.
    let mismatch = |psi: f64| {
        let line = CentreLine {
            start,
            theta,
            straight,
            bend,
            psi,
        };
        let (c, _) = line.at(total);
        c[2] - r * psi.cos() - contact
    };
    let (mut lo, mut hi) = (0.0_f64, std::f64::consts::FRAC_PI_2);
    if mismatch(lo) < 0.0 || mismatch(hi) > 0.0 {
        return Err(BuildError::Pose(format!(
            "no descent angle puts the basal ring on the floor (shoulder {straight:.3} su at {} deg, body {:.3} su)",
            spec.pose.shoulder_angle_deg,
            total - straight
        )));
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if mismatch(mid) > 0.0 {
            lo = mid
        } else {
            hi = mid
        }
    }
    let line = CentreLine {
        start,
        theta,
        straight,
        bend,
        psi: 0.5 * (lo + hi),
    };
    let n = g.per_ring as usize;
    let mut out = Vec::with_capacity(g.bead_count());
    for &s in &ring_s {
        let (c, phi) = line.at(s);
        let n1 = [-phi.sin(), 0.0, phi.cos()];
        for j in 0..n {
            let beta = std::f64::consts::TAU * j as f64 / n as f64;
            let (sb, cb) = beta.sin_cos();
            out.push([c[0] + r * cb * n1[0], c[1] + r * sb, c[2] + r * cb * n1[2]]);
        }
    }
    Ok(out)
}

/// Bead positions of the unstretched straight tube along +x (ring 0 at x = 0), with its axis at
/// height `axis_height`; the rest state of every spring.
pub fn straight_tube(g: &Geometry, axis_height: f64) -> Vec<[f64; 3]> {
    let a = g.spacing();
    let n = g.per_ring as usize;
    let mut out = Vec::with_capacity(g.bead_count());
    for ring in 0..g.rings {
        for j in 0..n {
            let beta = std::f64::consts::TAU * j as f64 / n as f64;
            let (sb, cb) = beta.sin_cos();
            out.push([
                f64::from(ring) * a,
                g.radius * sb,
                axis_height + g.radius * cb,
            ]);
        }
    }
    out
}
