//! Checkpoint files: a framed postcard [`trajectory::hydra::Checkpoint`] (`network::frame`, magic
//! `SMSLTCKP`) or [`MicelleCheckpoint`] (`SMSLTMCK`). Written atomically (temporary name, then
//! rename), so a crash while writing leaves the previous checkpoint intact. Read back, the
//! frame's length and checksum are checked (damage is reported as damage), then the decoded
//! contents are validated (what passes resumes without a panic).

use crate::RecordError;
use network::frame::{self, FrameError};
use std::path::Path;
use trajectory::hydra::Checkpoint;
use trajectory::micelle::MicelleCheckpoint;

/// Magic bytes of a checkpoint file.
pub const MAGIC: [u8; 8] = *b"SMSLTCKP";
/// Format version of Hydra checkpoints (2: the network carries its damping; 3: the header
/// carries the payload's length and CRC-32; 4: the network carries its label, network format
/// 4). Format 3 is still read; no single flipped bit turns 4 into 3.
pub const VERSION: u32 = 4;
/// Format version of micelle checkpoints (2: the header carries the payload's length and
/// CRC-32; 3: the profile block carries the stress sums; 4: the system carries its sampling
/// and its thermostat and friction modes, micelle system format 4; 8: the sampling carries the
/// checkpoint cadence, micelle system format 7). Formats 2, 3 and 4 are still read; no single
/// flipped bit turns 8 into one of them (5, 6 and 7 are skipped for that).
pub const MICELLE_VERSION: u32 = 8;

/// Writes `cp` to `path` atomically.
pub fn write(cp: &Checkpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &to_bytes(cp)).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// Magic bytes of a micelle checkpoint file.
pub const MICELLE_MAGIC: [u8; 8] = *b"SMSLTMCK";

/// Writes a micelle checkpoint to `path` atomically.
pub fn write_micelle(cp: &MicelleCheckpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &micelle_to_bytes(cp)).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// True when the file at `path` starts like a micelle checkpoint.
pub fn is_micelle(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| frame::has_magic(&b, &MICELLE_MAGIC))
}

/// Reads a micelle checkpoint, refusing other files, other versions, damaged ones and ones
/// whose contents do not make a state of their system.
pub fn read_micelle(path: &Path) -> Result<MicelleCheckpoint, RecordError> {
    let (bytes, shown) = read_bytes(path)?;
    micelle_from_bytes(&bytes, &shown)
}

/// [`read_micelle`] on bytes; `shown` names the source in errors.
pub fn micelle_from_bytes(bytes: &[u8], shown: &str) -> Result<MicelleCheckpoint, RecordError> {
    // checkpoints of formats 2, 3 and 4 (older system layouts; format 2 also without stress
    // sums in its profile block) still resume: a long run started by an older build goes on with
    // this one
    let version = frame::header_version(bytes, &MICELLE_MAGIC);
    let cp: MicelleCheckpoint = match version {
        Some(2) => decode_framed::<legacy::MicelleCheckpointV2>(bytes, shown, &MICELLE_MAGIC, 2)?
            .upgrade()
            .map_err(|detail| invalid(shown, detail))?,
        Some(3) => decode_framed::<legacy::MicelleCheckpointV3>(bytes, shown, &MICELLE_MAGIC, 3)?
            .upgrade()
            .map_err(|detail| invalid(shown, detail))?,
        Some(4) => decode_framed::<legacy::MicelleCheckpointV4>(bytes, shown, &MICELLE_MAGIC, 4)?
            .upgrade()
            .map_err(|detail| invalid(shown, detail))?,
        _ => decode_framed(bytes, shown, &MICELLE_MAGIC, MICELLE_VERSION)?,
    };
    check_micelle(&cp).map_err(|detail| invalid(shown, detail))?;
    Ok(cp)
}

/// Older micelle checkpoint layouts, read and converted to the current one.
mod legacy {
    use network::micelle::legacy::SystemV2;
    use serde::Deserialize;
    use trajectory::micelle::{MicelleCheckpoint, MicelleFrame, ProfileBlock};

    /// The profile block of format 2: no stress sums.
    #[derive(Deserialize)]
    pub struct ProfileBlockV2 {
        samples: u64,
        count: Vec<f64>,
        vx: Vec<f64>,
        temperature: Vec<f64>,
    }

    /// A micelle checkpoint of format 2.
    #[derive(Deserialize)]
    pub struct MicelleCheckpointV2 {
        system: SystemV2,
        frame: MicelleFrame,
        block: ProfileBlockV2,
        list_reference: Vec<[f64; 3]>,
        list_builds: u64,
    }

    /// A system of an older layout that upgrades to the current one.
    pub trait OlderSystem {
        /// The current layout.
        fn upgrade(self) -> Result<network::micelle::MicelleSystem, String>;
    }

    impl OlderSystem for SystemV2 {
        fn upgrade(self) -> Result<network::micelle::MicelleSystem, String> {
            SystemV2::upgrade(self)
        }
    }

    impl OlderSystem for network::micelle::legacy::SystemV4 {
        fn upgrade(self) -> Result<network::micelle::MicelleSystem, String> {
            network::micelle::legacy::SystemV4::upgrade(self)
        }
    }

    /// A micelle checkpoint of the current layout but for its system's.
    #[derive(Deserialize)]
    pub struct OlderSystemCheckpoint<S> {
        system: S,
        frame: MicelleFrame,
        block: ProfileBlock,
        list_reference: Vec<[f64; 3]>,
        list_builds: u64,
    }

    /// A micelle checkpoint of format 3: the system of formats 1 and 2.
    pub type MicelleCheckpointV3 = OlderSystemCheckpoint<SystemV2>;
    /// A micelle checkpoint of format 4: the system of format 4.
    pub type MicelleCheckpointV4 = OlderSystemCheckpoint<network::micelle::legacy::SystemV4>;

    /// A Hydra checkpoint of format 3: the network without its label.
    #[derive(Deserialize)]
    pub struct CheckpointV3 {
        network: network::hydra::legacy::NetworkV3,
        step: u64,
        time: f64,
        x: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        f_prev: Vec<[f64; 3]>,
        slow_since: Option<u64>,
    }

    impl CheckpointV3 {
        /// The current layout, the network labelled from its embedded spec.
        pub fn upgrade(self) -> Result<trajectory::hydra::Checkpoint, String> {
            Ok(trajectory::hydra::Checkpoint {
                network: self.network.upgrade()?,
                step: self.step,
                time: self.time,
                x: self.x,
                v: self.v,
                f_prev: self.f_prev,
                slow_since: self.slow_since,
            })
        }
    }

    impl MicelleCheckpointV2 {
        /// The current layout; the block in progress carries no stress samples (the next one
        /// starts its sums).
        pub fn upgrade(self) -> Result<MicelleCheckpoint, String> {
            let block = ProfileBlock {
                samples: self.block.samples,
                count: self.block.count,
                vx: self.block.vx,
                temperature: self.block.temperature,
                ..Default::default()
            };
            MicelleCheckpointV3 {
                system: self.system,
                frame: self.frame,
                block,
                list_reference: self.list_reference,
                list_builds: self.list_builds,
            }
            .upgrade()
        }
    }

    impl<S: OlderSystem> OlderSystemCheckpoint<S> {
        /// The current layout, the system upgraded from its embedded spec.
        pub fn upgrade(self) -> Result<MicelleCheckpoint, String> {
            Ok(MicelleCheckpoint {
                system: self.system.upgrade()?,
                frame: self.frame,
                block: self.block,
                list_reference: self.list_reference,
                list_builds: self.list_builds,
            })
        }
    }
}

/// The bytes of a micelle checkpoint file, as [`write_micelle`] writes them.
pub fn micelle_to_bytes(cp: &MicelleCheckpoint) -> Vec<u8> {
    frame::encode(&MICELLE_MAGIC, MICELLE_VERSION, cp)
}

/// The bytes of a Hydra checkpoint file, as [`write()`] writes them.
pub fn to_bytes(cp: &Checkpoint) -> Vec<u8> {
    frame::encode(&MAGIC, VERSION, cp)
}

fn invalid(shown: &str, detail: String) -> RecordError {
    RecordError::Checkpoint {
        path: shown.to_string(),
        detail: format!("invalid checkpoint: {detail}"),
    }
}

/// The contents of a decoded micelle checkpoint, beyond its system's own check.
pub fn check_micelle(cp: &MicelleCheckpoint) -> Result<(), String> {
    let sys = &cp.system;
    sys.check().map_err(|e| format!("system.{e}"))?;
    let n = sys.x.len();
    let f = &cp.frame;
    for (name, len) in [
        ("frame.x", f.x.len()),
        ("frame.v", f.v.len()),
        ("frame.zone", f.zone.len()),
        ("list_reference", cp.list_reference.len()),
    ] {
        if len != n {
            return Err(format!(
                "{name}: {len} entries, expected one per monomer ({n})"
            ));
        }
    }
    network::check::check_positions("frame.x", &f.x, sys.box_lengths)?;
    network::check::check_positions("list_reference", &cp.list_reference, sys.box_lengths)?;
    if let Some((i, v)) =
        f.v.iter()
            .enumerate()
            .find(|(_, v)| v.iter().any(|c| !c.is_finite()))
    {
        return Err(format!("frame.v[{i}]: {v:?} is not finite"));
    }
    if let Some(i) = f.zone.iter().position(|z| *z > 2) {
        return Err(format!(
            "frame.zone[{i}]: {}; allowed: 0 (bulk), 1 (bottom wall) or 2 (top wall)",
            f.zone[i]
        ));
    }
    // no bound on the step: `--steps` may run past the plan
    if !(f.time.is_finite() && f.time >= 0.0) {
        return Err(format!("frame.time: {} is not a finite time >= 0", f.time));
    }
    let b = &cp.block;
    let layers = b.count.len();
    if !(layers == 0 || layers == sys.plan.layers)
        || b.vx.len() != layers
        || b.temperature.len() != layers
    {
        return Err(format!(
            "block: {} / {} / {} layer sums (count / vx / temperature), expected none or one per layer ({})",
            b.count.len(),
            b.vx.len(),
            b.temperature.len(),
            sys.plan.layers
        ));
    }
    if b.count
        .iter()
        .chain(&b.vx)
        .chain(&b.temperature)
        .any(|x| !x.is_finite())
    {
        return Err("block: a layer sum is not finite".into());
    }
    Ok(())
}

fn read_bytes(path: &Path) -> Result<(Vec<u8>, String), RecordError> {
    let shown = path.display().to_string();
    let bytes = std::fs::read(path).map_err(|source| RecordError::Io {
        path: shown.clone(),
        source,
    })?;
    Ok((bytes, shown))
}

fn decode_framed<T: serde::de::DeserializeOwned>(
    bytes: &[u8],
    shown: &str,
    magic: &[u8; 8],
    version: u32,
) -> Result<T, RecordError> {
    let shown = shown.to_string();
    frame::decode(bytes, magic, version).map_err(|e| match e {
        FrameError::Damaged(detail) => RecordError::Damaged {
            path: shown,
            detail: format!("checkpoint: {detail}"),
        },
        e => RecordError::Checkpoint {
            path: shown,
            detail: match e {
                FrameError::Magic(_) => {
                    "not a somersault checkpoint of this kind (bad magic)".into()
                }
                FrameError::Version(v) if v < version => format!(
                    "checkpoint format version {v} was written by an older build; this build reads version {version} and cannot resume it (rerun from the spec, or resume with the build that wrote it)"
                ),
                FrameError::Version(v) => format!(
                    "checkpoint format version {v} was written by a newer build (this build reads {version}); resume it with that build"
                ),
                FrameError::Body(detail) | FrameError::Damaged(detail) => {
                    format!("the checkpoint does not decode: {detail}")
                }
            },
        },
    })
}

/// Reads a checkpoint, refusing other files, other versions, damaged ones and ones whose
/// contents do not make a state of their network.
pub fn read(path: &Path) -> Result<Checkpoint, RecordError> {
    let (bytes, shown) = read_bytes(path)?;
    from_bytes(&bytes, &shown)
}

/// [`read`] on bytes; `shown` names the source in errors.
pub fn from_bytes(bytes: &[u8], shown: &str) -> Result<Checkpoint, RecordError> {
    let version = frame::header_version(bytes, &MAGIC);
    let cp: Checkpoint = if version == Some(3) {
        decode_framed::<legacy::CheckpointV3>(bytes, shown, &MAGIC, 3)?
            .upgrade()
            .map_err(|detail| invalid(shown, detail))?
    } else {
        decode_framed(bytes, shown, &MAGIC, VERSION)?
    };
    check(&cp).map_err(|detail| invalid(shown, detail))?;
    Ok(cp)
}

/// The contents of a decoded Hydra checkpoint: its network's own check, then the state.
pub fn check(cp: &Checkpoint) -> Result<(), String> {
    cp.network.check().map_err(|e| format!("network.{e}"))?;
    let n = cp.network.bead_count();
    for (name, v) in [("x", &cp.x), ("v", &cp.v), ("f_prev", &cp.f_prev)] {
        // an empty F_{n−1} is allowed: the integrator then starts from the forces at x
        if v.len() != n && !(name == "f_prev" && v.is_empty()) {
            return Err(format!(
                "{name}: {} entries, expected one per bead ({n})",
                v.len()
            ));
        }
        if let Some((i, p)) = v
            .iter()
            .enumerate()
            .find(|(_, p)| p.iter().any(|c| !c.is_finite()))
        {
            return Err(format!("{name}[{i}]: {p:?} is not finite"));
        }
    }
    // no bound on the step: `--steps` may run past the plan
    if !cp.time.is_finite() {
        return Err(format!("time: {} is not finite", cp.time));
    }
    if let Some(s) = cp.slow_since
        && s > cp.step
    {
        return Err(format!(
            "slow_since: {s} is after the checkpoint's step {}",
            cp.step
        ));
    }
    Ok(())
}
