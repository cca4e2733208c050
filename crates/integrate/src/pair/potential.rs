//! The pair potentials of eq. 5.1–5.2 in one form.
//!
//! V(r) = ε_LJ[(σ/r)²⁴ − (σ/r)¹²] + ε_Y e^{−r/R}/r for r < r_c, in k_BT with r in σ:
//! - like monomers (eq. 5.1): ε_LJ = 0, ε_Y = ε_αα, R = R_αα;
//! - A–B (eq. 5.2): ε_LJ = ε_AB, ε_Y = ε*_AB = ε^c_AB e^{r₀/R_AB}, R = R_AB.
//!
//! At the cut-off the potential is truncated, energy-shifted (V − V(r_c)) or force-shifted
//! (V − V(r_c) − (r − r_c)V′(r_c)), per [`Shift`].

/// Cut-off treatment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Shift {
    /// Plain truncation: V and F jump at r_c.
    None,
    /// V(r_c) subtracted: V is continuous, F jumps.
    Energy,
    /// V and F both go to zero at r_c.
    Force,
}

/// The parameters of one pair type.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairParams {
    /// ε_LJ [k_BT] of the 24-12 term.
    pub lj: f64,
    /// σ of the 24-12 term.
    pub sigma: f64,
    /// ε_Y [k_BT σ] of the screened Coulomb term.
    pub yukawa: f64,
    /// Screening length R [σ].
    pub range: f64,
    /// Cut-off r_c [σ].
    pub cutoff: f64,
    /// Cut-off treatment.
    pub shift: Shift,
}

/// A pair potential prepared for evaluation.
#[derive(Debug, Clone, Copy, PartialEq)]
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
        };
        let (v_c, dv_c) = p.raw(params.cutoff);
        match params.shift {
            Shift::None => {}
            Shift::Energy => p.e_shift = v_c,
            Shift::Force => {
                p.e_shift = v_c;
                p.slope_c = dv_c;
            }
        }
        p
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
        if r2 >= self.cutoff2 {
            return 0.0;
        }
        // one square root and one division per pair
        let inv_r2 = 1.0 / r2;
        let r = r2.sqrt();
        let inv_r = r * inv_r2;
        let (_, dv) = self.raw_with_inverse(r, inv_r);
        -(dv - self.slope_c) * inv_r
    }
}
