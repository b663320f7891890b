//! Size estimates made before a request runs: what cannot fit in memory, or would take days, is
//! refused up front (exit 2, the estimate, the limit and the option to change) instead of being
//! OOM-killed half way. Outputs that stream (`freqresp`) need memory for one chunk and are not
//! limited here; the time-domain commands still hold their whole run.

use crate::error::{Error, Result};

/// Environment variable that sets the memory limit in MiB (default: 3/4 of the memory
/// available, at most [`DEFAULT_MEMORY_LIMIT_BYTES`]).
pub const MEMORY_LIMIT_ENV: &str = "RIDELAB_MEMORY_LIMIT_MB";

/// The limit when the machine's available memory cannot be read, and the cap otherwise.
pub const DEFAULT_MEMORY_LIMIT_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// Controller decisions in one run (duration × sample rate): each is at least one integrator
/// step (≈ 1 µs), so 1e8 is minutes of work — far past any ride study (60 s at 1 kHz is 6e4).
pub const MAX_CONTROLLER_SAMPLES: f64 = 1e8;

/// Time samples over all runs of one request (the harmonic test runs one per frequency):
/// 1e9 samples is tens of minutes of exact stepping and more of integration.
pub const MAX_TOTAL_SAMPLES: f64 = 1e9;

/// The memory a request may use, bytes.
pub fn memory_limit_bytes() -> f64 {
    if let Some(mb) = std::env::var(MEMORY_LIMIT_ENV)
        .ok()
        .and_then(|v| v.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite() && *v > 0.0)
    {
        return mb * (1u64 << 20) as f64;
    }
    match available_memory_bytes() {
        Some(avail) => (0.75 * avail).min(DEFAULT_MEMORY_LIMIT_BYTES),
        None => DEFAULT_MEMORY_LIMIT_BYTES,
    }
}

/// `MemAvailable` from /proc/meminfo (Linux); `None` elsewhere.
fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// Refuses `bytes` of working memory for `what` when it exceeds the limit, naming the option
/// (`option = value`) that sets the size.
/// [`check_memory`] for a time response held whole: `samples` × (`outputs` + time) numbers.
pub fn check_time_response(samples: usize, outputs: usize) -> Result<()> {
    check_memory(
        &format!("a time response of {samples} samples x {outputs} outputs"),
        8.0 * (samples * (outputs + 1)) as f64,
        "--duration-s / --dt-s / --outputs",
        format!("{samples} samples"),
    )
}

/// Refuses, naming `option` and `value`, a request for `what` that needs more than
/// [`memory_limit_bytes`] (`bytes`, estimated before allocating).
pub fn check_memory(
    what: &str,
    bytes: f64,
    option: &str,
    value: impl std::fmt::Display,
) -> Result<()> {
    let limit = memory_limit_bytes();
    if bytes <= limit {
        return Ok(());
    }
    Err(Error::argument(
        option,
        value,
        format!(
            "{what} needs about {} of memory, more than the limit of {} (3/4 of the memory \
             available, or {MEMORY_LIMIT_ENV}); make {option} smaller",
            human_bytes(bytes),
            human_bytes(limit)
        ),
    ))
}

/// Refuses a count of work items (`what`) above `limit`, naming the option that sets it.
pub fn check_count(
    what: &str,
    count: f64,
    limit: f64,
    option: &str,
    value: impl std::fmt::Display,
) -> Result<()> {
    if count <= limit {
        return Ok(());
    }
    Err(Error::argument(
        option,
        value,
        format!("gives {count:.3e} {what}; at most {limit:.0e} are allowed; make {option} smaller"),
    ))
}

/// `3.2 GB`, `512 MB`: sizes for messages.
pub fn human_bytes(bytes: f64) -> String {
    const UNITS: [&str; 5] = ["B", "kB", "MB", "GB", "TB"];
    let mut v = bytes;
    let mut unit = 0;
    while v >= 1000.0 && unit + 1 < UNITS.len() {
        v /= 1000.0;
        unit += 1;
    }
    if v.is_finite() && unit == UNITS.len() - 1 && v >= 1000.0 {
        return format!("{bytes:.1e} B");
    }
    format!("{v:.1} {}", UNITS[unit])
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_read_as_people_write_them() {
        assert_eq!(human_bytes(512.0), "512.0 B");
        assert_eq!(human_bytes(3.2e9), "3.2 GB");
        assert_eq!(human_bytes(2.5e16), "2.5e16 B");
    }

    #[test]
    fn counts_above_the_limit_are_refused_with_the_option() {
        assert!(check_count("samples", 10.0, 10.0, "--x", 1).is_ok());
        let e = check_count("samples", 11.0, 10.0, "--x", 1).unwrap_err();
        assert!(e.is_user_error());
        assert!(e.to_string().contains("--x"), "{e}");
    }
}
