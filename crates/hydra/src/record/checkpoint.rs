//! Hydra checkpoint files: a framed postcard [`Checkpoint`] (`network::frame`, magic
//! `SMSLTCKP`), written atomically (temporary name, then rename), so a crash while writing
//! leaves the previous checkpoint intact. Read back, the frame's length and checksum are
//! checked (damage is reported as damage), then the contents are validated ([`check`]: what
//! passes resumes without a panic). Checkpoints of format 3 are upgraded.

use crate::trajectory::Checkpoint;
use network::frame;
use record::RecordError;
use std::path::Path;

/// Magic bytes of a checkpoint file.
pub const MAGIC: [u8; 8] = *b"SMSLTCKP";
/// Format version of Hydra checkpoints (2: the network carries its damping; 3: the header
/// carries the payload's length and CRC-32; 4: the network carries its label, network format
/// 4). Format 3 is still read; no single flipped bit turns 4 into 3.
pub const VERSION: u32 = 4;
/// Writes `cp` to `path` atomically.
pub fn write(cp: &Checkpoint, path: &Path) -> Result<(), RecordError> {
    frame::write_atomic(path, &to_bytes(cp)).map_err(|source| RecordError::Io {
        path: path.display().to_string(),
        source,
    })
}

/// The bytes of a Hydra checkpoint file, as [`write()`] writes them.
pub fn to_bytes(cp: &Checkpoint) -> Vec<u8> {
    frame::encode(&MAGIC, VERSION, cp)
}

/// Hydra checkpoint layouts of older formats.
mod legacy {
    use serde::Deserialize;

    /// A Hydra checkpoint of format 3: the network without its label.
    #[derive(Deserialize)]
    pub struct CheckpointV3 {
        network: crate::network::legacy::NetworkV3,
        step: u64,
        time: f64,
        x: Vec<[f64; 3]>,
        v: Vec<[f64; 3]>,
        f_prev: Vec<[f64; 3]>,
        slow_since: Option<u64>,
    }

    impl CheckpointV3 {
        /// The current layout, the network labelled from its embedded spec.
        pub fn upgrade(self) -> Result<crate::trajectory::Checkpoint, String> {
            Ok(crate::trajectory::Checkpoint {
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
}

/// Reads a checkpoint, refusing other files, other versions, damaged ones and ones whose
/// contents do not make a state of their network.
pub fn read(path: &Path) -> Result<Checkpoint, RecordError> {
    let (bytes, shown) = record::checkpoint::read_bytes(path)?;
    from_bytes(&bytes, &shown)
}

/// [`read`] on bytes; `shown` names the source in errors.
pub fn from_bytes(bytes: &[u8], shown: &str) -> Result<Checkpoint, RecordError> {
    let version = frame::header_version(bytes, &MAGIC);
    let cp: Checkpoint = if version == Some(3) {
        record::checkpoint::decode_framed::<legacy::CheckpointV3>(bytes, shown, &MAGIC, 3)?
            .upgrade()
            .map_err(|detail| record::checkpoint::invalid(shown, detail))?
    } else {
        record::checkpoint::decode_framed(bytes, shown, &MAGIC, VERSION)?
    };
    check(&cp).map_err(|detail| record::checkpoint::invalid(shown, detail))?;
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
