//! Atomic file writes: write a temporary file beside the target, then rename it into place, so
//! an interrupted run never leaves a half-written output.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::{Error, Result};

/// Writes `contents` to `path` atomically (temporary file in the same directory, then rename).
///
/// Rename-over is right for regular files only. A device or a FIFO (`--out /dev/null`, a
/// named pipe) is written directly, and its write errors reported (`/dev/full`); a symlink is
/// resolved and its target replaced atomically in the target's own directory, so the link
/// stays a link.
pub fn write(path: &Path, contents: &[u8]) -> Result<()> {
    let mut file = StreamFile::create(path)?;
    file.write_all(contents).map_err(|e| Error::io(path, e))?;
    file.commit()
}

/// Writes several files as one output: every file is written to its temporary first, and only
/// when all succeeded are they renamed into place, so a run that fails (a bad path, a full
/// disk) leaves none of them new.
pub fn write_all(files: &[(&Path, &[u8])]) -> Result<()> {
    let mut staged = Vec::with_capacity(files.len());
    for (path, contents) in files {
        let mut file = StreamFile::create(path)?;
        file.write_all(contents).map_err(|e| Error::io(*path, e))?;
        file.flush_to_disk()?;
        staged.push(file);
    }
    staged.into_iter().try_for_each(StreamFile::commit)
}

/// An output file written as it is computed: bytes go to a temporary file beside the target
/// (straight to a device or FIFO), and [`StreamFile::commit`] renames it into place. Dropped
/// without a commit (an error on the way), the temporary file is removed: a failed run leaves
/// the earlier file as it was and no partial one.
pub struct StreamFile {
    out: std::io::BufWriter<std::fs::File>,
    /// `(temporary, target)` for a regular file; `None` for a device or FIFO.
    rename: Option<(PathBuf, PathBuf)>,
    shown: PathBuf,
}

impl StreamFile {
    /// Starts writing `path` (through a temporary file beside it for a regular file; a device
    /// or pipe is written in place).
    pub fn create(path: &Path) -> Result<StreamFile> {
        let shown = path.to_path_buf();
        if path.as_os_str().to_string_lossy().ends_with('/') {
            return Err(Error::argument(
                "output file",
                path.display(),
                "ends with '/': name a file",
            ));
        }
        if let Ok(meta) = std::fs::metadata(path) {
            if meta.is_dir() {
                return Err(Error::argument(
                    "output file",
                    path.display(),
                    "is a directory; name a file",
                ));
            }
            if !meta.is_file() {
                let f = std::fs::OpenOptions::new()
                    .write(true)
                    .open(path)
                    .map_err(|e| Error::io(path, e))?;
                return Ok(StreamFile {
                    out: std::io::BufWriter::with_capacity(1 << 16, f),
                    rename: None,
                    shown,
                });
            }
        }
        let target = match std::fs::symlink_metadata(path) {
            Ok(m) if m.file_type().is_symlink() => {
                std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?
            }
            _ => path.to_path_buf(),
        };
        let name = target
            .file_name()
            .ok_or_else(|| Error::argument("output file", path.display(), "must name a file"))?
            .to_string_lossy()
            .into_owned();
        let dir = match target.parent() {
            Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
            _ => PathBuf::from("."),
        };
        if !dir.is_dir() {
            let why = if dir.exists() {
                "is not a directory"
            } else {
                "does not exist"
            };
            return Err(Error::argument(
                "output file",
                path.display(),
                format!("its directory {} {why}", dir.display()),
            ));
        }
        let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
        let f = std::fs::File::create(&tmp).map_err(|e| Error::io(&target, e))?;
        unfinished::add(&tmp);
        Ok(StreamFile {
            out: std::io::BufWriter::with_capacity(1 << 16, f),
            rename: Some((tmp, target)),
            shown,
        })
    }

    /// Flushes and syncs the temporary file (a full disk shows here, before any rename).
    fn flush_to_disk(&mut self) -> Result<()> {
        self.out.flush().map_err(|e| Error::io(&self.shown, e))?;
        if self.rename.is_some() {
            self.out
                .get_ref()
                .sync_all()
                .map_err(|e| Error::io(&self.shown, e))?;
        }
        Ok(())
    }

    /// Puts the file in place (renames the temporary over the target).
    pub fn commit(mut self) -> Result<()> {
        self.flush_to_disk()?;
        if let Some((tmp, target)) = self.rename.take() {
            let renamed = std::fs::rename(&tmp, &target);
            unfinished::remove(&tmp);
            renamed.map_err(|e| {
                let _ = std::fs::remove_file(&tmp);
                Error::io(&target, e)
            })?;
        }
        Ok(())
    }
}

/// The temporary files of the [`StreamFile`]s not yet committed or dropped, kept so that a run
/// ending where no destructor runs (the allocator refused memory) can still remove them.
mod unfinished {
    use std::path::Path;

    #[cfg(unix)]
    static OPEN: std::sync::Mutex<Vec<std::ffi::CString>> = std::sync::Mutex::new(Vec::new());

    #[cfg(unix)]
    fn c_path(p: &Path) -> Option<std::ffi::CString> {
        use std::os::unix::ffi::OsStrExt;
        std::ffi::CString::new(p.as_os_str().as_bytes()).ok()
    }

    pub(super) fn add(_tmp: &Path) {
        #[cfg(unix)]
        if let (Some(c), Ok(mut open)) = (c_path(_tmp), OPEN.lock()) {
            open.push(c);
        }
    }

    pub(super) fn remove(_tmp: &Path) {
        #[cfg(unix)]
        if let (Some(c), Ok(mut open)) = (c_path(_tmp), OPEN.lock()) {
            open.retain(|o| *o != c);
        }
    }

    /// See [`super::remove_unfinished`].
    pub(super) fn remove_all() {
        #[cfg(target_os = "linux")]
        if let Ok(open) = OPEN.try_lock() {
            for c in open.iter() {
                // SAFETY: a NUL-terminated path; unlink allocates nothing
                unsafe { libc::unlink(c.as_ptr()) };
            }
        }
    }
}

/// Removes the temporary file of every output still being written, without allocating: the
/// last act of a process that cannot go on (its allocator refused memory). A no-op while
/// another thread is registering a file, and outside Linux.
pub fn remove_unfinished() {
    unfinished::remove_all();
}

impl Write for StreamFile {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        self.out.write(buf)
    }

    fn write_all(&mut self, buf: &[u8]) -> std::io::Result<()> {
        self.out.write_all(buf)
    }

    fn flush(&mut self) -> std::io::Result<()> {
        self.out.flush()
    }
}

impl Drop for StreamFile {
    fn drop(&mut self) {
        if let Some((tmp, _)) = &self.rename {
            let _ = std::fs::remove_file(tmp);
            unfinished::remove(tmp);
        }
    }
}

/// The file that marks a directory as written by `ridelab report`, listing what it wrote.
pub const REPORT_MARKER: &str = ".ridelab-report";

/// The pid of the run that swapped a report directory in, present only until that run has
/// finished carrying the user's files over: how the next run tells an interrupted swap's
/// leftover (the previous report) from a half-written new one. A finished report has none.
pub const RUN_MARKER: &str = ".ridelab-run";

/// Writes a set of files as one directory, replacing an earlier run's directory as a whole:
/// everything goes into a temporary sibling first, then one atomic exchange
/// (`renameat2(RENAME_EXCHANGE)` on Linux) swaps it in, so at every instant the directory holds
/// either the previous report or the new one. Where the exchange is not available (other
/// systems, some file systems) two renames do it, and for the moment between them the
/// directory is absent; the next run puts the previous one back if a crash fell there.
///
/// A directory that ridelab did not write (no [`REPORT_MARKER`], not empty) is refused unless
/// `force`, in which case the files are written into it one by one (each atomically) and
/// nothing is deleted. `of` names what the report is of (a model's name); the marker records
/// it, and a report of something else is not replaced unless `force`. Files that someone else put into a report directory are carried over,
/// never deleted — also when a run is killed half way (the next run finishes the carry-over).
/// Concurrent runs into the same parent directory take turns (an exclusive lock on the parent,
/// released when a run ends or dies): the last one wins and nothing is lost.
pub fn write_report_dir(
    dir: &Path,
    files: &[(String, Vec<u8>)],
    of: &str,
    force: bool,
) -> Result<()> {
    for (name, _) in files {
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
            return Err(Error::Numerical(format!(
                "report file name '{name}' is not a plain file name"
            )));
        }
    }
    let name = dir
        .file_name()
        .ok_or_else(|| Error::argument("`out`", dir.display(), "must name a directory"))?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(Error::argument(
            "`out`",
            dir.display(),
            "is a file; a report needs a directory",
        ));
    }
    std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
    let _turn = lock_dir(&parent);
    recover_interrupted(&parent, &name, dir)?;
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e| Error::io(p, e)
    };
    let previous = previous_report(dir, of, force)?;
    let marker = marker_text(files, of);
    if previous.is_none() {
        // --force into a foreign directory: file by file, delete nothing
        for (n, bytes) in files {
            write(&dir.join(n), bytes)?;
        }
        return write(&dir.join(REPORT_MARKER), marker.as_bytes());
    }
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).map_err(io(&tmp))?;
    let delay = crate::settings::get().test_write_delay_ms;
    let pause = || {
        if let Some(ms) = delay {
            std::thread::sleep(std::time::Duration::from_millis(ms)); // test hook: widen the window
        }
    };
    let filled = (|| -> Result<()> {
        for (n, bytes) in files {
            std::fs::write(tmp.join(n), bytes).map_err(io(&tmp.join(n)))?;
            pause();
        }
        std::fs::write(tmp.join(REPORT_MARKER), &marker).map_err(io(&tmp))?;
        std::fs::write(tmp.join(RUN_MARKER), pid.to_string()).map_err(io(&tmp))
    })();
    if let Err(e) = filled {
        // a full disk must not stay full of our half-written report
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    let finish = || {
        let _ = std::fs::remove_file(dir.join(RUN_MARKER));
        Ok(())
    };
    if !dir.exists() {
        std::fs::rename(&tmp, dir).map_err(io(dir))?;
        return finish();
    }
    // test hook: the two-rename swap of systems without an exchange
    let may_exchange = !crate::settings::get().test_no_exchange;
    if may_exchange && exchange(&tmp, dir).map_err(io(dir))? {
        // `tmp` now holds the previous report (the run marker names this pid, which is how an
        // interrupted run's leftover is told apart from a half-written new one)
        pause();
        carry_over(&tmp, dir)?;
        return finish();
    }
    let old = parent.join(format!(".{name}.old-{pid}"));
    std::fs::rename(dir, &old).map_err(io(dir))?;
    pause();
    std::fs::rename(&tmp, dir).map_err(io(dir))?;
    pause();
    carry_over(&old, dir)?;
    finish()
}

/// Refuses, before any work, a report directory that [`write_report_dir`] would refuse: one
/// ridelab did not write, or that holds the report of something other than `of` (without
/// `force`). Nothing is written.
pub fn check_report_dir(dir: &Path, of: &str, force: bool) -> Result<()> {
    if dir.exists() && !dir.is_dir() {
        return Err(Error::argument(
            "`out`",
            dir.display(),
            "is a file; a report needs a directory",
        ));
    }
    previous_report(dir, of, force).map(|_| ())
}

/// The files of the report now in `dir` (`Some(vec![])` when there is none), `None` for a
/// foreign directory written into under `force`; the refusals of [`write_report_dir`].
fn previous_report(dir: &Path, of: &str, force: bool) -> Result<Option<Vec<String>>> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e| Error::io(p, e)
    };
    Ok(if dir.exists() {
        match std::fs::read_to_string(dir.join(REPORT_MARKER)) {
            Ok(text) => match marker_of(&text) {
                Some(other) if other != of && !force => {
                    return Err(Error::argument(
                        "`out`",
                        dir.display(),
                        format!(
                            "holds the report of {other:?}, and this run's is of {of:?}: choose another directory, \
                             or pass `force` to replace that report"
                        ),
                    ))
                }
                _ => Some(marker_files(&text)),
            },
            Err(_) if std::fs::read_dir(dir).map_err(io(dir))?.next().is_none() => Some(Vec::new()),
            Err(_) if force => None,
            Err(_) => {
                return Err(Error::argument(
                    "`out`",
                    dir.display(),
                    "exists and was not written by ridelab report (no .ridelab-report in it): choose another directory, \
                     or pass `force` to write the report files into it (nothing is deleted)",
                ))
            }
        }
    } else {
        Some(Vec::new())
    })
}

/// Swaps two directories atomically; `Ok(false)` where the system cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use std::os::unix::ffi::OsStrExt;
    let c =
        |p: &Path| std::ffi::CString::new(p.as_os_str().as_bytes()).map_err(std::io::Error::other);
    let (ca, cb) = (c(a)?, c(b)?);
    // SAFETY: two valid NUL-terminated paths, relative to the working directory.
    let r = unsafe {
        libc::renameat2(
            libc::AT_FDCWD,
            ca.as_ptr(),
            libc::AT_FDCWD,
            cb.as_ptr(),
            libc::RENAME_EXCHANGE,
        )
    };
    if r == 0 {
        return Ok(true);
    }
    let e = std::io::Error::last_os_error();
    match e.raw_os_error() {
        Some(libc::EINVAL) | Some(libc::ENOSYS) | Some(libc::EOPNOTSUPP) => Ok(false),
        _ => Err(e),
    }
}

#[cfg(not(target_os = "linux"))]
fn exchange(_: &Path, _: &Path) -> std::io::Result<bool> {
    Ok(false)
}

/// An exclusive lock on `dir`, held until dropped (the process ending releases it too); `None`
/// where directories cannot be locked, and runs then do not take turns.
fn lock_dir(dir: &Path) -> Option<std::fs::File> {
    let f = std::fs::File::open(dir).ok()?;
    f.lock().ok()?;
    Some(f)
}

/// Moves what someone else put into the previous report `old` over to the new one `dir`,
/// removes what the previous run wrote, and then `old` itself (it stays only if a foreign
/// file clashed with a new one of the same name).
fn carry_over(old: &Path, dir: &Path) -> Result<()> {
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e| Error::io(p, e)
    };
    let previous = std::fs::read_to_string(old.join(REPORT_MARKER))
        .map(|t| marker_files(&t))
        .unwrap_or_default();
    for entry in std::fs::read_dir(old).map_err(io(old))? {
        let entry = entry.map_err(io(old))?;
        let n = entry.file_name().to_string_lossy().into_owned();
        if n == REPORT_MARKER || n == RUN_MARKER || previous.contains(&n) {
            let _ = std::fs::remove_file(entry.path());
        } else if !dir.join(&n).exists() {
            std::fs::rename(entry.path(), dir.join(&n)).map_err(io(&entry.path()))?;
        }
    }
    let _ = std::fs::remove_dir(old);
    Ok(())
}

fn marker_text(files: &[(String, Vec<u8>)], of: &str) -> String {
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    serde_json::json!({"written_by": "ridelab report", "of": of, "files": names}).to_string() + "\n"
}

/// What a marker's report is of (`None` for markers written before it was recorded).
fn marker_of(text: &str) -> Option<String> {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()?
        .get("of")?
        .as_str()
        .map(String::from)
}

fn marker_files(text: &str) -> Vec<String> {
    serde_json::from_str::<serde_json::Value>(text)
        .ok()
        .and_then(|v| v.get("files").and_then(|f| f.as_array()).cloned())
        .map(|a| {
            a.iter()
                .filter_map(|x| x.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

fn marker_pid(dir: &Path) -> Option<u64> {
    std::fs::read_to_string(dir.join(RUN_MARKER))
        .ok()?
        .trim()
        .parse()
        .ok()
}

/// Finishes what an interrupted run left behind (called under the parent's lock, so no other
/// run is writing): `.NAME.old-PID` is the previous report — put back if the swap did not
/// finish, else its foreign files are carried over; `.NAME.tmp-PID` is either a half-written
/// report (removed) or, when the directory's run marker names that PID, the previous report
/// after the exchange (its foreign files are carried over).
fn recover_interrupted(parent: &Path, name: &str, dir: &Path) -> Result<()> {
    let Ok(entries) = std::fs::read_dir(parent) else {
        return Ok(());
    };
    for entry in entries.flatten() {
        let n = entry.file_name().to_string_lossy().into_owned();
        let Some(rest) = n.strip_prefix(&format!(".{name}.")) else {
            continue;
        };
        let (kind, pid) = match rest.split_once('-') {
            Some((k, p)) => (k, p.parse::<u32>().ok()),
            None => continue,
        };
        // where directories cannot be locked, another live run may own it
        let alive = pid
            .is_some_and(|p| p != std::process::id() && Path::new(&format!("/proc/{p}")).exists());
        if alive {
            continue;
        }
        match kind {
            "old" if !dir.exists() => {
                std::fs::rename(entry.path(), dir).map_err(|e| Error::io(dir, e))?
            }
            "old" => carry_over(&entry.path(), dir)?,
            "tmp" if pid.is_some() && marker_pid(dir) == pid.map(u64::from) => {
                carry_over(&entry.path(), dir)?;
                let _ = std::fs::remove_file(dir.join(RUN_MARKER));
            }
            "tmp" => {
                let _ = std::fs::remove_dir_all(entry.path());
            }
            _ => {}
        }
    }
    Ok(())
}
