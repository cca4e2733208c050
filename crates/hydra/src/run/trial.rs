//! The trial the step check of `crate::build::trial` runs: the first steps of the run itself,
//! into memory, reporting a blow-up (the run's own detector) as text.

use super::run;
use crate::network::Network;
use crate::trajectory::MemorySink;
use runner::{RunError, RunOptions};

/// Integrates the first `steps` steps of `net` (the same steps a run takes) and returns the
/// blow-up it met, if any.
pub fn trial(net: &Network, steps: u64) -> Result<(), String> {
    let options = RunOptions {
        steps: Some(steps),
        ..Default::default()
    };
    match run(net, &mut MemorySink::default(), &options, &mut |_, _| {}) {
        Ok(_) => Ok(()),
        Err(RunError::BlowUp(b)) => Err(b.to_string()),
        // no stop flag and an infallible sink: neither can happen, but say so if it does
        Err(e) => Err(e.to_string()),
    }
}
