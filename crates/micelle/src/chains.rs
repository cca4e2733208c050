//! Chains: clusters of monomers joined by A–B bonds (an A and a B closer than the bond
//! cut-off), found with a union–find over a cell grid. A linear chain has every monomer with
//! at most two bonds; the chain length is the number of monomers in a cluster.

/// Chain statistics of one configuration.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ChainStats {
    /// Number of clusters (singletons included).
    pub clusters: usize,
    /// Mean monomers per cluster.
    pub mean_length: f64,
    /// Mean monomers per cluster of two or more.
    pub mean_length_bonded: f64,
    /// Histogram of cluster sizes: `sizes[k]` clusters of k monomers.
    pub sizes: Vec<usize>,
    /// Histogram of bonds per monomer: `valence[k]` monomers with k bonds.
    pub valence: Vec<usize>,
    /// Bonds counted.
    pub bonds: usize,
}

impl ChainStats {
    /// Fraction of monomers with exactly `k` bonds.
    pub fn valence_fraction(&self, k: usize) -> f64 {
        let n: usize = self.valence.iter().sum();
        self.valence.get(k).copied().unwrap_or(0) as f64 / n.max(1) as f64
    }

    /// Fraction of monomers with `k` or more bonds.
    pub fn valence_at_least(&self, k: usize) -> f64 {
        let n: usize = self.valence.iter().sum();
        self.valence.iter().skip(k).sum::<usize>() as f64 / n.max(1) as f64
    }
}

/// Bonds (i < j) between monomers of different types closer than `cutoff`, in a box with
/// `lengths` and `periodic` axes.
pub fn bonds(
    x: &[[f64; 3]],
    types: &[u8],
    lengths: [f64; 3],
    periodic: [bool; 3],
    cutoff: f64,
) -> Vec<(u32, u32)> {
    let cells = lengths.map(|l| ((l / cutoff).floor() as usize).clamp(1, 1024));
    let n_cells = cells[0] * cells[1] * cells[2];
    let cell = |p: &[f64; 3]| -> [usize; 3] {
        [0, 1, 2].map(|k| {
            let f = (p[k] / lengths[k] * cells[k] as f64).floor();
            if f >= cells[k] as f64 {
                cells[k] - 1
            } else if f > 0.0 {
                f as usize
            } else {
                0
            }
        })
    };
    let mut start = vec![0usize; n_cells + 1];
    let flat = |c: [usize; 3]| c[0] + cells[0] * (c[1] + cells[1] * c[2]);
    for p in x {
        start[flat(cell(p)) + 1] += 1;
    }
    for c in 0..n_cells {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut members = vec![0u32; x.len()];
    for (i, p) in x.iter().enumerate() {
        let c = flat(cell(p));
        members[fill[c]] = i as u32;
        fill[c] += 1;
    }
    let mut out = Vec::new();
    let c2 = cutoff * cutoff;
    let mut seen = Vec::with_capacity(27);
    for (i, p) in x.iter().enumerate() {
        let home = cell(p);
        seen.clear();
        for dz in -1i64..=1 {
            for dy in -1i64..=1 {
                for dx in -1i64..=1 {
                    let mut q = [0usize; 3];
                    let mut inside = true;
                    for (k, d) in [dx, dy, dz].into_iter().enumerate() {
                        let c = home[k] as i64 + d;
                        if (0..cells[k] as i64).contains(&c) {
                            q[k] = c as usize;
                        } else if periodic[k] {
                            q[k] = c.rem_euclid(cells[k] as i64) as usize;
                        } else {
                            inside = false;
                        }
                    }
                    let f = flat(q);
                    if !inside || seen.contains(&f) {
                        continue;
                    }
                    seen.push(f);
                    for &j in &members[start[f]..start[f + 1]] {
                        let j = j as usize;
                        if j <= i || types[j] == types[i] {
                            continue;
                        }
                        let mut r2 = 0.0;
                        for k in 0..3 {
                            let mut d = p[k] - x[j][k];
                            if periodic[k] {
                                d -= lengths[k] * (d / lengths[k]).round();
                            }
                            r2 += d * d;
                        }
                        if r2 < c2 {
                            out.push((i as u32, j as u32));
                        }
                    }
                }
            }
        }
    }
    out.sort_unstable();
    out
}

/// Chain statistics of a configuration.
pub fn analyse(
    x: &[[f64; 3]],
    types: &[u8],
    lengths: [f64; 3],
    periodic: [bool; 3],
    cutoff: f64,
) -> ChainStats {
    let bonds = bonds(x, types, lengths, periodic, cutoff);
    analyse_bonds(x.len(), &bonds)
}

/// Bonds per monomer of `n` monomers joined by `bonds`.
pub fn degrees(n: usize, bonds: &[(u32, u32)]) -> Vec<u32> {
    let mut degree = vec![0u32; n];
    for &(i, j) in bonds {
        for k in [i, j] {
            if let Some(d) = degree.get_mut(k as usize) {
                *d += 1;
            }
        }
    }
    degree
}

/// Chain statistics of `n` monomers joined by `bonds` (as [`bonds`] finds them).
pub fn analyse_bonds(n: usize, bonds: &[(u32, u32)]) -> ChainStats {
    let bonds: Vec<(u32, u32)> = bonds
        .iter()
        .copied()
        .filter(|&(i, j)| (i as usize) < n && (j as usize) < n)
        .collect();
    let mut parent: Vec<u32> = (0..n as u32).collect();
    fn root(parent: &mut [u32], mut i: u32) -> u32 {
        while parent[i as usize] != i {
            let p = parent[parent[i as usize] as usize];
            parent[i as usize] = p;
            i = p;
        }
        i
    }
    let mut degree = vec![0usize; n];
    for &(i, j) in &bonds {
        degree[i as usize] += 1;
        degree[j as usize] += 1;
        let (a, b) = (root(&mut parent, i), root(&mut parent, j));
        if a != b {
            parent[a.max(b) as usize] = a.min(b);
        }
    }
    let mut size = vec![0usize; n];
    for i in 0..n as u32 {
        let r = root(&mut parent, i);
        size[r as usize] += 1;
    }
    let mut sizes = vec![0usize; 2];
    let mut clusters = 0;
    let (mut bonded_clusters, mut bonded_monomers) = (0usize, 0usize);
    for &s in size.iter().filter(|&&s| s > 0) {
        clusters += 1;
        if sizes.len() <= s {
            sizes.resize(s + 1, 0);
        }
        sizes[s] += 1;
        if s >= 2 {
            bonded_clusters += 1;
            bonded_monomers += s;
        }
    }
    let mut valence = vec![0usize; 4];
    for &d in &degree {
        if valence.len() <= d {
            valence.resize(d + 1, 0);
        }
        valence[d] += 1;
    }
    ChainStats {
        clusters,
        mean_length: n as f64 / clusters.max(1) as f64,
        mean_length_bonded: bonded_monomers as f64 / bonded_clusters.max(1) as f64,
        sizes,
        valence,
        bonds: bonds.len(),
    }
}
