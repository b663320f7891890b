//! Sweeps split over a cluster: parts with sidecars merge to the unsharded output byte for byte,
//! `--resume` runs only what is missing or damaged, merge names every bad part (missing,
//! incomplete, truncated, foreign, from another split) with the command that re-runs it, and the
//! emitted Slurm scripts run as the scheduler would run them. The same array on a real Slurm is
//! `.ci/slurm-e2e.sh`.

use crate::common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use common::*;

const SCHEDULER_VARS: [&str; 7] = [
    "SLURM_ARRAY_TASK_ID",
    "SLURM_ARRAY_TASK_COUNT",
    "JOB_COMPLETION_INDEX",
    "PBS_ARRAY_INDEX",
    "LSB_JOBINDEX",
    "RIDELAB_SHARD_INDEX",
    "RIDELAB_SHARD_COUNT",
];

/// 18 designs: small, but every shard of a 4-way split holds several.
fn vary() -> Vec<String> {
    [
        "--vary",
        "half_car.front.damping_n_s_per_m=800:2400:6",
        "--vary",
        "half_car.rear.damping_n_s_per_m=800:1600:3",
        "--metrics",
        "peaks,modes",
    ]
    .map(String::from)
    .to_vec()
}

fn ridelab(args: &[String], env: &[(&str, &str)]) -> Output {
    let mut c = Command::new(bin());
    c.args(args).current_dir(repo_path(""));
    for v in SCHEDULER_VARS {
        c.env_remove(v);
    }
    for (k, v) in env {
        c.env(k, v);
    }
    c.output().unwrap()
}

fn ok(out: Output) -> String {
    assert!(
        out.status.success(),
        "failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

fn sweep(extra: &[&str]) -> Vec<String> {
    let mut a = vec!["sweep".to_string()];
    a.extend(vary());
    a.extend(extra.iter().map(|s| s.to_string()));
    a
}

fn reference(dir: &Path) -> Vec<u8> {
    let out = dir.join("ref.csv");
    ok(ridelab(&sweep(&["--out", out.to_str().unwrap()]), &[]));
    std::fs::read(out).unwrap()
}

fn run_shards(dir: &Path, n: usize, resume: bool) -> Vec<String> {
    (1..=n)
        .map(|k| {
            let shard = format!("{k}/{n}");
            let mut extra = vec!["--shard", &shard, "--part-of", dir.to_str().unwrap()];
            if resume {
                extra.push("--resume");
            }
            ok(ridelab(&sweep(&extra), &[]))
        })
        .collect()
}

fn merge(dir: &Path) -> (Option<i32>, String, PathBuf) {
    let out = dir.join("all.csv");
    let o = ridelab(
        &[
            "sweep".into(),
            "merge".into(),
            dir.display().to_string(),
            "--out".into(),
            out.display().to_string(),
        ],
        &[],
    );
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
        out,
    )
}

#[test]
fn parts_merge_to_the_unsharded_output_and_resume_runs_only_what_is_missing() {
    let dir = scratch_dir("cluster-resume");
    let want = reference(&dir);
    let parts = dir.join("parts");
    run_shards(&parts, 4, false);
    let (code, err, out) = merge(&parts);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::read(&out).unwrap() == want, "merged != unsharded");
    // lose part 2, then re-run the whole array with --resume
    std::fs::remove_file(parts.join("part-2-of-4.csv")).unwrap();
    std::fs::remove_file(&out).unwrap();
    let before = std::fs::metadata(parts.join("part-1-of-4.csv"))
        .unwrap()
        .modified()
        .unwrap();
    let logs = run_shards(&parts, 4, true);
    for (k, log) in logs.iter().enumerate() {
        let skipped = log.contains("skipped (--resume)");
        assert_eq!(skipped, k != 1, "shard {}: {log}", k + 1);
    }
    let after = std::fs::metadata(parts.join("part-1-of-4.csv"))
        .unwrap()
        .modified()
        .unwrap();
    assert_eq!(before, after, "a complete part is not rewritten");
    let (code, err, out) = merge(&parts);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::read(&out).unwrap() == want);
}

#[test]
fn merge_names_every_part_it_cannot_use_and_how_to_run_it_again() {
    let dir = scratch_dir("cluster-damage");
    let parts = dir.join("parts");
    run_shards(&parts, 4, false);
    // a foreign part: the same split of a sweep with another grid
    let other = dir.join("other");
    let mut foreign = vec!["sweep".to_string()];
    foreign.extend(vary().into_iter().map(|a| a.replace("1600:3", "1700:3")));
    foreign.extend(["--shard", "4/4", "--part-of", other.to_str().unwrap()].map(String::from));
    ok(ridelab(&foreign, &[]));
    // a part of a 2-way split of the same sweep would double-count designs
    let two = dir.join("two");
    ok(ridelab(
        &sweep(&["--shard", "1/2", "--part-of", two.to_str().unwrap()]),
        &[],
    ));
    std::fs::remove_file(parts.join("part-1-of-4.csv")).unwrap();
    let p2 = parts.join("part-2-of-4.csv");
    let bytes = std::fs::read(&p2).unwrap();
    std::fs::write(&p2, &bytes[..bytes.len() / 2]).unwrap();
    std::fs::remove_file(parts.join("part-3-of-4.csv.done")).unwrap();
    for f in ["part-4-of-4.csv", "part-4-of-4.csv.done"] {
        std::fs::copy(other.join(f), parts.join(f)).unwrap();
    }
    std::fs::copy(two.join("part-1-of-2.csv"), parts.join("part-1-of-2.csv")).unwrap();
    let (code, err, out) = merge(&parts);
    assert_eq!(code, Some(2), "{err}");
    for want in [
        "part 1 of 4 (part-1-of-4.csv): missing; re-run: ridelab sweep",
        "part 2 of 4 (part-2-of-4.csv): damaged",
        "part 3 of 4 (part-3-of-4.csv): incomplete",
        "part 4 of 4 (part-4-of-4.csv): from another sweep",
        "part-1-of-2.csv is not a part of this 4-way split",
        "5 problems with the parts of this 4-way split",
    ] {
        assert!(err.contains(want), "'{want}' missing from:\n{err}");
    }
    assert!(err.contains("--shard 2/4 --part-of"), "{err}");
    assert!(!out.exists(), "nothing merged");
    // the printed command runs part 1 again (after the strays are cleared)
    std::fs::remove_file(parts.join("part-1-of-2.csv")).unwrap();
    let line = err
        .lines()
        .find(|l| l.contains("part 1 of 4"))
        .unwrap()
        .split("re-run: ")
        .nth(1)
        .unwrap()
        .to_string();
    let words: Vec<String> = line.split_whitespace().skip(1).map(String::from).collect();
    ok(ridelab(&words, &[]));
    assert!(parts.join("part-1-of-4.csv.done").exists());
}

#[test]
fn a_shard_killed_between_its_part_and_its_sidecar_is_not_merged() {
    let dir = scratch_dir("cluster-kill");
    let want = reference(&dir);
    let parts = dir.join("parts");
    let o = ridelab(
        &sweep(&["--shard", "2/2", "--part-of", parts.to_str().unwrap()]),
        &[("RIDELAB_TEST_KILL_AFTER_PART", "2")],
    );
    assert!(!o.status.success(), "the hook kills the shard");
    assert!(parts.join("part-2-of-2.csv").exists());
    assert!(!parts.join("part-2-of-2.csv.done").exists());
    run_shards(&parts, 2, true);
    let (code, err, out) = merge(&parts);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::read(out).unwrap() == want);
}

#[test]
fn a_part_directory_of_another_sweep_is_refused() {
    let dir = scratch_dir("cluster-foreign-dir");
    run_shards(&dir, 2, false);
    let mut other = vec!["sweep".to_string()];
    other.extend(
        vary()
            .into_iter()
            .map(|a| a.replace("peaks,modes", "peaks")),
    );
    other.extend(["--shard", "1/2", "--part-of", dir.to_str().unwrap()].map(String::from));
    let o = ridelab(&other, &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("holds another sweep"), "{err}");
    // another split of the same sweep into the same directory is refused too
    let o = ridelab(
        &sweep(&["--shard", "1/3", "--part-of", dir.to_str().unwrap()]),
        &[],
    );
    assert_eq!(o.status.code(), Some(2));
}

/// The emitted scripts, run by bash with the variables Slurm would set: the array's tasks,
/// then the merge job. Kubernetes' 0-based JOB_COMPLETION_INDEX gives the same parts.
#[test]
fn emitted_slurm_scripts_run_as_the_scheduler_runs_them() {
    let dir = scratch_dir("cluster-emit");
    let want = reference(&dir);
    let s = dir.join("s");
    let out = ridelab(
        &sweep(&[
            "--emit-slurm",
            s.to_str().unwrap(),
            "--tasks",
            "3",
            "--partition",
            "short",
        ]),
        &[],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let array = std::fs::read_to_string(s.join("array.sbatch")).unwrap();
    for want in [
        "#SBATCH --array=1-3",
        "#SBATCH --cpus-per-task=2",
        "#SBATCH --time=01:00:00",
        "#SBATCH --partition=short",
        "--tasks 3 --shard-from-env --part-of",
        "--resume",
        "half_car.front.damping_n_s_per_m=800:2400:6",
    ] {
        assert!(
            array.contains(want),
            "'{want}' missing from array.sbatch:\n{array}"
        );
    }
    let submit = std::fs::read_to_string(s.join("submit.sh")).unwrap();
    assert!(submit.contains("--dependency=afterok:$array"), "{submit}");
    let manifest: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(s.join("sweep.json")).unwrap()).unwrap();
    assert_eq!(manifest["designs"], 18);
    assert_eq!(manifest["tasks"], 3);
    assert_eq!(manifest["ridelab_version"], env!("CARGO_PKG_VERSION"));
    let bash = |script: &str, env: &[(&str, String)]| {
        let mut c = Command::new("bash");
        c.arg(s.join(script)).env("RIDELAB", bin());
        for v in SCHEDULER_VARS {
            c.env_remove(v);
        }
        for (k, v) in env {
            c.env(k, v);
        }
        let o = c.output().unwrap();
        assert!(
            o.status.success(),
            "{script}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    for k in 1..=3 {
        bash("array.sbatch", &[("SLURM_ARRAY_TASK_ID", k.to_string())]);
    }
    bash("merge.sbatch", &[]);
    assert!(std::fs::read(s.join("all.csv")).unwrap() == want);

    let k8s = dir.join("k8s");
    for index in 0..3 {
        let i = index.to_string();
        ok(ridelab(
            &sweep(&[
                "--shard-from-env",
                "--tasks",
                "3",
                "--part-of",
                k8s.to_str().unwrap(),
            ]),
            &[("JOB_COMPLETION_INDEX", &i)],
        ));
    }
    let (code, err, out) = merge(&k8s);
    assert_eq!(code, Some(0), "{err}");
    assert!(std::fs::read(out).unwrap() == want);
    for f in ["part-1-of-3.csv", "part-2-of-3.csv", "part-3-of-3.csv"] {
        assert!(
            std::fs::read(k8s.join(f)).unwrap() == std::fs::read(s.join(f)).unwrap(),
            "{f}: Slurm and Kubernetes shards differ"
        );
    }
}

#[test]
fn shard_from_env_says_what_is_missing() {
    let dir = scratch_dir("cluster-env");
    let d = dir.to_str().unwrap();
    let o = ridelab(&sweep(&["--shard-from-env", "--part-of", d]), &[]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        err.contains("SLURM_ARRAY_TASK_ID") && err.contains("JOB_COMPLETION_INDEX"),
        "{err}"
    );
    let o = ridelab(
        &sweep(&["--shard-from-env", "--part-of", d]),
        &[("JOB_COMPLETION_INDEX", "1")],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("give --tasks N"), "{err}");
    let o = ridelab(
        &sweep(&["--shard-from-env", "--tasks", "2", "--part-of", d]),
        &[("SLURM_ARRAY_TASK_ID", "3")],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2));
    assert!(err.contains("gives shard 3 of 2"), "{err}");
}

/// Off a terminal (a scheduler's log) a shard prints progress lines, not a bar.
#[test]
fn a_shard_logs_progress_lines_for_the_scheduler() {
    let dir = scratch_dir("cluster-progress");
    let err = ok(ridelab(
        &sweep(&["--shard", "1/2", "--part-of", dir.to_str().unwrap()]),
        &[("RIDELAB_PROGRESS_INTERVAL_S", "0")],
    ));
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| l.starts_with("sweep shard 1/2: "))
        .collect();
    assert!(lines.len() >= 2, "{err}");
    assert!(
        lines.last().unwrap().contains("9/9 designs") && lines[0].contains("designs/s, eta"),
        "{err}"
    );
}

/// Hostile values for the scripts: a partition with a line break is refused, and so is a
/// directory that an `#SBATCH --output` line cannot carry (whitespace, a line break); a
/// directory full of shell syntax is allowed and stays one word when the scripts run (a fake
/// `sbatch` records what `submit.sh` passes it, the array and merge jobs run under bash).
#[test]
fn hostile_partitions_and_directories_cannot_inject_into_the_scripts() {
    let dir = scratch_dir("cluster-hostile");
    let canary = dir.join("PWNED");
    let partition = format!("gpu\ntouch {}", canary.display());
    for (flag_dir, partition, want) in [
        (dir.join("p"), Some(partition.as_str()), "--partition"),
        (dir.join("a\nb"), None, "cannot carry"),
        (dir.join("a b"), None, "cannot carry"),
        (dir.join("a%j"), None, "cannot carry"),
        (dir.join("it's"), None, "cannot carry"),
    ] {
        let mut extra = vec!["--emit-slurm", flag_dir.to_str().unwrap(), "--tasks", "1"];
        if let Some(p) = partition {
            extra.extend(["--partition", p]);
        }
        let o = ridelab(&sweep(&extra), &[]);
        let err = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{flag_dir:?}: {err}");
        assert!(err.contains(want), "{flag_dir:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "one line: {err}");
        assert!(!flag_dir.join("array.sbatch").exists());
    }
    let s = dir.join(format!("q$(touch${{IFS}}{});y`id`&", canary.display()));
    ok(ridelab(
        &sweep(&["--emit-slurm", s.to_str().unwrap(), "--tasks", "2"]),
        &[],
    ));
    let bin_dir = dir.join("fakebin");
    std::fs::create_dir_all(&bin_dir).unwrap();
    let log = dir.join("sbatch.log");
    let fake = bin_dir.join("sbatch");
    std::fs::write(
        &fake,
        format!(
            "#!/bin/bash\nprintf '%s|' \"$PWD\" \"$@\" >> '{}'\necho >> '{}'\necho 42\n",
            log.display(),
            log.display()
        ),
    )
    .unwrap();
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).unwrap();
    }
    let path = format!("{}:{}", bin_dir.display(), std::env::var("PATH").unwrap());
    let run = |script: &str, env: &[(&str, String)]| {
        let mut c = Command::new("bash");
        c.arg(s.join(script))
            .current_dir(&dir)
            .env("RIDELAB", bin())
            .env("PATH", &path);
        for v in SCHEDULER_VARS {
            c.env_remove(v);
        }
        for (k, v) in env {
            c.env(k, v);
        }
        let o = c.output().unwrap();
        assert!(
            o.status.success(),
            "{script}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    };
    run("submit.sh", &[]);
    let calls = std::fs::read_to_string(&log).unwrap();
    let sd = std::fs::canonicalize(&s).unwrap();
    let lines: Vec<&str> = calls.lines().collect();
    assert_eq!(lines.len(), 2, "{calls}");
    assert!(
        lines[0].starts_with(&format!("{}|--parsable|array.sbatch|", sd.display())),
        "{calls}"
    );
    assert!(lines[1].contains("--dependency=afterok:42|"), "{calls}");
    for k in 1..=2 {
        run("array.sbatch", &[("SLURM_ARRAY_TASK_ID", k.to_string())]);
    }
    run("merge.sbatch", &[]);
    assert!(
        std::fs::read(s.join("all.csv")).unwrap() == reference(&dir),
        "the hostile directory's sweep is the sweep"
    );
    assert!(!canary.exists(), "a value ran as a command");
}

/// A part edited in place without changing its length (one digit changed) passes the byte count
/// and must fail the checksum; a manifest whose counts were edited is refused before anything
/// is sized by it; a shard index past the largest number is refused, not wrapped.
#[test]
fn same_length_edits_and_tampered_manifests_are_refused() {
    let dir = scratch_dir("cluster-tamper");
    run_shards(&dir, 2, false);
    let p2 = dir.join("part-2-of-2.csv");
    let mut bytes = std::fs::read(&p2).unwrap();
    let at = bytes.len() - 3;
    let i = (0..at).rev().find(|&i| bytes[i].is_ascii_digit()).unwrap();
    bytes[i] = if bytes[i] == b'9' { b'8' } else { bytes[i] + 1 };
    std::fs::write(&p2, &bytes).unwrap();
    let (code, err, out) = merge(&dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("part 2 of 2 (part-2-of-2.csv): damaged"),
        "{err}"
    );
    assert!(!out.exists());
    // the manifest says a trillion tasks: refused at once
    let m = dir.join("sweep.json");
    let text = std::fs::read_to_string(&m).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut edited = v.clone();
    edited["tasks"] = serde_json::json!(1_000_000_000_000u64);
    std::fs::write(&m, edited.to_string()).unwrap();
    let (code, err, _) = merge(&dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("tasks = 1000000000000"), "{err}");
    let mut edited = v.clone();
    edited["designs"] = serde_json::json!(17);
    std::fs::write(&m, edited.to_string()).unwrap();
    let (code, err, _) = merge(&dir);
    assert_eq!(code, Some(2), "{err}");
    assert!(
        err.contains("does not match the manifest's own fields"),
        "{err}"
    );
    let env_dir = dir.join("env");
    let o = ridelab(
        &sweep(&[
            "--shard-from-env",
            "--tasks",
            "2",
            "--part-of",
            env_dir.to_str().unwrap(),
        ]),
        &[("JOB_COMPLETION_INDEX", &usize::MAX.to_string())],
    );
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("too large for a shard index"), "{err}");
}
