//! `somersault inspect`: what an MCAP trajectory holds.

use std::path::Path;

/// Prints channels, counts, time span, metadata and whether the file was finished. A damaged
/// file is listed up to its damage, then reported as an error (non-zero exit).
pub fn inspect(file: &Path) -> Result<(), String> {
    let rec = record::reader::read(file).map_err(|e| e.to_string())?;
    println!("file: {}", file.display());
    match (&rec.damage, rec.finished) {
        _ if rec.damaged.is_some() => {
            let d = rec.damaged.as_ref().map_or("", |d| d.detail.as_str());
            println!(
                "state: damaged (not finished; what is listed below was read before the damage): {d}"
            );
        }
        (None, true) => println!("state: finished"),
        (Some(d), _) => println!("state: recovered (not finished): {d}"),
        (None, false) => println!("state: recovered (not finished): no summary or end magic"),
    }
    if let Some(status) = rec.status() {
        println!(
            "status: {} after {} steps{}",
            status.get("outcome").map_or("?", String::as_str),
            status.get("steps").map_or("?", String::as_str),
            status
                .get("message")
                .filter(|m| !m.is_empty())
                .map(|m| format!(": {m}"))
                .unwrap_or_default()
        );
    } else {
        println!("status: none recorded (the run did not finish)");
    }
    println!("channels:");
    for c in &rec.channels {
        let span = c
            .span_ns
            .map(|(a, b)| format!("{:.3} ms .. {:.3} ms", a as f64 * 1e-6, b as f64 * 1e-6))
            .unwrap_or_else(|| "-".into());
        println!(
            "  {:<22} {:>7} messages  {:<9} {:<24} {}",
            c.topic, c.messages, c.encoding, c.schema, span
        );
    }
    println!("metadata:");
    for (name, map) in &rec.metadata {
        println!("  [{name}]");
        for (k, v) in map {
            let shown = if v.contains('\n') {
                format!("<{} lines>", v.lines().count())
            } else {
                v.clone()
            };
            println!("    {k} = {shown}");
        }
    }
    println!("attachments:");
    for (name, data) in &rec.attachments {
        println!("  {name} ({} bytes)", data.len());
    }
    match &rec.damaged {
        Some(d) => Err(format!(
            "{}: the file is damaged: {}",
            file.display(),
            d.detail
        )),
        None => Ok(()),
    }
}
