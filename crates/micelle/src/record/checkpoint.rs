//! Micelle checkpoint files: a framed postcard [`MicelleCheckpoint`] (`network::frame`, magic
//! `SMSLTMCK`), written atomically (temporary name, then rename), so a crash while writing
//! leaves the previous checkpoint intact. Read back, the frame's length and checksum are
//! checked (damage is reported as damage), then the contents are validated ([`check`]: what
//! passes resumes without a panic). Checkpoints of older formats are upgraded.

use crate::trajectory::MicelleCheckpoint;
use network::frame;
use record::RecordError;
use std::path::Path;

/// Format version of micelle checkpoints (2: the header carries the payload's length and
/// CRC-32; 3: the profile block carries the stress sums; 4: the system carries its sampling
/// and its thermostat and friction modes, micelle system format 4; 8: the sampling carries the
/// checkpoint cadence, micelle system format 7). Formats 2, 3 and 4 are still read; no single
/// flipped bit turns 8 into one of them (5, 6 and 7 are skipped for that).
pub const VERSION: u32 = 8;

/// Magic bytes of a micelle checkpoint file.
pub const MAGIC: [u8; 8] = *b"SMSLTMCK";

/// Writes a micelle checkpoint to `path` atomically.
pub fn write(cp: &MicelleCheckpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &to_bytes(cp)).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// True when the file at `path` starts like a micelle checkpoint.
pub fn is_checkpoint(path: &Path) -> bool {
    std::fs::read(path).is_ok_and(|b| frame::has_magic(&b, &MAGIC))
}

/// Reads a micelle checkpoint, refusing other files, other versions, damaged ones and ones
/// whose contents do not make a state of their system.
pub fn read(path: &Path) -> Result<MicelleCheckpoint, RecordError> {
    let (bytes, shown) = record::checkpoint::read_bytes(path)?;
    from_bytes(&bytes, &shown)
}

/// [`read()`] on bytes; `shown` names the source in errors.
pub fn from_bytes(bytes: &[u8], shown: &str) -> Result<MicelleCheckpoint, RecordError> {
    // checkpoints of formats 2, 3 and 4 (older system layouts; format 2 also without stress
    // sums in its profile block) still resume: a long run started by an older build goes on with
    // this one
    let version = frame::header_version(bytes, &MAGIC);
    let cp: MicelleCheckpoint = match version {
        Some(2) => record::checkpoint::decode_framed::<legacy::MicelleCheckpointV2>(
            bytes, shown, &MAGIC, 2,
        )?
        .upgrade()
        .map_err(|detail| record::checkpoint::invalid(shown, detail))?,
        Some(3) => record::checkpoint::decode_framed::<legacy::MicelleCheckpointV3>(
            bytes, shown, &MAGIC, 3,
        )?
        .upgrade()
        .map_err(|detail| record::checkpoint::invalid(shown, detail))?,
        Some(4) => record::checkpoint::decode_framed::<legacy::MicelleCheckpointV4>(
            bytes, shown, &MAGIC, 4,
        )?
        .upgrade()
        .map_err(|detail| record::checkpoint::invalid(shown, detail))?,
        _ => record::checkpoint::decode_framed(bytes, shown, &MAGIC, VERSION)?,
    };
    check(&cp).map_err(|detail| record::checkpoint::invalid(shown, detail))?;
    Ok(cp)
}

/// Older micelle checkpoint layouts, read and converted to the current one.
mod legacy {
    use crate::system::legacy::SystemV2;
    use crate::trajectory::{MicelleCheckpoint, MicelleFrame, ProfileBlock};
    use serde::Deserialize;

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
        fn upgrade(self) -> Result<crate::system::MicelleSystem, String>;
    }

    impl OlderSystem for SystemV2 {
        fn upgrade(self) -> Result<crate::system::MicelleSystem, String> {
            SystemV2::upgrade(self)
        }
    }

    impl OlderSystem for crate::system::legacy::SystemV4 {
        fn upgrade(self) -> Result<crate::system::MicelleSystem, String> {
            crate::system::legacy::SystemV4::upgrade(self)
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
    pub type MicelleCheckpointV4 = OlderSystemCheckpoint<crate::system::legacy::SystemV4>;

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

/// The bytes of a micelle checkpoint file, as [`write()`] writes them.
pub fn to_bytes(cp: &MicelleCheckpoint) -> Vec<u8> {
    frame::encode(&MAGIC, VERSION, cp)
}

/// The contents of a decoded micelle checkpoint, beyond its system's own check.
pub fn check(cp: &MicelleCheckpoint) -> Result<(), String> {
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
