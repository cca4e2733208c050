//! The example programs run and do what docs/pipelines.md says.

#[test]
fn custom_force_example_runs_and_the_current_moves_the_tip_sideways() {
    let out = std::env::temp_dir().join(format!("somersault-example-{}.mcap", std::process::id()));
    let run = |current: &str| {
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_custom-force"))
            .arg(&out)
            .arg(current)
            .output()
            .expect("run example");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let rec = hydra::record::read(&out).expect("recording");
        assert!(rec.finished);
        rec.observables.last().expect("observables").tip_y
    };
    let (still, pushed) = (run("0"), run("0.001"));
    // with no current the pose is symmetric in y; the current pushes the tip towards +y
    assert!(still.abs() < 1e-9, "tip y without current: {still}");
    assert!(pushed > 0.1, "tip y with current: {pushed}");
    let _ = std::fs::remove_file(&out);
}
