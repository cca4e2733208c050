//! Recording formats: a format 1 file (postcard states, no `recording_format_version`, as
//! builds before the protobuf states wrote it) still reads with the same states; a file that
//! declares a newer format is refused with the key, the found and the supported version.

use hydra::trajectory::StateFrame;
use record::file::McapFile;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("somersault-formats-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp dir");
    dir.join(name)
}

fn frames() -> Vec<StateFrame> {
    (0..3)
        .map(|k| StateFrame {
            step: 10 * k,
            time: 0.1 * k as f64,
            x: vec![[1.0 + k as f64, 2.0, 3.0], [4.0, 5.0, 6.0 - k as f64]],
            v: vec![[0.5, -0.25, 1e-9], [0.0, 0.0, 7.0]],
        })
        .collect()
}

/// Writes `frames` as a Hydra state channel with the given run metadata, in the given state
/// encoding (postcard: format 1; protobuf: format 2).
fn write(path: &Path, run: BTreeMap<String, String>, postcard: bool, frames: &[StateFrame]) {
    let mut file = McapFile::create(path, &[("run".to_string(), run)], &[], 1e-3).expect("create");
    let channel = if postcard {
        let text = b"postcard (serde) encoding of struct StateFrame";
        file.channel(
            ("somersault.StateFrame", "", text),
            hydra::record::TOPIC_STATE,
            "postcard",
        )
    } else {
        let descriptor = record::state::file_descriptor_set();
        file.channel(
            (hydra::record::STATE_SCHEMA, "protobuf", &descriptor),
            hydra::record::TOPIC_STATE,
            record::STATE_ENCODING,
        )
    }
    .expect("channel");
    let mut message = record::state::StateMessage::default();
    let mut buf = Vec::new();
    for (seq, f) in frames.iter().enumerate() {
        if postcard {
            buf = postcard::to_stdvec(f).expect("postcard");
        } else {
            message
                .encode_state(f.step, f.time, &f.x, &f.v, &[], &mut buf)
                .expect("encode");
        }
        file.write(channel, seq as u32, f.time, &buf)
            .expect("write");
    }
    file.finish("completed", 20, "").expect("finish");
}

#[test]
fn a_format_1_recording_with_postcard_states_still_reads() {
    let path = tmp("format1.mcap");
    let run = BTreeMap::from([("kind".to_string(), "hydra".to_string())]);
    write(&path, run, true, &frames());
    let rec = hydra::record::read(&path).expect("read");
    assert!(rec.finished);
    assert_eq!(rec.states, frames());
    assert_eq!(rec.channels[0].encoding, "postcard");
}

#[test]
fn a_format_2_recording_reads_the_same_states_bit_for_bit() {
    let path = tmp("format2.mcap");
    let run = BTreeMap::from([(
        record::RECORDING_FORMAT_KEY.to_string(),
        record::RECORDING_FORMAT_VERSION.to_string(),
    )]);
    write(&path, run, false, &frames());
    let rec = hydra::record::read(&path).expect("read");
    assert_eq!(rec.states, frames());
    assert_eq!(rec.channels[0].schema, "somersault.HydraState");
}

#[test]
fn a_recording_of_a_newer_format_is_refused_naming_the_versions() {
    let path = tmp("format99.mcap");
    let run = BTreeMap::from([(record::RECORDING_FORMAT_KEY.to_string(), "99".to_string())]);
    write(&path, run, false, &frames());
    let err = hydra::record::read(&path)
        .expect_err("newer format")
        .to_string();
    assert!(
        err.contains("recording format 99")
            && err.contains("recording_format_version")
            && err.contains(&format!(
                "formats 1 to {}",
                record::RECORDING_FORMAT_VERSION
            )),
        "{err}"
    );
}
