//! The study's heat findings (docs/procedure.md 3, "Heat findings") read from a heat run: its
//! trace.csv (the particles' temperatures and net heat rates) over its last heat-conducting
//! stage, with the heap in layers one diameter high above the base and, in each layer, an
//! edge and a centre part of equal area.
//!
//! - Edge particles heat faster than central ones at the same height: the mean temperature
//!   rise of the outer and inner parts of each layer.
//! - The net heat rate falls over time: the sum of the particles' net heat rates (the heat
//!   the base gives the heap, the pair terms cancelling).
//! - Its maximum moves from the bottom of the heap to the top: the layer with the largest
//!   mean net heat rate per particle, record by record.

use std::collections::BTreeMap;
use std::path::Path;

use anyhow::{bail, Context as _};

use super::results::RunRecord;
use crate::scene::{self, WallKind};

/// One traced particle in one record.
#[derive(Clone, Copy, Debug)]
struct Row {
    id: u32,
    pos: [f64; 3],
    temp: f64,
    heat_w: f64,
}

/// The heat stage of a run, analysed.
#[derive(Clone, Debug)]
pub struct HeatAnalysis {
    /// The stage analysed and its start, s of simulated time.
    pub stage: String,
    pub start_s: f64,
    /// `physics.heat_time_scale`: heating times are simulated time x this.
    pub time_scale: f64,
    /// Layer height (the largest particle diameter), m.
    pub layer_m: f64,
    /// Heating time of each record (simulated time since the stage's start x the scale), s.
    pub times_s: Vec<f64>,
    /// Net heat rate into the heap at each record, W.
    pub net_w: Vec<f64>,
    /// Mean net heat rate per particle, [record][layer], W.
    pub layer_w: Vec<Vec<f64>>,
    /// Particles in each layer.
    pub layer_counts: Vec<usize>,
    /// Mean temperature of each layer's edge and centre particles, [layer][record], K.
    pub edge_k: Vec<Vec<f64>>,
    pub centre_k: Vec<Vec<f64>>,
    /// Edge and centre particles in each layer.
    pub edge_counts: Vec<(usize, usize)>,
}

impl HeatAnalysis {
    /// The records with heat rates (all but a first one at the stage's first step).
    pub fn rated(&self) -> Vec<usize> {
        (0..self.net_w.len())
            .filter(|&k| self.net_w[k].is_finite())
            .collect()
    }

    /// The layer with the largest mean net heat rate per particle at record `k`.
    pub fn max_layer(&self, k: usize) -> usize {
        self.layer_w[k]
            .iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |a, (i, &w)| {
                    if w > a.1 {
                        (i, w)
                    } else {
                        a
                    }
                },
            )
            .0
    }

    /// The layers with at least two edge and two centre particles.
    pub fn compared_layers(&self) -> Vec<usize> {
        (0..self.layer_counts.len())
            .filter(|&l| self.edge_counts[l].0 >= 2 && self.edge_counts[l].1 >= 2)
            .collect()
    }

    /// Mean temperature rise of the edge and the centre of layer `l` at record `k`, K.
    pub fn rises(&self, l: usize, k: usize) -> (f64, f64) {
        (
            self.edge_k[l][k] - self.edge_k[l][0],
            self.centre_k[l][k] - self.centre_k[l][0],
        )
    }
}

/// Analyse the last heat-conducting stage of the run in `dir` (result.json, scene.toml,
/// trace.csv with particle rows in that stage).
pub fn analyse(dir: &Path) -> anyhow::Result<HeatAnalysis> {
    let r = RunRecord::read(dir)?;
    if !r.heat_on() {
        bail!(
            "{}: not a heat run (result.json: heat false)",
            dir.display()
        );
    }
    let (name, t0, t1) = heat_stage(&r)
        .with_context(|| format!("{}: no heat stage in result.json", dir.display()))?;
    let scale = r.heat_time_scale.unwrap_or(1.0);
    let (_, params) = scene::load(&dir.join("scene.toml"), &[])?;
    let w = params
        .base_wall
        .with_context(|| format!("{}: the scene has no base", dir.display()))?;
    let WallKind::Disk { centre, .. } = params.walls[w].kind else {
        bail!("{}: the base is not a disk", dir.display());
    };
    let layer = params.max_diameter();
    let records = read_trace(&dir.join("trace.csv"), t0, t1)?;
    if records.len() < 3 {
        bail!(
            "{}: trace.csv has {} records in stage `{name}` ({t0:.4}-{t1:.4} s); at least 3 are needed (output.trace_every_steps)",
            dir.display(),
            records.len()
        );
    }
    // Layers and edge/centre parts from the stage's first record (the heap stands still).
    let parts = Parts::of(records.values().next().unwrap(), centre, layer);
    let layers = parts.layer_counts.len();
    let mut a = HeatAnalysis {
        stage: name,
        start_s: t0,
        time_scale: scale,
        layer_m: layer,
        times_s: Vec::new(),
        net_w: Vec::new(),
        layer_w: Vec::new(),
        layer_counts: parts.layer_counts,
        edge_k: vec![Vec::new(); layers],
        centre_k: vec![Vec::new(); layers],
        edge_counts: parts.edge_counts,
    };
    for (t, rows) in &records {
        a.record((f64::from_bits(*t) - t0) * scale, rows, &parts.part);
    }
    Ok(a)
}

/// The last stage that conducted heat (in a result.json without per-stage `heat`: the last
/// stage that takes time): its name, start and end, s.
fn heat_stage(r: &RunRecord) -> Option<(String, f64, f64)> {
    let stage = r
        .stages
        .iter()
        .rev()
        .find(|s| s.heat.unwrap_or(true) && s.kind.as_deref() != Some("release"))?;
    Some((
        stage.name.clone().unwrap_or_default(),
        stage.start_s.unwrap_or(0.0),
        stage.end_s.unwrap_or(0.0),
    ))
}

/// The heap's layers and parts, from one record.
struct Parts {
    /// (layer, edge?) by particle id. Edge: outside r_layer / sqrt 2 (equal areas).
    part: BTreeMap<u32, (usize, bool)>,
    layer_counts: Vec<usize>,
    edge_counts: Vec<(usize, usize)>,
}

impl Parts {
    /// The parts of the particles in `first`, in layers `layer` m high above the base's
    /// `centre`.
    fn of(first: &[Row], centre: [f64; 3], layer: f64) -> Parts {
        let radial =
            |p: &Row| ((p.pos[0] - centre[0]).powi(2) + (p.pos[1] - centre[1]).powi(2)).sqrt();
        let layer_of = |p: &Row| ((p.pos[2] - centre[2]) / layer).floor().max(0.0) as usize;
        let layers = first.iter().map(|p| layer_of(p) + 1).max().unwrap_or(0);
        let mut layer_r = vec![0.0f64; layers];
        for p in first.iter() {
            let l = layer_of(p);
            layer_r[l] = layer_r[l].max(radial(p));
        }
        let part: BTreeMap<u32, (usize, bool)> = first
            .iter()
            .map(|p| {
                let l = layer_of(p);
                (
                    p.id,
                    (l, radial(p) >= layer_r[l] / std::f64::consts::SQRT_2),
                )
            })
            .collect();
        let mut layer_counts = vec![0; layers];
        let mut edge_counts = vec![(0, 0); layers];
        for &(l, e) in part.values() {
            layer_counts[l] += 1;
            if e {
                edge_counts[l].0 += 1;
            } else {
                edge_counts[l].1 += 1;
            }
        }
        Parts {
            part,
            layer_counts,
            edge_counts,
        }
    }
}

impl HeatAnalysis {
    /// Add the record of `rows` at heating time `time_s`, the particles in their `part`s.
    fn record(&mut self, time_s: f64, rows: &[Row], part: &BTreeMap<u32, (usize, bool)>) {
        let layers = self.layer_counts.len();
        let mut lw = vec![0.0; layers];
        let mut ln = vec![0usize; layers];
        let mut tk = vec![[0.0; 2]; layers];
        let mut tn = vec![[0usize; 2]; layers];
        let mut net = 0.0;
        for p in rows {
            let Some(&(l, e)) = part.get(&p.id) else {
                continue; // a particle that left the base after the first record
            };
            net += p.heat_w;
            lw[l] += p.heat_w;
            ln[l] += 1;
            let j = usize::from(!e);
            tk[l][j] += p.temp;
            tn[l][j] += 1;
        }
        // A record at the stage's first step holds the previous stage's loads: no heat rates
        // (its temperatures are the start's).
        let rates = rows.iter().any(|p| p.heat_w != 0.0);
        self.times_s.push(time_s);
        self.net_w.push(if rates { net } else { f64::NAN });
        self.layer_w.push(
            lw.iter()
                .zip(&ln)
                .map(|(w, &n)| {
                    if n > 0 && rates {
                        w / n as f64
                    } else {
                        f64::NAN
                    }
                })
                .collect(),
        );
        for l in 0..layers {
            let m = |j: usize| {
                if tn[l][j] > 0 {
                    tk[l][j] / tn[l][j] as f64
                } else {
                    f64::NAN
                }
            };
            self.edge_k[l].push(m(0));
            self.centre_k[l].push(m(1));
        }
    }
}

/// The particle rows of trace.csv with t in [t0, t1] (1 ns slack), by record time (its bits:
/// the times are positive, so their bits sort as they do).
fn read_trace(path: &Path, t0: f64, t1: f64) -> anyhow::Result<BTreeMap<u64, Vec<Row>>> {
    let text = std::fs::read_to_string(path).with_context(|| {
        format!(
            "{}: no trace (set output.trace_every_steps for the heat analysis)",
            path.display()
        )
    })?;
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap_or("").split(',').collect();
    let col = |n: &str| {
        header
            .iter()
            .position(|h| *h == n)
            .with_context(|| format!("{}: no column {n}", path.display()))
    };
    let (ct, ck, ci) = (col("t_s")?, col("kind")?, col("id")?);
    let (cx, cy, cz) = (col("x_m")?, col("y_m")?, col("z_m")?);
    let (cte, ch) = (col("temperature_k")?, col("heat_w")?);
    let mut out: BTreeMap<u64, Vec<Row>> = BTreeMap::new();
    for (n, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        if f.get(ck) != Some(&"particle") {
            continue;
        }
        let num = |c: usize| -> anyhow::Result<f64> {
            f.get(c)
                .and_then(|v| v.parse::<f64>().ok())
                .with_context(|| {
                    format!(
                        "{}: line {}: bad column {}",
                        path.display(),
                        n + 2,
                        header[c]
                    )
                })
        };
        let t = num(ct)?;
        if t < t0 - 1e-9 || t > t1 + 1e-9 {
            continue;
        }
        out.entry(t.to_bits()).or_default().push(Row {
            id: num(ci)? as u32,
            pos: [num(cx)?, num(cy)?, num(cz)?],
            temp: num(cte)?,
            heat_w: num(ch)?,
        });
    }
    Ok(out)
}

/// One of the study's heat findings, with our numbers.
#[derive(Clone, Debug)]
pub struct HeatFinding {
    pub finding: &'static str,
    pub ok: bool,
    pub ours: String,
}

/// The three heat findings (docs/procedure.md 3) from an analysed heat stage.
pub fn findings(a: &HeatAnalysis) -> anyhow::Result<Vec<HeatFinding>> {
    let rated = a.rated();
    if rated.len() < 2 {
        bail!("the heat stage has fewer than two records with heat rates");
    }
    Ok(vec![
        edge_finding(a),
        rate_finding(a, &rated),
        max_finding(a, &rated),
    ])
}

/// The heights of layer `l`, mm.
fn layer_mm(a: &HeatAnalysis, l: usize) -> (f64, f64) {
    (l as f64 * a.layer_m * 1e3, (l + 1) as f64 * a.layer_m * 1e3)
}

/// Edge against centre: the edge's lead in mean temperature rise, over the stage's records.
fn edge_finding(a: &HeatAnalysis) -> HeatFinding {
    let mm = |l: usize| layer_mm(a, l);
    let compared = a.compared_layers();
    let mut ahead = 0;
    let mut pooled = 0.0;
    let mut parts = Vec::new();
    for &l in &compared {
        let lead: Vec<f64> = (0..a.times_s.len())
            .map(|k| {
                let (e, c) = a.rises(l, k);
                e - c
            })
            .collect();
        let mean_lead = lead.iter().sum::<f64>() / lead.len() as f64;
        let (k_max, max_lead) =
            lead.iter().enumerate().fold(
                (0, 0.0f64),
                |b, (k, &d)| {
                    if d.abs() > b.1.abs() {
                        (k, d)
                    } else {
                        b
                    }
                },
            );
        if mean_lead > 0.0 {
            ahead += 1;
        }
        pooled += mean_lead;
        let (z0, z1) = mm(l);
        parts.push(format!(
            "layer {l} (z {z0:.0}-{z1:.0} mm, {} edge / {} centre): the edge's rise {:+.1} K against the centre's on average, {max_lead:+.1} K at most (after {:.0} s)",
            a.edge_counts[l].0, a.edge_counts[l].1, mean_lead, a.times_s[k_max]
        ));
    }
    HeatFinding {
        finding: "Edge particles heat faster than central ones at the same height.",
        ok: !compared.is_empty() && 2 * ahead > compared.len() && pooled > 0.0,
        ours: if compared.is_empty() {
            "no layer has two edge and two centre particles".into()
        } else {
            format!(
                "over {:.0} s of heating, {}; the edge leads in {ahead} of {} layers",
                a.times_s.last().unwrap(),
                parts.join("; "),
                compared.len()
            )
        },
    }
}

/// The net heat rate over time: from the first rated record to the last, against its peak.
fn rate_finding(a: &HeatAnalysis, rated: &[usize]) -> HeatFinding {
    let (k0, k1) = (rated[0], *rated.last().unwrap());
    let peak = rated
        .iter()
        .map(|&k| a.net_w[k])
        .fold(f64::NEG_INFINITY, f64::max);
    let (q0, q1) = (a.net_w[k0], a.net_w[k1]);
    HeatFinding {
        finding: "The net heat rate falls over time.",
        ok: q1 < q0 && q1 < 0.5 * peak,
        ours: format!(
            "the heat the base gives the heap goes from {q0:.3} W after {:.0} s to {q1:.3} W after {:.0} s ({:.0}% of its peak {peak:.3} W)",
            a.times_s[k0],
            a.times_s[k1],
            100.0 * q1 / peak
        ),
    }
}

/// Where the largest net heat rate is, record by record.
fn max_finding(a: &HeatAnalysis, rated: &[usize]) -> HeatFinding {
    let (k0, k1) = (rated[0], *rated.last().unwrap());
    let layers = a.layer_counts.len();
    let mm = |l: usize| layer_mm(a, l);
    let mut moves = Vec::new();
    let mut last = usize::MAX;
    for &k in rated {
        let l = a.max_layer(k);
        if l != last {
            moves.push(format!("layer {l} from {:.0} s", a.times_s[k]));
            last = l;
        }
    }
    let (l0, l1) = (a.max_layer(k0), a.max_layer(k1));
    let top = layers.saturating_sub(1);
    HeatFinding {
        finding: "The maximum of the net heat rate moves from the bottom of the heap to the top.",
        ok: l0 == 0 && l1 > l0 && l1 + 1 >= top,
        ours: format!(
            "the layer with the largest mean net heat rate per particle (of {layers}, layer {top} the top at z {:.0}-{:.0} mm): {}",
            mm(top).0,
            mm(top).1,
            moves.join(", ")
        ),
    }
}
