//! The pair potentials of eq. 5.1–5.2 in one form.
//!
//! V(r) = ε_LJ[(σ/r)²⁴ − (σ/r)¹²] + ε_Y e^{−r/R}/r for r < r_c, in k_BT with r in σ:
//! - like monomers (eq. 5.1): ε_LJ = 0, ε_Y = ε_αα, R = R_αα;
//! - A–B (eq. 5.2): ε_LJ = ε_AB, ε_Y = ε*_AB = ε^c_AB e^{r₀/R_AB}, R = R_AB.
//!
//! At the cut-off the potential is truncated, energy-shifted (V − V(r_c)) or force-shifted
//! (V − V(r_c) − (r − r_c)V′(r_c)), per [`CutoffShift`].
//!
//! Evaluation is analytic ([`AnalyticForce`]: 1/r by Newton's method and e^{−r/R} by a
//! polynomial, so that the force loop runs in vector lanes, `super::lanes`), or (like LAMMPS's
//! `pair_style table`) by a table in
//! s = r² with cubic Hermite interpolation between knots of F/r and V, built from the analytic
//! values and s-derivatives, so no square root, division or exponential is needed per pair
//! (the cubic is evaluated by Horner's rule in three fused multiply-adds, `f64::mul_add`, which
//! round once on every instruction set; the pair loops are compiled for several).
//! Below the table's inner radius the analytic form is used. The interpolation error is
//! ≤ h⁴ max|f⁗|/384 for knot spacing h, so the spacing is fine where the (σ/r)²⁴ core is steep
//! and coarse beyond (two segments); `tests/micelle_runs.rs` bounds it against the analytic form.

pub use choices::CutoffShift;

use crate::springs::inverse_sqrt;

/// The parameters of one pair type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// ε_LJ \[k_BT\] of the 24-12 term.
    pub lj: f64,
    /// σ of the 24-12 term.
    pub sigma: f64,
    /// ε_Y [k_BT σ] of the screened Coulomb term.
    pub yukawa: f64,
    /// Screening length R \[σ\].
    pub range: f64,
    /// Cut-off r_c \[σ\].
    pub cutoff: f64,
    /// Cut-off treatment.
    pub shift: CutoffShift,
}

/// A pair potential prepared for evaluation.
#[derive(Debug, Clone, PartialEq)]
pub struct PairPotential {
    /// Its parameters.
    pub params: PairParams,
    sigma2: f64,
    inv_range: f64,
    /// r_c².
    pub cutoff2: f64,
    /// Energy subtracted (V(r_c), or 0).
    e_shift: f64,
    /// dV/dr at r_c for the force shift (or 0).
    slope_c: f64,
    /// The interpolation table, when used.
    table: Option<Table>,
}

/// Cubic Hermite table in s = r² of F/r (`force`) and V (`energy`): per interval the four
/// coefficients of c0 + c1 t + c2 t² + c3 t³ with t ∈ [0, 1). Two segments of uniform
/// spacing: [s0, s1) with `n1` intervals, [s1, r_c²) after them, then one interval of zeros
/// that every s ≥ r_c² falls into, so the force loop needs no cut-off branch (a list entry in
/// the skin, beyond the cut-off, is a branch mispredicted at random otherwise).
#[derive(Debug, Clone, PartialEq)]
struct Table {
    s0: f64,
    s1: f64,
    inv_h1: f64,
    inv_h2: f64,
    n1: usize,
    force: Vec<[f64; 4]>,
    energy: Vec<[f64; 4]>,
}

impl Table {
    /// Interval and position in it of s ≥ s0.
    #[inline(always)]
    fn locate(&self, s: f64) -> (usize, f64) {
        let (u, base) = if s < self.s1 {
            ((s - self.s0) * self.inv_h1, 0)
        } else {
            ((s - self.s1) * self.inv_h2, self.n1)
        };
        let k = u as usize;
        let k_all = (base + k).min(self.force.len() - 1);
        (k_all, u - (k_all - base) as f64)
    }
}

/// Hermite coefficients of the interval with values (f0, f1) and slopes (d0, d1) per unit t.
fn hermite(f0: f64, f1: f64, d0: f64, d1: f64) -> [f64; 4] {
    [
        f0,
        d0,
        3.0 * (f1 - f0) - 2.0 * d0 - d1,
        2.0 * (f0 - f1) + d0 + d1,
    ]
}

#[inline(always)]
fn eval(c: &[f64; 4], t: f64) -> f64 {
    c[3].mul_add(t, c[2]).mul_add(t, c[1]).mul_add(t, c[0])
}

impl PairPotential {
    /// Prepares `params`.
    pub fn new(params: PairParams) -> Self {
        let mut p = Self {
            params,
            sigma2: params.sigma * params.sigma,
            inv_range: 1.0 / params.range,
            cutoff2: params.cutoff * params.cutoff,
            e_shift: 0.0,
            slope_c: 0.0,
            table: None,
        };
        let (v_c, dv_c) = p.raw(params.cutoff);
        match params.shift {
            CutoffShift::None => {}
            CutoffShift::Energy => p.e_shift = v_c,
            CutoffShift::Force => {
                p.e_shift = v_c;
                p.slope_c = dv_c;
            }
        }
        p
    }

    /// The same potential evaluated from a table in r²: `n1` intervals from `inner` to
    /// `split`, `n2` from `split` to the cut-off (analytic below `inner`).
    pub fn tabulated(params: PairParams, inner: f64, split: f64, n1: usize, n2: usize) -> Self {
        let mut p = Self::new(params);
        let (n1, n2) = (n1.max(1), n2.max(1));
        let (s0, s1) = (inner * inner, split * split);
        let (h1, h2) = ((s1 - s0) / n1 as f64, (p.cutoff2 - s1) / n2 as f64);
        // F/r, V and their derivatives in s at the knots
        let knot = |s: f64| {
            let r = s.sqrt();
            let (v, dv, d2v) = p.raw3(r);
            let dv = dv - p.slope_c;
            let f = -dv / r;
            let df_dr = -d2v / r + dv / (r * r);
            let e = v - p.e_shift - (r - p.params.cutoff) * p.slope_c;
            // d/ds = (d/dr) / (2r)
            (f, df_dr / (2.0 * r), e, dv / (2.0 * r))
        };
        let mut force = Vec::with_capacity(n1 + n2);
        let mut energy = Vec::with_capacity(n1 + n2);
        for (start, h, n) in [(s0, h1, n1), (s1, h2, n2)] {
            let mut a = knot(start);
            for k in 0..n {
                let b = knot(start + (k + 1) as f64 * h);
                force.push(hermite(a.0, b.0, a.1 * h, b.1 * h));
                energy.push(hermite(a.2, b.2, a.3 * h, b.3 * h));
                a = b;
            }
        }
        force.push([0.0; 4]);
        energy.push([0.0; 4]);
        p.table = Some(Table {
            s0,
            s1,
            inv_h1: 1.0 / h1,
            inv_h2: 1.0 / h2,
            n1,
            force,
            energy,
        });
        p
    }

    /// V, dV/dr and d²V/dr² of the unshifted potential.
    pub fn raw3(&self, r: f64) -> (f64, f64, f64) {
        let inv_r = 1.0 / r;
        let (v, dv) = self.raw_with_inverse(r, inv_r);
        let s2 = self.sigma2 * inv_r * inv_r;
        let s6 = s2 * s2 * s2;
        let s12 = s6 * s6;
        let s24 = s12 * s12;
        let y = self.params.yukawa * (-r * self.inv_range).exp() * inv_r;
        let k = self.inv_range + inv_r;
        let d2v = self.params.lj * (600.0 * s24 - 156.0 * s12) * inv_r * inv_r
            + y * (k * k + inv_r * inv_r);
        (v, dv, d2v)
    }

    /// The unshifted V(r) and dV/dr.
    #[inline(always)]
    pub fn raw(&self, r: f64) -> (f64, f64) {
        self.raw_with_inverse(r, 1.0 / r)
    }

    /// As [`PairPotential::raw`] with 1/r given (the force loop gets it without a division).
    #[inline(always)]
    fn raw_with_inverse(&self, r: f64, inv_r: f64) -> (f64, f64) {
        let s2 = self.sigma2 * inv_r * inv_r;
        let s6 = s2 * s2 * s2;
        let s12 = s6 * s6;
        let s24 = s12 * s12;
        let lj = self.params.lj;
        let y = self.params.yukawa * (-r * self.inv_range).exp() * inv_r;
        let v = lj * (s24 - s12) + y;
        let dv = lj * (12.0 * s12 - 24.0 * s24) * inv_r - y * (self.inv_range + inv_r);
        (v, dv)
    }

    /// V(r) with the cut-off treatment; 0 beyond r_c.
    #[inline]
    pub fn energy(&self, r: f64) -> f64 {
        let rc = self.params.cutoff;
        if let Some(t) = &self.table
            && r * r >= t.s0
        {
            // zero from the cut-off on (the table's last interval)
            let (k, u) = t.locate(r * r);
            return eval(&t.energy[k], u);
        }
        if r >= rc {
            return 0.0;
        }
        let (v, _) = self.raw(r);
        v - self.e_shift - (r - rc) * self.slope_c
    }

    /// −(dV/dr)/r with the cut-off treatment, from r²: the force on i is this times (x_i − x_j).
    /// Zero beyond r_c.
    #[inline(always)]
    pub fn force_over_r(&self, r2: f64) -> f64 {
        if let Some(t) = &self.table
            && r2 >= t.s0
        {
            // zero from the cut-off on (the table's last interval): no cut-off branch
            let (k, u) = t.locate(r2);
            return eval(&t.force[k], u);
        }
        if r2 >= self.cutoff2 {
            return 0.0;
        }
        self.analytic_force_over_r(r2)
    }

    /// Whether the force comes from a table (else from the analytic form of
    /// [`AnalyticForce`]).
    #[inline(always)]
    pub fn is_tabulated(&self) -> bool {
        self.table.is_some()
    }

    /// The coefficients of the analytic force.
    #[inline(always)]
    pub fn analytic(&self) -> AnalyticForce {
        AnalyticForce {
            sigma2: self.sigma2,
            lj: self.params.lj,
            yukawa: self.params.yukawa,
            inv_range: self.inv_range,
            slope_c: self.slope_c,
        }
    }

    /// −(dV/dr)/r below the cut-off, analytic: [`AnalyticForce::force_over_r`].
    #[inline(always)]
    fn analytic_force_over_r(&self, r2: f64) -> f64 {
        self.analytic().force_over_r(r2)
    }
}

/// The analytic force of one pair type, as plain numbers that a loop over mixed pair types
/// can select lane by lane.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct AnalyticForce {
    sigma2: f64,
    lj: f64,
    yukawa: f64,
    inv_range: f64,
    slope_c: f64,
}

impl AnalyticForce {
    /// −(dV/dr)/r with the cut-off treatment for r² < r_c², from r² alone: 1/r by Newton's
    /// method ([`inverse_sqrt`]), e^{−r/R} by [`exp_nonpositive`], no division and no branch,
    /// so that a loop over many r² runs in vector lanes. The one formula of the scalar path
    /// ([`PairPotential::force_over_r`] below the table or without one) and the lane path,
    /// which therefore agree bit for bit.
    #[inline(always)]
    pub fn force_over_r(&self, r2: f64) -> f64 {
        let inv_r = inverse_sqrt(r2);
        let inv_r2 = inv_r * inv_r;
        let r = r2 * inv_r;
        let s2 = self.sigma2 * inv_r2;
        let s6 = s2 * s2 * s2;
        let s12 = s6 * s6;
        let s24 = s12 * s12;
        let y = self.yukawa * exp_nonpositive(-r * self.inv_range) * inv_r;
        let dv = self.lj * (12.0 * s12 - 24.0 * s24) * inv_r - y * (self.inv_range + inv_r);
        -(dv - self.slope_c) * inv_r
    }

    /// `w[k]` = −(dV/dr)/r at r² = |`d[·][k]`|² with the coefficients of `pairs[tag[k]]`
    /// (tag 0, 1 or 2), each r² below its pair's cut-off (the caller keeps only those): one
    /// loop without branches (the coefficients chosen by selects), which the compiler runs in
    /// vector lanes. r² is summed as the caller summed it (no fused multiply-add), so it has
    /// the same bits.
    #[inline(always)]
    pub fn force_over_r_lanes(pairs: &[Self; 3], tag: &[u8], d: [&[f64]; 3], w: &mut [f64]) {
        let n = w.len();
        let (tag, dx, dy, dz) = (&tag[..n], &d[0][..n], &d[1][..n], &d[2][..n]);
        for k in 0..n {
            let r2 = dx[k] * dx[k] + dy[k] * dy[k] + dz[k] * dz[k];
            let pick = |f: fn(&Self) -> f64| match tag[k] {
                0 => f(&pairs[0]),
                1 => f(&pairs[1]),
                _ => f(&pairs[2]),
            };
            let c = Self {
                sigma2: pick(|c| c.sigma2),
                lj: pick(|c| c.lj),
                yukawa: pick(|c| c.yukawa),
                inv_range: pick(|c| c.inv_range),
                slope_c: pick(|c| c.slope_c),
            };
            w[k] = c.force_over_r(r2);
        }
    }
}

/// e^x for x ≤ 0, within 2 units in the last place, without a branch or a library call (so
/// that it runs in vector lanes): x = k ln 2 + f with k = round(x / ln 2) and |f| ≤ ln 2 / 2
/// (Cody and Waite's two-part ln 2, exact products for |k| < 2¹⁰), e^f by its Taylor
/// polynomial of degree 13 (truncation error below 2·10⁻¹⁸ relative), times 2ᵏ built from its
/// bit pattern. x below −708 is raised to −708 (e^x there is below the smallest normal double,
/// and the pair forces that use it are zero to every digit).
#[inline(always)]
pub fn exp_nonpositive(x: f64) -> f64 {
    // 1.5·2⁵²: adding it rounds to an integer, held in the low bits of the sum
    const ROUND: f64 = 6_755_399_441_055_744.0;
    const LN2_HI: f64 = f64::from_bits(0x3FE6_2E42_FEE0_0000);
    const LN2_LO: f64 = f64::from_bits(0x3DEA_39EF_3579_3C76);
    let x = x.clamp(-708.0, 0.0);
    let t = x.mul_add(std::f64::consts::LOG2_E, ROUND);
    let k = t - ROUND;
    let f = k.mul_add(-LN2_LO, k.mul_add(-LN2_HI, x));
    // 1/n! for n = 13 down to 0
    const C: [f64; 14] = [
        1.0 / 6_227_020_800.0,
        1.0 / 479_001_600.0,
        1.0 / 39_916_800.0,
        1.0 / 3_628_800.0,
        1.0 / 362_880.0,
        1.0 / 40_320.0,
        1.0 / 5_040.0,
        1.0 / 720.0,
        1.0 / 120.0,
        1.0 / 24.0,
        1.0 / 6.0,
        0.5,
        1.0,
        1.0,
    ];
    let mut p = C[0];
    for &c in &C[1..] {
        p = p.mul_add(f, c);
    }
    // 2^k: k + 1023 in the exponent field (t's low bits minus ROUND's are k)
    let scale =
        f64::from_bits((t.to_bits().wrapping_sub(ROUND.to_bits()).wrapping_add(1023)) << 52);
    p * scale
}
