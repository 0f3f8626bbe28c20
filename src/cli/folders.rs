//! The folder each command writes its results into, as the command resolves it: `--out`,
//! else its default under renders/. One place, so that the Python package reads back the
//! folder the command wrote.

use std::path::PathBuf;

use super::{Command, SweepArgs, TradeoffArgs};
use crate::{run, sweep};

/// The folder a command writes its results into, as the command resolves it (None: a
/// command with no such folder); what the Python package reads back.
pub fn out_dir(c: &Command) -> anyhow::Result<Option<PathBuf>> {
    Ok(match c {
        Command::Sweep(a) => Some(sweep_out(a, &sweep::Sweep::load(&a.sweep)?)),
        Command::Tradeoff(a) => Some(tradeoff_out(a)),
        Command::Calibrate(a) => Some(super::calibrate::out_dir(a)),
        Command::Run(a) => Some(
            a.out
                .clone()
                .unwrap_or_else(|| run::default_out_dir(&a.scene.scene)),
        ),
        _ => None,
    })
}

pub(super) fn sweep_out(a: &SweepArgs, s: &sweep::Sweep) -> PathBuf {
    a.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("renders").join(s.name()))
}

pub(super) fn tradeoff_out(a: &TradeoffArgs) -> PathBuf {
    let stem = a
        .scene
        .scene
        .file_stem()
        .map_or("scene".into(), |s| s.to_string_lossy().into_owned());
    a.out
        .clone()
        .unwrap_or_else(|| PathBuf::from("renders").join(format!("tradeoff-{stem}")))
}
