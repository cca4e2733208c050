//! The step check by trial integration (issue 19, `docs/model.md` §5.1).
//!
//! 2/ω_max bounds the springs; the floor contact at the impact speeds a run reaches is stiffer,
//! and those speeds depend on α, strain, mass, drag and floor in ways no closed form captures.
//! So build measures them: it integrates the first `integrator.trial_duration` su of the run
//! (every blow-up of the measured sweep happened in its first 4.8 su, at the contraction's
//! impact on the floor) and accepts the step only if that stretch does not blow up. An auto step
//! (`time_step = 0`) that fails is lowered by `trial_retry_factor` and rebuilt; an explicit step
//! that fails is refused, naming it.
//!
//! This crate does not integrate: the caller passes the trial (the runner's), so `model-build`
//! knows nothing of the integrator. Since a run is deterministic, a run of the accepted network
//! repeats the trial's steps bit for bit: its first `trial_duration` su cannot blow up.

use super::{BuildError, build};
use crate::network::Network;
use crate::spec::HydraSpec;

/// One lowering of the auto step after a trial blow-up.
#[derive(Debug, Clone, PartialEq)]
pub struct Retry {
    /// The `stability_fraction` whose trial blew up.
    pub stability_fraction: f64,
    /// The time step it gave \[su\].
    pub time_step: f64,
    /// What the trial reported.
    pub failure: String,
}

/// A network whose step passed the trial, and the lowerings it took.
#[derive(Debug, Clone)]
pub struct Checked {
    /// The accepted network (its `spec_toml` holds the `stability_fraction` that passed).
    pub net: Network,
    /// The spec it was built from: the input with the `stability_fraction` that passed.
    pub spec: HydraSpec,
    /// The auto steps that blew up first, in order (empty when the first one passed).
    pub retries: Vec<Retry>,
}

/// Builds `spec` and checks its step with `trial(net, steps)`, which integrates the first
/// `steps` steps and returns the blow-up it met, if any.
pub fn build_checked(
    spec: &HydraSpec,
    trial: &mut dyn FnMut(&Network, u64) -> Result<(), String>,
) -> Result<Checked, BuildError> {
    let mut spec = spec.clone();
    let mut retries = Vec::new();
    loop {
        let net = build(&spec)?;
        let i = &spec.integrator;
        if i.trial_duration == 0.0 {
            return Ok(Checked { net, spec, retries });
        }
        let steps = trial_steps(i.trial_duration, &net);
        let Err(failure) = trial(&net, steps) else {
            return Ok(Checked { net, spec, retries });
        };
        let dt = net.plan.time_step;
        if i.time_step > 0.0 {
            return Err(BuildError::Input {
                field: "integrator.time_step".into(),
                value: i.time_step.to_string(),
                detail: format!(
                    "allowed a step whose trial of the first {} su (integrator.trial_duration) does not blow up; at {dt} su it did: {failure}; use a smaller step, or time_step = 0 (auto), which lowers the step until the trial passes (docs/model.md section 5.1)",
                    i.trial_duration
                ),
            });
        }
        if retries.len() as u32 >= i.trial_retries {
            return Err(BuildError::Input {
                field: "integrator.stability_fraction".into(),
                value: i.stability_fraction.to_string(),
                detail: format!(
                    "allowed a fraction whose trial of the first {} su does not blow up; it still blew up after {} lowerings by integrator.trial_retry_factor = {} (step {dt} su): {failure}; the model as configured is likely non-physical (see docs/model.md section 5.1), or lower the fraction further",
                    i.trial_duration,
                    retries.len(),
                    i.trial_retry_factor
                ),
            });
        }
        retries.push(Retry {
            stability_fraction: i.stability_fraction,
            time_step: dt,
            failure,
        });
        let lowered = i.stability_fraction * i.trial_retry_factor;
        spec.integrator.stability_fraction = lowered;
    }
}

/// The steps of a trial of `duration` su: the run's own if it is shorter.
pub fn trial_steps(duration: f64, net: &Network) -> u64 {
    let steps = (duration / net.plan.time_step).ceil() as u64;
    steps.min(net.plan.steps)
}
