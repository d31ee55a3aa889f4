//! Long Rust work that Ctrl-C stops: the work runs on a scoped thread without the GIL while
//! the calling thread waits in 20 ms slices, looking at Python's signals between them; a
//! `KeyboardInterrupt` (or any signal handler's exception) sets the work's cancellation flag,
//! waits for it to stop (it looks at the flag every control instant) and is raised. Between
//! two slices the caller also reports the work's progress to a Python callable, with the GIL.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::{Condvar, Mutex};
use std::time::Duration;

use pyo3::prelude::*;

/// How long the caller waits between two looks at the signals.
const SLICE: Duration = Duration::from_millis(20);

/// Runs `work(cancel)` off the calling thread; see the module docs.
pub fn interruptible<T: Send>(
    py: Python<'_>,
    work: impl FnOnce(&AtomicBool) -> T + Send,
) -> PyResult<T> {
    with_progress(py, None, |cancel, _| work(cancel))
}

/// Runs `work(cancel, tick)` off the calling thread; every 20 ms that `tick` was called since,
/// `progress(count)` is called on this thread (the total count of ticks so far), and once at
/// the end. An exception in `progress` stops the work like Ctrl-C and is raised.
pub fn with_progress<T: Send>(
    py: Python<'_>,
    progress: Option<&Bound<'_, PyAny>>,
    work: impl FnOnce(&AtomicBool, &(dyn Fn() + Sync)) -> T + Send,
) -> PyResult<T> {
    let cancel = AtomicBool::new(false);
    let count = AtomicU64::new(0);
    let mut reported = 0;
    let mut report = || -> PyResult<()> {
        let now = count.load(Ordering::Relaxed);
        match progress {
            Some(f) if now != reported => {
                reported = now;
                f.call1((now,)).map(drop)
            }
            _ => Ok(()),
        }
    };
    let slot: (Mutex<Option<std::thread::Result<T>>>, Condvar) = (Mutex::new(None), Condvar::new());
    // Waits up to `limit` for the result (`None` on a time-out).
    let wait = |limit: Option<Duration>| -> Option<std::thread::Result<T>> {
        let (m, cv) = &slot;
        let mut g = m.lock().unwrap_or_else(|p| p.into_inner());
        loop {
            if let Some(r) = g.take() {
                return Some(r);
            }
            match limit {
                Some(d) => {
                    let (next, timeout) = cv.wait_timeout(g, d).unwrap_or_else(|p| p.into_inner());
                    g = next;
                    if timeout.timed_out() {
                        return g.take();
                    }
                }
                None => g = cv.wait(g).unwrap_or_else(|p| p.into_inner()),
            }
        }
    };
    let tick = || {
        count.fetch_add(1, Ordering::Relaxed);
    };
    std::thread::scope(|s| {
        s.spawn(|| {
            let r = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| work(&cancel, &tick)));
            let (m, cv) = &slot;
            *m.lock().unwrap_or_else(|p| p.into_inner()) = Some(r);
            cv.notify_all();
        });
        let done = loop {
            if let Some(r) = py.detach(|| wait(Some(SLICE))) {
                report()?;
                break r;
            }
            if let Err(e) = py.check_signals().and_then(|()| report()) {
                cancel.store(true, Ordering::Relaxed);
                // The work stops at its next look at the flag.
                let _ = py.detach(|| wait(None));
                return Err(e);
            }
        };
        done.map_err(|_| {
            crate::errors::FvscError::new_err(
                "the computation panicked in Rust (a bug: please report it)",
            )
        })
    })
}
