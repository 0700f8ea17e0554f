//! A flag that SIGINT or SIGTERM sets, for the long-running commands that are plain loops on
//! threads (the device peers, the loop-jitter measurement) rather than a tree on tokio: they
//! check it every cycle and end cleanly (their remote side sees the link end, not a crash).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

/// Set once SIGINT or SIGTERM (Ctrl-C elsewhere) arrived.
#[derive(Debug, Clone)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// Installs the handlers on a thread of their own; a second signal exits at once.
    pub fn install() -> std::io::Result<Self> {
        let flag = Arc::new(AtomicBool::new(false));
        let set = flag.clone();
        let runtime = tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()?;
        // Installed here, before the thread runs, so no signal can come before a handler exists.
        #[cfg(unix)]
        let (mut int, mut term) = {
            let _in = runtime.enter();
            use tokio::signal::unix::{SignalKind, signal};
            (
                signal(SignalKind::interrupt())?,
                signal(SignalKind::terminate())?,
            )
        };
        std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                runtime.block_on(async move {
                    for n in 0..2 {
                        // 128 + the signal's number, as a shell shows a process it killed.
                        #[cfg(unix)]
                        let code = tokio::select! {
                            _ = int.recv() => 130,
                            _ = term.recv() => 143,
                        };
                        #[cfg(not(unix))]
                        let code = match tokio::signal::ctrl_c().await {
                            Ok(()) => 130,
                            Err(_) => return,
                        };
                        if n == 1 {
                            std::process::exit(code);
                        }
                        set.store(true, Ordering::SeqCst);
                    }
                })
            })?;
        Ok(Self(flag))
    }

    /// True once a signal came.
    pub fn is_set(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }

    /// The flag itself, for loops that take an `AtomicBool`.
    pub fn flag(&self) -> &AtomicBool {
        &self.0
    }
}
