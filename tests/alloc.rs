//! "Hot loops do not allocate" (ARCHITECTURE.md), checked: a counting global allocator around
//! a stretch of steps of each engine, after a warm-up that sizes every buffer.
//!
//! Counts are per thread, so a test harness thread that allocates meanwhile is not counted; the
//! micelle stretch pins its pool to one thread for the same reason (work-stealing would run its
//! closures on other threads).

/// Allocations on this thread while `f` runs (`allocation-counter` installs the counting
/// global allocator of this test binary).
fn allocations(f: impl FnOnce()) -> u64 {
    allocation_counter::measure(f).count_total
}

#[test]
fn the_counter_counts() {
    // otherwise every zero below would pass vacuously
    let n = allocations(|| drop(std::hint::black_box(vec![0u8; 64])));
    assert_eq!(n, 1);
}

#[test]
fn hydra_steps_do_not_allocate() {
    // the default network, and one with every dissipation path (dashpots, anisotropic drag)
    for sets in [
        &[][..],
        &[
            "tube.bead_mass=1",
            "elasticity.retardation_time=5",
            "integrator.time_step=0.01",
            "environment.drag_anisotropy=2",
        ],
    ] {
        let net = workspace_tests::default_network(sets);
        let mut sim = hydra::run::assemble(&net, Vec::new());
        sim.advance(200, 100).expect("warm-up");
        let n = allocations(|| sim.advance(2_000, 100).expect("steps"));
        assert_eq!(n, 0, "{sets:?}: {n} allocations in 2 000 steps");
    }
}

#[test]
fn micelle_steps_allocate_only_when_the_neighbour_list_is_rebuilt() {
    let spec = workspace_tests::small_micelle_spec(&["analysis.discard_steps=0"]);
    let sys = micelle::build::build(&spec).expect("build");
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    pool.install(|| {
        let mut sim = micelle::run::assemble(&sys, micelle::run::initial_state(&sys), None);
        sim.advance(sys.plan.warmup_steps).expect("warm-up");
        micelle::run::end_warmup(&mut sim, &sys);
        sim.advance(2_000).expect("settle");
        // step by step: a step that rebuilds the list may grow its buffers; any other may not
        let mut other = 0;
        for _ in 0..500 {
            let builds = sim.forces.list.builds();
            let n = allocations(|| sim.advance(1).expect("step"));
            if sim.forces.list.builds() == builds {
                other += n;
            }
        }
        assert_eq!(
            other, 0,
            "{other} allocations in steps without a list rebuild"
        );
    });
}
