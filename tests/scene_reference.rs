//! The scene reference cannot drift: `docs/scene.md`'s generated part is what
//! `repose::scene::reference` makes from the schema's doc comments now, and it lists every
//! field the schema accepts (found here by walking the JSON schema, apart from the
//! generator's own walk).
//!
//! After changing a scene field or its doc comment, regenerate the page with
//! `UPDATE_DOCS=1 scripts/test --test scene_reference` and commit it with the change.

use std::path::PathBuf;

use repose::scene::reference::{self, BEGIN, END};
use serde_json::Value;

const REGENERATE: &str = "UPDATE_DOCS=1 scripts/test --test scene_reference";

fn page() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("docs/scene.md")
}

/// The byte range of the generated part: after the BEGIN line, up to the END line.
fn generated_range(text: &str) -> std::ops::Range<usize> {
    let begin = text
        .find(BEGIN)
        .map(|b| b + BEGIN.len() + 1)
        .unwrap_or_else(|| panic!("docs/scene.md has no line\n{BEGIN}\n(and {END} after it)"));
    let end = text[begin.min(text.len())..]
        .find(END)
        .map(|e| begin + e)
        .unwrap_or_else(|| panic!("docs/scene.md has no line {END} after {BEGIN}"));
    begin..end
}

#[test]
fn docs_scene_md_is_what_the_schema_generates() {
    let path = page();
    let text = std::fs::read_to_string(&path).expect("docs/scene.md");
    let range = generated_range(&text);
    let now = reference::markdown();
    if text[range.clone()] == now {
        return;
    }
    if std::env::var_os("UPDATE_DOCS").is_some_and(|v| v == "1") {
        let new = format!("{}{now}{}", &text[..range.start], &text[range.end..]);
        let tmp = path.with_extension("md.tmp");
        std::fs::write(&tmp, new).unwrap();
        std::fs::rename(&tmp, &path).unwrap();
        eprintln!("rewrote docs/scene.md from the scene schema");
        return;
    }
    let old = &text[range];
    let (line, was, is) = old
        .lines()
        .zip(now.lines())
        .enumerate()
        .find(|(_, (a, b))| a != b)
        .map(|(i, (a, b))| (i + 1, a.to_string(), b.to_string()))
        .unwrap_or((
            old.lines().count().min(now.lines().count()) + 1,
            "".into(),
            "".into(),
        ));
    panic!(
        "docs/scene.md is out of date with the scene schema (src/scene/schema.rs, view.rs).\n\
         First difference, line {line} of the generated part:\n  page:   {was}\n  schema: {is}\n\
         Regenerate it with:\n  {REGENERATE}"
    );
}

/// Every path the schema accepts, `--set` style (`materials.NAME.x`, `planes.N.x`), with
/// whether it is a table.
fn walk(defs: &Value, v: &Value, path: &str, out: &mut Vec<(String, bool)>) {
    let v = deref(defs, v);
    if let Some(variants) = v.get("oneOf").and_then(Value::as_array) {
        for variant in variants {
            walk(defs, variant, path, out);
        }
    }
    let Some(props) = v.get("properties").and_then(Value::as_object) else {
        return;
    };
    for (key, p) in props {
        let here = if path.is_empty() {
            key.clone()
        } else {
            format!("{path}.{key}")
        };
        let t = deref(defs, p);
        let map = t.get("additionalProperties").filter(|a| a.is_object());
        let items = t.get("items").map(|i| deref(defs, i));
        let is_table = |x: &Value| {
            x.get("properties").is_some()
                || x.get("oneOf")
                    .is_some_and(|o| o[0].get("properties").is_some())
        };
        if t.get("properties").is_some() {
            out.push((here.clone(), true));
            walk(defs, t, &here, out);
        } else if let Some(m) = map.filter(|m| is_table(deref(defs, m))) {
            out.push((here.clone(), true));
            walk(defs, m, &format!("{here}.NAME"), out);
        } else if let Some(i) = items.filter(|i| is_table(i)) {
            out.push((here.clone(), true));
            walk(defs, i, &format!("{here}.N"), out);
        } else {
            out.push((here, false));
        }
    }
}

fn deref<'a>(defs: &'a Value, v: &'a Value) -> &'a Value {
    if let Some(r) = v.get("$ref").and_then(Value::as_str) {
        return deref(defs, &defs[r.trim_start_matches("#/$defs/")]);
    }
    if let Some(any) = v.get("anyOf").and_then(Value::as_array) {
        if let Some(x) = any.iter().find(|a| a["type"] != "null") {
            return deref(defs, x);
        }
    }
    v
}

#[test]
fn docs_scene_md_lists_every_field_the_schema_accepts() {
    let text = std::fs::read_to_string(page()).expect("docs/scene.md");
    let generated = &text[generated_range(&text)];
    let schema = reference::schema();
    let mut paths = Vec::new();
    walk(&schema["$defs"], &schema, "", &mut paths);
    assert!(
        paths
            .iter()
            .any(|(p, _)| p == "materials.NAME.poisson_ratio")
            && paths.iter().any(|(p, _)| p == "stages.N.hold_s")
            && paths.len() > 80,
        "the walk found too little: {paths:?}"
    );
    let missing: Vec<&String> = paths
        .iter()
        .filter(|(p, table)| {
            if *table {
                !generated.contains(&format!("[{p}"))
            } else {
                !generated.contains(&format!("| `{p}` |"))
            }
        })
        .map(|(p, _)| p)
        .collect();
    assert!(
        missing.is_empty(),
        "docs/scene.md does not list {missing:?}; regenerate it with {REGENERATE}"
    );
}
