//! The map against the files (ARCHITECTURE.md, docs/layout.md): docs/layout.md names every
//! file under src/ (`.rs`), shaders/ (`.wgsl`), tests/ (`.rs`) and scripts/ (and python/'s `.rs`), in backquotes,
//! by the page's convention (a file under src/ by its path below src/, which begins with its
//! room: `physics/contact.rs`; every other file by its path from the repository root:
//! `shaders/forces.wgsl`, `tests/physics.rs`, `scripts/run`); every source path either page
//! names exists (a `.rs` or `.wgsl` file anywhere in the text, a backquoted path that starts
//! with a room or a source folder); each file the rooms table of ARCHITECTURE.md names lies
//! in its row's room, and its imports column is what the room's `crate::` paths name; and
//! no path on either page leads outside the repository. CPU only.

use std::collections::BTreeSet;
use std::path::{Component, Path, PathBuf};

mod common;
use common::files::files_in;
use common::rust_source::top_names;

/// The two pages of the map, from the repository root.
const PAGES: [&str; 2] = ["ARCHITECTURE.md", "docs/layout.md"];

/// The folders whose files docs/layout.md must name, and the ending a file there must have
/// to count ("" for every file).
const MAPPED: [(&str, &str); 5] = [
    ("src", ".rs"),
    ("shaders", ".wgsl"),
    ("tests", ".rs"),
    ("scripts", ""),
    ("python", ".rs"),
];

/// Folders at the root a backquoted path may start with and must then exist under.
const SOURCE_FOLDERS: [&str; 7] = [
    "src", "shaders", "tests", "scripts", "examples", "bench", "python",
];

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(rel: &str) -> String {
    std::fs::read_to_string(root().join(rel)).unwrap_or_else(|e| panic!("{rel}: {e}"))
}

/// Every file under the root's folder `dir`, recursively, as `/`-joined paths from the root,
/// sorted. A folder that is not there has no files.
fn files_under(dir: &str) -> Vec<String> {
    files_in(&root().join(dir))
        .iter()
        .map(|path| {
            let rel = path.strip_prefix(root()).unwrap();
            let parts: Vec<String> = rel
                .components()
                .map(|c| c.as_os_str().to_string_lossy().into_owned())
                .collect();
            parts.join("/")
        })
        .collect()
}

/// The rooms: the folders of src/.
fn rooms() -> BTreeSet<String> {
    std::fs::read_dir(root().join("src"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.is_dir())
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect()
}

/// The name docs/layout.md gives a file (a path from the root): below src/ for a file of
/// src/, the path itself otherwise.
fn map_name(path: &str) -> &str {
    path.strip_prefix("src/").unwrap_or(path)
}

/// The backquoted spans of `text` with the line each opens on (a span may run over a line
/// break, as Markdown allows). An unpaired backquote is an error naming its line.
fn spans(text: &str) -> Result<Vec<(usize, String)>, usize> {
    let mut out = Vec::new();
    let (mut line, mut open): (usize, Option<(usize, String)>) = (1, None);
    for c in text.chars() {
        match (c, open.as_mut()) {
            ('`', None) => open = Some((line, String::new())),
            ('`', Some(_)) => out.push(open.take().unwrap()),
            (c, Some((_, s))) => s.push(c),
            _ => {}
        }
        if c == '\n' {
            line += 1;
        }
    }
    match open {
        Some((l, _)) => Err(l),
        None => Ok(out),
    }
}

/// The words of `text` that could be paths (letters, digits and `_-./<>*`), each with its
/// line, a trailing full stop dropped.
fn words(text: &str) -> Vec<(usize, String)> {
    let path_char = |c: char| c.is_alphanumeric() || "_-./<>*".contains(c);
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        for w in line.split(|c: char| !path_char(c)) {
            let w = w.trim_end_matches('.');
            if !w.is_empty() {
                out.push((k + 1, w.to_string()));
            }
        }
    }
    out
}

/// A source file's name: ends in `.rs` or `.wgsl` after a stem, and is no pattern
/// (`render/<name>.rs`, `shaders/*.wgsl`).
fn is_source_name(w: &str) -> bool {
    let stem = w.trim_end_matches(".rs").trim_end_matches(".wgsl");
    let ends = w.ends_with(".rs") || w.ends_with(".wgsl");
    ends && !stem.is_empty() && !stem.ends_with('/') && !w.contains(['<', '>', '*'])
}

/// A backquoted word that names a place in the source: `room/...` or `src/...`,
/// `tests/...` and the other source folders, with a slash, and no pattern.
fn is_source_path(w: &str, rooms: &BTreeSet<String>) -> bool {
    let first = w.split('/').next().unwrap_or("");
    let known = rooms.contains(first) || SOURCE_FOLDERS.contains(&first);
    known && w.contains('/') && !w.contains(['<', '>', '*', '='])
}

/// Whether a path the map names exists: a path that starts with a room or a source folder
/// from the root or from src/ (a file or a folder); any other name (`rolling.rs`,
/// `report/one.rs`) as the tail of some file of the source folders.
fn exists(w: &str, rooms: &BTreeSet<String>, all: &[String]) -> bool {
    let first = w.split('/').next().unwrap_or("");
    if rooms.contains(first) || SOURCE_FOLDERS.contains(&first) {
        let w = w.trim_end_matches('/');
        return root().join(w).exists() || root().join("src").join(w).exists();
    }
    all.iter().any(|f| f.ends_with(&format!("/{w}")))
}

/// Every file of the source folders, from the root.
fn all_files() -> Vec<String> {
    SOURCE_FOLDERS.iter().flat_map(|d| files_under(d)).collect()
}

/// The source paths a page names, with their lines: every source file name in its text, and
/// every backquoted word that is a source path (its `::item` tail dropped).
fn named_paths(page: &str, text: &str, rooms: &BTreeSet<String>) -> Vec<(usize, String)> {
    let spans = spans(text).unwrap_or_else(|l| panic!("{page}:{l}: an unpaired backquote"));
    let mut out: Vec<(usize, String)> = words(text)
        .into_iter()
        .filter(|(_, w)| is_source_name(w))
        .collect();
    for (line, span) in spans {
        for w in span.split_whitespace() {
            let w = w.split("::").next().unwrap();
            let w = w.trim_end_matches(['.', ',', ';', ':', ')']);
            if is_source_path(w, rooms) && !is_source_name(w) {
                out.push((line, w.to_string()));
            }
        }
    }
    out
}

#[test]
fn every_file_is_on_the_map() {
    let text = read("docs/layout.md");
    let spans = spans(&text).unwrap_or_else(|l| panic!("docs/layout.md:{l}: unpaired backquote"));
    let named: BTreeSet<&str> = spans.iter().map(|(_, s)| s.as_str()).collect();
    let mut missing = Vec::new();
    let mut seen = 0;
    for (dir, ending) in MAPPED {
        for f in files_under(dir) {
            if !f.ends_with(ending) {
                continue;
            }
            seen += 1;
            if !named.contains(map_name(&f)) {
                missing.push(format!("{f} (as `{}`)", map_name(&f)));
            }
        }
    }
    assert!(seen > 200, "only {seen} files found: is the scan right?");
    assert!(
        missing.is_empty(),
        "files docs/layout.md does not name (a line `name`: what it holds, under its room):\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_path_the_map_names_exists() {
    let rooms = rooms();
    let all = all_files();
    let mut absent = Vec::new();
    let mut seen = 0;
    for page in PAGES {
        let text = read(page);
        for (line, w) in named_paths(page, &text, &rooms) {
            seen += 1;
            if !exists(&w, &rooms, &all) {
                absent.push(format!("{page}:{line}: `{w}`"));
            }
        }
    }
    assert!(seen > 300, "only {seen} paths found: is the scan right?");
    assert!(
        absent.is_empty(),
        "paths the map names that do not exist:\n{}",
        absent.join("\n")
    );
}

/// The room a row of ARCHITECTURE.md's rooms table is about (`| 1 | `physics/` | ...`).
fn row_room(line: &str, rooms: &BTreeSet<String>) -> Option<String> {
    let cell = line.split('|').nth(2)?.trim();
    let room = cell.strip_prefix('`')?.strip_suffix("/`")?;
    rooms.contains(room).then(|| room.to_string())
}

#[test]
fn each_file_of_the_rooms_table_is_in_its_room() {
    let rooms = rooms();
    let text = read("ARCHITECTURE.md");
    let (mut wrong, mut rows) = (Vec::new(), 0);
    for (k, line) in text.lines().enumerate() {
        let Some(room) = row_room(line, &rooms) else {
            continue;
        };
        rows += 1;
        let here = files_under(&format!("src/{room}"));
        let spans = spans(line).unwrap_or_else(|_| panic!("ARCHITECTURE.md:{}: backquote", k + 1));
        for (_, w) in spans {
            let bare = !w.contains('/') || !rooms.contains(w.split('/').next().unwrap());
            if is_source_name(&w) && bare && !here.iter().any(|f| f.ends_with(&format!("/{w}"))) {
                wrong.push(format!(
                    "ARCHITECTURE.md:{}: `{w}` is not in src/{room}/",
                    k + 1
                ));
            }
        }
    }
    assert_eq!(
        rows,
        rooms.len(),
        "rows of the rooms table against rooms of src/"
    );
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The other rooms `room`'s code names through `crate::` (comment lines left out).
fn imports_of(room: &str, rooms: &BTreeSet<String>) -> BTreeSet<String> {
    let mut out = BTreeSet::new();
    for f in files_under(&format!("src/{room}")) {
        let text = read(&f);
        let code: Vec<&str> = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect();
        for part in code.join("\n").split("crate::").skip(1) {
            out.extend(
                top_names(part)
                    .into_iter()
                    .filter(|r| r != room && rooms.contains(r)),
            );
        }
    }
    out
}

/// The rooms a row's imports column names: each comma-separated item's first word, every
/// room below the row's rank for "all of the above" and "everything", none for "nothing of
/// ours".
fn column_imports(cell: &str, rank: u32, ranks: &[(String, u32)]) -> BTreeSet<String> {
    let cell = cell.trim();
    if cell == "nothing of ours" {
        return BTreeSet::new();
    }
    if cell == "all of the above" || cell == "everything" {
        return ranks
            .iter()
            .filter(|(_, r)| *r < rank)
            .map(|(n, _)| n.clone())
            .collect();
    }
    cell.split(',')
        .filter_map(|item| item.split_whitespace().next())
        .map(|w| w.to_string())
        .collect()
}

#[test]
fn the_rooms_table_names_each_rooms_imports() {
    let rooms = rooms();
    let text = read("ARCHITECTURE.md");
    let rows: Vec<(String, u32, String)> = text
        .lines()
        .filter_map(|line| {
            let room = row_room(line, &rooms)?;
            let cells: Vec<&str> = line.split('|').collect();
            let rank = cells[1].trim().parse().ok()?;
            Some((room, rank, cells[4].to_string()))
        })
        .collect();
    let ranks: Vec<(String, u32)> = rows.iter().map(|(n, r, _)| (n.clone(), *r)).collect();
    let mut wrong = Vec::new();
    for (room, rank, cell) in &rows {
        let said = column_imports(cell, *rank, &ranks);
        let real = imports_of(room, &rooms);
        if said != real {
            let missing: Vec<_> = real.difference(&said).collect();
            let extra: Vec<_> = said.difference(&real).collect();
            wrong.push(format!(
                "{room}/: imports {missing:?} the column leaves out, names {extra:?} it does not import"
            ));
        }
    }
    assert_eq!(
        rows.len(),
        rooms.len(),
        "rows of the rooms table against rooms of src/"
    );
    assert!(
        wrong.is_empty(),
        "ARCHITECTURE.md's imports column:\n{}",
        wrong.join("\n")
    );
}

/// `rel` taken from the folder `base` (both from the root), `..` resolved; None when it
/// climbs above the root.
fn inside(base: &Path, rel: &str) -> Option<PathBuf> {
    let mut at: Vec<Component> = base.components().collect();
    for c in Path::new(rel).components() {
        match c {
            Component::ParentDir => {
                at.pop()?;
            }
            Component::Normal(_) => at.push(c),
            _ => return None,
        }
    }
    Some(at.iter().collect())
}

/// The targets of a page's Markdown links, `[text](target)`, with their lines.
fn link_targets(text: &str) -> Vec<(usize, String)> {
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        for part in line.split("](").skip(1) {
            if let Some(end) = part.find(')') {
                out.push((k + 1, part[..end].to_string()));
            }
        }
    }
    out
}

#[test]
fn no_path_leads_outside_the_repository() {
    let mut out = Vec::new();
    for page in PAGES {
        let text = read(page);
        let base = Path::new(page).parent().unwrap();
        let mut paths = link_targets(&text);
        paths.extend(words(&text));
        for (line, p) in paths {
            let url = p.contains("://") || p.starts_with("//");
            if url || p.len() < 2 || !(p.contains("../") || p.starts_with('/')) {
                continue;
            }
            let absolute = p.starts_with('/') && p.len() > 1;
            if absolute || inside(base, &p).is_none() {
                out.push(format!("{page}:{line}: `{p}`"));
            }
        }
    }
    assert!(
        out.is_empty(),
        "paths outside the repository (the map is the repository's own):\n{}",
        out.join("\n")
    );
}

/// The `file.rs::path::name` spans of a page (backquoted), as (file under src/, name).
fn item_mentions(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    for (i, span) in text.split('`').enumerate() {
        if i % 2 == 0 {
            continue;
        }
        let Some((file, path)) = span.split_once(".rs::") else {
            continue;
        };
        let name = path.rsplit("::").next().unwrap_or("");
        let plain = |s: &str| {
            s.chars()
                .all(|c| c.is_alphanumeric() || c == '_' || c == '/')
        };
        if !name.is_empty() && plain(file) && plain(name) {
            out.push((format!("{file}.rs"), name.to_string()));
        }
    }
    out
}

/// docs/model.md and the other pages name the code of each law as `physics/law.rs::mechanics`:
/// each such file exists under src/ and defines the item named last.
#[test]
fn every_named_item_is_defined_where_the_docs_say() {
    let mut pages = vec![root().join("ARCHITECTURE.md")];
    pages.extend(files_in(&root().join("docs")).into_iter().filter(|p| {
        p.extension().is_some_and(|e| e == "md")
            && p.parent() == Some(root().join("docs").as_path())
    }));
    let (mut seen, mut missing) = (0, Vec::new());
    for page in pages {
        let text = std::fs::read_to_string(&page).unwrap();
        for (file, name) in item_mentions(&text) {
            seen += 1;
            let src = std::fs::read_to_string(root().join("src").join(&file)).unwrap_or_default();
            let defined = ["fn", "struct", "enum", "const", "trait", "type", "static"]
                .iter()
                .any(|k| {
                    src.match_indices(&format!("{k} {name}")).any(|(at, m)| {
                        let next = src[at + m.len()..].chars().next();
                        !next.is_some_and(|c| c.is_alphanumeric() || c == '_')
                    })
                });
            if !defined {
                let page = page.strip_prefix(root()).unwrap().display().to_string();
                missing.push(format!("{page}: `{file}::..::{name}`"));
            }
        }
    }
    assert!(
        seen >= 30,
        "only {seen} `file.rs::item` names found: is the scan right?"
    );
    assert!(
        missing.is_empty(),
        "names the docs give that the file does not define:\n{}",
        missing.join("\n")
    );
    assert_eq!(
        item_mentions("a `physics/law.rs::Law::of` b `x` c `gpu/domain.rs::Domain` d"),
        [
            ("physics/law.rs".to_string(), "of".to_string()),
            ("gpu/domain.rs".into(), "Domain".into())
        ]
    );
}
