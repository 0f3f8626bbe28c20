//! The calling thread's side of a long call: the work runs on a thread of its own while this
//! one waits with the GIL released, taking it back every tenth of a second to run Python's
//! signal handlers (a KeyboardInterrupt there calls `stop` once, and the work is waited for:
//! it ends at its next chunk of steps with its state kept) and to call `tick`.

use std::sync::mpsc;
use std::sync::Mutex;
use std::time::Duration;

use pyo3::prelude::*;

/// How often the waiting thread looks at signals and progress.
const WATCH_EVERY: Duration = Duration::from_millis(100);

/// What the work gave, and the exception a signal handler raised meanwhile (None: none).
pub struct Watched<T> {
    pub result: anyhow::Result<T>,
    pub interrupted: Option<PyErr>,
}

pub fn watch<T: Send + 'static>(
    py: Python<'_>,
    work: impl FnOnce() -> anyhow::Result<T> + Send + 'static,
    stop: impl Fn(),
    mut tick: impl FnMut(Python<'_>) -> PyResult<()>,
) -> PyResult<Watched<T>> {
    let (tx, rx) = mpsc::channel();
    let worker = std::thread::spawn(move || {
        let _ = tx.send(work());
    });
    // (Behind a lock so that the released thread may wait on it.)
    let rx = Mutex::new(rx);
    let mut interrupted: Option<PyErr> = None;
    let result = loop {
        let got = py.detach(|| {
            rx.lock()
                .map(|r| r.recv_timeout(WATCH_EVERY))
                .map_err(|_| ())
        });
        match got {
            Ok(Ok(r)) => break r,
            Ok(Err(mpsc::RecvTimeoutError::Timeout)) => {}
            Ok(Err(mpsc::RecvTimeoutError::Disconnected)) | Err(()) => {
                break Err(anyhow::anyhow!("the work's thread ended without a result"))
            }
        }
        if interrupted.is_none() {
            if let Err(e) = py.check_signals() {
                stop();
                interrupted = Some(e);
            }
        }
        if interrupted.is_none() {
            tick(py)?;
        }
    };
    let _ = py.detach(|| worker.join());
    Ok(Watched {
        result,
        interrupted,
    })
}
