//! SIGINT and SIGTERM as a request to stop: the loop checks [`requested`] once a cycle and
//! ends the episode with the end reason `interrupted`, so that the trace still gets its
//! `end` event and every output is completed. A second signal stops the process at once.

use std::sync::Arc;
use std::sync::OnceLock;
use std::sync::atomic::{AtomicBool, Ordering};

static FLAG: OnceLock<Arc<AtomicBool>> = OnceLock::new();

fn flag() -> &'static Arc<AtomicBool> {
    FLAG.get_or_init(|| Arc::new(AtomicBool::new(false)))
}

/// Installs the handlers (once; later calls do nothing). The binary calls it for `pile
/// run` and `pile eval`; a library user who wants the same calls it too.
pub fn install() -> std::io::Result<()> {
    static INSTALLED: OnceLock<()> = OnceLock::new();
    if INSTALLED.get().is_some() {
        return Ok(());
    }
    for signal in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        // The second signal finds the flag set and terminates the process.
        signal_hook::flag::register_conditional_shutdown(signal, 1, Arc::clone(flag()))?;
        signal_hook::flag::register(signal, Arc::clone(flag()))?;
    }
    let _ = INSTALLED.set(());
    Ok(())
}

/// Whether a stop was requested (a signal arrived, or [`request`] was called).
pub fn requested() -> bool {
    flag().load(Ordering::Relaxed)
}

/// Requests a stop, as a signal would.
pub fn request() {
    flag().store(true, Ordering::Relaxed);
}
