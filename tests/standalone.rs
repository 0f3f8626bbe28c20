//! The repository stands alone: a clone holds everything its text points to.
//!
//! - No text file names a place outside the repository (`../shared`, `../.library`, `/work/`)
//!   or cites the old outside contract as `SPEC` (the physics is docs/model.md, the
//!   procedure docs/procedure.md).
//! - Every relative Markdown link of README.md, ARCHITECTURE.md and `docs/**/*.md` names a
//!   path that exists inside the repository.
//! - Every `docs/<name>.md` the code, the tests, the scripts, the shaders and the scenes
//!   mention exists.
//!
//! Each test lists every offender with its file and line.

use std::path::{Path, PathBuf};

mod common;
use common::files::files_in;

/// This file: it spells out what it looks for.
const SELF: &str = "tests/standalone.rs";

/// Folders whose text files are scanned, from the repository root.
const SCANNED_DIRS: &[&str] = &[
    "src", "shaders", "tests", "docs", "scripts", "scenes", "bench",
];
/// Single files scanned besides.
const SCANNED_FILES: &[&str] = &["README.md", "ARCHITECTURE.md"];
/// Not scanned: test inputs and golden images (data, not text that points anywhere).
const SKIPPED_DIRS: &[&str] = &["tests/data", "tests/golden"];

/// Where the code, tests, scripts, shaders and scenes may name a `docs/<name>.md`.
const MENTION_DIRS: &[&str] = &["src", "tests", "scripts", "shaders", "scenes"];

/// Places outside the repository a clone does not have.
const OUTSIDE: &[&str] = &["../shared", "../.library", "/work/"];

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `path` relative to the repository root, with forward slashes.
fn rel(path: &Path) -> String {
    let r = path.strip_prefix(root()).unwrap_or(path);
    r.to_string_lossy().replace('\\', "/")
}

/// Every file under `dir`, recursively, sorted, less the skipped folders.
fn files_under(dir: &Path) -> Vec<PathBuf> {
    let skipped = |p: &PathBuf| {
        SKIPPED_DIRS
            .iter()
            .any(|d| rel(p).starts_with(&format!("{d}/")))
    };
    files_in(dir).into_iter().filter(|p| !skipped(p)).collect()
}

/// The text of a file, or None for a binary one (a NUL byte, or not UTF-8).
fn text_of(path: &Path) -> Option<String> {
    let bytes = std::fs::read(path).ok()?;
    if bytes.contains(&0) {
        return None;
    }
    String::from_utf8(bytes).ok()
}

/// The text files of `dirs` (and `files`) with their text, this file left out.
fn texts(dirs: &[&str], files: &[&str]) -> Vec<(String, String)> {
    let mut paths = Vec::new();
    for d in dirs {
        paths.extend(files_under(&root().join(d)));
    }
    paths.extend(files.iter().map(|f| root().join(f)));
    paths
        .iter()
        .filter(|p| rel(p) != SELF)
        .filter_map(|p| Some((rel(p), text_of(p)?)))
        .collect()
}

fn is_word(c: char) -> bool {
    c.is_ascii_alphanumeric() || c == '_'
}

/// Whether `line` holds `word` as a whole word (regex `\bword\b`).
fn has_word(line: &str, word: &str) -> bool {
    line.match_indices(word).any(|(i, _)| {
        let before = line[..i].chars().next_back().is_none_or(|c| !is_word(c));
        let after = line[i + word.len()..]
            .chars()
            .next()
            .is_none_or(|c| !is_word(c));
        before && after
    })
}

/// What is wrong with one line: the outside places it names and a `SPEC` citation.
fn line_offences(line: &str) -> Vec<String> {
    let mut out: Vec<String> = OUTSIDE
        .iter()
        .filter(|p| line.contains(*p))
        .map(|p| format!("names `{p}`"))
        .collect();
    if has_word(line, "SPEC") {
        out.push("cites SPEC".into());
    }
    out
}

#[test]
fn the_word_scan_matches_whole_words_only() {
    assert!(has_word("(SPEC 1.1)", "SPEC"));
    assert!(has_word("SPEC", "SPEC"));
    assert!(has_word("SPEC's formula", "SPEC"));
    assert!(!has_word("SPECK_ROWS", "SPEC"));
    assert!(!has_word("MY_SPEC", "SPEC"));
    assert!(!has_word("the executable spec", "SPEC"));
    assert_eq!(line_offences("see ../shared/x and /work/y").len(), 2);
    assert!(line_offences("docs/model.md 1.1").is_empty());
}

#[test]
fn no_file_points_outside_the_repository_or_cites_spec() {
    let files = texts(SCANNED_DIRS, SCANNED_FILES);
    assert!(
        files.len() > 100,
        "only {} text files found: is the scan broken?",
        files.len()
    );
    let mut bad = Vec::new();
    for (path, text) in &files {
        for (i, line) in text.lines().enumerate() {
            for why in line_offences(line) {
                bad.push(format!("{path}:{}: {why}: {}", i + 1, line.trim()));
            }
        }
    }
    assert!(
        bad.is_empty(),
        "{} lines point outside the repository or cite SPEC (cite docs/model.md or \
         docs/procedure.md by section instead):\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// Markdown text with its code blanked (fenced blocks, indented blocks after a blank line,
/// inline code spans), where `[x](y)` is no link; one output line per input line.
fn prose_lines(text: &str) -> Vec<String> {
    let mut out = Vec::new();
    let (mut fenced, mut previous_blank, mut in_block) = (false, true, false);
    for line in text.lines() {
        if line.trim_start().starts_with("```") {
            fenced = !fenced;
            out.push(String::new());
            continue;
        }
        let blank = line.trim().is_empty();
        let code = line.starts_with("    ") && (previous_blank || in_block);
        in_block = code || in_block && blank;
        previous_blank = blank;
        if fenced || code {
            out.push(String::new());
            continue;
        }
        let spans = line.split('`').enumerate();
        out.push(spans.filter(|(i, _)| i % 2 == 0).map(|(_, s)| s).collect());
    }
    out
}

/// The targets of the inline links and images `[text](target)` of a Markdown text, each
/// with its line number (from 1).
fn links(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (n, line) in prose_lines(text).iter().enumerate() {
        let mut rest = line.as_str();
        while let Some(i) = rest.find("](") {
            let after = &rest[i + 2..];
            let end = after.find([')', ' ']).unwrap_or(after.len());
            out.push((n + 1, after[..end].to_string()));
            rest = &after[end..];
        }
    }
    out
}

/// Why a link target from `page` does not resolve inside the repository (None: it does, or
/// it is external or an anchor in the page).
fn broken_target(page: &Path, target: &str) -> Option<String> {
    let external = target.contains("://") || target.starts_with("mailto:");
    let path = target.split('#').next().unwrap_or("");
    if external || path.is_empty() {
        return None;
    }
    if path.starts_with('/') {
        return Some("an absolute path".into());
    }
    let full = page.parent().unwrap().join(path);
    let Ok(found) = full.canonicalize() else {
        return Some("no such file or folder".into());
    };
    let inside = root().canonicalize().is_ok_and(|r| found.starts_with(r));
    (!inside).then(|| "outside the repository".into())
}

/// README.md, ARCHITECTURE.md and every Markdown page under docs/.
fn markdown_pages() -> Vec<PathBuf> {
    let mut pages: Vec<PathBuf> = SCANNED_FILES.iter().map(|f| root().join(f)).collect();
    pages.extend(
        files_under(&root().join("docs"))
            .into_iter()
            .filter(|p| p.extension().is_some_and(|e| e == "md")),
    );
    pages
}

#[test]
fn every_relative_markdown_link_resolves_inside_the_repository() {
    let mut bad = Vec::new();
    let mut seen = 0;
    for page in markdown_pages() {
        let Some(text) = text_of(&page) else {
            bad.push(format!("{}: cannot be read as text", rel(&page)));
            continue;
        };
        for (line, target) in links(&text) {
            seen += 1;
            if let Some(why) = broken_target(&page, &target) {
                bad.push(format!("{}:{line}: ({target}): {why}", rel(&page)));
            }
        }
    }
    assert!(
        seen >= 40,
        "only {seen} links found: is the link parser broken?"
    );
    assert!(
        bad.is_empty(),
        "{} Markdown links do not resolve inside the repository:\n{}",
        bad.len(),
        bad.join("\n")
    );
}

/// A path character of a `docs/...` mention.
fn is_path_char(c: char) -> bool {
    is_word(c) || matches!(c, '.' | '/' | '-')
}

/// The `docs/<name>.md` paths one line mentions (bare or in backquotes), where `docs/`
/// starts a path of its own (not `x/docs/`, not `mydocs/`).
fn doc_mentions(line: &str) -> Vec<String> {
    let mut out = Vec::new();
    for (i, _) in line.match_indices("docs/") {
        if line[..i].chars().next_back().is_some_and(is_path_char) {
            continue;
        }
        let tail = &line[i..];
        let end = tail.find(|c: char| !is_path_char(c)).unwrap_or(tail.len());
        let path = tail[..end].trim_end_matches('.');
        if let Some(stem) = path.strip_suffix(".md") {
            if stem.len() > "docs/".len() {
                out.push(path.to_string());
            }
        }
    }
    out
}

#[test]
fn the_mention_scan_finds_doc_paths() {
    assert_eq!(doc_mentions("see `docs/model.md` 1.1"), ["docs/model.md"]);
    assert_eq!(
        doc_mentions("(docs/procedure.md 3)."),
        ["docs/procedure.md"]
    );
    assert_eq!(
        doc_mentions("at docs/study/index.md."),
        ["docs/study/index.md"]
    );
    assert!(doc_mentions("the `docs/*.md` pages, docs/study/, mydocs/x.md").is_empty());
}

#[test]
fn every_docs_page_the_code_mentions_exists() {
    let mut bad = Vec::new();
    let mut seen = 0;
    for (path, text) in texts(MENTION_DIRS, &[]) {
        for (i, line) in text.lines().enumerate() {
            for doc in doc_mentions(line) {
                seen += 1;
                if !root().join(&doc).is_file() {
                    bad.push(format!("{path}:{}: {doc}", i + 1));
                }
            }
        }
    }
    assert!(
        seen >= 20,
        "only {seen} mentions found: is the scan broken?"
    );
    assert!(
        bad.is_empty(),
        "{} mentions of docs pages that do not exist:\n{}",
        bad.len(),
        bad.join("\n")
    );
}
