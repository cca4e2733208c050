//! The short summary `run` prints: the basal tip over time and the final state.

use network::Network;
use trajectory::Observables;

/// Prints the tip height and position at about ten times, energies, and the final checks.
pub fn print(
    net: &Network,
    series: &[Observables],
    final_x: &[[f64; 3]],
    elapsed_s: f64,
    steps: u64,
) {
    let u = &net.units;
    println!(
        "{} beads, {} springs, dt = {:.5} su, {} steps in {:.2} s ({:.3e} steps/s)",
        net.bead_count(),
        net.springs.len(),
        net.plan.time_step,
        steps,
        elapsed_s,
        steps as f64 / elapsed_s.max(1e-9)
    );
    println!(
        "{:>9} {:>9} {:>9} {:>9} {:>11} {:>11} {:>11}",
        "t [su]", "t [ms]", "H [su]", "L [su]", "KE", "PE", "PE shoulder"
    );
    let n = series.len();
    let picks: Vec<usize> = if n <= 12 {
        (0..n).collect()
    } else {
        (0..=10).map(|k| k * (n - 1) / 10).collect()
    };
    for &k in &picks {
        let s = &series[k];
        println!(
            "{:>9.2} {:>9.2} {:>9.3} {:>9.3} {:>11.4e} {:>11.4e} {:>11.4e}",
            s.time,
            u.seconds(s.time) * 1e3,
            s.tip_height,
            s.tip_x,
            s.kinetic,
            s.potential,
            s.potential_shoulder
        );
    }
    let geometry = analyze::geometry::check(net, final_x);
    println!(
        "final shape: {} (inverted rings {:?}, flipped axial springs {}, kinks {:?}, largest bend {:.1} deg)",
        if geometry.is_clean() {
            "clean"
        } else {
            "DEFECTS"
        },
        geometry.inverted_rings,
        geometry.flipped_axial_springs,
        geometry.kinks,
        geometry.max_bend_deg
    );
    let v = analyze::stand::verdict(net, series);
    println!(
        "stands inverted: {} (tip {:.3} su at the end, lowest {:.3} su in the last {} su; threshold {:.3} = {} x straight-tube height {:.3})",
        if v.stands { "yes" } else { "no" },
        v.final_height,
        v.min_height_in_hold,
        net.criteria.stand_hold,
        v.threshold,
        net.criteria.stand_fraction,
        v.straight_height
    );
}
