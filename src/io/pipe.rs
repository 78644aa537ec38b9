//! Output into a pipe that closes early (`arachis ... | head`).
//!
//! Rust ignores SIGPIPE, so writing to a closed pipe returns an error and `println!` panics on
//! it. Command-line tools restore the default action instead: the process ends quietly when
//! the reader has gone, as `cat` or `grep` do. A long run piped this way stops like one
//! interrupted at the terminal between checkpoints.

/// Restores the default action of SIGPIPE (end the process) on Unix; does nothing elsewhere.
pub fn end_quietly_on_closed_pipe() {
    #[cfg(unix)]
    // SAFETY: setting a signal's disposition to its default is async-signal-safe and is done
    // before any thread of ours is started.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}
