//! Tests of the derivation against the thesis's printed numbers and of the input checks.

use super::*;

#[test]
fn printed_estimates_reproduce_the_thesis_numbers() {
    let u = UnitsSpec::default().derive().expect("default units derive");
    // eq. 2.25: xi ≈ 1.1; eq. 2.28: Γ_sim ≈ 55; eq. 2.32: 1 s ≈ 1.1e3 su; Table 2.2 length.
    assert!((u.xi - 1.12).abs() < 0.01, "xi = {}", u.xi);
    assert!((u.drag_sim - 55.9).abs() < 0.5, "drag_sim = {}", u.drag_sim);
    assert!(
        (1.0 / u.time_s - 1.1e3).abs() < 0.05e3,
        "1 s = {} su",
        1.0 / u.time_s
    );
    assert!((u.length_m - 0.1667e-3).abs() < 1e-7);
    // the derived mass unit is 2e-10 kg: Table 2.2's "2e-7 kg" is grams.
    assert!(
        (u.mass_kg - 2.0e-10).abs() < 0.2e-10,
        "mass unit {}",
        u.mass_kg
    );
}

#[test]
fn computed_estimates_are_self_consistent() {
    let spec = UnitsSpec {
        estimates: Estimates::Computed,
        ..UnitsSpec::default()
    };
    let u = spec.derive().expect("derive");
    // With exact estimates, k = 2E/(εL)², so the derived mass of the real Hydra equals the
    // model's mass anchor exactly: the unit system closes.
    assert!((u.hydra_mass_in_mass_units - spec.sim_mass).abs() < 1e-9 * spec.sim_mass);
    let k_units = u.stiffness_real_n_per_m * u.length_m.powi(2) / u.energy_j;
    assert!((k_units - spec.sim_stiffness).abs() < 1e-9);
}

#[test]
fn a_derived_quantity_that_fails_names_the_input_that_made_it_fail() {
    // 1e300 m passes the finite-and-positive check; ξ = Γ L² … overflows. The error names
    // units.length_m, the one input whose thesis value makes ξ finite again.
    let spec = UnitsSpec {
        length_m: 1e300,
        ..UnitsSpec::default()
    };
    let err = spec.derive().expect_err("xi overflows");
    assert_eq!(err.field, "length_m", "{err}");
    assert!(
        err.allowed.contains("ξ") && err.allowed.contains("change units.length_m"),
        "{err}"
    );
    // the same overflow from the energy side names the printed energy instead
    let spec = UnitsSpec {
        printed_energy_j: 1e-320,
        ..UnitsSpec::default()
    };
    let err = spec.derive().expect_err("xi overflows");
    assert_eq!(err.field, "printed_energy_j", "{err}");
}

#[test]
fn inputs_far_outside_any_physical_range_are_refused() {
    for (spec, field) in [
        (
            UnitsSpec {
                length_m: 2.0,
                ..UnitsSpec::default()
            },
            "length_m",
        ),
        (
            UnitsSpec {
                sim_stiffness: 1e200,
                ..UnitsSpec::default()
            },
            "sim_stiffness",
        ),
        (
            UnitsSpec {
                viscosity_pa_s: 1e9,
                ..UnitsSpec::default()
            },
            "viscosity_pa_s",
        ),
    ] {
        assert_eq!(spec.derive().expect_err("out of its window").field, field);
    }
}

#[test]
fn bad_inputs_name_the_field() {
    let spec = UnitsSpec {
        viscosity_pa_s: -1.0,
        ..UnitsSpec::default()
    };
    let err = spec.derive().expect_err("negative viscosity");
    assert_eq!(err.field, "viscosity_pa_s");
    let spec = UnitsSpec {
        inner_radius_m: 2.0e-4,
        ..UnitsSpec::default()
    };
    assert_eq!(
        spec.derive().expect_err("inner > outer").field,
        "inner_radius_m"
    );
}
