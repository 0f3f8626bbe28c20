//! A scene's identity, carried by its checkpoints: the resolved physics and geometry as
//! JSON (everything but the fields in [`NOT_PHYSICS`], which change how a state is looked
//! at, not the state) and a CRC-32 of that JSON. `repose render` compares a checkpoint's
//! with the scene it is given and names the fields that differ.

use serde::{Deserialize, Serialize};

use super::SimParams;

/// The resolved fields a checkpoint's state does not depend on: the scene's name and how it
/// is rendered, measured and written (so `repose render --set render.colour_by=speed`
/// renders a run's checkpoint).
pub const NOT_PHYSICS: [&str; 4] = ["name", "render", "measure", "output"];

/// The physics and geometry of a resolved scene, and their hash.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SceneIdentity {
    /// `crc32:` and eight hex digits, of `physics` as compact JSON (keys sorted).
    pub hash: String,
    /// The resolved parameters (SI units) less [`NOT_PHYSICS`].
    pub physics: serde_json::Value,
}

impl SimParams {
    /// This scene's identity. Take it from the parameters as resolved, before a run's
    /// stages switch heat on and off.
    pub fn identity(&self) -> SceneIdentity {
        let mut physics = serde_json::to_value(self).unwrap_or(serde_json::Value::Null);
        if let Some(map) = physics.as_object_mut() {
            for k in NOT_PHYSICS {
                map.remove(k);
            }
        }
        let text = physics.to_string();
        SceneIdentity {
            hash: format!("crc32:{:08x}", crc32fast::hash(text.as_bytes())),
            physics,
        }
    }
}

impl SceneIdentity {
    /// The fields that differ, as `path: this A, other B`, the first `max` in path order
    /// (and a count of the rest).
    pub fn differences(&self, other: &SceneIdentity, max: usize) -> Vec<String> {
        let mut a = Vec::new();
        let mut b = Vec::new();
        flatten("", &self.physics, &mut a);
        flatten("", &other.physics, &mut b);
        let a: std::collections::BTreeMap<_, _> = a.into_iter().collect();
        let b: std::collections::BTreeMap<_, _> = b.into_iter().collect();
        let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
        keys.sort();
        keys.dedup();
        let none = "(none)".to_string();
        let diff: Vec<String> = keys
            .into_iter()
            .filter(|k| a.get(*k) != b.get(*k))
            .map(|k| {
                format!(
                    "{k}: {} against {}",
                    a.get(k).unwrap_or(&none),
                    b.get(k).unwrap_or(&none)
                )
            })
            .collect();
        let mut out: Vec<String> = diff.iter().take(max).cloned().collect();
        if diff.len() > max {
            out.push(format!("and {} more", diff.len() - max));
        }
        out
    }
}

/// Leaves of a JSON tree as (dotted path, value as text).
fn flatten(prefix: &str, v: &serde_json::Value, out: &mut Vec<(String, String)>) {
    let join = |k: &str| {
        if prefix.is_empty() {
            k.to_string()
        } else {
            format!("{prefix}.{k}")
        }
    };
    match v {
        serde_json::Value::Object(m) => m.iter().for_each(|(k, v)| flatten(&join(k), v, out)),
        serde_json::Value::Array(xs) if !xs.iter().all(|x| x.is_number()) => xs
            .iter()
            .enumerate()
            .for_each(|(i, x)| flatten(&join(&i.to_string()), x, out)),
        _ => out.push((prefix.to_string(), v.to_string())),
    }
}
