//! Interrupted commands leave nothing behind: on SIGINT, SIGTERM or SIGHUP every
//! temporary output file still being written ([`crate::output::AtomicFile`]) is removed,
//! the old outputs stay as they were, and the process exits with 128 + the signal's
//! number (130, 143, 129), as a shell reports a process killed by it.

use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The temporary files being written now.
static LIVE: Mutex<Vec<PathBuf>> = Mutex::new(Vec::new());

fn live() -> std::sync::MutexGuard<'static, Vec<PathBuf>> {
    // A panic while holding the lock leaves the list itself intact.
    LIVE.lock().unwrap_or_else(|e| e.into_inner())
}

/// Remember a temporary file, to be removed if the process is interrupted.
pub fn track(temp: &Path) {
    live().push(temp.to_path_buf());
}

/// Forget a temporary file (removed or renamed into place).
pub fn untrack(temp: &Path) {
    let mut live = live();
    if let Some(i) = live.iter().rposition(|p| p == temp) {
        live.swap_remove(i);
    }
}

/// Run `f` (a rename into place) so that an interruption comes before or after it, never
/// between it and forgetting the temporary file.
pub fn settle<T>(temp: &Path, f: impl FnOnce() -> T) -> T {
    let mut live = live();
    let result = f();
    if let Some(i) = live.iter().rposition(|p| p == temp) {
        live.swap_remove(i);
    }
    result
}

/// Remove every tracked temporary file now; returns how many were removed.
pub fn remove_all() -> usize {
    remove_listed(&mut live())
}

fn remove_listed(live: &mut Vec<PathBuf>) -> usize {
    live.drain(..)
        .filter(|p| std::fs::remove_file(p).is_ok())
        .count()
}

/// The exit code for a process ended by signal `signal`.
pub fn exit_code(signal: i32) -> i32 {
    128 + signal
}

/// Handle SIGINT, SIGTERM and SIGHUP on a thread of their own: remove the temporary
/// files and exit with [`exit_code`]. Call once, early in `main`.
pub fn install() -> std::io::Result<()> {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let mut signals = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP])?;
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            if let Some(signal) = signals.forever().next() {
                // The lock is held to the end: no file is renamed into place meanwhile.
                let mut live = live();
                remove_listed(&mut live);
                eprintln!("\ninterrupted (signal {signal}): no output written");
                std::process::exit(exit_code(signal));
            }
        })?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tracked_files_are_removed_and_settled_ones_kept() {
        let dir = std::env::temp_dir().join(format!("strahl-interrupt-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let a = dir.join("a.tmp");
        let b = dir.join("b.tmp");
        std::fs::write(&a, "a").unwrap();
        std::fs::write(&b, "b").unwrap();
        track(&a);
        track(&b);
        settle(&b, || std::fs::rename(&b, dir.join("b")).unwrap());
        assert_eq!(remove_all(), 1);
        assert!(!a.exists());
        assert!(dir.join("b").exists());
        untrack(&a);
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!(exit_code(2), 130);
        assert_eq!(exit_code(15), 143);
        assert_eq!(exit_code(1), 129);
    }
}
