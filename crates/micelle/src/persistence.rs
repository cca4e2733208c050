//! The persistence length of the chains (a measurement the thesis lists as future work,
//! section 5.6), from the bond-angle correlation along chains:
//!
//! C(s) = ⟨b̂_i · b̂_{i+s}⟩ = exp(−s b / l_p),
//!
//! the mean over every linear chain (a cluster of A–B bonds whose monomers have at most two
//! bonds and which has two ends; branched clusters and rings are left out) and every pair of
//! its bonds s apart, with b̂_i the unit bond vectors in order along the chain and b the mean
//! bond length of those chains. l_p comes from a least-squares line through the origin of
//! ln C(s) against s, over s = 1, 2, … as long as C(s) ≥ [`FIT_FLOOR`] (beyond it the noise of
//! a finite sample dominates the logarithm): l_p = −b / slope.
//!
//! The sums (not the means) are kept, so samples are averaged by adding them
//! ([`BondCorrelation::merge`]) before one fit.

use super::orientation::bond_vector;

/// Largest separation s along a chain that is counted.
pub const MAX_SEPARATION: usize = 32;

/// The fit uses C(s) down to this value.
pub const FIT_FLOOR: f64 = 0.1;

/// Sums of the bond-angle correlation over linear chains.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BondCorrelation {
    /// Σ b̂_i · b̂_{i+s} for s = 1 ..= len (index s − 1).
    pub sum: Vec<f64>,
    /// Bond pairs in each sum.
    pub pairs: Vec<u64>,
    /// Σ |b| over the bonds of the chains counted \[σ\].
    pub length: f64,
    /// Bonds of the chains counted.
    pub bonds: u64,
    /// Linear chains counted.
    pub chains: u64,
}

/// A fitted persistence length.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PersistenceFit {
    /// l_p \[σ\].
    pub length: f64,
    /// l_p / b: in bonds.
    pub bonds: f64,
    /// Mean bond length b \[σ\].
    pub bond_length: f64,
    /// Separations used (s = 1 ..= this).
    pub separations: usize,
}

impl BondCorrelation {
    /// C(s) for s = 1, 2, … (NaN where no pair was counted).
    pub fn mean(&self) -> Vec<f64> {
        self.sum
            .iter()
            .zip(&self.pairs)
            .map(|(s, &n)| if n > 0 { s / n as f64 } else { f64::NAN })
            .collect()
    }

    /// Adds the sums of another sample.
    pub fn merge(&mut self, other: &BondCorrelation) {
        let n = self.sum.len().max(other.sum.len());
        self.sum.resize(n, 0.0);
        self.pairs.resize(n, 0);
        for (k, (s, p)) in other.sum.iter().zip(&other.pairs).enumerate() {
            self.sum[k] += s;
            self.pairs[k] += p;
        }
        self.length += other.length;
        self.bonds += other.bonds;
        self.chains += other.chains;
    }

    /// Mean bond length of the chains counted \[σ\] (0 without any).
    pub fn bond_length(&self) -> f64 {
        if self.bonds == 0 {
            0.0
        } else {
            self.length / self.bonds as f64
        }
    }

    /// The persistence length fitted to C(s) ≥ [`FIT_FLOOR`]; `None` when not even C(1) is
    /// above the floor or the correlation does not decay.
    pub fn fit(&self) -> Option<PersistenceFit> {
        let c = self.mean();
        let (mut sxy, mut sxx, mut used) = (0.0, 0.0, 0);
        for (k, &ck) in c.iter().enumerate() {
            if ck.is_nan() || ck < FIT_FLOOR {
                break;
            }
            let s = (k + 1) as f64;
            sxy += s * ck.ln();
            sxx += s * s;
            used = k + 1;
        }
        let slope = sxy / sxx;
        let b = self.bond_length();
        if used == 0 || slope.is_nan() || slope >= 0.0 || b.is_nan() || b <= 0.0 {
            return None;
        }
        Some(PersistenceFit {
            length: -b / slope,
            bonds: -1.0 / slope,
            bond_length: b,
            separations: used,
        })
    }
}

/// The bond-angle correlation of the linear chains of `n = x.len()` monomers joined by
/// `bonds`, for separations up to `max_s`.
pub fn correlation(
    x: &[[f64; 3]],
    bonds: &[(u32, u32)],
    lengths: [f64; 3],
    periodic: [bool; 3],
    max_s: usize,
) -> BondCorrelation {
    let n = x.len();
    // adjacency: at most two partners kept per monomer, the degree counted in full
    let mut degree = vec![0u32; n];
    let mut partners = vec![[u32::MAX; 2]; n];
    for &(i, j) in bonds {
        if i as usize >= n || j as usize >= n || i == j {
            continue;
        }
        for (a, b) in [(i, j), (j, i)] {
            let d = &mut degree[a as usize];
            if (*d as usize) < 2 {
                partners[a as usize][*d as usize] = b;
            }
            *d += 1;
        }
    }
    let mut out = BondCorrelation {
        sum: vec![0.0; max_s],
        pairs: vec![0; max_s],
        ..Default::default()
    };
    let mut seen = vec![false; n];
    let mut units: Vec<[f64; 3]> = Vec::new();
    for start in 0..n {
        if degree[start] != 1 || seen[start] {
            continue;
        }
        // walk from this end; the chain counts if every monomer on it has at most two bonds
        units.clear();
        let mut length = 0.0;
        let mut linear = true;
        let (mut prev, mut at) = (u32::MAX, start as u32);
        loop {
            seen[at as usize] = true;
            if degree[at as usize] > 2 {
                linear = false;
                break;
            }
            let next = partners[at as usize]
                .into_iter()
                .find(|&p| p != u32::MAX && p != prev);
            let Some(next) = next else { break };
            if seen[next as usize] {
                linear = false;
                break;
            }
            let Some(d) = bond_vector(x, (at, next), lengths, periodic) else {
                linear = false;
                break;
            };
            let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            if r.is_nan() || r <= 0.0 {
                linear = false;
                break;
            }
            length += r;
            units.push(d.map(|c| c / r));
            (prev, at) = (at, next);
        }
        if !linear || units.is_empty() {
            continue;
        }
        out.chains += 1;
        out.bonds += units.len() as u64;
        out.length += length;
        for s in 1..=max_s.min(units.len() - 1) {
            let mut acc = 0.0;
            for i in 0..units.len() - s {
                let (a, b) = (units[i], units[i + s]);
                acc += a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
            }
            out.sum[s - 1] += acc;
            out.pairs[s - 1] += (units.len() - s) as u64;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Splitmix64 as a uniform number in [0, 1): test data only.
    fn uniform(seed: &mut u64) -> f64 {
        *seed = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = *seed;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        ((z ^ (z >> 31)) >> 11) as f64 / (1u64 << 53) as f64
    }

    fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    }

    fn unit(a: [f64; 3]) -> [f64; 3] {
        let r = (a[0] * a[0] + a[1] * a[1] + a[2] * a[2]).sqrt();
        a.map(|c| c / r)
    }

    /// `chains` freely rotating chains of `bonds` bonds of length `b`: every bond at the fixed
    /// angle θ to the previous one (cos θ = `cos_theta`), at a uniformly random azimuth, so
    /// ⟨b̂_i · b̂_{i+s}⟩ = cos^s θ exactly and l_p = −b / ln cos θ. Chains are appended to
    /// `x` and `bond_list` (each its own monomers, far apart from the others).
    fn freely_rotating(
        chains: usize,
        bonds: usize,
        b: f64,
        cos_theta: f64,
        seed: &mut u64,
        x: &mut Vec<[f64; 3]>,
        bond_list: &mut Vec<(u32, u32)>,
    ) {
        let sin_theta = (1.0 - cos_theta * cos_theta).sqrt();
        for c in 0..chains {
            let mut p = [1000.0 * c as f64, 0.0, 0.0];
            let mut u = unit([
                uniform(seed) - 0.5,
                uniform(seed) - 0.5,
                uniform(seed) - 0.5,
            ]);
            let first = x.len() as u32;
            x.push(p);
            for k in 0..bonds {
                if k > 0 {
                    // two unit vectors perpendicular to u
                    let helper = if u[0].abs() < 0.9 {
                        [1.0, 0.0, 0.0]
                    } else {
                        [0.0, 1.0, 0.0]
                    };
                    let e1 = unit(cross(u, helper));
                    let e2 = cross(u, e1);
                    let phi = 2.0 * std::f64::consts::PI * uniform(seed);
                    u = unit([0, 1, 2].map(|a| {
                        cos_theta * u[a] + sin_theta * (phi.cos() * e1[a] + phi.sin() * e2[a])
                    }));
                }
                p = [0, 1, 2].map(|a| p[a] + b * u[a]);
                x.push(p);
                let i = first + k as u32;
                bond_list.push((i, i + 1));
            }
        }
    }

    #[test]
    fn freely_rotating_chains_give_their_exact_persistence_length() {
        let (cos_theta, b) = (0.8, 1.05);
        let exact = -b / f64::ln(cos_theta);
        let mut seed = 3;
        let batches = 10;
        let mut estimates = Vec::new();
        let mut all = BondCorrelation::default();
        for _ in 0..batches {
            let (mut x, mut bonds) = (Vec::new(), Vec::new());
            freely_rotating(40, 60, b, cos_theta, &mut seed, &mut x, &mut bonds);
            let c = correlation(&x, &bonds, [1e9; 3], [false; 3], MAX_SEPARATION);
            assert_eq!(c.chains, 40);
            assert!((c.bond_length() - b).abs() < 1e-9);
            estimates.push(c.fit().expect("a fit").length);
            all.merge(&c);
        }
        // the statistical error from the scatter of independent batches
        let m = estimates.iter().sum::<f64>() / batches as f64;
        let var = estimates.iter().map(|e| (e - m).powi(2)).sum::<f64>() / (batches - 1) as f64;
        let se = (var / batches as f64).sqrt();
        let fit = all.fit().expect("a fit");
        assert!(
            (fit.length - exact).abs() < 4.0 * se,
            "l_p = {} σ, exact {exact} σ, standard error {se}",
            fit.length
        );
        // and the error is small: the test can tell l_p to a few per cent
        assert!(se < 0.03 * exact, "standard error {se}");
        // C(1) itself is cos θ
        assert!((all.mean()[0] - cos_theta).abs() < 0.01);
    }

    #[test]
    fn branched_clusters_and_rings_are_left_out() {
        // a star of three arms and a ring of four: no linear chain
        let x = vec![
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [10.0, 0.0, 0.0],
            [11.0, 0.0, 0.0],
            [11.0, 1.0, 0.0],
            [10.0, 1.0, 0.0],
        ];
        let bonds = vec![(0, 1), (0, 2), (0, 3), (4, 5), (5, 6), (6, 7), (4, 7)];
        let c = correlation(&x, &bonds, [100.0; 3], [false; 3], 4);
        assert_eq!(c.chains, 0);
        assert!(c.fit().is_none());
        // a straight chain correlates fully and has no finite fit
        let x: Vec<[f64; 3]> = (0..5).map(|i| [i as f64, 0.0, 0.0]).collect();
        let bonds = vec![(0, 1), (1, 2), (2, 3), (3, 4)];
        let c = correlation(&x, &bonds, [100.0; 3], [false; 3], 4);
        assert_eq!((c.chains, c.bonds), (1, 4));
        assert_eq!(c.mean()[..3], [1.0, 1.0, 1.0]);
        assert!(c.fit().is_none());
    }
}
