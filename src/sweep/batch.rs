//! A sweep's runs in batches (`repose sweep --batch K`, `run::batch`): the runs grouped by
//! what a batch must share (`run::batch::batch_key`: stages, time step, backend), in the
//! sweep's order, K at most a batch; and one batch run under its runs' locks, each run's
//! outcome as for a run alone (done, failed and kept as `failed.txt`, or an output failure).

use std::path::Path;

use super::{claim, outcome, run_options, RunOutcome, RunSpec};
use crate::run::{self, batch::BatchRun, Backend};
use crate::scene;

/// `runs` in batches of at most `k` runs that share a key, each batch in the order of its
/// first run; a run whose scene does not load is a batch of its own (it fails as it would
/// alone).
pub(super) fn group(
    scene: &Path,
    runs: &[RunSpec],
    k: usize,
    backend: Backend,
) -> Vec<Vec<RunSpec>> {
    let mut groups: Vec<(Option<String>, Vec<RunSpec>)> = Vec::new();
    for r in runs {
        let key = scene::load(scene, &r.sets)
            .ok()
            .map(|(_, p)| run::batch::batch_key(&p, backend));
        match groups
            .iter_mut()
            .find(|(g, v)| key.is_some() && *g == key && v.len() < k.max(1))
        {
            Some((_, v)) => v.push(r.clone()),
            None => groups.push((key, vec![r.clone()])),
        }
    }
    groups.into_iter().map(|(_, v)| v).collect()
}

/// Run the batch `rs` into `out/runs/<key>/`: each run's outcome, in order.
pub(super) fn one_batch(
    scene: &Path,
    rs: &[RunSpec],
    out: &Path,
    backend: Backend,
) -> Vec<RunOutcome> {
    let mut outcomes: Vec<Option<RunOutcome>> = rs.iter().map(|_| None).collect();
    let mut locks = Vec::new();
    let mut members: Vec<(usize, BatchRun)> = Vec::new();
    for (i, r) in rs.iter().enumerate() {
        let dir = match claim(r, out) {
            Err(e) => {
                outcomes[i] = Some(Err(e));
                continue;
            }
            Ok(Err(o)) => {
                outcomes[i] = Some(Ok(Ok(o)));
                continue;
            }
            Ok(Ok((dir, lock))) => {
                locks.push(lock);
                dir
            }
        };
        match scene::load(scene, &r.sets) {
            Ok((sc, params)) => members.push((
                i,
                BatchRun {
                    scene: sc,
                    params,
                    opts: run_options(dir, backend),
                },
            )),
            Err(e) => outcomes[i] = Some(outcome(r, &dir, Err(e.into()))),
        }
    }
    let (at, batch): (Vec<usize>, Vec<BatchRun>) = members.into_iter().unzip();
    match run::batch::run_batch(batch) {
        Ok(results) => {
            for (i, res) in at.into_iter().zip(results) {
                let dir = out.join("runs").join(&rs[i].key);
                outcomes[i] = Some(outcome(&rs[i], &dir, res.map(|res| res.angle_deg)));
            }
        }
        Err(e) => {
            for i in at {
                let dir = out.join("runs").join(&rs[i].key);
                outcomes[i] = Some(outcome(&rs[i], &dir, Err(anyhow::anyhow!("{e:#}"))));
            }
        }
    }
    drop(locks);
    outcomes
        .into_iter()
        .map(|o| o.unwrap_or_else(|| Err(anyhow::anyhow!("a run of the batch was left out"))))
        .collect()
}
