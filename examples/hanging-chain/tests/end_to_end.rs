//! The hanging chain end to end on the generic stages: its exact answers, a bit-identical
//! resume, and bad input refused by name.

use hanging_chain::{HangingChain, analyse, build, exact};
use model::Model;
use std::cell::Cell;
use std::path::{Path, PathBuf};

fn spec() -> String {
    std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("chain.toml"))
        .expect("chain.toml")
}

fn temp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("hanging-chain-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// Records a run from `state` to `out` (checkpoints to `ck`), asking `stop` after each stop.
fn record(
    out: &Path,
    ck: &Path,
    state: <HangingChain as Model>::State,
    system: &hanging_chain::Chain,
    stop: &dyn Fn() -> bool,
) {
    let mut rec = record::model::ModelRecorder::<HangingChain>::create(
        out,
        system,
        &[],
        Some(ck.to_path_buf()),
    )
    .expect("recorder");
    let mut sim = HangingChain::assemble(system, state);
    let schedule = HangingChain::schedule(system);
    let start = model::run::Start::Fire;
    let outcome =
        model::run::run::<HangingChain, _>(system, &mut sim, &schedule, &mut rec, stop, start)
            .expect("run");
    let step = HangingChain::clock(&sim).step;
    rec.finish(&format!("{outcome:?}"), step, "")
        .expect("finish");
}

#[test]
fn the_chain_comes_to_its_exact_rest_with_its_slowest_mode() {
    let chain = build(&spec(), "chain.toml").expect("spec");
    let (out, ck) = (temp("exact.mcap"), temp("exact.ckpt"));
    record(
        &out,
        &ck,
        HangingChain::initial_state(&chain),
        &chain,
        &|| false,
    );
    let rec = record::model::read::<HangingChain>(&out).expect("read");
    assert!(rec.finished);
    assert_eq!(rec.samples.len(), 801);
    assert_eq!(rec.scene_frames, 81);
    let r = analyse(&rec.system, &rec.samples).expect("analysis");
    let (tip, tau) = exact(&chain);
    let tau = tau.expect("mode 1 is overdamped in chain.toml");
    // the discrete scheme's rest is the exact static solution; what is left of the start's
    // distance (0.9) after the run is 0.9 e^{-T/τ}
    let t_end = chain.schedule.steps as f64 * chain.params.time_step;
    let left = 0.9 * (-t_end / tau).exp();
    assert!((r.tip_final - tip).abs() <= 2.0 * left, "{r:?}");
    // velocity Verlet changes a mode's decay rate by O((ω₁Δt)²) relative (1.4e-4 here)
    let omega_dt = (50.0f64 * 4.0 * (std::f64::consts::PI / 38.0).sin().powi(2)).sqrt() * 0.01;
    assert!(
        (r.tau_fit - tau).abs() <= omega_dt * omega_dt * tau,
        "τ fitted {} vs exact {tau}",
        r.tau_fit
    );
}

#[test]
fn a_resumed_chain_continues_bit_for_bit() {
    let chain = build(&spec(), "chain.toml").expect("spec");
    let (full, ck_full) = (temp("full.mcap"), temp("full.ckpt"));
    record(
        &full,
        &ck_full,
        HangingChain::initial_state(&chain),
        &chain,
        &|| false,
    );
    // interrupted at step 2500 (the runner asks every 10 steps); the last checkpoint is 2000's
    let (cut, ck) = (temp("cut.mcap"), temp("cut.ckpt"));
    let asked = Cell::new(0);
    let stop = || {
        asked.set(asked.get() + 1);
        asked.get() > 250
    };
    record(
        &cut,
        &ck,
        HangingChain::initial_state(&chain),
        &chain,
        &stop,
    );
    let (system, state) = record::model::read_checkpoint::<HangingChain>(&ck).expect("checkpoint");
    assert_eq!(state.clock.step, 2000);
    let resumed = temp("resumed.mcap");
    record(&resumed, &temp("resumed.ckpt"), state, &system, &|| false);
    let a = record::model::read::<HangingChain>(&full).expect("full");
    let b = record::model::read::<HangingChain>(&resumed).expect("resumed");
    let from: Vec<_> = a.samples.iter().filter(|s| s.0.step >= 2000).collect();
    assert_eq!(from.len(), b.samples.len());
    for (x, y) in from.iter().zip(&b.samples) {
        assert_eq!(x.0, y.0);
        let bits = |v: &[f64]| v.iter().map(|c| c.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&x.1), bits(&y.1), "step {}", x.0.step);
    }
}

#[test]
fn bad_input_is_refused_by_name() {
    let bad = |from: &str, to: &str, field: &str| {
        let text = spec().replace(from, to);
        let e = build(&text, "bad.toml").expect_err("refused");
        assert!(e.contains("bad.toml") && e.contains(field), "{e}");
    };
    bad("mass = 1.0", "mass = -1.0", "mass");
    bad("beads = 10", "beads = 1", "beads");
    bad("observe_every = 10", "observe_every = 0", "observe_every");
    bad("drag = 5.0", "drag = 5.0\ndrgg = 1", "drgg");
    // another model's checkpoint, and a file that is none
    let chain = build(&spec(), "chain.toml").expect("spec");
    let junk = temp("junk.ckpt");
    std::fs::write(&junk, b"not a checkpoint at all, just text").expect("write");
    let e = record::model::read_checkpoint::<HangingChain>(&junk).expect_err("junk");
    assert!(e.to_string().contains("not a model checkpoint"), "{e}");
    struct Other;
    impl Model for Other {
        const KIND: &'static str = "other";
        type System = hanging_chain::Chain;
        type State = hanging_chain::ChainState;
        type Sim = hanging_chain::ChainSim;
        type Error = model::Blowup;
        fn initial_state(s: &Self::System) -> Self::State {
            HangingChain::initial_state(s)
        }
        fn assemble(s: &Self::System, st: Self::State) -> Self::Sim {
            HangingChain::assemble(s, st)
        }
        fn advance(sim: &mut Self::Sim, n: u64) -> Result<(), model::Blowup> {
            HangingChain::advance(sim, n)
        }
        fn state(sim: &Self::Sim) -> Self::State {
            HangingChain::state(sim)
        }
        fn clock(sim: &Self::Sim) -> model::Clock {
            HangingChain::clock(sim)
        }
        fn schedule(s: &Self::System) -> model::schedule::Schedule {
            s.schedule.clone()
        }
        fn observable_names(s: &Self::System) -> Vec<String> {
            HangingChain::observable_names(s)
        }
        fn observe(s: &Self::System, sim: &mut Self::Sim, out: &mut Vec<f64>) {
            HangingChain::observe(s, sim, out)
        }
        fn positions(sim: &Self::Sim) -> &[model::Vec3] {
            HangingChain::positions(sim)
        }
        fn scene_style(s: &Self::System) -> model::SceneStyle {
            HangingChain::scene_style(s)
        }
    }
    let other = temp("other.ckpt");
    record::model::write_checkpoint::<Other>(&other, &chain, &HangingChain::initial_state(&chain))
        .expect("write");
    let e = record::model::read_checkpoint::<HangingChain>(&other).expect_err("other kind");
    assert!(e.to_string().contains("model `other`"), "{e}");
}
