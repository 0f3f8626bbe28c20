//! A run watched and stopped from another thread: the stepping loop publishes where it is
//! (stage, simulated time, steps) a few times a second and looks at the stop flag after
//! every chunk of steps; a stopped run ends as a blow-up does, its state kept as
//! `checkpoint_interrupted.json` and no result.json written. The Python package's `run`
//! steps on a thread of its own and stops it this way on Ctrl-C; [`stop_all`] stops every
//! run of the process (the commands that run many).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Mutex;

use crate::output::Checkpoint;

/// Where a run is, as its progress bar says it.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Progress {
    /// The stage under way and its place in the scene's list (from 0) of `stages`.
    pub stage: String,
    pub stage_index: usize,
    pub stages: usize,
    /// Simulated time, s, and steps taken since the start.
    pub time_s: f64,
    pub steps: u64,
    pub particles: usize,
    pub kinetic_energy_j: f64,
    /// Steps a second over the stage so far.
    pub steps_per_s: f64,
}

/// Every run of the process asked to stop (a sweep's, a calibration's, a tradeoff's: the
/// Python package's Ctrl-C on a command that runs many); cleared by [`clear_stop_all`].
static STOP_ALL: AtomicBool = AtomicBool::new(false);

/// Ask every run under way to stop after its current chunk of steps, and every sweep to
/// start no other; an interrupted run is not recorded as failed, so a resumed sweep runs it.
pub fn stop_all() {
    STOP_ALL.store(true, Ordering::Relaxed);
}

pub fn clear_stop_all() {
    STOP_ALL.store(false, Ordering::Relaxed);
}

pub fn stopping_all() -> bool {
    STOP_ALL.load(Ordering::Relaxed)
}

/// The stop flag and the last progress of one run (or of every run that shares it), and
/// the run's last state when asked to keep it (the Python package's `Result.state()`, which
/// then needs no checkpoint file read back).
#[derive(Default)]
pub struct Control {
    stop: AtomicBool,
    progress: Mutex<Progress>,
    keep_state: AtomicBool,
    state: Mutex<Option<Checkpoint>>,
}

impl Control {
    /// A control whose run leaves its last state here as well as in its checkpoint file.
    pub fn keeping_state() -> Control {
        let c = Control::default();
        c.keep_state.store(true, Ordering::Relaxed);
        c
    }

    pub(super) fn keeps_state(&self) -> bool {
        self.keep_state.load(Ordering::Relaxed)
    }

    pub(super) fn keep(&self, state: Checkpoint) {
        *self.state.lock().unwrap_or_else(|e| e.into_inner()) = Some(state);
    }

    /// The run's last state (its last stage's checkpoint), once it finished.
    pub fn take_state(&self) -> Option<Checkpoint> {
        self.state.lock().unwrap_or_else(|e| e.into_inner()).take()
    }

    /// Ask the run to stop after its current chunk of steps.
    pub fn stop(&self) {
        self.stop.store(true, Ordering::Relaxed);
    }

    pub fn stopped(&self) -> bool {
        self.stop.load(Ordering::Relaxed)
    }

    /// The last progress published.
    pub fn progress(&self) -> Progress {
        self.progress
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    pub(super) fn publish(&self, p: Progress) {
        *self.progress.lock().unwrap_or_else(|e| e.into_inner()) = p;
    }
}

/// The run was stopped through its [`Control`]; its state at the stop is in `checkpoint`.
#[derive(Debug, thiserror::Error)]
#[error("interrupted in stage {stage} at t = {time_s:.4} s; the state then is {}", checkpoint.display())]
pub struct Interrupted {
    pub stage: String,
    pub time_s: f64,
    pub checkpoint: PathBuf,
}

/// The checkpoint an interrupted run leaves.
pub const INTERRUPTED_CHECKPOINT: &str = "checkpoint_interrupted.json";
