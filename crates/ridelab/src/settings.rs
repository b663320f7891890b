//! What the library is told about its process and never reads for itself: the `ridelab`
//! binary reads its environment (`RIDELAB_MEMORY_LIMIT_MB`, ...) once at start and sets these
//! with [`set`]; a program embedding the library sets what it wants and otherwise gets the
//! defaults, whatever its environment holds. The sizes themselves are checked in `budget`.

use std::sync::RwLock;

/// Process-wide settings; [`Settings::DEFAULT`] until [`set`] is called.
#[derive(Debug, Clone, PartialEq)]
pub struct Settings {
    /// An explicit memory budget for the whole run, bytes: it lowers the limit read off the
    /// machine (see [`crate::budget::memory_limit_bytes`]) or, where nothing can be read, sets it.
    pub memory_limit_bytes: Option<f64>,
    /// How long a model file that is a stream (a FIFO, a pipe) may take to arrive, s.
    pub read_timeout_s: f64,
    /// Test instrumentation: the sweep shard whose part is left without its sidecar (the
    /// process aborts between the two, as a preempted task would).
    #[doc(hidden)]
    pub test_kill_after_part: Option<usize>,
    /// Test instrumentation: a pause between the files of a report directory, ms.
    #[doc(hidden)]
    pub test_write_delay_ms: Option<u64>,
    /// Test instrumentation: swap report directories by two renames, as where the atomic
    /// exchange is missing.
    #[doc(hidden)]
    pub test_no_exchange: bool,
}

impl Settings {
    /// No explicit memory budget, a 60 s stream timeout, no test hooks.
    pub const DEFAULT: Settings = Settings {
        memory_limit_bytes: None,
        read_timeout_s: 60.0,
        test_kill_after_part: None,
        test_write_delay_ms: None,
        test_no_exchange: false,
    };
}

impl Default for Settings {
    fn default() -> Self {
        Settings::DEFAULT
    }
}

static CURRENT: RwLock<Settings> = RwLock::new(Settings::DEFAULT);

/// Replaces the process's settings (a memory budget that is not a positive finite number of
/// bytes is dropped, as is a timeout that is not a positive finite time).
pub fn set(mut settings: Settings) {
    settings.memory_limit_bytes = settings
        .memory_limit_bytes
        .filter(|b| b.is_finite() && *b > 0.0);
    if !(settings.read_timeout_s.is_finite() && settings.read_timeout_s > 0.0) {
        settings.read_timeout_s = Settings::DEFAULT.read_timeout_s;
    }
    *CURRENT.write().unwrap_or_else(|e| e.into_inner()) = settings;
}

/// The process's settings now.
pub fn get() -> Settings {
    CURRENT.read().unwrap_or_else(|e| e.into_inner()).clone()
}
