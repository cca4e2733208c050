//! JSON has no infinity: an infinite (or NaN) f64 is written as `null` and read back as +∞.

use serde::{Deserialize, Deserializer, Serializer};

/// Writes finite values as numbers and anything else as `null`.
pub fn serialize<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
    if value.is_finite() {
        s.serialize_f64(*value)
    } else {
        s.serialize_none()
    }
}

/// Reads `null` as +∞.
pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
}
