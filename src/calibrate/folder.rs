//! What a calibration's folder holds: `question.json` (the question it answers, so that
//! another is refused before any run) and the runs under `runs/<key>/`, each made with this
//! calibration's settings, read back as result.json.

use std::path::Path;

use anyhow::{bail, ensure, Context as _};

use super::{Calibration, Target};
use crate::output;
use crate::sweep::{self, RunSpec};

/// `question.json`: what a calibration folder answers (the scene, its overrides, the varied
/// fields and ranges, the targets and the seeds; not the run limit, which a resumed
/// calibration may raise).
const QUESTION: &str = "question.json";

fn question(c: &Calibration) -> serde_json::Value {
    let mut q = serde_json::json!({
        "scene": c.scene,
        "sets": c.sets,
        "vary": c.vary,
        "targets": c.targets.iter().map(target_question).collect::<Vec<_>>(),
        "seeds": c.seeds,
    });
    // A second test is part of the question (a one-test folder's question is as before).
    if c.tests().len() > 1 {
        q["tests"] = serde_json::json!(c.tests());
    }
    q
}

/// A target in the question: its field and value, and its test when not the scene.
fn target_question(t: &Target) -> serde_json::Value {
    let mut q = serde_json::json!({"field": t.field, "value": t.value});
    if let Some(s) = &t.scene {
        q["scene"] = serde_json::json!(s);
    }
    q
}

/// A folder that holds another question's calibration is refused (its answer would be
/// replaced and its runs mixed with this one's).
pub(super) fn check_question(out: &Path, c: &Calibration) -> anyhow::Result<()> {
    let path = out.join(QUESTION);
    let old = match std::fs::read_to_string(&path) {
        Ok(text) => serde_json::from_str::<serde_json::Value>(&text)
            .with_context(|| format!("{}: not a calibration's question", path.display()))?,
        Err(_) if out.join("calibration.json").exists() || out.join("runs").exists() => bail!(
            "{} holds runs or a calibration of no recorded question: give this one another \
             --out",
            out.display()
        ),
        Err(_) => return Ok(()),
    };
    ensure!(
        old == question(c),
        "{} holds another calibration ({}): its answer would be lost; give this one another \
         --out (or delete that folder)",
        out.display(),
        old
    );
    Ok(())
}

pub(super) fn write_question(out: &Path, c: &Calibration) -> anyhow::Result<()> {
    output::write_json(&out.join(QUESTION), &question(c))
}

/// A folder's runs must be this calibration's: a run already there under a key must have
/// been made with the same overrides (another scene's --set, another seed list is another
/// calibration: refused, not mixed).
pub(super) fn check_folder(out: &Path, specs: &[RunSpec]) -> anyhow::Result<()> {
    for r in specs {
        let path = out.join("runs").join(&r.key).join("run.json");
        let Ok(text) = std::fs::read_to_string(&path) else {
            continue;
        };
        let old: RunSpec = serde_json::from_str(&text)
            .with_context(|| format!("{}: not a run of a calibration", path.display()))?;
        ensure!(
            old.sets == r.sets,
            "{} holds another calibration: run {} was made with other settings; give this \
             one another --out",
            out.display(),
            r.key
        );
    }
    Ok(())
}

/// A run's result.json; a failed run stops the calibration with its reason.
pub(super) fn read_result(out: &Path, r: &RunSpec) -> anyhow::Result<serde_json::Value> {
    let dir = out.join("runs").join(&r.key);
    let failed = dir.join(sweep::FAILED);
    if failed.exists() {
        let why = std::fs::read_to_string(&failed).unwrap_or_default();
        bail!(
            "run {} failed: {}; the calibration stops (narrow --range past the values that \
             fail, or mend the scene; delete {} to run it again)",
            r.key,
            why.trim(),
            failed.display()
        );
    }
    let path = dir.join(sweep::RESULT);
    serde_json::from_str(
        &std::fs::read_to_string(&path)
            .with_context(|| format!("cannot read {}", path.display()))?,
    )
    .with_context(|| format!("{}: not a result", path.display()))
}
