//! Scene files: TOML (serde, unknown fields rejected) -> validated [`SimParams`] in SI units.
//!
//! Every field carries its unit in its name (`_m`, `_s`, `_pa`, ...) and documents its default.
//! Material defaults are the study's Table 1 (docs/procedure.md 3), so a scene states only what
//! differs.
//! Errors name the file, the line (when it can be found), the field and the allowed range.

mod bodies;
mod drum;
mod identity;
mod material;
mod overrides;
pub mod reference;
mod resolve;
mod resolved;
mod schema;
mod view;
pub use bodies::{
    COLUMN_PACKING_FRACTION, DEFAULT_DIAMETER_M, MAX_FILL_COUNT, MAX_LOOSE_PACKING_FRACTION,
    MAX_START_SPEED_M_S, MAX_TEMPERATURE_K,
};
pub use drum::{Drum, MAX_DRUM_FILL_FRACTION, MAX_DRUM_FROUDE, MIN_DRUM_DIAMETERS};
pub use identity::{SceneIdentity, NOT_PHYSICS};
pub use material::{beta_of, rayleigh_time, MaterialParams, PairParams};
pub use overrides::apply_set;
use overrides::{field_at, locate_path, named_field};
pub use resolved::*;
pub use schema::*;
pub use view::*;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// A scene error: the file, the line when known, the field and what is allowed.
#[derive(Debug, thiserror::Error)]
#[error("{file}{line}: {field}: {message}", line = match .line { Some(l) => format!(":{l}"), None => String::new() })]
pub struct SceneError {
    pub file: String,
    pub line: Option<usize>,
    pub field: String,
    pub message: String,
}

/// The largest scene file read, bytes (64 MiB: half a million explicit particles). A larger
/// file, or a stream that does not end, is refused before it is parsed.
pub const MAX_SCENE_BYTES: u64 = 64 << 20;

/// Load a scene file, apply `--set path=value` overrides, parse and validate.
pub fn load(path: &Path, sets: &[String]) -> Result<(Scene, SimParams), SceneError> {
    let fail = |message: String| SceneError {
        file: path.display().to_string(),
        line: None,
        field: "(file)".into(),
        message,
    };
    let text =
        read_bounded(path, MAX_SCENE_BYTES).map_err(|e| fail(format!("cannot read: {e}")))?;
    load_str(&text, &path.display().to_string(), sets)
}

/// A text file's contents, refused (as an `InvalidData` error naming the limit) past
/// `max_bytes`; the bound holds for pipes and devices, whose size is not known beforehand.
pub fn read_bounded(path: &Path, max_bytes: u64) -> std::io::Result<String> {
    use std::io::Read;
    let mut text = String::new();
    std::fs::File::open(path)?
        .take(max_bytes + 1)
        .read_to_string(&mut text)?;
    if text.len() as u64 > max_bytes {
        return Err(std::io::Error::new(
            std::io::ErrorKind::InvalidData,
            format!("larger than {} MiB, the most read", max_bytes >> 20),
        ));
    }
    Ok(text)
}

/// As [`load`], from text; `file` names it in errors.
pub fn load_str(text: &str, file: &str, sets: &[String]) -> Result<(Scene, SimParams), SceneError> {
    let err = |line: Option<usize>, field: &str, message: String| SceneError {
        file: file.to_string(),
        line,
        field: field.to_string(),
        message,
    };
    let line_of = |offset: usize| text[..offset.min(text.len())].matches('\n').count() + 1;
    let mut value: toml::Value = toml::from_str(text).map_err(|e| {
        let line = e.span().map(|s| line_of(s.start));
        let mut message = e.message().to_string();
        // The parser gives no message for some characters (a NUL in a comment): name it.
        if message.is_empty() {
            let at = e.span().map_or(0, |s| s.start).min(text.len());
            let c = text.get(at..).and_then(|t| t.chars().next());
            message = match c {
                Some(c) => format!("the character {c:?} is not allowed here"),
                None => "the file ends too soon".into(),
            };
        }
        err(line, "(syntax)", message)
    })?;
    for s in sets {
        apply_set(&mut value, s).map_err(|m| {
            let path = s.split('=').next().unwrap_or(s).trim();
            err(
                None,
                if path.is_empty() { s } else { path },
                format!("--set {s}: {m}"),
            )
        })?;
    }
    let scene: Scene = value.try_into().map_err(|e: toml::de::Error| {
        if let Some((set, why)) = failing_set(text, sets) {
            let path = set.split('=').next().unwrap_or(set).trim();
            return err(None, path, format!("--set {set}: {why}{}", one_of(path)));
        }
        let msg = e.message().to_string();
        // The tree has no spans; the same error from the text alone does (unless --set
        // caused it). Name the field by the line and the table it sits in.
        let span = toml::from_str::<Scene>(text)
            .err()
            .filter(|e2| e2.message() == e.message())
            .and_then(|e2| e2.span());
        match span {
            Some(sp) => {
                let (line, field) = failing_stage(text, &msg).unwrap_or_else(|| {
                    let line = line_of(sp.start);
                    (line, field_at(text, line, &msg))
                });
                let msg = if msg.contains("expected one of") {
                    msg
                } else {
                    format!("{msg}{}", one_of(&field))
                };
                err(Some(line), &field, msg)
            }
            None => err(None, &named_field(&msg).unwrap_or("(scene)".into()), msg),
        }
    })?;
    let params = SimParams::resolve(&scene).map_err(|(field, message)| {
        let line = if sets
            .iter()
            .any(|s| s.split('=').next().map(str::trim) == Some(field.as_str()))
        {
            None
        } else {
            locate_path(text, &field)
        };
        err(line, &field, message)
    })?;
    Ok((scene, params))
}

/// A stage's own error (its line and `stages.N.field`): toml's span for an error inside an
/// array of tagged tables covers the array from its first table, so the field was named in
/// the first stage (`stages.0.max_time_s` for a `max_time_s` under the second).
fn failing_stage(text: &str, msg: &str) -> Option<(usize, String)> {
    let value: toml::Value = toml::from_str(text).ok()?;
    let stages = value.get("stages")?.as_array()?;
    let i = stages.iter().position(|st| {
        st.clone()
            .try_into::<Stage>()
            .is_err_and(|e| e.message() == msg)
    })?;
    let field = match named_field(msg) {
        Some(k) => format!("stages.{i}.{k}"),
        None if msg.starts_with("unknown variant") => format!("stages.{i}.kind"),
        None => format!("stages.{i}"),
    };
    let line =
        locate_path(text, &field).or_else(|| locate_path(text, &format!("stages.{i}.kind")))?;
    Some((line, field))
}

/// ` (one of: a, b, c)` for a field that takes one of a set of names, else nothing (serde's
/// "expected string only" for `fill.packing=3` named none of them).
fn one_of(field: &str) -> String {
    let allowed = reference::allowed_values(field);
    if allowed.is_empty() {
        String::new()
    } else {
        format!(" (one of: {})", allowed.join(", "))
    }
}

/// When an override makes the scene fail (or fail otherwise than the file alone does, when
/// the file is no scene either: serde names the first bad field it meets): the first `--set`
/// after which it does and serde's message (the value and the type it expected). The file
/// is parsed again only on this error path.
fn failing_set<'a>(text: &str, sets: &'a [String]) -> Option<(&'a str, String)> {
    let mut value: toml::Value = toml::from_str(text).ok()?;
    let why = |v: &toml::Value| {
        v.clone()
            .try_into::<Scene>()
            .err()
            .map(|e| e.message().to_string())
    };
    let mut before = why(&value);
    for s in sets {
        apply_set(&mut value, s).ok()?;
        let now = why(&value);
        if now.is_some() && now != before {
            return now.map(|m| (s.as_str(), m));
        }
        before = now;
    }
    None
}

/// The scene path of a shipped scene, relative to the crate root.
pub fn shipped(rel: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(rel)
}
