//! The re-measures as rows of the reference's runs, for the analysis: each run's row with
//! the angles and the wall time of the variant's measurement.

use std::path::Path;

use serde_json::Value;

use super::{read, values, variant_path, Remeasure};
use crate::tradeoff::{Knob, Reference};

/// The reference rows (`sweep::collect` of `DIR/reference/`) as each variant of `knob`
/// re-measured them, by the variant's value: angles from the re-measure, wall time the
/// reference run's minus its own measuring time plus the re-measure's; a reference run that
/// failed stays failed, one not re-measured is missing. Variants not measured yet are left
/// out.
pub fn variant_rows(
    dir: &Path,
    r: &Reference,
    knob: Knob,
    reference: &[Value],
) -> anyhow::Result<Vec<(f64, Vec<Value>)>> {
    let own_path = dir.join(knob.name()).join("reference.json");
    if !own_path.exists() {
        return Ok(vec![]);
    }
    let own: Remeasure = read(&own_path)?;
    let mut out = Vec::new();
    for v in values(knob, r) {
        let path = variant_path(dir, knob, v);
        if !path.exists() {
            continue;
        }
        let f: Remeasure = read(&path)?;
        let rows = reference.iter().map(|row| joined(row, &own, &f)).collect();
        out.push((v, rows));
    }
    Ok(out)
}

/// One reference row as the re-measure `f` saw it (`own`: the reference's own re-measure).
fn joined(row: &Value, own: &Remeasure, f: &Remeasure) -> Value {
    let mut row = row.clone();
    if row["status"] != "done" {
        return row;
    }
    let key = row["run"].as_str().unwrap_or_default().to_string();
    let Value::Object(map) = &mut row else {
        return row;
    };
    // The per-view angles are the reference's: not this measurement's.
    map.remove("azimuths");
    match (f.run(&key), own.run(&key)) {
        (Some(m), Some(o)) if m.error.is_none() && o.error.is_none() => {
            let wall = map
                .get("wall_s")
                .and_then(Value::as_f64)
                .unwrap_or(f64::NAN);
            let set = |map: &mut serde_json::Map<String, Value>, k: &str, v: Option<f64>| {
                map.insert(k.into(), v.map_or(Value::Null, Value::from));
            };
            set(map, "angle_deg", m.angle_deg);
            set(map, "angle_spread_deg", m.angle_spread_deg);
            set(map, "angle_profile_deg", m.angle_profile_deg);
            set(map, "angle_profile_spread_deg", m.angle_profile_spread_deg);
            set(
                map,
                "angle_pixel_sensitivity_deg",
                m.angle_pixel_sensitivity_deg,
            );
            set(map, "reference_wall_s", Some(wall));
            set(map, "reference_measure_s", Some(o.measure_s));
            set(map, "measure_s", Some(m.measure_s));
            set(map, "wall_s", Some(wall - o.measure_s + m.measure_s));
            set(map, "pixel_mm", Some(f.pixel_mm));
            map.insert("measure_azimuths".into(), Value::from(f.azimuths));
        }
        (Some(m), _) if m.error.is_some() => {
            map.insert("status".into(), Value::from("failed"));
            map.insert("error".into(), Value::from(m.error.clone()));
        }
        _ => {
            map.insert("status".into(), Value::from("missing"));
        }
    }
    row
}
