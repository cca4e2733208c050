//! A flat profile of one benchmark part with `perf record`, for the "what bounds it" part of
//! docs/performance.md: which functions the samples fall in, measured on the same run.

use std::process::Command;

/// (share of samples in %, function) of the heaviest functions when this program runs `args`
/// under `perf record`, heaviest first; an error says why there is no profile (perf missing
/// or not permitted, e.g. by `kernel.perf_event_paranoid`).
pub fn perf_top(args: &[&str], top: usize) -> Result<Vec<(f64, String)>, String> {
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this program: {e}"))?;
    let dir = std::env::temp_dir().join(format!("somersault-profile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
    let data = dir.join("perf.data");
    let record = Command::new("perf")
        .arg("record")
        .arg("-q")
        .arg("-o")
        .arg(&data)
        .arg("--")
        .arg(&exe)
        .args(args)
        .output()
        .map_err(|e| format!("cannot run perf ({e}); install it (Debian: linux-perf)"))?;
    if !record.status.success() {
        let _ = std::fs::remove_dir_all(&dir);
        return Err(format!(
            "perf record failed: {}",
            String::from_utf8_lossy(&record.stderr).trim()
        ));
    }
    let report = Command::new("perf")
        .arg("report")
        .arg("-i")
        .arg(&data)
        .args(["--stdio", "--no-children", "--sort", "symbol"])
        .output()
        .map_err(|e| format!("cannot run perf report: {e}"));
    let _ = std::fs::remove_dir_all(&dir);
    let report = report?;
    let text = String::from_utf8_lossy(&report.stdout);
    let rows: Vec<(f64, String)> = text
        .lines()
        .filter(|l| !l.trim_start().starts_with('#'))
        .filter_map(parse_line)
        .take(top)
        .collect();
    if rows.is_empty() {
        return Err("perf report gave no samples".into());
    }
    Ok(rows)
}

/// "  61.17%  [.] path::to::function" → (61.17, "path::to::function" without the
/// instruction-set suffix of a multiversioned clone).
fn parse_line(line: &str) -> Option<(f64, String)> {
    let (share, rest) = line.trim_start().split_once('%')?;
    let share: f64 = share.trim().parse().ok()?;
    // the symbol ends where perf's next (padded) column begins
    let symbol = rest.trim_start().strip_prefix("[.]")?.trim();
    let symbol = symbol.split("  ").next().unwrap_or(symbol).trim_end();
    Some((share, short_name(symbol)))
}

/// Drops the `::name_avx512…_version` segment that `multiversion` adds to each clone.
fn short_name(symbol: &str) -> String {
    match symbol.rsplit_once("::") {
        Some((head, last)) if last.ends_with("_version") => head.to_string(),
        _ => symbol.to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn report_lines_parse_into_shares_and_short_names() {
        let line = "    61.17%  [.] integrate::springs::plan::band_kernel::band_kernel_avx512bw_avx512f_version";
        assert_eq!(
            parse_line(line),
            Some((61.17, "integrate::springs::plan::band_kernel".to_string()))
        );
        let padded = "  8.40%  [.] integrate::verlet::step::step_avx2_version      -      -";
        assert_eq!(
            parse_line(padded),
            Some((8.4, "integrate::verlet::step".to_string()))
        );
        assert_eq!(parse_line("     0.04%  [k] next_uptodate_folio"), None);
        assert_eq!(parse_line("# Samples: 2K"), None);
    }
}
