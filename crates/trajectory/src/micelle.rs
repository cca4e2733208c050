//! What a micelle run produces: states, observables with layer profiles, checkpoints, and the
//! sink that receives them.

use schemars::JsonSchema;
use serde::{Deserialize, Serialize};

/// A full-precision micelle state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicelleFrame {
    /// Step.
    pub step: u64,
    /// Time [τ].
    pub time: f64,
    /// Positions [σ].
    pub x: Vec<[f64; 3]>,
    /// Velocities [σ/τ].
    pub v: Vec<[f64; 3]>,
    /// Zone of each monomer: 0 bulk, 1 bottom wall, 2 top wall.
    pub zone: Vec<u8>,
}

/// One observables sample; the layer arrays hold the means over the profile samples taken
/// since the previous observables sample (`profile_samples` of them; empty before the shear).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, JsonSchema)]
pub struct MicelleObservables {
    /// Step.
    pub step: u64,
    /// Time [τ].
    pub time: f64,
    /// "equilibration" or "shear".
    pub phase: String,
    /// Kinetic temperature of the bulk monomers [k_BT], from velocities relative to their
    /// layer's mean flow under shear, relative to the centre of mass before.
    pub temperature: f64,
    /// Pair energy per monomer [k_BT].
    pub potential_per_monomer: f64,
    /// Monomers frozen into the walls.
    pub frozen: u64,
    /// Mean number of monomers per chain (bonded A–B cluster, singletons included).
    pub mean_chain_length: f64,
    /// Fraction of monomers with exactly two bonds.
    pub two_bonded_fraction: f64,
    /// Fraction of monomers with three or more bonds (branch points).
    pub branched_fraction: f64,
    /// Neighbour-list builds so far.
    pub list_builds: u64,
    /// Profile samples averaged into the layer arrays.
    pub profile_samples: u64,
    /// Layer centre heights [σ].
    pub layer_z: Vec<f64>,
    /// Mean v_x per layer [σ/τ].
    pub layer_vx: Vec<f64>,
    /// Temperature per layer [k_BT].
    pub layer_temperature: Vec<f64>,
    /// Number density per layer [σ⁻³].
    pub layer_density: Vec<f64>,
}

impl MicelleObservables {
    /// The first observable that is not a finite number (a layer entry named with its
    /// index), with its value.
    pub fn first_non_finite(&self) -> Option<(String, f64)> {
        let scalars = [
            ("time", self.time),
            ("temperature", self.temperature),
            ("potential_per_monomer", self.potential_per_monomer),
            ("mean_chain_length", self.mean_chain_length),
            ("two_bonded_fraction", self.two_bonded_fraction),
            ("branched_fraction", self.branched_fraction),
        ];
        let layers = [
            ("layer_z", &self.layer_z),
            ("layer_vx", &self.layer_vx),
            ("layer_temperature", &self.layer_temperature),
            ("layer_density", &self.layer_density),
        ];
        scalars
            .into_iter()
            .find(|(_, v)| !v.is_finite())
            .map(|(name, v)| (name.to_string(), v))
            .or_else(|| {
                layers.into_iter().find_map(|(name, values)| {
                    let k = values.iter().position(|v| !v.is_finite())?;
                    Some((format!("{name}[{k}]"), values[k]))
                })
            })
    }
}

/// Everything needed to continue a micelle run bit-identically: the system (with its spec and
/// seed; the noise is a function of seed, step and monomer) and the state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicelleCheckpoint {
    /// The system as built.
    pub system: network::micelle::MicelleSystem,
    /// The state at the checkpoint.
    pub frame: MicelleFrame,
    /// Profile sums of the block in progress (samples, then per layer Σ n, Σ v̄_x, Σ T).
    pub block: ProfileBlock,
    /// Positions the neighbour list was last built from (so the resumed run rebuilds, and
    /// folds positions into the box, at the same steps as the uninterrupted one).
    pub list_reference: Vec<[f64; 3]>,
    /// Neighbour-list builds so far.
    pub list_builds: u64,
}

/// Running sums of layer profile samples.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ProfileBlock {
    /// Samples taken.
    pub samples: u64,
    /// Σ over samples of the number of monomers per layer.
    pub count: Vec<f64>,
    /// Σ over samples of the mean v_x per layer.
    pub vx: Vec<f64>,
    /// Σ over samples of the layer temperature.
    pub temperature: Vec<f64>,
}

/// Receives what a micelle run produces.
pub trait MicelleSink {
    /// The writer's error type.
    type Error: std::error::Error + Send + Sync + 'static;
    /// A full-precision state.
    fn state(&mut self, frame: &MicelleFrame) -> Result<(), Self::Error>;
    /// An observables sample.
    fn observables(&mut self, sample: &MicelleObservables) -> Result<(), Self::Error>;
    /// Positions and zones for a 3-D frame.
    fn scene(&mut self, time: f64, x: &[[f64; 3]], zone: &[u8]) -> Result<(), Self::Error>;
}

/// A sink that keeps everything in memory.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct MicelleMemory {
    /// States.
    pub states: Vec<MicelleFrame>,
    /// Observables.
    pub observables: Vec<MicelleObservables>,
    /// Scene frames seen.
    pub scenes: usize,
}

impl MicelleSink for MicelleMemory {
    type Error = std::convert::Infallible;
    fn state(&mut self, frame: &MicelleFrame) -> Result<(), Self::Error> {
        self.states.push(frame.clone());
        Ok(())
    }
    fn observables(&mut self, sample: &MicelleObservables) -> Result<(), Self::Error> {
        self.observables.push(sample.clone());
        Ok(())
    }
    fn scene(&mut self, _: f64, _: &[[f64; 3]], _: &[u8]) -> Result<(), Self::Error> {
        self.scenes += 1;
        Ok(())
    }
}
