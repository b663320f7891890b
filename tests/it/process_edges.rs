//! The edges of the process, round 2: outputs that stream (a response of any length in memory
//! for one block), requests sized before they run, one run's files written all or none, and
//! the report directory swapped atomically — killed after the swap and run four at a time.

use crate::common;

use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use common::*;
use ridelab::lti::fast_freqresp::STREAM_BLOCK;
use ridelab::lti::{freqresp_blocks, freqresp_with, FrequencyGrid, ResponsePath};
use ridelab::Model;

fn siso() -> ridelab::StateSpace {
    Model::zhang2016()
        .state_space(None)
        .unwrap()
        .select(&["road_front"], &["body_accel"])
        .unwrap()
}

/// Blocks start where the one-shot evaluation's chunks start, so the streamed values are the
/// same numbers bit for bit; an offset error at a block edge shows as a mismatch.
#[test]
fn streamed_blocks_are_the_one_shot_response_bit_for_bit() {
    let sys = siso();
    let n = STREAM_BLOCK + 7;
    let grid = FrequencyGrid::linear(0.0, 20.0, n).unwrap();
    for path in [ResponsePath::Auto, ResponsePath::Hessenberg] {
        let whole = freqresp_with(&sys, grid.freq_hz(), path).unwrap();
        let mut streamed = Vec::with_capacity(n);
        let mut blocks = Vec::new();
        let accuracy = freqresp_blocks(&sys, grid.freq_hz(), path, |f, v| {
            blocks.push((f[0], f.len()));
            streamed.extend_from_slice(v);
            Ok(true)
        })
        .unwrap();
        assert_eq!(blocks.len(), 2, "{path:?}: two blocks");
        assert_eq!(blocks[1], (grid.freq_hz()[STREAM_BLOCK], 7), "{path:?}");
        assert_eq!(streamed.len(), n);
        assert!(
            streamed == whole.values(),
            "{path:?}: streamed values differ from the one-shot response"
        );
        assert_eq!(accuracy.path, whole.accuracy.path);
    }
    // the reference path too (fewer points: one LU each)
    let short = &grid.freq_hz()[..300];
    let whole = freqresp_with(&sys, short, ResponsePath::Lu).unwrap();
    let mut streamed = Vec::new();
    freqresp_blocks(&sys, short, ResponsePath::Lu, |_, v| {
        streamed.extend_from_slice(v);
        Ok(true)
    })
    .unwrap();
    assert!(streamed == whole.values());
}

/// A grid point on a pole at the very end is refused before the first block is emitted, so a
/// stream never ends in an error after half its rows.
#[test]
fn a_pole_anywhere_on_the_grid_is_refused_before_anything_is_emitted() {
    // an undamped car has its poles on the axis, at grid points one can name
    let mut undamped = Model::zhang2016();
    if let ridelab::Vehicle::HalfCar(h) = &mut undamped.vehicle {
        h.front.damping_n_s_per_m = 0.0;
        h.rear.damping_n_s_per_m = 0.0;
    }
    let sys0 = undamped
        .state_space(None)
        .unwrap()
        .select(&["road_front"], &["body_accel"])
        .unwrap();
    let on_axis = sys0
        .poles()
        .unwrap()
        .into_iter()
        .filter(|p| p.im > 0.0)
        .map(|p| p.im / (2.0 * std::f64::consts::PI))
        .next()
        .unwrap();
    let mut f: Vec<f64> = (0..STREAM_BLOCK + 10)
        .map(|k| 0.5 + k as f64 * 1e-5)
        .collect();
    *f.last_mut().unwrap() = on_axis;
    let mut emitted = 0;
    let r = freqresp_blocks(&sys0, &f, ResponsePath::Auto, |_, _| {
        emitted += 1;
        Ok(true)
    });
    assert!(matches!(r, Err(ridelab::Error::PoleOnGrid { .. })), "{r:?}");
    assert_eq!(emitted, 0, "nothing emitted before the refusal");
}

#[test]
fn freqresp_csv_streams_while_json_is_sized_first() {
    let dir = scratch_dir("edges-stream");
    let csv = dir.join("r.csv");
    let json = dir.join("r.json");
    let run = |format: &str, out: &std::path::Path| {
        Command::new(bin())
            .args([
                "freqresp",
                "--outputs",
                "body_accel",
                "--inputs",
                "road_front",
                "--fmin-hz",
                "0.5",
                "--fmax-hz",
                "20",
                "--points",
                "200000",
                "--format",
                format,
                "--out",
                out.to_str().unwrap(),
            ])
            .env("RIDELAB_MEMORY_LIMIT_MB", "1")
            .output()
            .unwrap()
    };
    // JSON holds the values (200 000 x 16 bytes = 3.2 MB > 1 MiB): refused, with the way out
    let j = run("json", &json);
    let err = String::from_utf8_lossy(&j.stderr);
    assert_eq!(j.status.code(), Some(2), "{err}");
    assert!(
        err.contains("--points = 200000") && err.contains("use --format csv"),
        "{err}"
    );
    assert!(!json.exists(), "nothing written");
    // CSV streams: the same request goes through under the same limit
    let c = run("csv", &csv);
    assert!(c.status.success(), "{}", String::from_utf8_lossy(&c.stderr));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<&str> = text.lines().collect();
    assert_eq!(rows.len(), 200_001, "header + one row per frequency");
    assert_eq!(
        rows[0],
        "freq_hz,body_accel:road_front:re,body_accel:road_front:im"
    );
    // spot-check rows on both sides of the block edge against the library
    let grid = FrequencyGrid::linear(0.5, 20.0, 200_000).unwrap();
    let sys = siso();
    for k in [0, 1, STREAM_BLOCK - 1, STREAM_BLOCK, 199_999] {
        let cells: Vec<f64> = rows[k + 1].split(',').map(|x| x.parse().unwrap()).collect();
        let want = ridelab::lti::freqresp(&sys, &[grid.freq_hz()[k]]).unwrap();
        let h = want.at(0, 0, 0);
        assert_eq!(cells[0], grid.freq_hz()[k]);
        let e = ((cells[1] - h.re).powi(2) + (cells[2] - h.im).powi(2)).sqrt();
        // modal vs LU at one frequency: κ(V)·ε-level, 1e-12 relative is far above it
        assert!(e <= 1e-12 * h.norm(), "row {k}: {cells:?} vs {h}");
    }
}

#[test]
fn a_closed_pipe_ends_a_long_stream_early_and_quietly() {
    let mut child = Command::new(bin())
        .args([
            "freqresp",
            "--fmin-hz",
            "0.5",
            "--fmax-hz",
            "20",
            "--points",
            "10000000",
            "--format",
            "csv",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Read;
        let mut head = [0u8; 4096];
        child
            .stdout
            .as_mut()
            .unwrap()
            .read_exact(&mut head)
            .unwrap();
        assert!(head.starts_with(b"freq_hz,"));
    } // the reader goes away after 4 kB of a ~20 GB output
    drop(child.stdout.take());
    let t0 = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            t0.elapsed() < Duration::from_secs(120),
            "still computing long after its reader left"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let mut err = String::new();
    use std::io::Read;
    child
        .stderr
        .take()
        .unwrap()
        .read_to_string(&mut err)
        .unwrap();
    assert!(status.success(), "{status:?}: {err}");
    assert!(err.is_empty(), "quiet: {err}");
}

/// Sized before it runs: none of these may start (each ran out of memory or for hours).
#[test]
fn requests_that_cannot_fit_are_refused_before_they_start() {
    for (args, want) in [
        (
            vec!["equivalent", "--freq-hz", "1e6", "--settle-s", "4"],
            "of memory, more than the limit",
        ),
        (
            vec!["equivalent", "--freq-hz", "1", "--max-settle-s", "1e9"],
            "time samples over all harmonic runs",
        ),
        (
            vec!["equivalent", "--freq-hz", "1", "--settle-s", "1e9"],
            "time samples over all harmonic runs",
        ),
        (
            vec![
                "simulate",
                "--road",
                "pulse",
                "--controller",
                "skyhook:sample_hz=1e12",
                "--duration-s",
                "1",
            ],
            "controller samples",
        ),
    ] {
        let t0 = Instant::now();
        let out = run_cli(&args);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(want), "{args:?}: {err}");
        // refused up front, not after a run: well under the seconds any of these would take
        assert!(t0.elapsed() < Duration::from_secs(30), "{args:?}");
    }
    // the time response itself is sized: 100 s at 1 ms of the half car under a 10 MiB limit, as
    // JSON (laid out per channel, so held); as CSV it streams in that limit
    let out = Command::new(bin())
        .args([
            "simulate",
            "--road",
            "pulse",
            "--duration-s",
            "100",
            "--format",
            "json",
        ])
        .env("RIDELAB_MEMORY_LIMIT_MB", "10")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(
        err.contains("100001 samples") && err.contains("of memory"),
        "{err}"
    );
    assert!(out.stdout.is_empty());
    let csv = Command::new(bin())
        .args(["simulate", "--road", "pulse", "--duration-s", "100"])
        .args(["--outputs", "body_accel,pitch_accel"])
        .env("RIDELAB_MEMORY_LIMIT_MB", "10")
        .output()
        .unwrap();
    assert_eq!(
        csv.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&csv.stderr)
    );
    assert_eq!(csv.stdout.iter().filter(|&&b| b == b'\n').count(), 100_002);
}

#[test]
fn a_run_whose_second_file_fails_writes_neither() {
    let dir = scratch_dir("edges-all-or-none");
    let svg = dir.join("b.svg");
    let data = dir.join("b.json");
    std::fs::write(&data, "earlier").unwrap();
    // the plot's directory does not exist: the data file must not be replaced either
    let out = run_cli(&[
        "bode",
        "--input",
        "road_front",
        "--output",
        "body_accel",
        "--out",
        dir.join("missing/b.svg").to_str().unwrap(),
        "--data",
        data.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(std::fs::read_to_string(&data).unwrap(), "earlier");
    // and the other way round
    let out = run_cli(&[
        "equivalent",
        "--freq-hz",
        "1,2",
        "--plot",
        svg.to_str().unwrap(),
        "--out",
        dir.join("missing/e.json").to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(!svg.exists(), "the plot of a failed run is not written");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(names, ["b.json"], "no temporary files left");
}

#[test]
fn a_sweep_with_every_design_invalid_writes_nothing_and_says_so() {
    let dir = scratch_dir("edges-sweep");
    let out_file = dir.join("s.csv");
    let out = run_cli(&[
        "sweep",
        "--vary",
        "half_car.body_mass_kg=-5:-1:3",
        "--skip-invalid",
        "--out",
        out_file.to_str().unwrap(),
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("3 of 3 designs skipped"), "{err}");
    assert!(!out_file.exists(), "no 0-byte CSV that passes for a result");
}

#[test]
fn equivalent_warns_when_the_transient_outlasts_the_settling_time() {
    let dir = scratch_dir("edges-undamped");
    let mut m: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(repo_path("data/zhang2016_table1.json")).unwrap(),
    )
    .unwrap();
    m["half_car"]["front"]["damping_n_s_per_m"] = 0.0.into();
    m["half_car"]["rear"]["damping_n_s_per_m"] = 0.0.into();
    let file = dir.join("undamped.json");
    std::fs::write(&file, m.to_string()).unwrap();
    let warnings = |model: Option<&str>| {
        let mut args = vec!["equivalent", "--freq-hz", "1,2"];
        if let Some(f) = model {
            args.extend(["--model", f]);
        }
        let v: serde_json::Value = serde_json::from_str(&ok_stdout(&args)).unwrap();
        v["warnings"].as_array().unwrap().len()
    };
    assert_eq!(warnings(Some(file.to_str().unwrap())), 1, "undamped car");
    assert_eq!(warnings(None), 0, "Zhang's car settles within 4 s");
}

fn study(out: &std::path::Path, delay_ms: &str) -> Command {
    study_with(out, delay_ms, true)
}

fn study_with(out: &std::path::Path, delay_ms: &str, exchange: bool) -> Command {
    let mut c = Command::new(bin());
    if !exchange {
        c.env("RIDELAB_TEST_NO_EXCHANGE", "1");
    }
    c.args(["study", "--out", out.to_str().unwrap()])
        .env("RIDELAB_TEST_WRITE_DELAY_MS", delay_ms)
        .current_dir(repo_path(""))
        .stdout(Stdio::null())
        .stderr(Stdio::null());
    c
}

fn listing(dir: &std::path::Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

/// Killed in the instant after the swap (the new report in place, the previous one with the
/// user's file beside it): the directory is never absent, and the next run carries the user's
/// file over instead of deleting it with the leftovers.
#[cfg(target_os = "linux")]
#[test]
fn killed_right_after_the_swap_the_users_file_survives() {
    let dir = scratch_dir("edges-swap-kill");
    let out = dir.join("s");
    assert!(study(&out, "0").status().unwrap().success());
    std::fs::write(out.join("my_notes.txt"), "keep").unwrap();
    let mut child = study(&out, "300").spawn().unwrap();
    let ours = child.id().to_string();
    let t0 = Instant::now();
    loop {
        assert!(out.is_dir(), "the report directory is never absent");
        let marker = std::fs::read_to_string(out.join(".ridelab-run")).unwrap_or_default();
        if marker.trim() == ours {
            break; // swapped in; the carry-over is 300 ms away
        }
        assert!(t0.elapsed() < Duration::from_secs(120), "never swapped");
        std::thread::sleep(Duration::from_millis(5));
    }
    child.kill().unwrap();
    child.wait().unwrap();
    assert!(
        !out.join("my_notes.txt").exists(),
        "killed before the carry-over"
    );
    assert!(study(&out, "0").status().unwrap().success());
    assert_eq!(
        std::fs::read_to_string(out.join("my_notes.txt")).unwrap(),
        "keep",
        "the next run carried the user's file over"
    );
    assert_eq!(listing(&dir), ["s"], "no leftovers");
}

/// Four runs into one directory at once, each slowed down: they take turns, each succeeds,
/// and the user's file in the report directory is kept — with the atomic exchange and with
/// the two-rename swap of other systems (where, without turns, runs collided with
/// `Directory not empty` and lost the file).
#[test]
fn concurrent_runs_take_turns_and_lose_nothing() {
    for exchange in [true, false] {
        let dir = scratch_dir(&format!("edges-concurrent-{exchange}"));
        let out = dir.join("s");
        assert!(study(&out, "0").status().unwrap().success());
        std::fs::write(out.join("my_notes.txt"), "keep").unwrap();
        let children: Vec<_> = (0..4)
            .map(|_| study_with(&out, "40", exchange).spawn().unwrap())
            .collect();
        for mut c in children {
            assert!(c.wait().unwrap().success(), "exchange {exchange}");
        }
        assert_eq!(
            std::fs::read_to_string(out.join("my_notes.txt")).unwrap(),
            "keep",
            "exchange {exchange}"
        );
        assert_eq!(listing(&dir), ["s"], "exchange {exchange}: no leftovers");
        assert!(out.join("summary.md").exists());
    }
}

/// A FIFO that nothing writes to hung `check` forever; it is refused after the read deadline
/// (2 s here through the test hook), while a writer that comes late is still read.
#[cfg(target_os = "linux")]
#[test]
fn a_fifo_with_no_writer_is_refused_and_a_late_writer_is_read() {
    let dir = scratch_dir("edges-fifo");
    let fifo = dir.join("model");
    if !Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success())
    {
        eprintln!("no mkfifo here; skipped");
        return;
    }
    let t0 = Instant::now();
    let out = Command::new(bin())
        .args(["check", "--model", fifo.to_str().unwrap()])
        .env("RIDELAB_READ_TIMEOUT_S", "2")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("no complete model file within 2 s"), "{err}");
    assert!(
        t0.elapsed() < Duration::from_secs(60),
        "refused at the deadline"
    );
    // a writer one second late
    let text = std::fs::read(repo_path("data/zhang2016_table1.json")).unwrap();
    let writer = {
        let fifo = fifo.clone();
        std::thread::spawn(move || {
            std::thread::sleep(Duration::from_secs(1));
            std::fs::write(&fifo, text).unwrap();
        })
    };
    let out = Command::new(bin())
        .args(["check", "--model", fifo.to_str().unwrap()])
        .env("RIDELAB_READ_TIMEOUT_S", "30")
        .output()
        .unwrap();
    writer.join().unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).starts_with("ok: 'Zhang et al. 2016"));
}

/// Memory as a cluster job or a limited shell sees it: under `ulimit -v` a request that would
/// not fit is refused (exit 2, naming the limit), not aborted by the allocator (134) or killed
/// (137); a request that fits still runs.
#[test]
fn a_ulimit_is_a_memory_limit_too() {
    let sh = |limit_kib: u64, args: &str| {
        Command::new("sh")
            .arg("-c")
            .arg(format!("ulimit -v {limit_kib} && exec \"$0\" {args}",))
            .arg(bin())
            .current_dir(repo_path(""))
            .env_remove("RIDELAB_MEMORY_LIMIT_MB")
            .output()
            .unwrap()
    };
    // 7e5 points x 52 channels held as JSON values: 588 MB, under an 800 MB address space
    // (about 500 MB of it usable): far below the machine's memory, so only the ulimit refuses
    let o = sh(
        800_000,
        "freqresp --fmin-hz 0.1 --fmax-hz 20 --points 700000 --format json --out /dev/null",
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.contains("ulimit -v") && err.contains("--format csv"),
        "{err}"
    );
    let o = sh(
        800_000,
        "freqresp --fmin-hz 0.1 --fmax-hz 20 --points 2000 --format json --out /dev/null",
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
}
