//! The layer stress and the flow curve (a measurement the thesis lists as future work,
//! section 5.6). The run records, per layer, the mean pressure tensor of its stress samples
//! (`integrate::stress`: kinetic part relative to the layer flow plus the pair virial shared
//! by the Irving–Kirkwood slab rule). Here the recorded block means are averaged over every
//! block after the discarded start (weighted by the stress samples in each), and set against
//! the local shear rate γ̇(z) = dv_x/dz of the averaged velocity profile: the pairs
//! (γ̇_L, σ_xz,L) with σ_xz = −P_xz are the flow curve, on which shear bands show as layers of
//! one stress at very different shear rates.

use crate::trajectory::MicelleObservables;

/// Time-averaged layer pressure tensors.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct StressProfile {
    /// Pressure tensor per layer \[k_BT/σ³\], \[xx, yy, zz, xy, xz, yz\].
    pub pressure: Vec<[f64; 6]>,
    /// Its kinetic part \[k_BT/σ³\].
    pub kinetic: Vec<[f64; 6]>,
    /// Stress samples averaged.
    pub samples: u64,
    /// First and last step of the blocks used.
    pub steps: (u64, u64),
}

impl StressProfile {
    /// σ_xz = −P_xz per layer \[k_BT/σ³\].
    pub fn shear_stress(&self) -> Vec<f64> {
        self.pressure.iter().map(|p| -p[4]).collect()
    }

    /// The virial pressure tr P / 3 per layer \[k_BT/σ³\].
    pub fn pressure_trace(&self) -> Vec<f64> {
        self.pressure
            .iter()
            .map(|p| (p[0] + p[1] + p[2]) / 3.0)
            .collect()
    }

    /// Normal-stress differences per layer, N₁ = P_zz − P_xx and N₂ = P_yy − P_zz \[k_BT/σ³\]
    /// (σ_xx − σ_zz and σ_zz − σ_yy).
    pub fn normal_stress_differences(&self) -> Vec<(f64, f64)> {
        self.pressure
            .iter()
            .map(|p| (p[2] - p[0], p[1] - p[2]))
            .collect()
    }
}

/// Averages the stress blocks recorded after `discard_until` (a step). `None` without any.
pub fn average(observables: &[MicelleObservables], discard_until: u64) -> Option<StressProfile> {
    let blocks: Vec<&MicelleObservables> = observables
        .iter()
        .filter(|o| o.stress_samples > 0 && o.step > discard_until && !o.layer_pressure.is_empty())
        .collect();
    let first = blocks.first()?;
    let n = first.layer_pressure.len();
    let mut out = StressProfile {
        pressure: vec![[0.0; 6]; n],
        kinetic: vec![[0.0; 6]; n],
        samples: 0,
        steps: (first.step, first.step),
    };
    for b in blocks
        .iter()
        .filter(|b| b.layer_pressure.len() == n && b.layer_pressure_kinetic.len() == n)
    {
        let w = b.stress_samples as f64;
        for k in 0..n {
            for c in 0..6 {
                out.pressure[k][c] += w * b.layer_pressure[k][c];
                out.kinetic[k][c] += w * b.layer_pressure_kinetic[k][c];
            }
        }
        out.samples += b.stress_samples;
        out.steps.1 = b.step;
    }
    let w = out.samples.max(1) as f64;
    for k in 0..n {
        for c in 0..6 {
            out.pressure[k][c] /= w;
            out.kinetic[k][c] /= w;
        }
    }
    Some(out)
}

/// dv_x/dz per layer from the profile `vx` at heights `z`: central differences inside,
/// one-sided ones at the two outer layers (0 with fewer than two layers).
pub fn local_shear_rate(z: &[f64], vx: &[f64]) -> Vec<f64> {
    let n = z.len().min(vx.len());
    if n < 2 {
        return vec![0.0; n];
    }
    (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
            (vx[b] - vx[a]) / (z[b] - z[a])
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_local_shear_rate_of_a_linear_profile_is_its_slope() {
        let z: Vec<f64> = (0..5).map(|k| 3.0 + k as f64).collect();
        let vx: Vec<f64> = z.iter().map(|z| 0.02 * z - 0.06).collect();
        for g in local_shear_rate(&z, &vx) {
            assert!((g - 0.02).abs() < 1e-12);
        }
        // two bands: slope 0.01 below, 0.05 above; the layers inside each band see its slope
        let vx: Vec<f64> = z
            .iter()
            .map(|&z| {
                if z <= 5.0 {
                    0.01 * z
                } else {
                    0.05 + 0.05 * (z - 5.0)
                }
            })
            .collect();
        let g = local_shear_rate(&z, &vx);
        assert!((g[0] - 0.01).abs() < 1e-12 && (g[4] - 0.05).abs() < 1e-12);
    }
}
