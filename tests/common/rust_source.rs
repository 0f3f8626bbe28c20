//! Reading our own Rust source in the house-rule tests (`tests/layers.rs`,
//! `tests/docs_map.rs`).

/// The rooms a path after `crate::` names: one (`run::x`) or a braced list
/// (`{run, scene::X, gpu::{a, b}}`), each item's first segment.
pub fn top_names(part: &str) -> Vec<String> {
    let ident = |s: &str| -> String {
        s.trim_start()
            .chars()
            .take_while(|c| c.is_alphanumeric() || *c == '_')
            .collect()
    };
    let Some(inner) = part.strip_prefix('{') else {
        return vec![ident(part)];
    };
    let (mut depth, mut items, mut start) = (0usize, Vec::new(), 0usize);
    for (k, c) in inner.char_indices() {
        match c {
            '{' => depth += 1,
            '}' if depth == 0 => {
                items.push(ident(&inner[start..k]));
                break;
            }
            '}' => depth -= 1,
            ',' if depth == 0 => {
                items.push(ident(&inner[start..k]));
                start = k + 1;
            }
            _ => {}
        }
    }
    items
}
