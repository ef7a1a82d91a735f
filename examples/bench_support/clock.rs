//! The process's CPU time and resident set, which every benchmark reports beside its wall time
//! (the machine may be shared: CPU time says how much of the wall time was our own work).

/// CPU seconds of this process so far (user + system, all threads, exited ones included), from
/// /proc/self/stat (10 ms ticks; 0 where /proc is missing).
pub fn cpu_seconds() -> f64 {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    // Fields after the command name (which is in parentheses): utime and stime are 14 and 15.
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<f64> = rest
        .split_whitespace()
        .map(|v| v.parse().unwrap_or(0.0))
        .collect();
    (f.get(11).copied().unwrap_or(0.0) + f.get(12).copied().unwrap_or(0.0)) / 100.0
}

/// (current, peak) resident set in GB, from /proc/self/status.
#[allow(dead_code)]
pub fn rss_gb() -> (f64, f64) {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
            / 1e6
    };
    (field("VmRSS:"), field("VmHWM:"))
}

/// Resets the peak RSS to the current one (Linux ≥ 4.0).
#[allow(dead_code)]
pub fn reset_peak() {
    let _ = std::fs::write("/proc/self/clear_refs", "5");
}
