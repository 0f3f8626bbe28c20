//! ARCHITECTURE.md's rule "a room a newcomer can read": no file under src/ or shaders/ over
//! 600 lines, no function under src/ or shaders/ (Rust or WGSL) over 120 lines, no test file
//! over 800 lines. A file or
//! function that is over and known is listed in `KNOWN`, and the test fails when a listed
//! one has come under (so the list only shrinks).

use std::path::Path;

mod common;
use common::files::files_with_ext;

const FILE_LINES: usize = 600;
const FN_LINES: usize = 120;
const TEST_FILE_LINES: usize = 800;

/// Over the limits today, to be split (issue 12): a path, or `path::function`.
const KNOWN: &[&str] = &[];

/// The code of `text` with comments, strings and character literals blanked (so braces in
/// them do not count), line by line.
fn code_lines(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut line = String::new();
    let (mut in_str, mut in_block) = (false, 0usize);
    let c: Vec<char> = text.chars().collect();
    let mut i = 0;
    while i < c.len() {
        let ch = c[i];
        let next = c.get(i + 1).copied();
        if ch == '\n' {
            out.push(std::mem::take(&mut line));
            i += 1;
            continue;
        }
        if in_block > 0 {
            if ch == '*' && next == Some('/') {
                in_block -= 1;
                i += 2;
            } else if ch == '/' && next == Some('*') {
                in_block += 1;
                i += 2;
            } else {
                i += 1;
            }
            continue;
        }
        if in_str {
            if ch == '\\' {
                i += 2;
            } else {
                if ch == '"' {
                    in_str = false;
                }
                i += 1;
            }
            continue;
        }
        match ch {
            '/' if next == Some('/') => {
                while i < c.len() && c[i] != '\n' {
                    i += 1;
                }
            }
            '/' if next == Some('*') => {
                in_block = 1;
                i += 2;
            }
            '"' => {
                in_str = true;
                line.push('"');
                i += 1;
            }
            // A character literal ('x', '\n', '{'); a lifetime ('a) has no closing quote.
            '\'' if next == Some('\\') => {
                let end = (i + 2..c.len()).find(|&k| c[k] == '\'').unwrap_or(i + 1);
                i = end + 1;
            }
            '\'' if c.get(i + 2) == Some(&'\'') => i += 3,
            _ => {
                line.push(ch);
                i += 1;
            }
        }
    }
    out.push(line);
    out
}

/// A line that starts a function item: its name.
fn fn_name(line: &str) -> Option<&str> {
    let mut s = line.trim_start();
    for p in [
        "pub(crate) ",
        "pub(super) ",
        "pub ",
        "const ",
        "async ",
        "unsafe ",
    ] {
        s = s.strip_prefix(p).unwrap_or(s);
    }
    let rest = s.strip_prefix("fn ")?;
    let end = rest
        .find(|c: char| !(c.is_alphanumeric() || c == '_'))
        .unwrap_or(rest.len());
    Some(&rest[..end])
}

/// Every function of a file longer than `limit` lines, as (name, lines).
fn long_functions(text: &str, limit: usize) -> Vec<(String, usize)> {
    let lines = code_lines(text);
    let mut long = Vec::new();
    for (i, l) in lines.iter().enumerate() {
        let Some(name) = fn_name(l) else { continue };
        let (mut depth, mut opened) = (0i64, false);
        for (j, m) in lines.iter().enumerate().skip(i) {
            for ch in m.chars() {
                match ch {
                    '{' => {
                        depth += 1;
                        opened = true;
                    }
                    '}' => depth -= 1,
                    ';' if !opened => depth = i64::MIN,
                    _ => {}
                }
            }
            if depth == i64::MIN {
                break; // a declaration without a body
            }
            if opened && depth == 0 {
                if j - i + 1 > limit {
                    long.push((name.to_string(), j - i + 1));
                }
                break;
            }
        }
    }
    long
}

#[test]
fn the_function_scan_finds_bodies_and_skips_strings() {
    let text = "fn a() {\n    let s = \"}}\";\n    let c = '}';\n    // }\n    x\n}\n\
                trait T { fn b(&self); }\nfn c<'a>(x: &'a str) {\n\n\n}\n";
    assert_eq!(
        long_functions(text, 3),
        vec![("a".to_string(), 6), ("c".to_string(), 4)]
    );
    // WGSL: an entry point under its attributes, a helper, a struct (not a function).
    let wgsl = "@compute @workgroup_size(64)\nfn k(@builtin(global_invocation_id) g: vec3<u32>) {\n\
                // }\n    let x = 1u;\n}\nstruct S {\n    a: f32,\n\n\n}\nfn h() -> f32 {\n    return 1.0;\n}\n";
    assert_eq!(
        long_functions(wgsl, 2),
        vec![("k".to_string(), 4), ("h".to_string(), 3)]
    );
}

#[test]
fn no_room_is_over_its_size() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut over = Vec::new();
    let mut checked = 0;
    let rel = |p: &Path| p.strip_prefix(root).unwrap().display().to_string();
    for (dir, ext, limit) in [
        ("src", "rs", FILE_LINES),
        ("shaders", "wgsl", FILE_LINES),
        ("tests", "rs", TEST_FILE_LINES),
    ] {
        for f in files_with_ext(&root.join(dir), ext) {
            let text = std::fs::read_to_string(&f).unwrap();
            let n = text.lines().count();
            checked += 1;
            if n > limit {
                over.push((rel(&f), format!("{n} lines (limit {limit})")));
            }
            if dir != "tests" {
                for (name, len) in long_functions(&text, FN_LINES) {
                    over.push((
                        format!("{}::{name}", rel(&f)),
                        format!("{len} lines (limit {FN_LINES})"),
                    ));
                }
            }
        }
    }
    assert!(
        checked > 100,
        "only {checked} files found: is the scan right?"
    );
    let unknown: Vec<String> = over
        .iter()
        .filter(|(w, _)| !KNOWN.contains(&w.as_str()))
        .map(|(w, n)| format!("{w}: {n}"))
        .collect();
    let mended: Vec<&&str> = KNOWN
        .iter()
        .filter(|k| !over.iter().any(|(w, _)| w == **k))
        .collect();
    assert!(
        unknown.is_empty(),
        "over the size limits (split them by idea; see ARCHITECTURE.md):\n{}",
        unknown.join("\n")
    );
    assert!(
        mended.is_empty(),
        "now within the limits: take them off KNOWN in tests/sizes.rs: {mended:?}"
    );
}
