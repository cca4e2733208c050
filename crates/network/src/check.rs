//! The pieces every model's validation of a decoded built system is made of ([`finite`],
//! [`at_least`], [`in_range`], [`check_positions`]): a file's checksum catches accidental
//! damage; a model's check (e.g. `hydra::network::check`) catches a file that was built wrong
//! or edited and resealed. Each error names the field, the value and what is allowed.

/// `Ok` when `x` is finite; else an error naming `field`.
pub fn finite(field: &str, x: f64) -> Result<(), String> {
    if x.is_finite() {
        Ok(())
    } else {
        Err(format!("{field}: {x} is not a finite number"))
    }
}

/// `Ok` when `x` is finite and at least `min` (above it when `strict`); else an error naming
/// `field`.
pub fn at_least(field: &str, x: f64, min: f64, strict: bool) -> Result<(), String> {
    let ok = x.is_finite() && if strict { x > min } else { x >= min };
    if ok {
        Ok(())
    } else {
        let rel = if strict { ">" } else { ">=" };
        Err(format!("{field}: {x} is not a finite number {rel} {min}"))
    }
}

/// `Ok` when `x` is a number in \[`lo`, `hi`\]; else an error naming `field`.
pub fn in_range(field: &str, x: f64, lo: f64, hi: f64) -> Result<(), String> {
    if x.is_finite() && (lo..=hi).contains(&x) {
        Ok(())
    } else {
        Err(format!("{field}: {x} is not a number in [{lo}, {hi}]"))
    }
}

/// Positions finite and within one box length of the box (monomers move less than that
/// between two foldings into it).
pub fn check_positions(field: &str, x: &[[f64; 3]], box_lengths: [f64; 3]) -> Result<(), String> {
    for (i, p) in x.iter().enumerate() {
        for k in 0..3 {
            let l = box_lengths[k];
            if !(p[k].is_finite() && p[k] >= -l && p[k] <= 2.0 * l) {
                return Err(format!(
                    "{field}[{i}][{k}]: {} is not a finite number in [-{l}, {}] (the box ± its length)",
                    p[k],
                    2.0 * l
                ));
            }
        }
    }
    Ok(())
}
