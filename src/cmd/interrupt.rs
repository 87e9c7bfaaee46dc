//! Ctrl-C (SIGINT) and SIGTERM for a command that keeps its work on disk: instead of dying
//! silently, it says what is kept and how to continue, releases what it holds, and exits with
//! the shell's code for the signal (128 + its number).
//!
//! The two signals are blocked in the main thread before any other thread starts (every thread
//! inherits the mask), and one thread waits for them with `sigwait`: the words are printed by
//! ordinary code on that thread, not by a signal handler, which could only call a few
//! async-signal-safe functions. Records already written stay whole: the journals are
//! appended a line at a time and every other file is written whole (a killed run's
//! temporaries are removed on `--resume`), so ending the process at any point loses only the
//! work in flight.

/// Turns Ctrl-C and SIGTERM into a call of `on_stop` (with the signal's name) on a thread of its
/// own, then the end of the process with code 128 + the signal's number. Call it before any
/// other thread is started, and once.
///
/// # Errors
///
/// When the signal mask cannot be set (the signals then keep their default action).
pub fn on_stop(on_stop: impl Fn(&'static str) + Send + 'static) -> std::io::Result<()> {
    let set = stop_signals();
    // SAFETY: `pthread_sigmask` reads the set, which `stop_signals` initialised; the old mask
    // is not asked for.
    #[allow(unsafe_code)]
    let rc = unsafe { libc::pthread_sigmask(libc::SIG_BLOCK, &set, std::ptr::null_mut()) };
    if rc != 0 {
        return Err(std::io::Error::from_raw_os_error(rc));
    }
    std::thread::Builder::new()
        .name("signals".into())
        .spawn(move || {
            let mut signal: libc::c_int = 0;
            // SAFETY: `sigwait` reads the initialised set and writes the signal's number into
            // `signal`, a valid integer of this frame.
            #[allow(unsafe_code)]
            let rc = unsafe { libc::sigwait(&set, &mut signal) };
            if rc != 0 {
                return;
            }
            let name = if signal == libc::SIGINT {
                "Ctrl-C (SIGINT)"
            } else {
                "SIGTERM"
            };
            on_stop(name);
            std::process::exit(128 + signal);
        })?;
    Ok(())
}

/// The set of SIGINT and SIGTERM.
fn stop_signals() -> libc::sigset_t {
    // SAFETY: a `sigset_t` is plain data; `sigemptyset` initialises it before `sigaddset` adds
    // the two signals, both valid signal numbers.
    #[allow(unsafe_code)]
    unsafe {
        let mut set: libc::sigset_t = std::mem::zeroed();
        libc::sigemptyset(&mut set);
        libc::sigaddset(&mut set, libc::SIGINT);
        libc::sigaddset(&mut set, libc::SIGTERM);
        set
    }
}

/// The command line that continues this run: the program's own arguments with `--resume` in
/// place of `--overwrite` (or added), each quoted for a POSIX shell where it needs it.
pub fn resume_command() -> String {
    let mut args: Vec<String> = std::env::args_os()
        .map(|a| a.to_string_lossy().into_owned())
        .collect();
    if let Some(first) = args.first_mut() {
        *first = "swpc".into();
    }
    args.retain(|a| a != "--overwrite");
    if !args.iter().any(|a| a == "--resume") {
        args.push("--resume".into());
    }
    args.iter().map(|a| quoted(a)).collect::<Vec<_>>().join(" ")
}

/// `word` as a POSIX shell reads it back: as it is when it holds only safe characters, else in
/// single quotes.
fn quoted(word: &str) -> String {
    let safe = !word.is_empty()
        && word
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./:=,+@%".contains(c));
    if safe {
        word.to_string()
    } else {
        format!("'{}'", word.replace('\'', "'\\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn words_are_quoted_only_when_the_shell_needs_it() {
        assert_eq!(quoted("--out"), "--out");
        assert_eq!(quoted("runs/my run"), "'runs/my run'");
        assert_eq!(quoted("it's"), "'it'\\''s'");
        assert_eq!(quoted(""), "''");
    }
}
