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

/// The generated rows: (field, default column, description).
fn rows(markdown: &str) -> Vec<(String, String, String)> {
    markdown
        .lines()
        .filter(|l| l.starts_with("| `"))
        .filter_map(|l| {
            let cells: Vec<&str> = l.trim_matches('|').split(" | ").collect();
            (cells.len() == 4).then(|| {
                let c = |i: usize| cells[i].trim().to_string();
                (c(0), c(2), c(3))
            })
        })
        .collect()
}

/// A description that says "Default X" (not "Default: ..." nor "Default `NAME` = ...") where
/// the default column already gives X: the default is said twice and can drift.
fn restated_default(default: &str, description: &str) -> bool {
    default != "none"
        && description.match_indices("Default ").any(|(at, m)| {
            let rest = &description[at + m.len()..];
            !rest.starts_with(':') && !rest.starts_with("`DEFAULT_")
        })
}

#[test]
fn no_description_restates_its_default() {
    let now = reference::markdown();
    let all = rows(&now);
    assert!(
        all.len() > 60,
        "only {} rows read: is the parser right?",
        all.len()
    );
    let twice: Vec<String> = all
        .iter()
        .filter(|(_, d, text)| restated_default(d, text))
        .map(|(f, d, text)| format!("{f} (default column {d}): {text}"))
        .collect();
    assert!(
        twice.is_empty(),
        "descriptions that say their default again (the column gives it; drop it from the doc \
         comment):\n{}",
        twice.join("\n")
    );
    assert!(restated_default("0.3", "In [0, 1]. Default 0.3."));
    assert!(!restated_default(
        "none",
        "Default `wall`, else `particle`."
    ));
    assert!(!restated_default("false", "Default: every stage."));
}

/// A limit or default a constant holds reaches the reference only through its constant (a
/// doc comment's [`NAME`] link, written `NAME` = value): the value written out by hand would
/// not follow the constant when it changes. Single digits (MIN_FOV_DEG's 1) and a half
/// (MAX_DRUM_FILL_FRACTION's 0.5; the Poisson ratio's bound and the 1/2 of a kinetic energy
/// are written 0.5 too) are too common in prose to tell apart and are left out.
#[test]
fn constants_reach_the_reference_through_their_names() {
    let now = reference::markdown();
    let mut by_hand = Vec::new();
    for (f, _, text) in rows(&now) {
        for (name, value) in reference::CONSTANTS {
            let linked = format!("`{name}` = {value}");
            let rest = text.replace(&linked, "");
            let mentions = [format!("{value}"), format!("{value:e}")];
            if mentions[0].len() < 2 || value == 0.5 {
                continue;
            }
            let hit = mentions.iter().find(|v| {
                rest.match_indices(v.as_str()).any(|(at, m)| {
                    let digit = |c: Option<char>| c.is_some_and(|c| c.is_ascii_digit() || c == '.');
                    !digit(rest[..at].chars().next_back())
                        && !digit(rest[at + m.len()..].chars().next())
                })
            });
            if let Some(v) = hit {
                by_hand.push(format!("{f}: {v} written by hand (it is {name})"));
            }
        }
    }
    // The links themselves made it through.
    assert!(
        now.contains("`MAX_TEMPERATURE_K` = 10000"),
        "the constants' links are not expanded"
    );
    assert!(
        by_hand.is_empty(),
        "values of named constants written out in doc comments (link the constant \
         instead, and list it in reference::CONSTANTS):\n{}",
        by_hand.join("\n")
    );
}
