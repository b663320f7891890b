//! `ridelab sweep` on a cluster: `--emit-slurm DIR` writes an sbatch array (one shard per task),
//! a dependent merge job and the manifest; `--part-of DIR` runs one shard into the directory
//! (`--shard-from-env` takes K from Slurm, Kubernetes Indexed Jobs, PBS or LSF; `--resume`
//! skips a shard whose part is complete); `ridelab sweep merge DIR` checks every part and
//! concatenates them. The part and manifest format lives in `ridelab::report::sweep_parts`.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;
use std::time::{Duration, Instant};

use ridelab::report::sweep_parts::{self, Manifest, PartProblem};
use ridelab::{atomic, Error, Result};

/// The cluster options of `ridelab sweep`.
#[derive(Debug, Clone, clap::Args)]
pub struct ClusterArgs {
    /// Write a Slurm job array for this sweep into DIR (array.sbatch, merge.sbatch, submit.sh,
    /// sweep.json) instead of running it.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["shard", "part_of", "out"])]
    pub emit_slurm: Option<PathBuf>,
    /// Shards (array tasks) of the split: with --emit-slurm, and with --shard-from-env where
    /// the environment does not say how many [default with --emit-slurm: 4].
    #[arg(long, value_name = "N")]
    pub tasks: Option<usize>,
    /// CPUs per array task (sbatch --cpus-per-task; the shard's threads).
    #[arg(long, value_name = "C", default_value_t = 2)]
    pub cpus_per_task: usize,
    /// Time limit per array task (sbatch --time).
    #[arg(long, value_name = "HH:MM:SS", default_value = "01:00:00")]
    pub time: String,
    /// Slurm partition (sbatch --partition; default: the cluster's).
    #[arg(long, value_name = "NAME")]
    pub partition: Option<String>,
    /// Write this shard into DIR as part-K-of-N.csv (or .jsonl) with a .done sidecar (row
    /// count, checksum), for `ridelab sweep merge DIR`.
    #[arg(long, value_name = "DIR", conflicts_with = "out")]
    pub part_of: Option<PathBuf>,
    /// Take the shard K/N from the scheduler's environment: SLURM_ARRAY_TASK_ID (1-based),
    /// JOB_COMPLETION_INDEX (Kubernetes Indexed Job, 0-based), PBS_ARRAY_INDEX or LSB_JOBINDEX
    /// (1-based), or RIDELAB_SHARD_INDEX (1-based); N from --tasks, SLURM_ARRAY_TASK_COUNT or
    /// RIDELAB_SHARD_COUNT.
    #[arg(long, conflicts_with = "shard")]
    pub shard_from_env: bool,
    /// With --part-of: skip the shard if its part is already complete and from this sweep.
    #[arg(long, requires = "part_of")]
    pub resume: bool,
    /// Format of part files when there is no --out to take it from.
    #[arg(long, value_enum, default_value = "csv")]
    pub format: PartFormat,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PartFormat {
    Csv,
    Jsonl,
}

/// `ridelab sweep merge DIR`.
#[derive(Debug, clap::Args)]
pub struct MergeArgs {
    /// The sweep directory (holds sweep.json and the part files).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// The merged file [default: DIR/all.csv or DIR/all.jsonl].
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

/// K/N from the scheduler's environment (see [`ClusterArgs::shard_from_env`]).
pub fn shard_from_env(tasks: Option<usize>) -> Result<(usize, usize)> {
    let var = |n: &str| std::env::var(n).ok().filter(|v| !v.trim().is_empty());
    let number = |name: &str, v: &str| -> Result<usize> {
        v.trim().parse().map_err(|_| Error::InvalidArgument {
            name: name.into(),
            value: v.into(),
            rule: "must be a whole number".into(),
        })
    };
    let sources: [(&str, usize); 5] = [
        ("SLURM_ARRAY_TASK_ID", 1),
        ("JOB_COMPLETION_INDEX", 0),
        ("PBS_ARRAY_INDEX", 1),
        ("LSB_JOBINDEX", 1),
        ("RIDELAB_SHARD_INDEX", 1),
    ];
    let Some((name, base, value)) = sources
        .iter()
        .find_map(|(n, base)| var(n).map(|v| (*n, *base, v)))
    else {
        return Err(Error::InvalidArgument {
            name: "--shard-from-env".into(),
            value: "(no scheduler variable set)".into(),
            rule: "needs one of SLURM_ARRAY_TASK_ID, JOB_COMPLETION_INDEX, PBS_ARRAY_INDEX, \
                   LSB_JOBINDEX, RIDELAB_SHARD_INDEX"
                .into(),
        });
    };
    // 0-based indices count from 0; the largest whole number has no successor
    let k = number(name, &value)?
        .checked_add(1 - base)
        .ok_or_else(|| Error::argument(name, &value, "is too large for a shard index"))?;
    let n = match tasks {
        Some(n) => n,
        None => match var("SLURM_ARRAY_TASK_COUNT").or_else(|| var("RIDELAB_SHARD_COUNT")) {
            Some(v) => number("SLURM_ARRAY_TASK_COUNT / RIDELAB_SHARD_COUNT", &v)?,
            None => {
                return Err(Error::InvalidArgument {
                    name: "--shard-from-env".into(),
                    value: format!("{name}={value}"),
                    rule: "the shard count is not in the environment: give --tasks N".into(),
                })
            }
        },
    };
    if k == 0 || k > n {
        return Err(Error::InvalidArgument {
            name: name.into(),
            value,
            rule: format!("gives shard {k} of {n}; needs 1 <= K <= N"),
        });
    }
    Ok((k, n))
}

/// The manifest in `dir` for this sweep split `tasks` ways: written if absent, refused if the
/// directory holds another sweep or another split.
pub fn manifest_for(dir: &Path, fresh: Manifest) -> Result<Manifest> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    match Manifest::read(dir)? {
        None => {
            fresh.write(dir)?;
            Ok(fresh)
        }
        Some(m) if m == fresh => Ok(m),
        Some(m) => Err(Error::InvalidArgument {
            name: "--part-of".into(),
            value: dir.display().to_string(),
            rule: format!(
                "holds another sweep (id {}, {} tasks, ridelab {}; this one is id {}, {} tasks): \
                 use a new directory",
                m.sweep_id, m.tasks, m.ridelab_version, fresh.sweep_id, fresh.tasks
            ),
        }),
    }
}

/// The command that runs shard `k` of the sweep in `dir` again.
pub fn rerun_command(dir: &Path, m: &Manifest, k: usize) -> String {
    let mut words = vec!["ridelab".to_string(), "sweep".into()];
    words.extend(m.args.iter().cloned());
    words.extend([
        "--format".into(),
        m.format.clone(),
        "--shard".into(),
        format!("{k}/{}", m.tasks),
        "--part-of".into(),
        dir.display().to_string(),
    ]);
    let cmd = words
        .iter()
        .map(|w| sh_quote(w))
        .collect::<Vec<_>>()
        .join(" ");
    if dir.join("array.sbatch").exists() {
        format!(
            "{cmd}  (on Slurm: sbatch --array={k} {})",
            dir.join("array.sbatch").display()
        )
    } else {
        cmd
    }
}

/// `ridelab sweep merge DIR [--out FILE]`.
pub fn merge(a: MergeArgs) -> Result<()> {
    let Some(m) = Manifest::read(&a.dir)? else {
        return Err(Error::InvalidArgument {
            name: "DIR".into(),
            value: a.dir.display().to_string(),
            rule: format!("has no {} (not a sweep directory)", sweep_parts::MANIFEST),
        });
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| a.dir.join(format!("all.{}", m.format)));
    match sweep_parts::merge(&a.dir, &m) {
        Ok(bytes) => {
            atomic::write(&out, &bytes)?;
            say!(
                "merged {} parts ({} designs, {} bytes) into {}",
                m.tasks,
                m.designs,
                bytes.len(),
                out.display()
            );
            Ok(())
        }
        Err(problems) => {
            for (k, p) in &problems {
                if *k == 0 {
                    eprintln!("ridelab: {p}");
                } else {
                    eprintln!(
                        "ridelab: part {k} of {} ({}): {p}; re-run: {}",
                        m.tasks,
                        m.part_name(*k),
                        rerun_command(&a.dir, &m, *k)
                    );
                }
            }
            Err(Error::InvalidArgument {
                name: "DIR".into(),
                value: a.dir.display().to_string(),
                rule: format!(
                    "{} problem{} with the parts of this {}-way split (listed above); nothing \
                     was written",
                    problems.len(),
                    if problems.len() == 1 { "" } else { "s" },
                    m.tasks
                ),
            })
        }
    }
}

/// With `--resume`: `Some(rows)` when shard `k`'s part is complete, so the shard is skipped.
pub fn already_done(dir: &Path, m: &Manifest, k: usize) -> Option<usize> {
    match sweep_parts::check_part(dir, m, k) {
        Ok(rows) => Some(rows),
        Err(PartProblem::Missing) => None,
        Err(p) => {
            eprintln!("ridelab: part {k} of {}: {p}; running it again", m.tasks);
            None
        }
    }
}

/// Writes the Slurm array, the merge job, the submit script and the manifest into `dir`.
pub fn emit_slurm(dir: &Path, m: &Manifest, a: &ClusterArgs) -> Result<()> {
    if !valid_time(&a.time) {
        return Err(Error::InvalidArgument {
            name: "--time".into(),
            value: a.time.clone(),
            rule: "must be HH:MM:SS (or D-HH:MM:SS)".into(),
        });
    }
    if a.cpus_per_task == 0 {
        return Err(Error::InvalidArgument {
            name: "--cpus-per-task".into(),
            value: "0".into(),
            rule: "must be at least 1".into(),
        });
    }
    if let Some(p) = &a.partition {
        // a partition name (or a comma-separated list) goes raw into an #SBATCH line
        if p.is_empty()
            || !p
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || "_-.,".contains(c))
        {
            return Err(Error::argument(
                "--partition",
                format!("{p:?}"),
                "must be a Slurm partition name (letters, digits, '_', '-', '.'; several separated by ',')",
            ));
        }
    }
    // checked before anything is written, and again once symlinks are resolved
    slurm_safe_dir(&std::path::absolute(dir).map_err(|e| Error::io(dir, e))?)?;
    let m = manifest_for(dir, m.clone()).map_err(|e| match e {
        Error::InvalidArgument { value, rule, .. } => Error::InvalidArgument {
            name: "--emit-slurm".into(),
            value,
            rule,
        },
        other => other,
    })?;
    let dir_abs = std::fs::canonicalize(dir).map_err(|e| Error::io(dir, e))?;
    slurm_safe_dir(&dir_abs)?;
    let exe = std::env::current_exe()
        .map_err(|e| Error::io("<ridelab executable>", e))?
        .display()
        .to_string();
    let exe = sh_quote(&exe);
    let d = dir_abs.display().to_string();
    let logs = dir_abs.join("logs");
    std::fs::create_dir_all(&logs).map_err(|e| Error::io(&logs, e))?;
    let partition = a
        .partition
        .as_ref()
        .map(|p| format!("#SBATCH --partition={p}\n"))
        .unwrap_or_default();
    let args: Vec<String> = m.args.iter().map(|w| sh_quote(w)).collect();
    let version = &m.ridelab_version;
    let array = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=ridelab-sweep\n\
         #SBATCH --array=1-{n}\n\
         #SBATCH --cpus-per-task={c}\n\
         #SBATCH --time={t}\n\
         #SBATCH --output={d}/logs/part-%a-of-{n}.log\n\
         {partition}\
         # Written by ridelab {version} (sweep --emit-slurm): shard K of {n} of sweep {id},\n\
         # whose exact arguments are in sweep.json. Re-submitting runs only the shards whose\n\
         # parts are missing or damaged (--resume); `ridelab sweep merge` checks and joins them.\n\
         set -euo pipefail\n\
         RIDELAB=\"${{RIDELAB:-}}\"\n\
         [ -n \"$RIDELAB\" ] || RIDELAB={exe}\n\
         export RAYON_NUM_THREADS=\"${{SLURM_CPUS_PER_TASK:-{c}}}\"\n\
         exec \"$RIDELAB\" sweep {args} --format {fmt} --tasks {n} --shard-from-env --part-of {dq} --resume\n",
        n = m.tasks,
        c = a.cpus_per_task,
        t = a.time,
        id = m.sweep_id,
        exe = exe,
        args = args.join(" "),
        fmt = m.format,
        dq = sh_quote(&d),
    );
    let merge = format!(
        "#!/bin/bash\n\
         #SBATCH --job-name=ridelab-merge\n\
         #SBATCH --cpus-per-task=1\n\
         #SBATCH --time=00:30:00\n\
         #SBATCH --output={d}/logs/merge.log\n\
         {partition}\
         # Written by ridelab {version}: checks every part of sweep {id} and joins them.\n\
         set -euo pipefail\n\
         RIDELAB=\"${{RIDELAB:-}}\"\n\
         [ -n \"$RIDELAB\" ] || RIDELAB={exe}\n\
         exec \"$RIDELAB\" sweep merge {dq} --out {out}\n",
        id = m.sweep_id,
        dq = sh_quote(&d),
        out = sh_quote(&format!("{d}/all.{}", m.format)),
    );
    let submit = format!(
        "#!/bin/bash\n\
         # Submits the array and a merge job that runs when every task succeeded. Arguments go\n\
         # to the array's sbatch, e.g. `--array=3` to run one shard again. Run it again after\n\
         # failures: finished shards are skipped.\n\
         set -euo pipefail\n\
         cd {dq}\n\
         array=$(sbatch --parsable \"$@\" array.sbatch)\n\
         array=${{array%%;*}}\n\
         merge=$(sbatch --parsable --dependency=afterok:$array --kill-on-invalid-dep=yes merge.sbatch)\n\
         echo \"submitted array job $array ({n} shards) and merge job ${{merge%%;*}}\"\n",
        dq = sh_quote(&d),
        n = m.tasks,
    );
    let readme = format!(
        "Sweep {id} ({designs} designs in {n} shards), ridelab {version}. Submit with ./submit.sh; \
         after failures run ./submit.sh again (finished shards are skipped); the merged result is \
         all.{fmt} (or run: ridelab sweep merge {d}).\n",
        id = m.sweep_id,
        designs = m.designs,
        n = m.tasks,
        fmt = m.format,
    );
    let files: Vec<(PathBuf, String)> = vec![
        (dir_abs.join("array.sbatch"), array),
        (dir_abs.join("merge.sbatch"), merge),
        (dir_abs.join("submit.sh"), submit),
        (dir_abs.join("README.txt"), readme),
    ];
    let staged: Vec<(&Path, &[u8])> = files
        .iter()
        .map(|(p, t)| (p.as_path(), t.as_bytes()))
        .collect();
    atomic::write_all(&staged)?;
    #[cfg(unix)]
    for (p, _) in &files {
        use std::os::unix::fs::PermissionsExt;
        if p.extension().is_some_and(|e| e == "sh" || e == "sbatch") {
            let _ = std::fs::set_permissions(p, std::fs::Permissions::from_mode(0o755));
        }
    }
    say!(
        "wrote {d}/array.sbatch ({} shards of {} designs), merge.sbatch, submit.sh, sweep.json",
        m.tasks,
        m.designs
    );
    say!("submit with: {d}/submit.sh");
    Ok(())
}

/// Refuses a directory that an `#SBATCH --output=DIR/...` line cannot carry.
fn slurm_safe_dir(dir: &Path) -> Result<()> {
    if let Some(c) = dir
        .to_string_lossy()
        .chars()
        .find(|c| c.is_whitespace() || c.is_control() || "%\"'\\".contains(*c))
    {
        // `#SBATCH --output=DIR/...` is read by sbatch, not by a shell: it cannot quote, '%'
        // starts a file-name pattern and a line break would end the directive.
        return Err(Error::argument(
            "--emit-slurm",
            format!("{:?}", dir.display().to_string()),
            format!(
                "holds {c:?}, which an #SBATCH --output line cannot carry; choose a directory whose absolute path has no whitespace, control characters, quotes, '%' or '\\'"
            ),
        ));
    }
    Ok(())
}

fn valid_time(t: &str) -> bool {
    let hms = t.rsplit_once('-').map_or(t, |(days, rest)| {
        if days.chars().all(|c| c.is_ascii_digit()) && !days.is_empty() {
            rest
        } else {
            "x"
        }
    });
    let parts: Vec<&str> = hms.split(':').collect();
    parts.len() == 3
        && parts
            .iter()
            .all(|p| (1..=2).contains(&p.len()) && p.chars().all(|c| c.is_ascii_digit()))
}

/// A word for `sh`: bare when it is plainly safe, else single-quoted.
pub fn sh_quote(word: &str) -> String {
    let safe = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=:,+@%".contains(c));
    if safe {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

/// Progress for a scheduler's log (stderr that is not a terminal): a line every few seconds
/// with the designs done, the rate and the time left.
pub struct LogProgress {
    label: String,
    total: usize,
    done: AtomicUsize,
    started: Instant,
    last: Mutex<Instant>,
    every: Duration,
}

impl LogProgress {
    pub fn new(label: String, total: usize) -> LogProgress {
        let every = std::env::var("RIDELAB_PROGRESS_INTERVAL_S")
            .ok()
            .and_then(|v| v.parse::<f64>().ok())
            .filter(|v| v.is_finite() && *v >= 0.0)
            .unwrap_or(5.0);
        let now = Instant::now();
        LogProgress {
            label,
            total,
            done: AtomicUsize::new(0),
            started: now,
            last: Mutex::new(now),
            every: Duration::from_secs_f64(every),
        }
    }

    pub fn inc(&self) {
        let done = self.done.fetch_add(1, Ordering::Relaxed) + 1;
        let finished = done >= self.total;
        // the last design always reports (waiting for the lock); others skip if it is busy
        let mut last = match (finished, self.last.try_lock()) {
            (_, Ok(l)) => l,
            (true, Err(_)) => match self.last.lock() {
                Ok(l) => l,
                Err(_) => return,
            },
            (false, Err(_)) => return,
        };
        if last.elapsed() < self.every && !finished {
            return;
        }
        *last = Instant::now();
        let secs = self.started.elapsed().as_secs_f64().max(1e-9);
        let rate = done as f64 / secs;
        let eta = (self.total - done.min(self.total)) as f64 / rate.max(1e-9);
        eprintln!(
            "{}: {done}/{} designs, {rate:.0} designs/s, eta {eta:.0} s",
            self.label, self.total
        );
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_quoted_for_sh() {
        assert_eq!(sh_quote("half_car.front.k=1:2:3"), "half_car.front.k=1:2:3");
        assert_eq!(sh_quote("a b"), "'a b'");
        assert_eq!(sh_quote("it's"), "'it'\\''s'");
        assert_eq!(sh_quote(""), "''");
    }

    #[test]
    fn slurm_times() {
        for t in ["01:00:00", "1-02:00:00", "0:5:0"] {
            assert!(valid_time(t), "{t}");
        }
        for t in ["1h", "01:00", "-01:00:00", "01:00:000"] {
            assert!(!valid_time(t), "{t}");
        }
    }
}
