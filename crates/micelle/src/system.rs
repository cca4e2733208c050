//! A built micelle system (chapter 5): monomer types and positions, the pair terms of eq.
//! 5.1–5.2 per type pair, and the run plan. Plain data, written as framed postcard like a
//! Hydra network: as the system file of `somersault build` (magic `SMSLTMIC`, [`write()`],
//! [`read()`]: checked like a network file, then validated by [`MicelleSystem::check`]), and
//! attached to every micelle recording as `system.bin`.

mod check;
pub mod legacy;

use network::frame::FrameError;
use serde::{Deserialize, Serialize};

/// File magic of a micelle system file.
pub const MAGIC: [u8; 8] = *b"SMSLTMIC";
/// Format version (2: the header carries the payload's length and CRC-32; 4: the plan carries
/// the thermostat and friction modes and the system its sampling, so no stage after the build
/// reads the spec; 7: the sampling carries the checkpoint cadence). 3, 5 and 6 are skipped:
/// the checksum does not cover the version field, and no single flipped bit may turn the
/// current version into an older one this build reads (7 is two bits from each of 1, 2 and
/// 4), or a damaged file would be read as an older one.
pub const FORMAT_VERSION: u32 = 7;

/// The format before the sampling carried the checkpoint cadence ([`legacy::SystemV4`]).
pub const PRE_CHECKPOINT_VERSION: u32 = 4;

/// The format before the header carried a length and checksum (micelle recordings of older
/// builds attach it; see [`decode_any`]).
pub const UNSEALED_VERSION: u32 = 1;

/// The sealed format before the system carried its sampling and modes ([`legacy`]).
pub const PRE_SAMPLING_VERSION: u32 = 2;

/// Decodes the system in `bytes`: the current format, or formats 4 and 2 (upgraded, [`legacy`]), or
/// with `unsealed` also format 1 (recordings of older builds, whose attachment CRC covers
/// the bytes).
pub fn decode_any(bytes: &[u8], unsealed: bool) -> Result<MicelleSystem, FrameError> {
    let upgrade = |old: legacy::SystemV2| old.upgrade().map_err(FrameError::Body);
    // the version in the header picks the layout (an older sealed file passes the checksum
    // under its own version only)
    let found = network::frame::header_version(bytes, &MAGIC);
    match found {
        Some(PRE_CHECKPOINT_VERSION) => {
            network::frame::decode::<legacy::SystemV4>(bytes, &MAGIC, PRE_CHECKPOINT_VERSION)?
                .upgrade()
                .map_err(FrameError::Body)
        }
        Some(PRE_SAMPLING_VERSION) => {
            upgrade(network::frame::decode(bytes, &MAGIC, PRE_SAMPLING_VERSION)?)
        }
        Some(UNSEALED_VERSION) if unsealed => upgrade(network::frame::decode_unsealed(
            bytes,
            &MAGIC,
            UNSEALED_VERSION,
        )?),
        _ => network::frame::decode(bytes, &MAGIC, FORMAT_VERSION),
    }
}

/// Monomer type A.
pub const TYPE_A: u8 = 0;
/// Monomer type B.
pub const TYPE_B: u8 = 1;

/// V(r) = lj[(σ/r)²⁴ − (σ/r)¹²] + yukawa e^{−r/range}/r for r < cutoff.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PairTerms {
    /// ε of the 24-12 term \[k_BT\].
    pub lj: f64,
    /// σ of the 24-12 term.
    pub sigma: f64,
    /// Prefactor of the screened Coulomb term [k_BT σ].
    pub yukawa: f64,
    /// Screening length \[σ\].
    pub range: f64,
    /// Cut-off \[σ\].
    pub cutoff: f64,
}

pub use choices::{CutoffShift, FrictionReference, ThermostatMode};

/// The run plan.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicellePlan {
    /// Time step \[τ\].
    pub dt: f64,
    /// Friction Γ.
    pub friction: f64,
    /// Neighbour-list skin \[σ\].
    pub skin: f64,
    /// Equilibration steps (periodic in x, y, z).
    pub equilibration_steps: u64,
    /// Warm-up steps with capped forces (the start of the equilibration).
    pub warmup_steps: u64,
    /// Force cap of the warm-up.
    pub warmup_force_cap: f64,
    /// Friction of the warm-up.
    pub warmup_friction: f64,
    /// Shear steps (walls in z).
    pub shear_steps: u64,
    /// Wall thickness \[σ\].
    pub wall_thickness: f64,
    /// Velocity of the top wall along x [σ/τ] (shear rate × bulk height).
    pub top_wall_velocity: f64,
    /// Layer thickness \[σ\].
    pub layer_thickness: f64,
    /// Number of bulk layers.
    pub layers: usize,
    /// What the layer thermostat rescales under shear (eq. 5.6–5.8), or off.
    pub thermostat: ThermostatMode,
    /// The layer thermostat acts every this many steps (≥ 1).
    pub thermostat_every: u64,
    /// Where the Langevin friction and noise take their reference velocity under shear.
    pub friction_reference: FrictionReference,
}

/// What a run samples and records, and what its analysis counts (the spec's `output` and
/// `analysis` tables, carried by the system so that no stage after the build reads a spec).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicelleSampling {
    /// Observables (with chain statistics) every this many steps (≥ 1).
    pub observables_every: u64,
    /// Full-precision states every this many steps (0: first and last only).
    pub state_every: u64,
    /// 3-D scenes every this many steps (0: none).
    pub scene_every: u64,
    /// A layer-profile sample every this many shear steps (≥ 1).
    pub profile_every: u64,
    /// A layer-stress sample every this many shear steps (0: none).
    pub stress_every: u64,
    /// Two monomers closer than this are bonded, for chain statistics \[σ\].
    pub bond_cutoff: f64,
    /// Shear steps discarded before the averaging window.
    pub discard_steps: u64,
    /// A checkpoint every this many steps (0: none unless the run asks; the spec's
    /// `output.checkpoint_every`).
    pub checkpoint_every: u64,
}

/// A micelle system ready to run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MicelleSystem {
    /// Box edge lengths \[σ\].
    pub box_lengths: [f64; 3],
    /// Type of each monomer ([`TYPE_A`] or [`TYPE_B`]).
    pub types: Vec<u8>,
    /// Initial positions.
    pub x: Vec<[f64; 3]>,
    /// Initial velocities.
    pub v: Vec<[f64; 3]>,
    /// Monomer mass.
    pub mass: f64,
    /// k_BT.
    pub kt: f64,
    /// Pair terms for A–A (= B–B) and A–B.
    pub like: PairTerms,
    /// A–B terms.
    pub cross: PairTerms,
    /// Cut-off treatment.
    pub shift: CutoffShift,
    /// Tables: (inner radius, split radius, inner intervals, outer intervals), or `None` for
    /// analytic evaluation.
    pub table: Option<(f64, f64, u64, u64)>,
    /// Seed of the noise.
    pub seed: u64,
    /// The run plan.
    pub plan: MicellePlan,
    /// What a run samples and its analysis counts.
    pub sampling: MicelleSampling,
    /// The resolved spec (TOML) it was built from.
    pub spec_toml: String,
}

impl MicelleSystem {
    /// The system as bytes (framed postcard).
    pub fn to_bytes(&self) -> Vec<u8> {
        network::frame::encode(&MAGIC, FORMAT_VERSION, self)
    }
}

/// Why a micelle system file could not be read or written: the file and what is wrong (which
/// check failed, or the field at fault and what is allowed).
#[derive(Debug, thiserror::Error)]
#[error("{path}: {detail}")]
pub struct SystemFileError {
    /// The file.
    pub path: String,
    /// What is wrong.
    pub detail: String,
}

/// True when the bytes start with the micelle system magic (or one a bit or two off it, in
/// bytes that are not text: a damaged system file).
pub fn looks_like_system(bytes: &[u8]) -> bool {
    network::frame::has_magic(bytes, &MAGIC)
}

/// Decodes a micelle system file (the [`network::frame`]d postcard of [`MicelleSystem::to_bytes`],
/// the same bytes a recording attaches as `system.bin`) and validates it
/// ([`MicelleSystem::check`]); `path` names the source in errors.
pub fn from_bytes(bytes: &[u8], path: &str) -> Result<MicelleSystem, SystemFileError> {
    let err = |detail: String| SystemFileError {
        path: path.into(),
        detail,
    };
    let sys: MicelleSystem = decode_any(bytes, false).map_err(|e| {
            err(match e {
                FrameError::Magic(found) => format!(
                    "not a somersault micelle system file (expected magic {:?}, found {found:?})",
                    String::from_utf8_lossy(&MAGIC)
                ),
                FrameError::Version(found) => format!(
                    "micelle system format version {found} is not supported (this build reads version {FORMAT_VERSION}); {}",
                    if found < FORMAT_VERSION {
                        "rebuild it from its spec with `somersault build`"
                    } else {
                        "it was written by a newer build of somersault: run it with that build"
                    }
                ),
                FrameError::Damaged(detail) => {
                    format!("the micelle system file is damaged ({detail}); rebuild it from its spec")
                }
                FrameError::Body(detail) => {
                    format!("micelle system body does not decode ({detail})")
                }
            })
        })?;
    sys.check()
        .map_err(|detail| err(format!("invalid micelle system: {detail}")))?;
    Ok(sys)
}

/// Writes a micelle system file atomically (to `PATH.part`, then renamed).
pub fn write(sys: &MicelleSystem, path: &std::path::Path) -> Result<(), SystemFileError> {
    network::frame::write_atomic(path, &sys.to_bytes()).map_err(|e| SystemFileError {
        path: path.display().to_string(),
        detail: e.to_string(),
    })
}

/// Reads and validates a micelle system file.
pub fn read(path: &std::path::Path) -> Result<MicelleSystem, SystemFileError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|e| SystemFileError {
        path: shown.clone(),
        detail: format!("cannot read: {e}"),
    })?;
    from_bytes(&bytes, &shown)
}
