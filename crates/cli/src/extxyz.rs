//! Extended XYZ text (the format of ASE, OVITO and VMD's `xyz` plugin): per frame a count
//! line, a comment line of `key=value` pairs (`Properties=` names the columns), then one line
//! per particle. Pure formatting; `cmd_export_xyz` decides what goes in.

use std::fmt::Write;

/// What every frame of one export shares: the columns and each particle's species.
pub struct Layout {
    /// The `Properties=` value, e.g. `species:S:1:pos:R:3:vel:R:3:region:S:1`.
    pub properties: &'static str,
    /// The species column (element symbols, so that ASE accepts them).
    pub species: Vec<&'static str>,
}

/// One frame's own values besides positions and velocities.
pub struct FrameInfo {
    /// `Lattice=` (orthorhombic edge lengths), if the model has a box.
    pub lattice: Option<[f64; 3]>,
    /// `pbc=`: the periodic axes.
    pub pbc: [bool; 3],
    /// Further `key=value` pairs (values without spaces or quotes), in order.
    pub keys: Vec<(&'static str, String)>,
}

/// A number as the shortest text that reads back as the same `f64` (Rust's float formatting
/// guarantees the round trip), in positional form where that is short and with an exponent
/// otherwise, so `1e-9` is not printed as ten zeros and a digit.
pub fn real(x: f64) -> String {
    let a = x.abs();
    if a == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{x}")
    } else {
        format!("{x:e}")
    }
}

/// A number for the comment line: like [`real`], but always with a decimal point or an
/// exponent (Rust's `Debug` form), so that ASE reads `Time=0.0` as a float, not the integer 0.
pub fn real_key(x: f64) -> String {
    format!("{x:?}")
}

fn flag(b: bool) -> char {
    if b { 'T' } else { 'F' }
}

/// Appends one frame to `out`; `labels` holds the columns after `vel` of each particle,
/// already as text (e.g. `shoulder 3 F`).
pub fn frame(
    out: &mut String,
    layout: &Layout,
    labels: &[String],
    info: &FrameInfo,
    x: &[[f64; 3]],
    v: &[[f64; 3]],
) -> Result<(), String> {
    if x.len() != layout.species.len() || v.len() != x.len() {
        return Err(format!(
            "a state holds {} positions and {} velocities for {} particles",
            x.len(),
            v.len(),
            layout.species.len()
        ));
    }
    // writing into a String cannot fail
    let _ = writeln!(out, "{}", x.len());
    if let Some([lx, ly, lz]) = info.lattice {
        let (lx, ly, lz) = (real(lx), real(ly), real(lz));
        let _ = write!(out, "Lattice=\"{lx} 0 0 0 {ly} 0 0 0 {lz}\" ");
    }
    let _ = write!(out, "Properties={}", layout.properties);
    for (key, value) in &info.keys {
        let _ = write!(out, " {key}={value}");
    }
    let [a, b, c] = info.pbc.map(flag);
    let _ = writeln!(out, " pbc=\"{a} {b} {c}\"");
    for (i, (p, w)) in x.iter().zip(v).enumerate() {
        let _ = write!(out, "{}", layout.species[i]);
        for value in p.iter().chain(w) {
            let _ = write!(out, " {}", real(*value));
        }
        match labels.get(i) {
            Some(l) if !l.is_empty() => {
                let _ = writeln!(out, " {l}");
            }
            _ => out.push('\n'),
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_read_back_as_the_same_bits() {
        for x in [
            0.0,
            -0.0,
            1.0,
            0.1 + 0.2,
            -7.341_777_285_809_24,
            1e-9,
            5e-324,
            1e300,
            123_456.789,
        ] {
            let text = real(x);
            assert!(!text.contains(' '), "{text}");
            let back: f64 = text.parse().expect("parse");
            assert_eq!(back.to_bits(), x.to_bits(), "{x} -> {text}");
        }
        assert_eq!(real(1e-9), "1e-9");
        assert_eq!(real(2.5), "2.5");
        assert_eq!(real_key(2000.0), "2000.0");
        assert_eq!(real_key(0.0), "0.0");
        assert_eq!(real_key(1e-9).parse::<f64>().expect("parse"), 1e-9);
    }

    #[test]
    fn a_frame_has_a_count_a_comment_and_one_line_per_particle() {
        let layout = Layout {
            properties: "species:S:1:pos:R:3:vel:R:3:region:S:1",
            species: vec!["C", "O"],
        };
        let labels = ["body".to_string(), "shoulder".to_string()];
        let info = FrameInfo {
            lattice: Some([10.0, 10.0, 5.0]),
            pbc: [true, true, false],
            keys: vec![("Time", real_key(1.5)), ("step", "3".into())],
        };
        let mut out = String::new();
        let x = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0]];
        frame(&mut out, &layout, &labels, &info, &x, &x).expect("frame");
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.len(), 4);
        assert_eq!(lines[0], "2");
        assert_eq!(
            lines[1],
            "Lattice=\"10 0 0 0 10 0 0 0 5\" Properties=species:S:1:pos:R:3:vel:R:3:region:S:1 Time=1.5 step=3 pbc=\"T T F\""
        );
        assert_eq!(lines[3], "O 4 5 6 4 5 6 shoulder");
        let err = frame(&mut out, &layout, &labels, &info, &x[..1], &x).expect_err("short");
        assert!(err.contains("1 positions"), "{err}");
    }
}
