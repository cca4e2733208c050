//! Bond extension, bond alignment with the flow and branching, over the whole box and per
//! layer (measurements the thesis lists as future work, section 5.6). Pure functions of
//! positions and the A–B bonds of [`super::chains::bonds`].
//!
//! For each bond with unit vector b̂ (nearest image, from the lower index to the higher; the
//! sign does not matter) the alignment tensor is Q = ⟨(3 b̂ ⊗ b̂ − I)/2⟩. Its xx component is
//! ⟨P2(cos θ_x)⟩, θ_x the angle to the flow direction x: 1 for bonds all along x, −1/2 for
//! bonds all perpendicular to it, 0 for isotropic ones. The flow-alignment angle
//! χ = ½ atan2(2Q_xz, Q_xx − Q_zz) is the angle between x and the principal axis of Q's x–z
//! block (the flow–gradient plane). A bond belongs to the layer of its midpoint's height; a
//! monomer to the layer of its height (so the wall monomers, outside the layers, are not
//! counted).

use super::chains::degrees;

/// Layers of equal thickness from `z0` (the bulk layers of a run under shear).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LayerGrid {
    /// Bottom of the first layer \[σ\].
    pub z0: f64,
    /// Layer thickness \[σ\].
    pub thickness: f64,
    /// Number of layers.
    pub count: usize,
}

impl LayerGrid {
    /// The layer holding height `z`, if any.
    pub fn of(&self, z: f64) -> Option<usize> {
        let f = (z - self.z0) / self.thickness;
        (f >= 0.0 && f < self.count as f64).then_some(f as usize)
    }
}

/// Sums over a set of bonds: count, Σ length, Σ (3 b̂ ⊗ b̂ − I)/2 as \[xx, yy, zz, xy, xz, yz\].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct BondSums {
    /// Bonds.
    pub bonds: u64,
    /// Σ |b| \[σ\].
    pub length: f64,
    /// Σ (3 b̂ ⊗ b̂ − I)/2.
    pub q: [f64; 6],
}

impl BondSums {
    /// Adds a bond vector.
    pub fn add(&mut self, b: [f64; 3]) {
        let r = (b[0] * b[0] + b[1] * b[1] + b[2] * b[2]).sqrt();
        if r.is_nan() || r <= 0.0 {
            return;
        }
        let u = b.map(|c| c / r);
        self.bonds += 1;
        self.length += r;
        let pairs = [(0, 0), (1, 1), (2, 2), (0, 1), (0, 2), (1, 2)];
        for (k, (a, c)) in pairs.into_iter().enumerate() {
            let delta = if a == c { 1.0 } else { 0.0 };
            self.q[k] += 0.5 * (3.0 * u[a] * u[c] - delta);
        }
    }

    /// Adds the sums of `other`.
    pub fn merge(&mut self, other: &BondSums) {
        self.bonds += other.bonds;
        self.length += other.length;
        for (a, b) in self.q.iter_mut().zip(other.q) {
            *a += b;
        }
    }

    /// Mean bond length \[σ\] (0 without bonds).
    pub fn mean_length(&self) -> f64 {
        if self.bonds == 0 {
            0.0
        } else {
            self.length / self.bonds as f64
        }
    }

    /// The mean alignment tensor Q (zero without bonds).
    pub fn mean_q(&self) -> [f64; 6] {
        let n = self.bonds.max(1) as f64;
        self.q.map(|c| c / n)
    }

    /// ⟨P2(cos θ_x)⟩ = Q_xx (0 without bonds).
    pub fn p2_x(&self) -> f64 {
        self.mean_q()[0]
    }

    /// The flow-alignment angle χ = ½ atan2(2Q_xz, Q_xx − Q_zz) in degrees (0 without bonds).
    pub fn angle_deg(&self) -> f64 {
        let q = self.mean_q();
        if self.bonds == 0 {
            return 0.0;
        }
        0.5 * (2.0 * q[4]).atan2(q[0] - q[2]).to_degrees()
    }
}

/// The bond vector x_j − x_i of a bond (i, j), nearest image along periodic axes.
pub fn bond_vector(
    x: &[[f64; 3]],
    (i, j): (u32, u32),
    lengths: [f64; 3],
    periodic: [bool; 3],
) -> Option<[f64; 3]> {
    let (a, b) = (x.get(i as usize)?, x.get(j as usize)?);
    let mut d = [0.0; 3];
    for k in 0..3 {
        d[k] = b[k] - a[k];
        if periodic[k] && lengths[k] > 0.0 {
            d[k] -= lengths[k] * (d[k] / lengths[k]).round();
        }
    }
    Some(d)
}

/// Bond sums over every bond, and per layer of `grid` when given (bond at its midpoint).
pub fn bond_sums(
    x: &[[f64; 3]],
    bonds: &[(u32, u32)],
    lengths: [f64; 3],
    periodic: [bool; 3],
    grid: Option<&LayerGrid>,
) -> (BondSums, Vec<BondSums>) {
    let mut all = BondSums::default();
    let mut layers = vec![BondSums::default(); grid.map_or(0, |g| g.count)];
    for &bond in bonds {
        let Some(d) = bond_vector(x, bond, lengths, periodic) else {
            continue;
        };
        all.add(d);
        if let Some(g) = grid {
            let mid = x[bond.0 as usize][2] + 0.5 * d[2];
            if let Some(k) = g.of(mid) {
                layers[k].add(d);
            }
        }
    }
    (all, layers)
}

/// Per layer of `grid`: (monomers, monomers with three or more bonds).
pub fn branching_per_layer(
    x: &[[f64; 3]],
    bonds: &[(u32, u32)],
    grid: &LayerGrid,
) -> Vec<(u64, u64)> {
    let degree = degrees(x.len(), bonds);
    let mut out = vec![(0u64, 0u64); grid.count];
    for (p, d) in x.iter().zip(&degree) {
        if let Some(k) = grid.of(p[2]) {
            out[k].0 += 1;
            out[k].1 += u64::from(*d >= 3);
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(n: usize, dir: [f64; 3]) -> (Vec<[f64; 3]>, Vec<(u32, u32)>) {
        let x = (0..n)
            .map(|i| dir.map(|c| 5.0 + 1.05 * i as f64 * c))
            .collect();
        let bonds = (0..n as u32 - 1).map(|i| (i, i + 1)).collect();
        (x, bonds)
    }

    #[test]
    fn a_straight_chain_along_x_has_p2_one_and_along_z_minus_one_half() {
        let free = [false; 3];
        let (x, b) = line(10, [1.0, 0.0, 0.0]);
        let (s, _) = bond_sums(&x, &b, [100.0; 3], free, None);
        assert!((s.p2_x() - 1.0).abs() < 1e-12, "{}", s.p2_x());
        assert!((s.mean_length() - 1.05).abs() < 1e-12);
        assert!(s.angle_deg().abs() < 1e-9);
        let (x, b) = line(10, [0.0, 0.0, 1.0]);
        let (s, _) = bond_sums(&x, &b, [100.0; 3], free, None);
        assert!((s.p2_x() + 0.5).abs() < 1e-12, "{}", s.p2_x());
        // a chain tilted by 30° towards +z in the x–z plane
        let t = 30f64.to_radians();
        let (x, b) = line(10, [t.cos(), 0.0, t.sin()]);
        let (s, _) = bond_sums(&x, &b, [100.0; 3], free, None);
        assert!((s.angle_deg() - 30.0).abs() < 1e-9, "{}", s.angle_deg());
        assert!((s.p2_x() - 0.5 * (3.0 * t.cos().powi(2) - 1.0)).abs() < 1e-12);
    }

    #[test]
    fn bonds_and_branch_points_land_in_the_layers_of_their_midpoints() {
        // a chain along z through five layers of 1 σ from z0 = 2
        let x: Vec<[f64; 3]> = (0..6).map(|i| [1.0, 1.0, 2.0 + i as f64]).collect();
        let mut bonds: Vec<(u32, u32)> = (0..5).map(|i| (i, i + 1)).collect();
        // a third bond on monomer 2 (layer 2) makes it a branch point
        let mut x = x;
        x.push([2.0, 1.0, 4.5]);
        bonds.push((2, 6));
        let grid = LayerGrid {
            z0: 2.0,
            thickness: 1.0,
            count: 5,
        };
        let (all, layers) = bond_sums(&x, &bonds, [10.0; 3], [false; 3], Some(&grid));
        assert_eq!(all.bonds, 6);
        let counts: Vec<u64> = layers.iter().map(|l| l.bonds).collect();
        // midpoints 2.5, 3.5, 4.5 and 4.25 (the side bond), 5.5, 6.5
        assert_eq!(counts, vec![1, 1, 2, 1, 1]);
        let br = branching_per_layer(&x, &bonds, &grid);
        assert_eq!(br[2], (2, 1));
        assert_eq!(br.iter().map(|b| b.1).sum::<u64>(), 1);
    }

    /// Splitmix64 as a uniform number in [0, 1): test data only.
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    /// A freely jointed chain held at one end and pulled along x at the other with force F
    /// (bond length b, f = F b / k_BT): every bond carries the tension F, so each bond's
    /// direction is independent with density ∝ exp(f cos θ_x), sampled exactly by inverting
    /// its distribution, cos θ_x = 1 + ln(1 − u(1 − e^{−2f}))/f. Then
    /// ⟨P2(cos θ_x)⟩ = 1 − 3 L(f)/f with L(f) = coth f − 1/f the Langevin function.
    fn pulled_chain(f: f64, n: usize, seed: &mut u64) -> (Vec<[f64; 3]>, Vec<(u32, u32)>) {
        let mut x = vec![[0.0; 3]];
        for _ in 0..n {
            let u = uniform(seed);
            let c = if f > 0.0 {
                1.0 + (1.0 - u * (1.0 - (-2.0 * f).exp())).ln() / f
            } else {
                2.0 * u - 1.0
            };
            let s = (1.0 - c * c).max(0.0).sqrt();
            let phi = 2.0 * std::f64::consts::PI * uniform(seed);
            let last = *x.last().expect("one monomer at least");
            x.push([
                last[0] + c,
                last[1] + s * phi.cos(),
                last[2] + s * phi.sin(),
            ]);
        }
        let bonds = (0..n as u32).map(|i| (i, i + 1)).collect();
        (x, bonds)
    }

    #[test]
    fn a_chain_pulled_along_x_aligns_as_the_freely_jointed_chain_under_tension() {
        let mut seed = 5;
        let n = 20_000;
        for f in [0.0, 1.0, 5.0] {
            let (x, b) = pulled_chain(f, n, &mut seed);
            let (s, _) = bond_sums(&x, &b, [1e9; 3], [false; 3], None);
            let expected = if f == 0.0 {
                0.0
            } else {
                1.0 - 3.0 * (1.0 / f.tanh() - 1.0 / f) / f
            };
            // independent bonds: the standard error of the mean of P2 (|P2| ≤ 1, variance
            // ≤ 1/5 for isotropic bonds, less when aligned) is at most sqrt(0.2/n)
            let tol = 4.0 * (0.2 / n as f64).sqrt();
            assert!(
                (s.p2_x() - expected).abs() < tol,
                "f = {f}: <P2> = {}, expected {expected} ± {tol}",
                s.p2_x()
            );
        }
    }
}
