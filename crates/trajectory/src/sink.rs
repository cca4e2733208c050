//! The one [`Sink`] trait every model's writers implement and its runner feeds, generic over
//! the model's state frame `F` and observables sample `O` (e.g. `hydra::trajectory::StateFrame`
//! and `Observables`), and [`Memory`], the sink that keeps everything.

/// Receives what a run produces. Each call may fail (a full disk); the runner stops at the
/// first failure and reports it.
pub trait Sink<F, O> {
    /// The writer's error type.
    type Error: std::error::Error + Send + Sync + 'static;
    /// A full-precision state.
    fn state(&mut self, frame: &F) -> Result<(), Self::Error>;
    /// An observables sample.
    fn observables(&mut self, sample: &O) -> Result<(), Self::Error>;
    /// Positions for a 3-D scene frame at `time` (in the model's time unit), with a zone per
    /// particle (the micelles' fluid, bottom and top walls; empty for a model without zones).
    fn scene(&mut self, time: f64, x: &[[f64; 3]], zone: &[u8]) -> Result<(), Self::Error>;
}

/// A sink that keeps everything in memory (tests, quick summaries, the reproduction's runs).
#[derive(Debug, Clone, PartialEq)]
pub struct Memory<F, O> {
    /// States received.
    pub states: Vec<F>,
    /// Observables received.
    pub observables: Vec<O>,
    /// Number of scene frames received.
    pub scenes: usize,
}

impl<F, O> Default for Memory<F, O> {
    fn default() -> Self {
        Self {
            states: Vec::new(),
            observables: Vec::new(),
            scenes: 0,
        }
    }
}

impl<F: Clone, O: Clone> Sink<F, O> for Memory<F, O> {
    type Error = std::convert::Infallible;
    fn state(&mut self, frame: &F) -> Result<(), Self::Error> {
        self.states.push(frame.clone());
        Ok(())
    }
    fn observables(&mut self, sample: &O) -> Result<(), Self::Error> {
        self.observables.push(sample.clone());
        Ok(())
    }
    fn scene(&mut self, _time: f64, _x: &[[f64; 3]], _zone: &[u8]) -> Result<(), Self::Error> {
        self.scenes += 1;
        Ok(())
    }
}
