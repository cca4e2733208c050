//! The one error of the derivation: an input out of its physical window, or one whose
//! derived quantities are not finite, named by the input to change.

/// An input of the derivation that is out of its physical range, or whose derived quantities
/// are not finite: `field` is always an input (the one to change), never a derived name.
#[derive(Debug, Clone, PartialEq)]
pub struct UnitsError {
    /// Field name inside the `units` table.
    pub field: &'static str,
    /// The offending value.
    pub value: f64,
    /// What is allowed.
    pub allowed: String,
}

impl std::fmt::Display for UnitsError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "units.{} = {} is not allowed: {}",
            self.field, self.value, self.allowed
        )
    }
}

impl std::error::Error for UnitsError {}
