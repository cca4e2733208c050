//! Least-squares fits (solved with faer): circles through points (appendix A) and the
//! exponential rise z(t) = a(1 − e^{−t/τ}) + b (section 3.1).

pub mod circle;
pub mod exponential;
