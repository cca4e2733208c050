//! CPU time of this thread and of this process, from `/proc` (Linux), for the time table: on
//! a machine shared with other work a run's wall seconds grow with the load, its CPU seconds
//! do not, so ΣCPU / cores is what the reproduction takes on an otherwise idle machine.

/// CPU seconds (user + system) of the calling thread; `None` where `/proc` does not say.
pub fn thread_seconds() -> Option<f64> {
    ticks("/proc/thread-self/stat")
}

/// CPU seconds (user + system) of the whole process, every thread.
pub fn process_seconds() -> Option<f64> {
    ticks("/proc/self/stat")
}

fn ticks(path: &str) -> Option<f64> {
    let text = std::fs::read_to_string(path).ok()?;
    // fields after the command name, which is in parentheses and may hold spaces
    let rest = &text[text.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // utime and stime are fields 14 and 15 of stat(5); `rest` starts at field 3
    let utime: f64 = fields.get(11)?.parse().ok()?;
    let stime: f64 = fields.get(12)?.parse().ok()?;
    // USER_HZ is 100 on every Linux ABI this runs on (sysconf(_SC_CLK_TCK))
    Some((utime + stime) / 100.0)
}
