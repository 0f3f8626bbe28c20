//! ARCHITECTURE.md's rule "arrows point down": no room of src/ imports a room above it in the
//! order of ARCHITECTURE.md's table, except the departures that page names.

use std::path::Path;

mod common;
use common::files::files_with_ext;
use common::rust_source::top_names;

/// The rooms bottom to top (ARCHITECTURE.md, "The rooms"); rooms of equal rank may not
/// import each other either unless listed in `DEPARTURES`.
const ROOMS: [(&str, u32); 13] = [
    ("image", 0),
    ("scene", 0),
    ("measure", 1),
    ("physics", 1),
    ("output", 2),
    ("gpu", 3),
    ("render", 4),
    ("run", 5),
    ("sweep", 6),
    ("study", 7),
    ("tradeoff", 8),
    ("calibrate", 8),
    ("cli", 9),
];

/// Upward imports ARCHITECTURE.md allows under "The rooms" (it allows none): (from, to).
const DEPARTURES: [(&str, &str); 0] = [];

fn rank(room: &str) -> Option<u32> {
    ROOMS.iter().find(|r| r.0 == room).map(|r| r.1)
}

#[test]
fn no_room_imports_a_room_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let all = files_with_ext(&src, "rs");
    let mut up = Vec::new();
    let mut seen = 0;
    for f in &all {
        let rel = f.strip_prefix(&src).unwrap();
        let first = rel
            .components()
            .next()
            .unwrap()
            .as_os_str()
            .to_string_lossy();
        let room = first.trim_end_matches(".rs").to_string();
        let Some(own) = rank(&room) else { continue };
        let text = std::fs::read_to_string(f).unwrap();
        // The code without its comment lines, joined (a `use` may span lines).
        let code: String = text
            .lines()
            .filter(|l| !l.trim_start().starts_with("//"))
            .collect::<Vec<_>>()
            .join("\n");
        for part in code.split("crate::").skip(1) {
            for to in top_names(part) {
                let Some(theirs) = rank(&to) else { continue };
                seen += 1;
                if to != room
                    && theirs >= own
                    && !DEPARTURES.contains(&(room.as_str(), to.as_str()))
                {
                    up.push(format!("{}: {room} imports {to}", rel.display()));
                }
            }
        }
    }
    assert!(seen > 100, "only {seen} imports found: is the scan right?");
    assert!(up.is_empty(), "imports that point up:\n{}", up.join("\n"));
}
