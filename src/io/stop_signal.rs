//! A graceful stop on Ctrl-C or `kill`: the run writes a final checkpoint and the same command
//! continues it.

use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use crate::error::Error;

/// A flag raised by SIGINT or SIGTERM, for a graceful stop with a final checkpoint. A second
/// signal, while the first one's checkpoint is being written, ends the process at once.
pub fn stop_flag() -> Result<Arc<AtomicBool>, Error> {
    let flag = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register_conditional_shutdown(sig, 1, Arc::clone(&flag))
            .and_then(|_| signal_hook::flag::register(sig, Arc::clone(&flag)))
            .map_err(|e| Error::Run(format!("cannot install the signal handler: {e}")))?;
    }
    Ok(flag)
}
