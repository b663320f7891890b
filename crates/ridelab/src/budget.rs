//! Size estimates made before a request runs: what cannot fit in memory, or would take days, is
//! refused up front (exit 2, the estimate, the limit and the option to change) instead of being
//! OOM-killed half way. Outputs that stream (`freqresp`) need memory for one chunk and are not
//! limited here; the time-domain commands still hold their whole run.

use crate::error::{Error, Result};

/// The limit when the machine's available memory cannot be read, and the cap otherwise.
pub const DEFAULT_MEMORY_LIMIT_BYTES: f64 = 8.0 * (1u64 << 30) as f64;

/// Controller decisions in one run (duration × sample rate): each is at least one integrator
/// step (≈ 1 µs), so 1e8 is minutes of work — far past any ride study (60 s at 1 kHz is 6e4).
pub const MAX_CONTROLLER_SAMPLES: f64 = 1e8;

/// Time samples over all runs of one request (the harmonic test runs one per frequency):
/// 1e9 samples is tens of minutes of exact stepping and more of integration.
pub const MAX_TOTAL_SAMPLES: f64 = 1e9;

/// The memory a request may use, bytes: 3/4 of the least of what the machine has available,
/// what this process's cgroup (v2 `memory.max`, v1 `memory.limit_in_bytes`, in every ancestor)
/// leaves, what `ulimit -v` / `ulimit -d` (RLIMIT_AS, RLIMIT_DATA) leave, and
/// [`DEFAULT_MEMORY_LIMIT_BYTES`]; the explicit setting
/// ([`crate::settings::Settings::memory_limit_bytes`]; the binary reads it from its environment) lowers it
/// further or, where nothing can be read, sets it. The explicit setting is for the whole run:
/// what the process has grown by since its first check counts against it, so buffers that
/// are checked one by one (a road table, then the response) add up. A Slurm job, a container or a limited shell
/// is refused with exit 2 instead of being killed half way.
pub fn memory_limit_bytes() -> f64 {
    let explicit = crate::settings::get().memory_limit_bytes;
    let measured = [
        available_memory_bytes(),
        cgroup_headroom_bytes(),
        rlimit_headroom_bytes(),
    ]
    .into_iter()
    .flatten()
    .fold(f64::INFINITY, f64::min);
    let derived = (0.75 * measured).min(DEFAULT_MEMORY_LIMIT_BYTES);
    match explicit {
        // The explicit setting may pass the default cap, never what the process can get. It is
        // a budget for the whole run, so what the process has grown by since its first check
        // (the buffers earlier checks let through, now filled) is spent; the measured limits
        // see that growth by themselves.
        Some(e) => (e - grown_since_first_check_bytes())
            .max(0.0)
            .min(0.75 * measured),
        None => derived,
    }
}

/// How much this process's resident memory has grown since the first call (0 the first time,
/// and where it cannot be read).
fn grown_since_first_check_bytes() -> f64 {
    static FIRST: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    let now = resident_bytes();
    (now - *FIRST.get_or_init(|| now)).max(0.0)
}

/// This process's resident memory (VmRSS, Linux); 0 elsewhere.
fn resident_bytes() -> f64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with("VmRSS:"))?.to_owned();
            line.split_whitespace().nth(1)?.parse::<f64>().ok()
        })
        .map_or(0.0, |kib| kib * 1024.0)
}

/// `MemAvailable` from /proc/meminfo (Linux); `None` elsewhere.
fn available_memory_bytes() -> Option<f64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: f64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024.0)
}

/// What this process's memory cgroups still allow (limit minus usage, the least over the
/// cgroup and its ancestors; v2 and v1); `None` when unlimited or unreadable.
fn cgroup_headroom_bytes() -> Option<f64> {
    let own = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    cgroup_headroom_in(&own, std::path::Path::new("/sys/fs/cgroup"))
}

/// [`cgroup_headroom_bytes`] for a `/proc/self/cgroup` text and a cgroup file-system root.
fn cgroup_headroom_in(own: &str, fs_root: &std::path::Path) -> Option<f64> {
    let read = |p: &std::path::Path| -> Option<f64> {
        std::fs::read_to_string(p).ok()?.trim().parse::<f64>().ok()
    };
    let mut least = f64::INFINITY;
    for line in own.lines() {
        let mut f = line.splitn(3, ':');
        let (_, controllers, path) = (f.next()?, f.next()?, f.next()?);
        let (root, limit_file, usage_file) = match controllers {
            "" => (fs_root.to_path_buf(), "memory.max", "memory.current"),
            c if c.split(',').any(|x| x == "memory") => (
                fs_root.join("memory"),
                "memory.limit_in_bytes",
                "memory.usage_in_bytes",
            ),
            _ => continue,
        };
        let mut dir = root.join(path.trim_start_matches('/'));
        loop {
            // "max" (v2) does not parse and v1's "unlimited" is about 2^63: both mean no limit
            if let Some(limit) = read(&dir.join(limit_file)).filter(|l| *l < 1e18) {
                let used = read(&dir.join(usage_file)).unwrap_or(0.0);
                least = least.min((limit - used).max(0.0));
            }
            if dir == root || !dir.pop() {
                break;
            }
        }
    }
    least.is_finite().then_some(least)
}

/// What `ulimit -v` and `ulimit -d` leave: each limit minus this process's current size of
/// that kind (VmSize, VmData); `None` when unlimited.
#[cfg(target_os = "linux")]
fn rlimit_headroom_bytes() -> Option<f64> {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let kib = |key: &str| -> f64 {
        status
            .lines()
            .find(|l| l.starts_with(key))
            .and_then(|l| l.split_whitespace().nth(1)?.parse::<f64>().ok())
            .map_or(0.0, |k| k * 1024.0)
    };
    let mut least = f64::INFINITY;
    for (resource, key) in [(libc::RLIMIT_AS, "VmSize:"), (libc::RLIMIT_DATA, "VmData:")] {
        let mut r = libc::rlimit {
            rlim_cur: 0,
            rlim_max: 0,
        };
        // SAFETY: getrlimit writes the struct it is given.
        if unsafe { libc::getrlimit(resource, &mut r) } == 0 && r.rlim_cur != libc::RLIM_INFINITY {
            least = least.min((r.rlim_cur as f64 - kib(key)).max(0.0));
        }
    }
    least.is_finite().then_some(least)
}

#[cfg(not(target_os = "linux"))]
fn rlimit_headroom_bytes() -> Option<f64> {
    None
}

/// Refuses `bytes` of memory for `what` (an allocation about to be made, summed over every
/// buffer it needs) when over [`memory_limit_bytes`]; `what` names the request in the
/// caller's terms.
pub fn check_bytes(what: &str, bytes: usize) -> Result<()> {
    let limit = memory_limit_bytes();
    if (bytes as f64) <= limit {
        return Ok(());
    }
    Err(Error::Refused(format!(
        "{what} needs about {} of memory, more than the {} this process may use (3/4 of the least of the memory available, the cgroup limit, ulimit -v / -d, or the explicit `settings.memory_limit_bytes`); ask for fewer points or channels",
        human_bytes(bytes as f64),
        human_bytes(limit)
    )))
}

/// Refuses `bytes` of working memory for `what` when it exceeds the limit, naming the option
/// (`option = value`) that sets the size.
/// [`check_memory`] for a time response held whole: `samples` × (`outputs` + time) numbers.
pub fn check_time_response(samples: usize, outputs: usize) -> Result<()> {
    check_memory(
        &format!("a time response of {samples} samples x {outputs} outputs"),
        8.0 * (samples * (outputs + 1)) as f64,
        "`duration_s` / `dt_s` / `outputs`",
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
            "{what} needs about {} of memory, more than the limit of {} (3/4 of the least of \
             the memory available, the cgroup limit and ulimit -v / -d, or the explicit `settings.memory_limit_bytes`); \
             make {option} smaller",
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
    fn cgroup_limits_are_read_over_every_ancestor_v1_and_v2() {
        let root = std::env::temp_dir().join(format!("ridelab-cgroup-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        let job = root.join("slurm/uid_0/job_7");
        std::fs::create_dir_all(&job).unwrap();
        // v2: the job allows 2 GB and uses 0.5; its parent allows 1 GB and uses 0.2: 0.8 left
        std::fs::write(job.join("memory.max"), "2000000000\n").unwrap();
        std::fs::write(job.join("memory.current"), "500000000\n").unwrap();
        std::fs::write(root.join("slurm/uid_0/memory.max"), "1000000000\n").unwrap();
        std::fs::write(root.join("slurm/uid_0/memory.current"), "200000000\n").unwrap();
        std::fs::write(root.join("slurm/memory.max"), "max\n").unwrap();
        let got = cgroup_headroom_in("0::/slurm/uid_0/job_7\n", &root).unwrap();
        assert_eq!(got, 8e8);
        // v1, in a hybrid layout: the memory controller's own hierarchy
        let v1 = root.join("memory/docker/abc");
        std::fs::create_dir_all(&v1).unwrap();
        std::fs::write(v1.join("memory.limit_in_bytes"), "300000000").unwrap();
        std::fs::write(v1.join("memory.usage_in_bytes"), "100000000").unwrap();
        let text = "4:memory:/docker/abc\n1:cpu:/\n0::/\n";
        assert_eq!(cgroup_headroom_in(text, &root), Some(2e8));
        // unlimited (v1's 2^63 - page) is no limit
        std::fs::write(v1.join("memory.limit_in_bytes"), "9223372036854771712").unwrap();
        assert_eq!(cgroup_headroom_in("4:memory:/docker/abc\n", &root), None);
        let _ = std::fs::remove_dir_all(&root);
    }

    #[test]
    fn counts_above_the_limit_are_refused_with_the_option() {
        assert!(check_count("samples", 10.0, 10.0, "--x", 1).is_ok());
        let e = check_count("samples", 11.0, 10.0, "--x", 1).unwrap_err();
        assert!(e.is_user_error());
        assert!(e.to_string().contains("--x"), "{e}");
    }
}
