//! Interruption: SIGINT (Ctrl-C) and SIGTERM turned into a flag that a long run polls, so it
//! stops at the next control cycle and commits what it has instead of dying mid-write.
//!
//! Nothing here acts on its own: a library that embeds sea leaves the process's signals
//! to its host. An application opts in once with [`install_handler`] (the `sea` command
//! and the examples do, before their runs) and then passes [`requested`] as the stop
//! condition of its runs and sweeps.

use std::sync::atomic::{AtomicBool, Ordering};

static REQUESTED: AtomicBool = AtomicBool::new(false);

/// Replaces the default action of SIGINT and SIGTERM (ending the process at once) by
/// setting the flag [`requested`] reads. Idempotent. Returns `false`, and changes nothing,
/// when another handler owns the signals already (the host handles them itself).
pub fn install_handler() -> bool {
    static INSTALLED: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *INSTALLED
        .get_or_init(|| ctrlc::set_handler(|| REQUESTED.store(true, Ordering::SeqCst)).is_ok())
}

/// True once SIGINT or SIGTERM has arrived after [`install_handler`] (always false
/// without it).
pub fn requested() -> bool {
    REQUESTED.load(Ordering::SeqCst)
}
