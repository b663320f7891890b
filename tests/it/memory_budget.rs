//! A run's memory as a whole, measured: under an explicit `RIDELAB_MEMORY_LIMIT_MB` a command
//! either finishes with its peak resident memory within the limit (over what the same binary
//! needs to start and load the model) or is refused with exit 2 before it grows; never killed
//! (137) or aborted (134). Sweep rows stream (a sweep is no longer refused for the rows it used
//! to hold), simulate's buffers add up, and the widest legal vehicle streams its response.

use crate::common;

use std::path::Path;
use std::process::{Command, Stdio};

use common::{bin, repo_path, scratch_dir};

/// A finished child's exit code and peak resident memory in bytes (its own, from `wait4`, so
/// the other tests' children running at the same time do not count).
fn run_measured(cmd: &mut Command, stdout: &Path) -> (Option<i32>, f64, String) {
    let out = std::fs::File::create(stdout).unwrap();
    let err_path = stdout.with_extension("stderr");
    let err = std::fs::File::create(&err_path).unwrap();
    let child = cmd
        .current_dir(repo_path(""))
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap();
    let pid = child.id() as libc::pid_t;
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value for wait4 to fill in
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our own unreaped child; status and usage are valid for writes
    let got = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    assert_eq!(got, pid, "wait4");
    // the child is reaped here; `child` must not be waited for again
    std::mem::forget(child);
    let code = libc::WIFEXITED(status).then(|| libc::WEXITSTATUS(status));
    let stderr = std::fs::read_to_string(&err_path).unwrap();
    (code, usage.ru_maxrss as f64 * 1024.0, stderr)
}

/// The peak resident memory of `args` at its smallest size: what the process needs whatever
/// the request (code, the model, thread stacks, the allocator's first arenas), outside what the
/// memory limit budgets.
fn baseline_rss(dir: &Path, args: &[&str]) -> f64 {
    let mut cmd = Command::new(bin());
    cmd.args(args).env_remove("RIDELAB_MEMORY_LIMIT_MB");
    let (code, rss, err) = run_measured(&mut cmd, &dir.join("baseline.out"));
    assert_eq!(code, Some(0), "{err}");
    rss
}

const MB: f64 = 1024.0 * 1024.0;

/// A sweep's rows leave a block at a time: 10 000 designs whose rows once had to be held whole
/// (about 34 MB by the old estimate, refused under 8 MB) now run under 8 MB, in blocks that do not
/// fall where the unlimited run's blocks fall, and the file is the unlimited run's byte for byte
/// (one header, no row twice or missing at a block edge).
#[test]
fn a_sweep_streams_its_rows_within_the_memory_limit() {
    let dir = scratch_dir("budget-sweep");
    let vary = [
        "--vary",
        "half_car.front.damping_n_s_per_m=800:2400:100",
        "--vary",
        "half_car.rear.spring_stiffness_n_per_m=15000:25000:100",
        "--metrics",
        "modes",
    ];
    let mut outputs = Vec::new();
    for (name, limit) in [("free.csv", None), ("limited.csv", Some("8"))] {
        let out = dir.join(name);
        let mut cmd = Command::new(bin());
        cmd.arg("sweep")
            .args(vary)
            .args(["--out", out.to_str().unwrap()]);
        match limit {
            Some(l) => cmd.env("RIDELAB_MEMORY_LIMIT_MB", l),
            None => cmd.env_remove("RIDELAB_MEMORY_LIMIT_MB"),
        };
        let (code, _, err) = run_measured(&mut cmd, &dir.join(format!("{name}.stdout")));
        assert_eq!(code, Some(0), "{name}: {err}");
        outputs.push(std::fs::read(&out).unwrap());
    }
    let text = String::from_utf8(outputs[0].clone()).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 10_001, "one header and a row per design");
    assert!(lines[0].starts_with("design_index,"));
    for (i, l) in lines[1..].iter().enumerate() {
        assert!(l.starts_with(&format!("{i},")), "row {i}: {l}");
    }
    assert!(outputs[0] == outputs[1], "limited run != unlimited run");

    // the same sweep as JSON lines: the same designs, one object each
    let jsonl = dir.join("limited.jsonl");
    let mut cmd = Command::new(bin());
    cmd.arg("sweep")
        .args(vary)
        .args(["--out", jsonl.to_str().unwrap()])
        .env("RIDELAB_MEMORY_LIMIT_MB", "8");
    let (code, _, err) = run_measured(&mut cmd, &dir.join("jsonl.stdout"));
    assert_eq!(code, Some(0), "{err}");
    let rows = std::fs::read_to_string(&jsonl).unwrap();
    for (i, l) in rows.lines().enumerate() {
        let v: serde_json::Value = serde_json::from_str(l).unwrap();
        assert_eq!(v["design_index"], i, "{l}");
    }
    assert_eq!(rows.lines().count(), 10_000);
}

/// An invalid design part way through a streamed sweep (without `--skip-invalid`) is refused and
/// leaves nothing behind: not the blocks already streamed, not an earlier file at `--out`.
#[test]
fn a_streamed_sweep_refused_part_way_leaves_the_old_file() {
    let dir = scratch_dir("budget-sweep-invalid");
    let out = dir.join("s.csv");
    std::fs::write(&out, "earlier").unwrap();
    let mut cmd = Command::new(bin());
    // the last designs have a negative rear damping: invalid, after thousands of valid rows
    cmd.args([
        "sweep",
        "--vary",
        "half_car.front.damping_n_s_per_m=800:2400:100",
        "--vary",
        "half_car.rear.damping_n_s_per_m=1000:-10:60",
        "--metrics",
        "modes",
        "--out",
        out.to_str().unwrap(),
    ])
    // small enough that the 6 000 rows (about 29 MB) must stream; 4 MB was so small that the
    // run's own growth (rows in flight on a loaded machine) spent the budget before the
    // invalid design was reached, and the run was refused for memory instead
    .env("RIDELAB_MEMORY_LIMIT_MB", "8");
    let (code, _, err) = run_measured(&mut cmd, &dir.join("s.stdout"));
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("design ") && err.contains("--skip-invalid"),
        "{err}"
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "earlier");
    let left: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .filter(|n| n != "s.csv" && !n.starts_with("s.std"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

/// Simulate's buffers are checked one at a time (the road profile, then the response held for
/// JSON); under an explicit limit their sum counts. Each request either finishes within the
/// limit or is refused with exit 2 — for every duration from well inside to well outside it.
#[test]
fn simulate_stays_within_an_explicit_limit_or_is_refused() {
    let dir = scratch_dir("budget-simulate");
    let sim = |duration_s: &'static str| {
        [
            "simulate",
            "--road",
            "iso8608:class=C,speed_m_s=20",
            "--rear-road",
            "delayed",
            "--duration-s",
            duration_s,
            "--format",
            "json",
            "--out",
        ]
    };
    let json = dir.join("sim.json");
    let mut small = sim("1").to_vec();
    small.push(json.to_str().unwrap());
    let base = baseline_rss(&dir, &small);
    let limit_mb = 40.0;
    let mut finished = 0;
    let mut refused = 0;
    for duration_s in ["10", "30", "60", "120", "240", "1200"] {
        let mut cmd = Command::new(bin());
        cmd.args(sim(duration_s))
            .arg(&json)
            .env("RIDELAB_MEMORY_LIMIT_MB", format!("{limit_mb}"));
        let (code, rss, err) = run_measured(&mut cmd, &dir.join("sim.stdout"));
        match code {
            Some(0) => {
                finished += 1;
                let grown = (rss - base) / MB;
                assert!(
                    grown <= limit_mb,
                    "{duration_s} s: grew {grown:.1} MB over the {limit_mb} MB limit\n{err}"
                );
            }
            Some(2) => {
                refused += 1;
                assert!(err.contains("of memory"), "{duration_s} s: {err}");
            }
            c => panic!("{duration_s} s: exit {c:?}\n{err}"),
        }
    }
    // the range spans the limit: both outcomes happen
    assert!(
        finished > 0 && refused > 0,
        "{finished} finished, {refused} refused"
    );
}

/// The widest vehicle the model file allows: 20 free bodies (120 DOFs), 64 road inputs and
/// 4096 outputs, 262 144 channels (4 MiB of values a frequency).
fn widest_legal_model() -> serde_json::Value {
    use serde_json::json;
    let (bodies_n, inputs_n, outputs_n) = (20, 64, 4096);
    let mut bodies = Vec::new();
    let mut springs = Vec::new();
    let mut contacts = Vec::new();
    let mut outputs = Vec::new();
    for b in 0..bodies_n {
        let x = 3.0 * b as f64;
        bodies.push(json!({
            "name": format!("b{b}"), "mass_kg": 50.0 + 10.0 * b as f64, "cg_m": [x, 0.0, 0.5],
            "inertia_kg_m2": {"roll": 20.0, "pitch": 30.0 + b as f64, "yaw": 40.0},
            "dofs": ["surge", "sway", "heave", "roll", "pitch", "yaw"],
        }));
        // surge, sway and yaw held by the ground (heave, roll and pitch by the tyres)
        for (axis, k) in [
            (json!([1, 0, 0]), 2e5),
            (json!([0, 1, 0]), 3e5),
            (json!("yaw"), 4e4),
        ] {
            springs.push(json!({
                "name": format!("g{}", springs.len()), "from": {"body": format!("b{b}")},
                "to": "ground", "axis": axis, "stiffness_n_per_m": k, "damping_n_s_per_m": 500.0,
            }));
        }
        if b > 0 {
            // an inclined link to the previous body couples every DOF of the chain
            springs.push(json!({
                "name": format!("link{b}"), "from": {"body": format!("b{b}"), "at_m": [x - 1.0, 0.3, 0.6]},
                "to": {"body": format!("b{}", b - 1), "at_m": [x - 2.0, -0.2, 0.4]},
                "axis": [1.0, 0.7, 0.4], "stiffness_n_per_m": 5e4, "damping_n_s_per_m": 800.0,
            }));
        }
    }
    for i in 0..inputs_n {
        // three tyres under each body, the last four bodies a fourth
        let (b, corner) = if i < 3 * bodies_n {
            (i / 3, i % 3)
        } else {
            (i - 3 * bodies_n, 3)
        };
        let at = [
            [0.8, 0.7, 0.0],
            [0.8, -0.7, 0.0],
            [-0.8, 0.0, 0.0],
            [-0.9, 0.5, 0.0],
        ][corner];
        contacts.push(json!({
            "name": format!("t{i}"), "body": format!("b{b}"),
            "at_m": [3.0 * b as f64 + at[0], at[1], at[2]], "input": format!("road_{i}"),
            "stiffness_n_per_m": 2e5 + 1e3 * i as f64, "damping_n_s_per_m": 100.0,
        }));
    }
    let kinds = ["displacement", "velocity", "acceleration"];
    for o in 0..outputs_n {
        let b = o % bodies_n;
        let axis = [[0, 0, 1], [1, 0, 0], [0, 1, 0]][(o / bodies_n) % 3];
        outputs.push(json!({
            "name": format!("o{o}"), "kind": kinds[(o / (3 * bodies_n)) % 3], "body": format!("b{b}"),
            "at_m": [3.0 * b as f64 + 0.01 * (o % 7) as f64, 0.1, 0.5], "axis": axis,
        }));
    }
    json!({"name": "widest", "multibody": {
        "bodies": bodies, "springs": springs, "contacts": contacts,
        "outputs": outputs, "default_outputs": false,
    }})
}

/// The widest legal vehicle under an explicit budget: its model load, realisation, working
/// copies and blocks are spent from one budget, so a 150 MB run is refused (the working copies
/// do not fit after the load) and a 300 MB run streams 24 frequencies (262 144 complex values a
/// row) within it, in blocks of what is left; under `ulimit -v` from far too small to enough,
/// every run is refused or finishes. A JSON response (the values held) is refused up front.
#[test]
fn the_widest_legal_model_streams_or_is_refused_never_killed() {
    let dir = scratch_dir("budget-widest");
    let model = dir.join("widest.json");
    let text = widest_legal_model().to_string();
    assert!(
        text.len() < 1 << 20,
        "{} bytes: over the model file limit",
        text.len()
    );
    std::fs::write(&model, &text).unwrap();
    let m = model.to_str().unwrap();
    // the binary's own footprint: what it has before its first request
    let base = baseline_rss(&dir, &["channels"]);
    let freqresp = |limit_mb: f64, points: &str, format: &str, out: &Path| {
        let mut cmd = Command::new(bin());
        cmd.args([
            "freqresp",
            "--model",
            m,
            "--fmin-hz",
            "0.5",
            "--fmax-hz",
            "20",
        ])
        .args(["--points", points, "--format", format, "--out"])
        .arg(out)
        .env("RIDELAB_MEMORY_LIMIT_MB", format!("{limit_mb}"));
        let stdout = dir.join(format!("{format}-{points}-{limit_mb}.stdout"));
        run_measured(&mut cmd, &stdout)
    };
    let null = Path::new("/dev/null");
    let (code, _, err) = freqresp(150.0, "24", "csv", null);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("working copies") && err.contains("of memory"),
        "{err}"
    );
    // the library names its own setting; the command line shows the variable that sets it
    assert!(
        err.contains("RIDELAB_MEMORY_LIMIT_MB") && !err.contains("settings."),
        "{err}"
    );
    let (code, rss, err) = freqresp(300.0, "24", "csv", null);
    assert_eq!(code, Some(0), "{err}");
    let grown = (rss - base) / MB;
    // 5 %: what the estimates leave out (the CSV header, the allocator's rounding)
    assert!(
        grown <= 1.05 * 300.0,
        "grew {grown:.1} MB under a 300 MB budget"
    );

    // the streamed text: a header and a row per frequency, every value a finite number
    let csv = dir.join("r.csv");
    let (code, _, err) = freqresp(300.0, "3", "csv", &csv);
    assert_eq!(code, Some(0), "{err}");
    let text = std::fs::read_to_string(&csv).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 4, "header + 3 frequencies");
    for l in &lines {
        assert_eq!(l.split(',').count(), 1 + 2 * 64 * 4096);
    }
    for l in &lines[1..] {
        for v in l.split(',') {
            let x: f64 = v.parse().unwrap();
            assert!(x.is_finite(), "{v}");
        }
    }
    drop(text);
    let _ = std::fs::remove_file(&csv);

    // Under an address-space limit from far too small to enough, every run is refused with
    // exit 2 or finishes: never aborted (134), killed (137), a panic (101) or a hang (a process
    // out of memory in the middle of printing a panic deadlocked once).
    let mut seen = Vec::new();
    let earlier = dir.join("earlier.csv");
    for limit_kib in [
        60_000, 100_000, 120_000, 130_000, 140_000, 200_000, 1_000_000,
    ] {
        std::fs::write(&earlier, "earlier").unwrap();
        let mut child = Command::new("sh")
            .arg("-c")
            .arg(format!(
                "ulimit -v {limit_kib} && exec \"$0\" freqresp --model \"$1\" --points 2 \
                 --fmin-hz 0.5 --fmax-hz 20 --format csv --out \"$2\""
            ))
            .arg(bin())
            .arg(m)
            .arg(&earlier)
            .env_remove("RIDELAB_MEMORY_LIMIT_MB")
            .env("RUST_BACKTRACE", "1")
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        let status = loop {
            if let Some(s) = child.try_wait().unwrap() {
                break s;
            }
            if t0.elapsed() > std::time::Duration::from_secs(300) {
                let _ = child.kill();
                panic!("ulimit -v {limit_kib}: still running after 300 s (a hang)");
            }
            std::thread::sleep(std::time::Duration::from_millis(50));
        };
        let mut err = String::new();
        std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
        let code = status.code();
        assert!(
            matches!(code, Some(0) | Some(2)),
            "ulimit -v {limit_kib}: exit {code:?}\n{err}"
        );
        if code == Some(2) {
            // refused by a check (naming the limit) or by the allocator (the last resort)
            assert!(err.contains("ulimit -v") && err.contains("memory"), "{err}");
            assert_eq!(std::fs::read_to_string(&earlier).unwrap(), "earlier");
        }
        let temporary: Vec<_> = std::fs::read_dir(&dir)
            .unwrap()
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.contains(".tmp-"))
            .collect();
        assert!(
            temporary.is_empty(),
            "ulimit -v {limit_kib}: left {temporary:?}"
        );
        seen.push(code);
    }
    assert!(
        seen.contains(&Some(0)) && seen.contains(&Some(2)),
        "{seen:?}"
    );

    // as JSON the values are held: 96 x 4 MiB is more than a 300 MB budget
    let json = dir.join("r.json");
    let (code, _, err) = freqresp(300.0, "96", "json", &json);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("--format csv"), "{err}");
    assert!(!json.exists());
}

/// An explicit budget that is not a positive number of MiB is refused, naming the variable,
/// rather than ignored (the run would go on under the machine's limit without a word).
#[test]
fn a_memory_budget_that_is_not_a_number_is_refused() {
    for bad in ["abc", "0", "-5", "nan", "1e400"] {
        let out = Command::new(bin())
            .args(["modes"])
            .env("RIDELAB_MEMORY_LIMIT_MB", bad)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad}: {err}");
        assert!(
            err.contains("RIDELAB_MEMORY_LIMIT_MB") && err.contains("positive number of MiB"),
            "{bad}: {err}"
        );
        assert!(out.stdout.is_empty());
    }
}
