//! A sweep's results gathered from its run folders (`results.json`, `results.csv`) and
//! the merge of shards' folders into one.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context as _};
use serde::Serialize;
use serde_json::Value;

use super::{check_plan, Plan, FAILED, RESULT};
use crate::output;

/// One row of the results: the run, its status and every result field.
pub fn collect(out: &Path) -> anyhow::Result<Vec<Value>> {
    let plan_path = out.join("sweep.json");
    let plan: Plan = serde_json::from_str(
        &std::fs::read_to_string(&plan_path)
            .with_context(|| format!("cannot read {}", plan_path.display()))?,
    )
    .with_context(|| format!("{}: not a sweep plan", plan_path.display()))?;
    let names: Vec<String> = plan
        .sweep
        .parameters
        .iter()
        .map(|p| p.path.clone())
        .collect();
    let mut rows = Vec::new();
    for r in &plan.runs {
        let dir = out.join("runs").join(&r.key);
        let mut row = serde_json::Map::new();
        row.insert("run".into(), Value::from(r.key.clone()));
        row.insert("index".into(), Value::from(r.index));
        row.insert("seed".into(), Value::from(r.seed));
        for (n, v) in names.iter().zip(&r.values) {
            row.insert(n.clone(), Value::from(*v));
        }
        if dir.join(RESULT).exists() {
            let v: Value = serde_json::from_str(&std::fs::read_to_string(dir.join(RESULT))?)
                .with_context(|| format!("{}: not a result", dir.join(RESULT).display()))?;
            row.insert("status".into(), Value::from("done"));
            if let Value::Object(m) = v {
                for (k, val) in m {
                    row.entry(k).or_insert(val);
                }
            }
        } else if dir.join(FAILED).exists() {
            row.insert("status".into(), Value::from("failed"));
            let why = std::fs::read_to_string(dir.join(FAILED)).unwrap_or_default();
            row.insert("error".into(), Value::from(why.trim().to_string()));
        } else {
            row.insert("status".into(), Value::from("missing"));
        }
        rows.push(Value::Object(row));
    }
    Ok(rows)
}

/// Write `results.json` (every field) and `results.csv` (the scalar fields; `scene`,
/// `azimuths` and `stages` stay in the JSON) from the run folders.
pub fn write_results(out: &Path) -> anyhow::Result<(usize, usize)> {
    let rows = collect(out)?;
    output::write_json(&out.join("results.json"), &rows)?;
    // Columns: the run's own first (key, index, seed, swept values, status, error), then
    // every other scalar field (alphabetical, as result.json's keys come back).
    let mut cols: Vec<String> = ["run", "index", "seed"].map(String::from).to_vec();
    let plan: Plan = serde_json::from_str(&std::fs::read_to_string(out.join("sweep.json"))?)?;
    cols.extend(plan.sweep.parameters.iter().map(|p| p.path.clone()));
    cols.extend(["status", "error"].map(String::from));
    for r in &rows {
        if let Value::Object(m) = r {
            for (k, v) in m {
                let scalar = !matches!(v, Value::Array(_) | Value::Object(_));
                if scalar && !cols.contains(k) {
                    cols.push(k.clone());
                }
            }
        }
    }
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(&cols)?;
    for r in &rows {
        let rec: Vec<String> = cols
            .iter()
            .map(|c| match r.get(c) {
                None | Some(Value::Null) => String::new(),
                Some(Value::String(s)) => s.clone(),
                Some(v) => v.to_string(),
            })
            .collect();
        w.write_record(&rec)?;
    }
    let bytes = w.into_inner().map_err(|e| anyhow::anyhow!("csv: {e}"))?;
    output::write_atomic(&out.join("results.csv"), &bytes)?;
    let done = rows.iter().filter(|r| r["status"] == "done").count();
    Ok((done, rows.len()))
}

/// What `merge` found.
#[derive(Clone, Debug, Serialize)]
pub struct MergeSummary {
    pub runs_total: usize,
    pub done: usize,
    pub failed: usize,
    /// Keys of runs no shard has.
    pub missing: Vec<String>,
}

/// Join the run folders of sweep shards (`sources`, each a sweep's output folder) into
/// `out`. The shards must be the same sweep; a run in two shards is an error unless their
/// results are the same bytes. Missing runs are listed, not fatal.
pub fn merge(sources: &[PathBuf], out: &Path) -> anyhow::Result<MergeSummary> {
    if sources.is_empty() {
        bail!("nothing to merge");
    }
    let mut plan: Option<(Plan, PathBuf)> = None;
    for src in sources {
        let p = src.join("sweep.json");
        let this: Plan = serde_json::from_str(
            &std::fs::read_to_string(&p).with_context(|| format!("cannot read {}", p.display()))?,
        )
        .with_context(|| format!("{}: not a sweep plan", p.display()))?;
        match &plan {
            None => plan = Some((this, src.clone())),
            Some((first, from)) => {
                if first.runs != this.runs {
                    bail!(
                        "{} and {} are not shards of the same sweep",
                        from.display(),
                        src.display()
                    );
                }
            }
        }
    }
    let (plan, _) = plan.unwrap();
    std::fs::create_dir_all(out.join("runs"))
        .with_context(|| format!("cannot create {}", out.display()))?;
    let plan = check_plan(out, plan)?;
    output::write_json(&out.join("sweep.json"), &plan)?;
    // Where each run's result is.
    let mut found: BTreeMap<String, PathBuf> = BTreeMap::new();
    for src in sources {
        for r in &plan.runs {
            let d = src.join("runs").join(&r.key);
            if !(d.join(RESULT).exists() || d.join(FAILED).exists()) {
                continue;
            }
            let d_out = out.join("runs").join(&r.key);
            if d == d_out {
                found.insert(r.key.clone(), d);
                continue;
            }
            if let Some(prev) = found.get(&r.key) {
                let same =
                    std::fs::read(prev.join(RESULT)).ok() == std::fs::read(d.join(RESULT)).ok();
                if !same {
                    bail!(
                        "run {} is in {} and {} with different results",
                        r.key,
                        prev.display(),
                        d.display()
                    );
                }
                continue;
            }
            copy_dir(&d, &d_out)?;
            found.insert(r.key.clone(), d);
        }
    }
    let (done, _) = write_results(out)?;
    let rows = collect(out)?;
    Ok(MergeSummary {
        runs_total: plan.runs.len(),
        done,
        failed: rows.iter().filter(|r| r["status"] == "failed").count(),
        missing: rows
            .iter()
            .filter(|r| r["status"] == "missing")
            .map(|r| r["run"].as_str().unwrap_or("").to_string())
            .collect(),
    })
}

/// Copy a run folder (files and sub-folders), each file atomically, the result last.
fn copy_dir(from: &Path, to: &Path) -> anyhow::Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("cannot create {}", to.display()))?;
    let mut entries: Vec<_> = std::fs::read_dir(from)
        .with_context(|| format!("cannot read {}", from.display()))?
        .collect::<Result<_, _>>()?;
    // result.json last: a merge killed midway leaves the run unfinished, not half-copied.
    entries.sort_by_key(|e| e.file_name() == RESULT);
    for e in entries {
        let p = e.path();
        let name = e.file_name();
        if name.to_string_lossy().starts_with('.') {
            continue;
        }
        if p.is_dir() {
            copy_dir(&p, &to.join(&name))?;
        } else {
            let bytes =
                std::fs::read(&p).with_context(|| format!("cannot read {}", p.display()))?;
            output::write_atomic(&to.join(&name), &bytes)?;
        }
    }
    Ok(())
}
