//! SIGINT and SIGTERM. While a command computes, a signal ends the process at once: the
//! registered temporary folder and lock file are removed first, so the output folder is
//! left as it was. While it writes (and commits) its output set, the signal is only
//! recorded; the command stops at its next [`checkpoint`], its guards remove what they
//! own on the way out, and the binary exits 128 + the signal (130, 143).

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard, Once};

/// A command stopped by a signal (the binary maps it to the exit code).
#[derive(Debug, thiserror::Error)]
#[error("interrupted by {}; {what}", signal_name(*.signal))]
pub struct Interrupted {
    pub signal: i32,
    /// What the output folder holds now.
    pub what: String,
}

impl Interrupted {
    /// 128 + the signal: 130 for SIGINT, 143 for SIGTERM.
    pub fn exit_code(&self) -> i32 {
        128 + self.signal
    }
}

fn signal_name(signal: i32) -> String {
    match signal {
        2 => "SIGINT".into(),
        15 => "SIGTERM".into(),
        s => format!("signal {s}"),
    }
}

struct State {
    /// Removed if a signal arrives while computing.
    cleanup: Vec<PathBuf>,
    /// A set is being written: signals wait for the next checkpoint.
    writing: bool,
    /// The first signal received.
    signal: Option<i32>,
}

static STATE: Mutex<State> = Mutex::new(State {
    cleanup: Vec::new(),
    writing: false,
    signal: None,
});

fn state() -> MutexGuard<'static, State> {
    STATE.lock().unwrap_or_else(|p| p.into_inner())
}

/// SIGXFSZ ignored: a write over the file-size limit (`ulimit -f`) then fails with an
/// error the command reports, its temporary files removed, instead of killing it.
pub fn ignore_file_size_signal() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to SIG_IGN has no other effect.
    unsafe {
        libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
    }
}

/// Start listening for SIGINT and SIGTERM (once per process).
pub fn install() {
    static ONCE: Once = Once::new();
    ONCE.call_once(listen);
}

#[cfg(unix)]
fn listen() {
    use signal_hook::consts::{SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM]) else {
        // Without a handler the default action (end the process) still applies; the
        // temporary folder is then removed by the next run into the same folder.
        return;
    };
    std::thread::spawn(move || {
        for signal in signals.forever() {
            on_signal(signal);
        }
    });
}

#[cfg(not(unix))]
fn listen() {}

fn on_signal(signal: i32) {
    let mut s = state();
    s.signal.get_or_insert(signal);
    if s.writing {
        return;
    }
    // The lock is kept until exit, so the command cannot start writing meanwhile.
    for p in &s.cleanup {
        let _ = if p.is_dir() {
            std::fs::remove_dir_all(p)
        } else {
            std::fs::remove_file(p)
        };
    }
    let what = if s.cleanup.is_empty() {
        ""
    } else {
        " while computing; the output folder is left as it was"
    };
    eprintln!("error: interrupted by {}{what}", signal_name(signal));
    std::process::exit(128 + signal);
}

/// Stop here if a signal has arrived.
pub fn checkpoint(what: &str) -> Result<(), Interrupted> {
    match state().signal {
        Some(signal) => Err(Interrupted {
            signal,
            what: what.to_string(),
        }),
        None => Ok(()),
    }
}

/// Something a command holds (an output set, a lock) with the paths a signal handler
/// must remove while the command computes. Dropped, it drops what it holds first.
pub struct Guard<T> {
    inner: Option<T>,
}

/// Make what a guard holds (a lock, a temporary folder) with signals held off, so none
/// can end the process between a file being made and its registration for clean-up;
/// a signal meanwhile stops the command here, after the guard removed what was made.
pub fn guarded<T>(
    make: impl FnOnce() -> paratol::Result<T>,
    cleanup: impl FnOnce(&T) -> Vec<PathBuf>,
) -> anyhow::Result<Guard<T>> {
    install();
    state().writing = true;
    let made = make().map(|inner| {
        let paths = cleanup(&inner);
        Guard::new(inner, paths)
    });
    state().writing = false;
    checkpoint("while starting; nothing written")?;
    Ok(made?)
}

impl<T> Guard<T> {
    /// Register `cleanup` for the computing phase and hold `inner`.
    fn new(inner: T, cleanup: Vec<PathBuf>) -> Guard<T> {
        state().cleanup = cleanup;
        Guard { inner: Some(inner) }
    }

    /// From now on a signal waits for the next [`checkpoint`].
    pub fn start_writing(&self) {
        state().writing = true;
    }

    /// Back to computing: a signal ends the process at once again, removing the
    /// registered paths.
    pub fn start_computing(&self) {
        state().writing = false;
    }

    /// Run the last step (commit) on what is held, with signals held off.
    pub fn finish<R>(mut self, last: impl FnOnce(T) -> R) -> Option<R> {
        self.start_writing();
        self.inner.take().map(last)
    }
}

impl<T> std::ops::Deref for Guard<T> {
    type Target = T;
    fn deref(&self) -> &T {
        self.inner.as_ref().expect("held until finish or drop")
    }
}

impl<T> Drop for Guard<T> {
    fn drop(&mut self) {
        // Its own clean-up (temporary folder, lock) while signals still wait.
        self.start_writing();
        drop(self.inner.take());
        let mut s = state();
        s.cleanup.clear();
        s.writing = false;
    }
}
