//! Reading a model from something that is not a regular file (a FIFO, `/dev/stdin`, a device):
//! bounded in size, like every read, and in time, so a FIFO that no one writes to or a pipe
//! that never closes is refused instead of hanging. Regular files are read in `model::file`.

use std::path::Path;
use std::time::{Duration, Instant};

use crate::error::{Error, Result};

fn timeout() -> Duration {
    Duration::from_secs_f64(crate::settings::get().read_timeout_s)
}

/// At most `limit` bytes of `path`, refused if it has not ended within
/// [`crate::settings::Settings::read_timeout_s`].
#[cfg(target_os = "linux")]
pub fn read_stream(path: &Path, limit: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    use std::os::fd::AsRawFd;
    use std::os::unix::fs::OpenOptionsExt;
    // O_NONBLOCK: opening a FIFO for reading would otherwise wait for a writer, unbounded
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .custom_flags(libc::O_NONBLOCK)
        .open(path)
        .map_err(|e| Error::io(path, e))?;
    let deadline = Instant::now() + timeout();
    let mut bytes = Vec::new();
    let mut buf = [0u8; 1 << 16];
    loop {
        let left = deadline.saturating_duration_since(Instant::now());
        let mut pfd = libc::pollfd {
            fd: file.as_raw_fd(),
            events: libc::POLLIN,
            revents: 0,
        };
        let ms = left.as_millis().min(i32::MAX as u128) as i32;
        // SAFETY: one valid pollfd for an fd this function owns.
        let ready = unsafe { libc::poll(&mut pfd, 1, ms) };
        if ready < 0 {
            let e = std::io::Error::last_os_error();
            if e.kind() == std::io::ErrorKind::Interrupted {
                continue;
            }
            return Err(Error::io(path, e));
        }
        if ready == 0 {
            return Err(Error::Parse {
                file: path.display().to_string(),
                message: format!(
                    "no complete model file within {:.0} s ({} bytes read): a FIFO or pipe \
                     that nothing writes to, or that is never closed",
                    timeout().as_secs_f64(),
                    bytes.len()
                ),
            });
        }
        let want = (limit - bytes.len() as u64).min(buf.len() as u64) as usize;
        match file.read(&mut buf[..want]) {
            Ok(0) => return Ok(bytes),
            Ok(n) => {
                bytes.extend_from_slice(&buf[..n]);
                if bytes.len() as u64 >= limit {
                    return Ok(bytes);
                }
            }
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => {}
            Err(e) if e.kind() == std::io::ErrorKind::Interrupted => {}
            Err(e) => return Err(Error::io(path, e)),
        }
    }
}

/// Elsewhere: bounded in size (a FIFO with no writer still waits for one).
#[cfg(not(target_os = "linux"))]
pub fn read_stream(path: &Path, limit: u64) -> Result<Vec<u8>> {
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .map_err(|e| Error::io(path, e))?
        .take(limit)
        .read_to_end(&mut bytes)
        .map_err(|e| Error::io(path, e))?;
    Ok(bytes)
}
