//! Harmonic springs U = ½ k (r − l₀)², r = |x_j − x_i|, F_i = k (r − l₀) (x_j − x_i)/r.
//!
//! Springs are kept as a flat list (for per-spring queries and energy groups) and, for speed,
//! compiled into a `plan` on first use: springs whose bead indices differ by the same offset d
//! over a dense range of i become a *band* (`i → i + d` for i in a contiguous range, with k = 0
//! fillers for missing pairs), which is evaluated on contiguous structure-of-arrays slices and
//! vectorises; the rest stay in a generic list (separations gathered into contiguous arrays, so
//! that its pair factors vectorise too). The plan numbers the beads its own way first
//! ([`HarmonicSprings::bead_order`]): a tube of 10-bead rings numbered ring by ring is
//! evaluated position by position, where every spring family is one dense band. Each element's arithmetic is the same in both
//! paths and on every instruction set (fused multiply-adds only where written, as
//! `f64::mul_add`), and sums run in a fixed order, so results do not depend on the CPU's vector
//! width. The column form
//! ([`crate::columns::ColumnForce`]) reads the positions where the integrator keeps them and
//! writes the first beads' shares straight into the output, so it skips the copies of the
//! per-bead form; the bits are the same.
//!
//! Each element's pair factor m = k (r − l₀)/r comes from [`pair_factor`]: 1/r is an inverse
//! square root by Newton's method ([`inverse_sqrt`]), multiplications and fused multiply-adds
//! only, so the CPU's divide unit (which a square root and a division per spring would queue on)
//! stays out of the hot loop. It is within a few units in the last place of 1/√r², far below the
//! integration error, and the same bits on every instruction set: each `f64::mul_add` rounds
//! once wherever it runs (in software on a CPU without FMA, which is slow but exact).
//!
//! Squared separations are raised to [`MIN_SEPARATION`]² before the inverse square root, so two
//! beads at the same point (or a k = 0 filler) give zero force instead of NaN: m stays finite for
//! any k l₀ below 10¹⁵⁸, and m · 0 = 0. A NaN separation still gives a NaN force.

mod plan;

/// The separation below which a spring takes 1/r as 1/`MIN_SEPARATION` \[su\].
pub const MIN_SEPARATION: f64 = 1e-150;

/// The bit pattern whose shift-and-subtract gives 1/√x to about 3.4 % for any positive normal
/// x (the double-precision counterpart of the well-known single-precision constant).
const INVERSE_SQRT_MAGIC: u64 = 0x5FE6_EB50_C7B5_37A9;

/// 1/√x for x ≥ [`MIN_SEPARATION`]² (smaller or NaN x is raised to it), within 4 units in the
/// last place: a bit-pattern guess, then four Newton steps y ← y (3/2 − x y²/2), each of which
/// squares the relative error (3.4·10⁻² → 1.7·10⁻³ → 4.6·10⁻⁶ → 3·10⁻¹¹ → rounding).
#[inline(always)]
pub fn inverse_sqrt(x: f64) -> f64 {
    let x = x.max(MIN_SEPARATION * MIN_SEPARATION);
    let mut y = f64::from_bits(INVERSE_SQRT_MAGIC.wrapping_sub(x.to_bits() >> 1));
    let half = 0.5 * x;
    for _ in 0..4 {
        y *= (-half).mul_add(y * y, 1.5);
    }
    y
}

/// |d|² for a separation d, as every spring path computes it (two fused multiply-adds).
#[inline(always)]
pub fn squared_length(dx: f64, dy: f64, dz: f64) -> f64 {
    dz.mul_add(dz, dy.mul_add(dy, dx * dx))
}

/// m = k (r − l₀)/r from r² = |d|², so that the force on the first bead is m d: the arithmetic
/// of every spring path (bands, generic springs, [`HarmonicSprings::force_on_first`]).
#[inline(always)]
pub fn pair_factor(r2: f64, k: f64, rest: f64) -> f64 {
    let y = inverse_sqrt(r2);
    k * r2.mul_add(y, -rest) * y
}

use crate::Vec3;
use crate::columns::{ColumnForce, Columns, ColumnsMut};
use crate::force::Force;
use plan::{Output, Plan};

/// A list of harmonic springs, each tagged with an energy group (e.g. shoulder / body).
#[derive(Debug, Clone, Default)]
pub struct HarmonicSprings {
    ij: Vec<[u32; 2]>,
    k: Vec<f64>,
    rest: Vec<f64>,
    group: Vec<u8>,
    plan: Option<Plan>,
    /// Columns come in the plan's order ([`ColumnForce::set_order`]), not the natural one.
    columns_in_order: bool,
}

impl HarmonicSprings {
    /// An empty list.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds a spring between beads i and j with stiffness k, rest length l₀ and energy group.
    pub fn add(&mut self, i: u32, j: u32, k: f64, rest: f64, group: u8) {
        self.ij.push([i, j]);
        self.k.push(k);
        self.rest.push(rest);
        self.group.push(group);
        self.plan = None;
        self.columns_in_order = false;
    }

    /// Number of springs.
    pub fn len(&self) -> usize {
        self.k.len()
    }

    /// True when there are no springs.
    pub fn is_empty(&self) -> bool {
        self.k.is_empty()
    }

    /// Energy of each group added into `out` (indexed by group).
    pub fn group_energies(&self, x: &[Vec3], out: &mut [f64]) {
        for s in 0..self.len() {
            let (_, r) = self.delta(x, s);
            out[self.group[s] as usize] += 0.5 * self.k[s] * (r - self.rest[s]).powi(2);
        }
    }

    /// Force that spring `s` exerts on its first bead i (towards j when stretched).
    pub fn force_on_first(&self, x: &[Vec3], s: usize) -> Vec3 {
        let [i, j] = self.ij[s];
        let (a, b) = (x[i as usize], x[j as usize]);
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let m = pair_factor(squared_length(d[0], d[1], d[2]), self.k[s], self.rest[s]);
        [m * d[0], m * d[1], m * d[2]]
    }

    /// Fraction of springs evaluated in vectorised bands (after the first evaluation).
    pub fn banded_fraction(&self) -> Option<f64> {
        self.plan
            .as_ref()
            .map(|p| p.banded_springs() as f64 / self.len().max(1) as f64)
    }

    /// Fraction of band elements that are real springs rather than k = 0 fillers (which cost
    /// as much to evaluate), after the first evaluation.
    pub fn band_fill(&self) -> Option<f64> {
        self.plan
            .as_ref()
            .map(|p| p.banded_springs() as f64 / p.band_slots().max(1) as f64)
    }

    /// Band elements evaluated each step: springs in bands plus k = 0 fillers (after the first
    /// evaluation).
    pub fn band_elements(&self) -> Option<usize> {
        self.plan.as_ref().map(|p| p.band_slots())
    }

    /// The order the springs are evaluated in for `beads` beads, `order[slot] = bead` (`None`:
    /// the natural order), compiling the plan if needed. The plan tries the natural order and,
    /// for each divisor p of the bead count, the transpose that reads the beads as rows of p
    /// column by column, and keeps the one with the fewest band elements and generic springs:
    /// a tube of rings numbered ring by ring is evaluated position by position, where every
    /// spring family is one dense band. Every path (per bead, columns in either order)
    /// evaluates in this order, so they give the same bits.
    pub fn bead_order(&mut self, beads: usize) -> Option<&[u32]> {
        self.plan(beads).order()
    }

    /// Band elements (springs and k = 0 fillers) evaluated per step for `beads` beads,
    /// compiling the plan if needed.
    pub fn band_elements_for(&mut self, beads: usize) -> Option<usize> {
        let slots = self.plan(beads).band_slots();
        (slots > 0).then_some(slots)
    }

    /// Seconds that `steps` passes of the spring bands take with the positions `x` of one run
    /// (per bead) repeated in `lanes` interleaved vector lanes, the layout of runs advanced
    /// together (see the plan's `time_lanes`); `lanes` = 1 is one run's bands. A measurement
    /// for `cargo xtask bench`, which divides by the band elements and lanes.
    pub fn time_band_lanes(&mut self, x: &[Vec3], lanes: usize, steps: u64) -> f64 {
        let beads = x.len();
        let plan = self.plan(beads);
        let mut cols: [Vec<f64>; 3] = std::array::from_fn(|_| vec![0.0; beads]);
        let [c0, c1, c2] = &mut cols;
        let mut soa = [&mut c0[..], &mut c1[..], &mut c2[..]];
        match plan.order() {
            Some(order) => crate::columns::split_beads_in(x, order, &mut soa),
            None => crate::columns::split_beads(x, &mut soa),
        }
        plan.time_lanes([&cols[0], &cols[1], &cols[2]], lanes, steps)
    }

    /// The plan for `beads` beads, compiled on first use (or when the bead count changed).
    fn plan(&mut self, beads: usize) -> &mut Plan {
        if self.plan.as_ref().is_none_or(|p| p.beads() != beads) {
            self.plan = None;
            self.columns_in_order = false;
        }
        self.plan
            .get_or_insert_with(|| Plan::new(&self.ij, &self.k, &self.rest, beads))
    }

    fn evaluate(&mut self, x: &[Vec3], f: &mut [Vec3], out: Output<&[Vec3]>) {
        self.plan(x.len()).evaluate(x, f, out);
    }

    fn evaluate_columns(&mut self, x: Columns<'_>, f: ColumnsMut<'_>, out: Output<Columns<'_>>) {
        let beads = x
            .iter()
            .map(|c| c.len())
            .chain(f.iter().map(|c| c.len()))
            .min();
        let in_order = self.columns_in_order;
        self.plan(beads.unwrap_or(0))
            .evaluate_columns(x, f, out, in_order);
    }

    fn delta(&self, x: &[Vec3], s: usize) -> (Vec3, f64) {
        let [i, j] = self.ij[s];
        let (a, b) = (x[i as usize], x[j as usize]);
        let d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        (d, (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt())
    }
}

impl Force for HarmonicSprings {
    fn name(&self) -> &'static str {
        "springs"
    }

    fn accumulate(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        self.evaluate(x, f, Output::Add);
    }

    fn assign(&mut self, x: &[Vec3], f: &mut [Vec3]) {
        self.evaluate(x, f, Output::Assign);
    }

    fn assign_plus(&mut self, x: &[Vec3], f: &mut [Vec3], plus: &[Vec3]) {
        if plus.len() == f.len() && f.len() == x.len() {
            self.evaluate(x, f, Output::AssignPlus(plus));
        } else {
            self.assign(x, f);
            crate::force::add_per_bead(plus, f);
        }
    }

    fn columns(&mut self) -> Option<&mut dyn ColumnForce> {
        Some(self)
    }

    fn energy(&self, x: &[Vec3]) -> f64 {
        (0..self.len())
            .map(|s| {
                let (_, r) = self.delta(x, s);
                0.5 * self.k[s] * (r - self.rest[s]).powi(2)
            })
            .sum()
    }
}

impl ColumnForce for HarmonicSprings {
    fn accumulate_columns(&mut self, x: Columns<'_>, f: ColumnsMut<'_>) {
        self.evaluate_columns(x, f, Output::Add);
    }

    fn assign_columns(&mut self, x: Columns<'_>, f: ColumnsMut<'_>) {
        self.evaluate_columns(x, f, Output::Assign);
    }

    fn assign_plus_columns(&mut self, x: Columns<'_>, mut f: ColumnsMut<'_>, plus: Columns<'_>) {
        let n = f[0].len();
        let lengths = x.iter().chain(&plus).map(|c| c.len());
        if lengths.chain(f.iter().map(|c| c.len())).all(|len| len == n) {
            self.evaluate_columns(x, f, Output::AssignPlus(plus));
        } else {
            self.assign_columns(x, crate::columns::reborrow(&mut f));
            crate::columns::add_columns(plus, f);
        }
    }

    /// The plan's order ([`HarmonicSprings::bead_order`]).
    fn preferred_order(&mut self, beads: usize) -> Option<&[u32]> {
        self.bead_order(beads)
    }

    /// The natural order, or the plan's own.
    fn set_order(&mut self, order: Option<&[u32]>) -> bool {
        self.columns_in_order = match order {
            None => false,
            Some(order) => self.plan(order.len()).order() == Some(order),
        };
        order.is_none() || self.columns_in_order
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The Newton iteration ends at rounding: within 4 units in the last place of 1/√x
    /// (√ and ÷ correctly rounded, at most about one unit off themselves) over the whole range
    /// of squared separations, odd and even exponents alike.
    #[test]
    fn inverse_sqrt_is_within_a_few_ulp_of_one_over_the_square_root() {
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut worst: f64 = 0.0;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            let u = (state >> 11) as f64 / (1u64 << 53) as f64;
            let x = 10f64.powf(-300.0 + 600.0 * u);
            let reference = 1.0 / x.sqrt();
            worst = worst.max(((inverse_sqrt(x) - reference) / reference).abs());
        }
        assert!(
            worst <= 4.0 * f64::EPSILON,
            "worst relative error {worst:e}"
        );
    }

    #[test]
    fn pair_factor_is_hookes_law_and_finite_at_zero_separation() {
        // k = 3, l0 = 1, r = 2: m = 3 (2 - 1)/2
        let m = pair_factor(4.0, 3.0, 1.0);
        assert!((m - 1.5).abs() <= 4.0 * f64::EPSILON * 1.5, "{m}");
        assert!(pair_factor(1.0, 3.0, 1.0).abs() <= 4.0 * f64::EPSILON * 3.0);
        let at_zero = pair_factor(0.0, 1e3, 1.0);
        assert!(at_zero.is_finite() && at_zero * 0.0 == 0.0, "{at_zero}");
        assert!(pair_factor(f64::NAN, 1.0, 1.0).is_nan());
        assert!(!pair_factor(f64::INFINITY, 1.0, 1.0).is_finite());
    }
}
