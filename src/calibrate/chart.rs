//! `calibration.png`. One field: each seed's value and each probe's mean +- its standard
//! error against the field, the target, the line the answer is read from and the answer with
//! its 95% interval. Two fields: the probes in the plane of the two fields in the order run,
//! and the answer with its 95% interval on the second field.

use std::path::Path;

use super::{Answer, Calibration, Probe};
use crate::study::charts::{self, Series, Style};

pub fn chart(
    path: &Path,
    c: &Calibration,
    probes: &[Probe],
    answer: Option<&Answer>,
) -> anyhow::Result<()> {
    if c.vary.len() == 2 {
        return plane_chart(path, c, probes, answer);
    }
    let t = &c.targets[0];
    let mut series = vec![
        Series {
            label: "seeds".into(),
            style: Style::Dots,
            points: probes
                .iter()
                .flat_map(|p| p.points(0, 0).map(|(x, y)| (x, y, 0.0)).collect::<Vec<_>>())
                .collect(),
        },
        Series {
            label: "probe mean +- se".into(),
            style: Style::ErrorBars,
            points: probes
                .iter()
                .map(|p| (p.at[0], p.mean(0), p.se(0)))
                .collect(),
        },
    ];
    // The target across the range, or, with an answer, across a quarter of it either side
    // of the answer (the legend then finds a corner free of it).
    let (lo, hi) = (c.vary[0].lo, c.vary[0].hi);
    let (x0, x1) = answer.map_or((lo, hi), |a| {
        let q = (hi - lo) / 4.0;
        ((a.value[0] - q).max(lo), (a.value[0] + q).min(hi))
    });
    series.push(Series {
        label: format!("target {}", t.value),
        style: Style::DashedLine,
        points: vec![(x0, t.value, 0.0), (x1, t.value, 0.0)],
    });
    if let Some(a) = answer {
        let (lo, hi) = probes
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), p| {
                (l.min(p.mean(0)), h.max(p.mean(0)))
            });
        if let Some(line) = &a.line {
            let (x0, x1) = line
                .fitted_at
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &x| {
                    (l.min(x), h.max(x))
                });
            series.push(Series {
                label: "local line".into(),
                style: Style::Line,
                points: [x0, x1]
                    .iter()
                    .map(|&x| (x, line.intercept + line.slope * x, 0.0))
                    .collect(),
            });
        }
        let [ilo, ihi] = a.interval_95[0];
        series.push(Series {
            label: format!("answer {:.4}", a.value[0]),
            style: Style::Line,
            points: vec![(a.value[0], lo, 0.0), (a.value[0], hi, 0.0)],
        });
        series.push(Series {
            label: format!("95%: {ilo:.4} to {ihi:.4}"),
            style: Style::DashedLine,
            points: vec![
                (ilo, lo, 0.0),
                (ilo, hi, 0.0),
                (ihi, hi, 0.0),
                (ihi, lo, 0.0),
            ],
        });
    }
    charts::xy_chart(
        path,
        &format!("Calibration: {} against {}", t.field, c.vary[0].path),
        &c.vary[0].path,
        &t.field,
        &series,
        false,
    )
}

fn plane_chart(
    path: &Path,
    c: &Calibration,
    probes: &[Probe],
    answer: Option<&Answer>,
) -> anyhow::Result<()> {
    let pts: Vec<(f64, f64, f64)> = probes.iter().map(|p| (p.at[0], p.at[1], 0.0)).collect();
    let mut series = vec![
        Series {
            label: "probes, in order".into(),
            style: Style::Line,
            points: pts.clone(),
        },
        Series {
            label: String::new(),
            style: Style::Dots,
            points: pts,
        },
    ];
    if let Some(a) = answer {
        series.push(Series {
            label: format!("answer {:.4}, {:.4} (+- 95%)", a.value[0], a.value[1]),
            style: Style::ErrorBars,
            points: vec![(
                a.value[0],
                a.value[1],
                (a.interval_95[1][1] - a.interval_95[1][0]) / 2.0,
            )],
        });
    }
    let targets: Vec<String> = c
        .targets
        .iter()
        .map(|t| format!("{} = {}", t.field, t.value))
        .collect();
    charts::xy_chart(
        path,
        &format!("Calibration to {}", targets.join(", ")),
        &c.vary[0].path,
        &c.vary[1].path,
        &series,
        false,
    )
}
