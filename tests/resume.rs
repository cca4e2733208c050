//! Checkpoint and resume: a run continued from a checkpoint (through its file format) hands the
//! sink exactly the states and observables, bit for bit, that the uninterrupted run does.

use hydra::trajectory::{Checkpoint, MemorySink};
use std::sync::{Arc, Mutex};

fn bits(v: &[[f64; 3]]) -> Vec<u64> {
    v.iter().flatten().map(|x| x.to_bits()).collect()
}

fn check(name: &str, sets: &[&str]) {
    let net = workspace_tests::default_network(sets);
    let steps = 30_000;
    let options = runner::RunOptions {
        steps: Some(steps),
        ..Default::default()
    };
    let mut whole = MemorySink::default();
    hydra::run::run(&net, &mut whole, &options, &mut |_, _| {}).expect("uninterrupted run");

    // the same run, checkpointing every 7 000 steps; keep the checkpoint at step 14 000
    let kept: Arc<Mutex<Option<Checkpoint>>> = Arc::new(Mutex::new(None));
    let keep = kept.clone();
    let save: Arc<runner::CheckpointFn<hydra::run::Checkpoint>> =
        Arc::new(move |cp: &Checkpoint| {
            if cp.step == 14_000 {
                *keep.lock().map_err(|e| e.to_string())? = Some(cp.clone());
            }
            Ok(())
        });
    let with_checkpoints = runner::RunOptions {
        steps: Some(steps),
        checkpoint: Some((7_000, save)),
        ..Default::default()
    };
    let mut first = MemorySink::default();
    hydra::run::run(&net, &mut first, &with_checkpoints, &mut |_, _| {})
        .expect("run with checkpoints");
    assert_eq!(
        first.observables, whole.observables,
        "checkpointing does not change the run"
    );
    let cp = kept
        .lock()
        .expect("lock")
        .clone()
        .expect("a checkpoint at step 14 000");

    // through the file format
    let dir = std::env::temp_dir().join(format!("somersault-ckpt-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("tmp");
    let path = dir.join("run.ckpt");
    hydra::record::checkpoint::write(&cp, &path).expect("write");
    let cp = hydra::record::checkpoint::read(&path).expect("read");
    let mut resumed = MemorySink::default();
    hydra::run::resume(&cp, &mut resumed, &options, &mut |_, _| {}).expect("resume");

    let later: Vec<_> = whole.states.iter().filter(|s| s.step > 14_000).collect();
    assert!(!later.is_empty());
    assert_eq!(later.len(), resumed.states.len());
    for (a, b) in later.iter().zip(&resumed.states) {
        assert_eq!(a.step, b.step);
        assert_eq!(
            bits(&a.x),
            bits(&b.x),
            "positions differ at step {}",
            a.step
        );
        assert_eq!(
            bits(&a.v),
            bits(&b.v),
            "velocities differ at step {}",
            a.step
        );
    }
    let later_obs: Vec<_> = whole
        .observables
        .iter()
        .filter(|o| o.step > 14_000)
        .cloned()
        .collect();
    assert_eq!(later_obs, resumed.observables);
    // a truncated checkpoint is refused as damaged, with the lengths
    let bytes = std::fs::read(&path).expect("bytes");
    std::fs::write(&path, &bytes[..bytes.len() / 2]).expect("cut");
    let err = hydra::record::checkpoint::read(&path).expect_err("truncated");
    assert!(
        err.to_string().contains("damaged") && err.to_string().contains("length mismatch"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resumed_run_is_bit_identical_to_the_uninterrupted_one() {
    check("corrected", &[]);
}

#[test]
fn resume_is_exact_for_the_printed_scheme_too() {
    // the printed eq. 2.17 uses F_{n-1}: the checkpoint must carry it (the printed scheme needs
    // a small step to stay stable at all: at 0.1 of the limit it blows up within 900 steps)
    check(
        "printed",
        &[
            "integrator.force_indices=as_printed",
            "integrator.stability_fraction=0.02",
        ],
    );
}

#[test]
fn resume_is_exact_with_dashpots_and_anisotropic_drag() {
    // the split sub-flows keep no state between steps beyond the positions and velocities
    // (r̂ is recomputed from the positions, with the same bits), so a checkpoint needs nothing more
    check(
        "damped",
        &[
            "tube.bead_mass=1",
            "elasticity.retardation_time=5",
            "integrator.time_step=0.01",
            "environment.drag_anisotropy=2",
        ],
    );
}

#[test]
fn micelle_checkpoints_of_formats_2_3_and_4_still_resume() {
    // checkpoints as older builds wrote them, from a short run of a small system: format 2
    // (the profile block without stress sums) and format 3 (with them), both with the system
    // layout from before it carried its sampling and modes (taken from its embedded spec), and
    // format 4 (the system without its checkpoint cadence)
    let spec = workspace_tests::small_micelle_spec(&[
        "equilibration.steps=300",
        "equilibration.warmup_steps=200",
        "shear.steps=200",
        "analysis.discard_steps=0",
        "output.observables_every=100",
        "output.state_every=0",
        "output.scene_every=0",
        "output.checkpoint_every=150",
    ]);
    let sys = micelle::build::build(&spec).expect("build");
    let cp = workspace_tests::micelle_checkpoint_at(&sys, 350);
    assert!(
        cp.block.samples > 0,
        "the block in progress has profile samples"
    );
    let b = &cp.block;
    let legacy = |rest: Vec<u8>, version: u32| {
        let mut payload = workspace_tests::legacy_micelle_system(&cp.system);
        payload.extend(rest);
        network::frame::seal(&micelle::record::checkpoint::MAGIC, version, &payload)
    };
    let rest2 = postcard::to_allocvec(&(
        &cp.frame,
        (b.samples, &b.count, &b.vx, &b.temperature),
        &cp.list_reference,
        cp.list_builds,
    ))
    .expect("postcard");
    let rest3 = postcard::to_allocvec(&(&cp.frame, &cp.block, &cp.list_reference, cp.list_builds))
        .expect("postcard");
    let v3 = micelle::record::checkpoint::from_bytes(&legacy(rest3, 3), "old3.ckpt")
        .expect("format 3 reads");
    assert_eq!(v3, cp, "format 3 upgrades to the same checkpoint");
    let rest4 = postcard::to_allocvec(&(&cp.frame, &cp.block, &cp.list_reference, cp.list_builds))
        .expect("postcard");
    let mut payload4 = workspace_tests::micelle_system_v4(&cp.system);
    payload4.extend(rest4);
    let v4 = micelle::record::checkpoint::from_bytes(
        &network::frame::seal(&micelle::record::checkpoint::MAGIC, 4, &payload4),
        "old4.ckpt",
    )
    .expect("format 4 reads");
    assert_eq!(v4, cp, "format 4 upgrades to the same checkpoint");
    assert!(
        cp.system.sampling.checkpoint_every > 0,
        "the cadence came from the embedded spec, not a default"
    );
    let old4 = network::frame::seal(
        &micelle::system::MAGIC,
        micelle::system::PRE_CHECKPOINT_VERSION,
        &workspace_tests::micelle_system_v4(&sys),
    );
    assert_eq!(
        micelle::system::from_bytes(&old4, "old4.system").expect("format 4 reads"),
        sys
    );
    // a system file of format 2, as `somersault build` of an older build wrote it
    let old_file = network::frame::seal(
        &micelle::system::MAGIC,
        micelle::system::PRE_SAMPLING_VERSION,
        &workspace_tests::legacy_micelle_system(&sys),
    );
    assert_eq!(
        micelle::system::from_bytes(&old_file, "old.system").expect("format 2 reads"),
        sys
    );
    let bytes = legacy(rest2, 2);
    let read = micelle::record::checkpoint::from_bytes(&bytes, "old.ckpt").expect("format 2 reads");
    assert_eq!(read.frame, cp.frame);
    assert_eq!(read.system, cp.system);
    assert_eq!(
        (
            read.block.samples,
            &read.block.count,
            &read.block.vx,
            &read.block.temperature
        ),
        (b.samples, &b.count, &b.vx, &b.temperature)
    );
    assert_eq!(read.block.stress_samples, 0, "no stress sums in format 2");
    // and it resumes to the same trajectory as the current format's checkpoint
    let finish = |cp: &micelle::trajectory::MicelleCheckpoint| {
        let mut mem = micelle::trajectory::MicelleMemory::default();
        micelle::run::resume(cp, &mut mem, &Default::default(), &mut |_, _| {})
            .expect("resume")
            .state
    };
    let (a, b) = (finish(&cp), finish(&read));
    assert_eq!(bits(&a.x), bits(&b.x));
    assert_eq!(bits(&a.v), bits(&b.v));
}
