//! Atomic file writes: write a temporary file beside the target, then rename it into place, so
//! an interrupted run never leaves a half-written output.

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// Writes `contents` to `path` atomically (temporary file in the same directory, then rename).
///
/// Rename-over is right for regular files only. A device or a FIFO (`--out /dev/null`, a
/// named pipe) is written directly, and its write errors reported (`/dev/full`); a symlink is
/// resolved and its target replaced atomically in the target's own directory, so the link
/// stays a link.
pub fn write(path: &Path, contents: &[u8]) -> Result<()> {
    if let Ok(meta) = std::fs::metadata(path) {
        if !meta.is_file() && !meta.is_dir() {
            let result = std::fs::OpenOptions::new()
                .write(true)
                .open(path)
                .and_then(|mut f| f.write_all(contents).and_then(|()| f.flush()));
            return result.map_err(|e| Error::io(path, e));
        }
    }
    let resolved;
    let path = match std::fs::symlink_metadata(path) {
        Ok(m) if m.file_type().is_symlink() => {
            resolved = std::fs::canonicalize(path).map_err(|e| Error::io(path, e))?;
            resolved.as_path()
        }
        _ => path,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let name = path
        .file_name()
        .ok_or_else(|| Error::argument("path", path.display(), "must name a file"))?
        .to_string_lossy();
    let tmp = dir.join(format!(".{name}.tmp-{}", std::process::id()));
    let result = (|| -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(Error::io(path, e));
    }
    Ok(())
}

/// The file that marks a directory as written by `ridelab report`, listing what it wrote.
pub const REPORT_MARKER: &str = ".ridelab-report";

/// Writes a set of files as one directory, replacing an earlier run's directory as a whole:
/// everything goes into a temporary sibling first, then two renames swap it in, so an
/// interrupted run leaves the previous report intact. A directory that ridelab did not write
/// (no [`REPORT_MARKER`], not empty) is refused unless `force`, in which case the files are
/// written into it one by one (each atomically) and nothing is deleted. Files that someone
/// else put into a report directory are carried over, never deleted.
pub fn write_report_dir(dir: &Path, files: &[(String, Vec<u8>)], force: bool) -> Result<()> {
    for (name, _) in files {
        if name.is_empty() || name.contains(['/', '\\']) || name.starts_with('.') {
            return Err(Error::Numerical(format!(
                "report file name '{name}' is not a plain file name"
            )));
        }
    }
    let name = dir
        .file_name()
        .ok_or_else(|| Error::argument("--out", dir.display(), "must name a directory"))?
        .to_string_lossy()
        .into_owned();
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => Path::new(".").to_path_buf(),
    };
    if dir.exists() && !dir.is_dir() {
        return Err(Error::argument(
            "--out",
            dir.display(),
            "is a file; a report needs a directory",
        ));
    }
    std::fs::create_dir_all(&parent).map_err(|e| Error::io(&parent, e))?;
    recover_interrupted(&parent, &name, dir)?;
    let io = |p: &Path| {
        let p = p.to_path_buf();
        move |e| Error::io(p, e)
    };
    let previous: Option<Vec<String>> = if dir.exists() {
        match std::fs::read_to_string(dir.join(REPORT_MARKER)) {
            Ok(text) => Some(marker_files(&text)),
            Err(_) if std::fs::read_dir(dir).map_err(io(dir))?.next().is_none() => Some(Vec::new()),
            Err(_) if force => None,
            Err(_) => {
                return Err(Error::argument(
                    "--out",
                    dir.display(),
                    "exists and was not written by ridelab report (no .ridelab-report in it): choose another directory, \
                     or pass --force to write the report files into it (nothing is deleted)",
                ))
            }
        }
    } else {
        Some(Vec::new())
    };
    let marker = marker_text(files);
    let Some(previous) = previous else {
        // --force into a foreign directory: file by file, delete nothing
        for (n, bytes) in files {
            write(&dir.join(n), bytes)?;
        }
        return write(&dir.join(REPORT_MARKER), marker.as_bytes());
    };
    let pid = std::process::id();
    let tmp = parent.join(format!(".{name}.tmp-{pid}"));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).map_err(io(&tmp))?;
    let delay = std::env::var("RIDELAB_TEST_WRITE_DELAY_MS")
        .ok()
        .and_then(|v| v.parse::<u64>().ok());
    let filled = (|| -> Result<()> {
        for (n, bytes) in files {
            std::fs::write(tmp.join(n), bytes).map_err(io(&tmp.join(n)))?;
            if let Some(ms) = delay {
                std::thread::sleep(std::time::Duration::from_millis(ms)); // test hook: widen the window
            }
        }
        std::fs::write(tmp.join(REPORT_MARKER), &marker).map_err(io(&tmp))
    })();
    if let Err(e) = filled {
        // a full disk must not stay full of our half-written report
        let _ = std::fs::remove_dir_all(&tmp);
        return Err(e);
    }
    if !dir.exists() {
        return std::fs::rename(&tmp, dir).map_err(io(dir));
    }
    let old = parent.join(format!(".{name}.old-{pid}"));
    std::fs::rename(dir, &old).map_err(io(dir))?;
    std::fs::rename(&tmp, dir).map_err(io(dir))?;
    // carry over what someone else put there; remove only what the earlier run wrote
    for entry in std::fs::read_dir(&old).map_err(io(&old))? {
        let entry = entry.map_err(io(&old))?;
        let n = entry.file_name().to_string_lossy().into_owned();
        if n == REPORT_MARKER || previous.contains(&n) {
            let _ = std::fs::remove_file(entry.path());
        } else if !dir.join(&n).exists() {
            std::fs::rename(entry.path(), dir.join(&n)).map_err(io(&entry.path()))?;
        }
    }
    let _ = std::fs::remove_dir(&old); // stays only if a foreign file clashed with a new one
    Ok(())
}

fn marker_text(files: &[(String, Vec<u8>)]) -> String {
    let names: Vec<&str> = files.iter().map(|(n, _)| n.as_str()).collect();
    serde_json::json!({"written_by": "ridelab report", "files": names}).to_string() + "\n"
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

/// Undoes what an interrupted run left behind: a `.NAME.old-PID` whose swap did not finish is
/// moved back, and `.NAME.tmp-PID` directories of dead runs are removed (they hold only files
/// ridelab wrote).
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
        let alive = pid
            .is_some_and(|p| p == std::process::id() || Path::new(&format!("/proc/{p}")).exists());
        if alive {
            continue;
        }
        match kind {
            "old" if !dir.exists() => {
                std::fs::rename(entry.path(), dir).map_err(|e| Error::io(dir, e))?
            }
            "tmp" => {
                let _ = std::fs::remove_dir_all(entry.path());
            }
            _ => {}
        }
    }
    Ok(())
}
