//! The report's section on a heat run: what was analysed ([`crate::study::heat`]), its
//! charts (the net heat rate, the rate by layer, the edge and centre temperatures) and the
//! three heat findings.

use std::fmt::Write as _;
use std::path::Path;

use super::super::charts::{self, Series, Style};
use super::super::heat::{self, HeatAnalysis};
use super::Report;
use crate::output;
use crate::sweep;

/// The heat section of the heat run in `d`: its charts into `out`, its findings.
pub(super) fn section(d: &Path, out: &Path, rep: &mut Report) -> anyhow::Result<()> {
    let a = heat::analyse(d)?;
    let name = d
        .file_name()
        .map_or("heat".into(), |n| n.to_string_lossy().to_string());
    writeln!(rep.body, "## Heat: `{}`\n", d.display())?;
    writeln!(
        rep.body,
        "Stage `{}` from t = {:.4} s, heating times x {} (`physics.heat_time_scale`); the heap in layers {:.0} mm high above the base, each split at r_layer / sqrt 2 into an edge and a centre of equal area ({} particles per layer from the bottom: {}).\n",
        a.stage,
        a.start_s,
        sweep::toml_number(a.time_scale),
        a.layer_m * 1e3,
        a.layer_counts.iter().sum::<usize>(),
        a.layer_counts.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
    )?;
    let pngs = heat_charts(&a, &name, out)?;
    for f in heat::findings(&a)? {
        writeln!(rep.body, "Study: {} Ours: {}.\n", f.finding, f.ours)?;
        rep.finding(f.finding, f.ok, f.ours);
    }
    writeln!(
        rep.body,
        "![net heat rate]({}) ![heat rate by layer]({})",
        pngs.net, pngs.layers
    )?;
    if let Some(edge) = &pngs.edge {
        writeln!(rep.body, "![edge and centre]({edge})")?;
    }
    if d.join("temperature.png").exists() {
        let to = format!("{name}-temperature.png");
        output::write_atomic(&out.join(&to), &std::fs::read(d.join("temperature.png"))?)?;
        writeln!(rep.body, "![temperature, half section]({to})")?;
    }
    writeln!(rep.body)?;
    Ok(())
}

/// The heat charts' file names (the edge chart when a layer has both parts to compare).
struct HeatPngs {
    net: String,
    layers: String,
    edge: Option<String>,
}

/// Draw the heat charts of `a` into `out`, named after the run `name`.
fn heat_charts(a: &HeatAnalysis, name: &str, out: &Path) -> anyhow::Result<HeatPngs> {
    let t = |k: usize| a.times_s[k];
    let over_time = |v: &dyn Fn(usize) -> f64| -> Vec<(f64, f64, f64)> {
        (0..a.times_s.len()).map(|k| (t(k), v(k), 0.0)).collect()
    };
    let net = format!("{name}-net-heat-rate.png");
    charts::xy_chart(
        &out.join(&net),
        "Net heat rate into the heap",
        "heating time (s)",
        "net heat rate (W)",
        &[Series {
            label: "repose: sum of the particles' net heat rates".into(),
            style: Style::Line,
            points: over_time(&|k| a.net_w[k]),
        }],
        false,
    )?;
    let layer_series: Vec<Series> = (0..a.layer_counts.len())
        .map(|l| Series {
            label: format!(
                "layer {l}: z {:.0}-{:.0} mm ({} particles)",
                l as f64 * a.layer_m * 1e3,
                (l + 1) as f64 * a.layer_m * 1e3,
                a.layer_counts[l]
            ),
            style: Style::Line,
            points: over_time(&|k| 1e3 * a.layer_w[k][l]),
        })
        .collect();
    let layers = format!("{name}-layer-heat-rate.png");
    charts::xy_chart(
        &out.join(&layers),
        "Mean net heat rate per particle, by layer",
        "heating time (s)",
        "net heat rate per particle (mW)",
        &layer_series,
        false,
    )?;
    let mut edge_series = Vec::new();
    for l in a.compared_layers().into_iter().take(2) {
        for (what, v, style) in [
            ("edge", &a.edge_k[l], Style::Line),
            ("centre", &a.centre_k[l], Style::DashedLine),
        ] {
            edge_series.push(Series {
                label: format!("layer {l}, {what}"),
                style,
                points: over_time(&|k| v[k]),
            });
        }
    }
    let edge = if edge_series.is_empty() {
        None
    } else {
        let png = format!("{name}-edge-centre.png");
        charts::xy_chart(
            &out.join(&png),
            "Mean temperature of the edge and the centre of the lowest layers",
            "heating time (s)",
            "temperature (K)",
            &edge_series,
            false,
        )?;
        Some(png)
    };
    Ok(HeatPngs { net, layers, edge })
}
