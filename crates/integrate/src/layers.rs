//! Layers along z and the layer-wise thermostat of eq. 5.6–5.8.
//!
//! The bulk between the walls is cut into layers of equal thickness. For each layer the
//! thermostat finds ξ_L with ½Σ m (ξ_L w_i)² = 3/2 N_L k_BT and sets w_i ← ξ_L w_i, where w_i
//! is either the whole velocity (eq. 5.8 as printed, which also scales the mean flow of the
//! layer towards the thermal speed) or the velocity relative to the layer's centre-of-mass
//! velocity (which keeps the flow). Sums run over particles in index order (deterministic).

use crate::Vec3;

/// Layers of equal thickness from `z0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Layers {
    /// Bottom of the first layer.
    pub z0: f64,
    /// Layer thickness.
    pub thickness: f64,
    /// Number of layers.
    pub count: usize,
}

impl Layers {
    /// The layer holding height `z`, if any.
    #[inline]
    pub fn of(&self, z: f64) -> Option<usize> {
        let f = (z - self.z0) / self.thickness;
        if f >= 0.0 && f < self.count as f64 {
            Some(f as usize)
        } else {
            None
        }
    }

    /// The centre height of layer `k`.
    pub fn centre(&self, k: usize) -> f64 {
        self.z0 + (k as f64 + 0.5) * self.thickness
    }
}

/// Per-layer sums over free particles.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct LayerMoments {
    /// Particles in each layer.
    pub count: Vec<u64>,
    /// Σ v per layer.
    pub momentum: Vec<Vec3>,
    /// Σ |v|² per layer.
    pub v2: Vec<f64>,
}

impl LayerMoments {
    /// Sums over particles with `free[i]`, reusing the buffers.
    pub fn gather(&mut self, layers: &Layers, x: &[Vec3], v: &[Vec3], free: &[bool]) {
        self.count.clear();
        self.count.resize(layers.count, 0);
        self.momentum.clear();
        self.momentum.resize(layers.count, [0.0; 3]);
        self.v2.clear();
        self.v2.resize(layers.count, 0.0);
        for i in 0..x.len() {
            if !free[i] {
                continue;
            }
            if let Some(k) = layers.of(x[i][2]) {
                let vi = v[i];
                self.count[k] += 1;
                for a in 0..3 {
                    self.momentum[k][a] += vi[a];
                }
                self.v2[k] += vi[0] * vi[0] + vi[1] * vi[1] + vi[2] * vi[2];
            }
        }
    }

    /// Mean velocity of layer `k` (zero for an empty layer).
    pub fn mean_velocity(&self, k: usize) -> Vec3 {
        let n = self.count[k].max(1) as f64;
        let p = self.momentum[k];
        [p[0] / n, p[1] / n, p[2] / n]
    }

    /// Σ |v − ū|² of layer `k`: twice the kinetic energy of the motion relative to the layer
    /// (per unit mass).
    pub fn relative_v2(&self, k: usize) -> f64 {
        let u = self.mean_velocity(k);
        let n = self.count[k] as f64;
        (self.v2[k] - n * (u[0] * u[0] + u[1] * u[1] + u[2] * u[2])).max(0.0)
    }
}

pub use choices::ThermostatMode;

/// The layer thermostat.
#[derive(Debug, Clone, PartialEq)]
pub struct LayerThermostat {
    /// The layers.
    pub layers: Layers,
    /// What is rescaled.
    pub mode: ThermostatMode,
    /// Acts every this many steps.
    pub every: u64,
    moments: LayerMoments,
}

impl LayerThermostat {
    /// A thermostat over `layers`.
    pub fn new(layers: Layers, mode: ThermostatMode, every: u64) -> Self {
        Self {
            layers,
            mode,
            every: every.max(1),
            moments: LayerMoments::default(),
        }
    }

    /// Rescales the velocities of free particles in each layer to temperature `kt`.
    pub fn apply(&mut self, x: &[Vec3], v: &mut [Vec3], free: &[bool], mass: f64, kt: f64) {
        // off rescales nothing (runs build no thermostat then; this one was built anyway)
        if self.mode == ThermostatMode::Off {
            return;
        }
        self.moments.gather(&self.layers, x, v, free);
        let m = &self.moments;
        for i in 0..x.len() {
            if !free[i] {
                continue;
            }
            let Some(k) = self.layers.of(x[i][2]) else {
                continue;
            };
            let n = m.count[k] as f64;
            let (u, sum) = match self.mode {
                ThermostatMode::Off => return, // returned above
                ThermostatMode::AsPrinted => ([0.0; 3], m.v2[k]),
                ThermostatMode::Relative => (m.mean_velocity(k), m.relative_v2(k)),
            };
            if sum <= 0.0 {
                continue;
            }
            // eq. 5.8: ξ_L = sqrt(3 k_BT N_L / Σ m w²)
            let xi = (3.0 * kt * n / (mass * sum)).sqrt();
            for a in 0..3 {
                v[i][a] = u[a] + xi * (v[i][a] - u[a]);
            }
        }
    }
}
