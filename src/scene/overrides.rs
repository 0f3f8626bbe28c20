//! The scene as text: `--set` overrides on the TOML tree, and the line where a field
//! stands in the file (for errors that name it).

/// Fields that say the same thing two ways (a scene gives one of each pair): an override of
/// either replaces the other, so `--set simulation.dt_rayleigh=0.1` works on a scene that
/// sets `dt_s`, and the other way round.
const ALTERNATIVES: &[(&str, &str, &str)] = &[("simulation", "dt_s", "dt_rayleigh")];

/// Apply one `a.b.c=value` override to the TOML tree. Numeric segments index arrays
/// (`stages.0.duration_s=0.5`). The value is parsed as TOML, else taken as a string.
pub fn apply_set(root: &mut toml::Value, set: &str) -> Result<(), String> {
    let (path, raw) = set
        .split_once('=')
        .ok_or_else(|| format!("expected path=value, got `{set}`"))?;
    for &(table, a, b) in ALTERNATIVES {
        let other = match path
            .trim()
            .strip_prefix(table)
            .and_then(|k| k.strip_prefix('.'))
        {
            Some(k) if k == a => b,
            Some(k) if k == b => a,
            _ => continue,
        };
        if let Some(t) = root.get_mut(table).and_then(toml::Value::as_table_mut) {
            t.remove(other);
        }
    }
    let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {raw}")) {
        Ok(mut t) => t.remove("v").unwrap_or(toml::Value::String(raw.into())),
        // A number TOML cannot hold (1e400, a 23-digit count) is out of range, not a string.
        Err(_) if looks_numeric(raw) => {
            return Err(format!(
                "`{}` is a number past what a scene holds (integers to {}, floats to {:e})",
                raw.trim(),
                i64::MAX,
                f64::MAX
            ))
        }
        Err(_) => toml::Value::String(raw.to_string()),
    };
    let keys: Vec<&str> = path.trim().split('.').collect();
    if keys.iter().any(|k| k.is_empty()) {
        return Err(format!("bad path `{path}`"));
    }
    let mut cur = root;
    for (i, k) in keys.iter().enumerate() {
        let last = i + 1 == keys.len();
        cur = match cur {
            toml::Value::Table(t) => {
                if last {
                    t.insert(k.to_string(), value);
                    return Ok(());
                }
                // An element of a list the file does not write (a default): there is no
                // list to index, and a table made in its place would be a type error.
                if !t.contains_key(*k) && keys[i + 1].parse::<usize>().is_ok() {
                    let whole = keys[..=i].join(".");
                    return Err(format!(
                        "`{whole}` is not in the scene, so it has no element {}: set it whole, \
                         e.g. `{whole}=[...]`",
                        keys[i + 1]
                    ));
                }
                t.entry(k.to_string())
                    .or_insert_with(|| toml::Value::Table(Default::default()))
            }
            toml::Value::Array(a) => {
                let idx: usize = k
                    .parse()
                    .map_err(|_| format!("`{k}` indexes an array: give a number"))?;
                let len = a.len();
                let slot = a
                    .get_mut(idx)
                    .ok_or_else(|| format!("index {idx} out of range (array of {len})"))?;
                if last {
                    *slot = value;
                    return Ok(());
                }
                slot
            }
            _ => return Err(format!("`{k}` is inside a value that is not a table")),
        };
    }
    Ok(())
}

/// Whether `raw` is written as a number: a sign, digits (with `_`), a fraction, an exponent.
fn looks_numeric(raw: &str) -> bool {
    let t = raw.trim().trim_start_matches(['+', '-']);
    let (mantissa, exponent) = match t.find(['e', 'E']) {
        Some(i) => (&t[..i], Some(&t[i + 1..])),
        None => (t, None),
    };
    let digits = |s: &str| !s.is_empty() && s.chars().all(|c| c.is_ascii_digit() || c == '_');
    let (int, frac) = mantissa.split_once('.').unwrap_or((mantissa, "0"));
    digits(int) && digits(frac) && exponent.is_none_or(|e| digits(e.trim_start_matches(['+', '-'])))
}

/// The table that line `line` (1-based) sits in, as a field path: `a.b` of `[a.b]`, or
/// `a.N` of the N-th `[[a]]` block (from 0).
pub(super) fn table_above(text: &str, line: usize) -> String {
    let mut blocks: std::collections::HashMap<String, usize> = Default::default();
    let mut table = String::new();
    for l in text.lines().take(line) {
        let t = l.trim();
        if let Some(h) = t.strip_prefix("[[").and_then(|r| r.strip_suffix("]]")) {
            let h = h.trim().to_string();
            let n = blocks.entry(h.clone()).or_insert(0);
            table = format!("{h}.{n}");
            *n += 1;
        } else if let Some(h) = t.strip_prefix('[').and_then(|r| r.strip_suffix(']')) {
            table = h.trim().to_string();
        }
    }
    table
}

/// The field serde's "missing field `k`" or "unknown field `k`" names.
pub(super) fn named_field(message: &str) -> Option<String> {
    ["missing field `", "unknown field `"]
        .iter()
        .find_map(|p| message.strip_prefix(p))
        .and_then(|r| r.split('`').next())
        .map(str::to_string)
}

/// The field a parse error at line `line` is about: the key written on that line, else the
/// field a "missing field `k`" or "unknown field `k`" message names, else the table.
pub(super) fn field_at(text: &str, line: usize, message: &str) -> String {
    let table = table_above(text, line);
    let on_line = text
        .lines()
        .nth(line.saturating_sub(1))
        .filter(|l| !l.trim_start().starts_with('['))
        .and_then(|l| l.split_once('='))
        .map(|(k, _)| k.trim().trim_matches('"').to_string())
        .filter(|k| !k.is_empty());
    match (on_line.or_else(|| named_field(message)), table.is_empty()) {
        (Some(k), true) => k,
        (Some(k), false) => format!("{table}.{k}"),
        (None, false) => table,
        (None, true) => "(scene)".into(),
    }
}

/// The line of a dotted field path such as `materials.particle.poisson_ratio` or
/// `stages.2.kind`: the key inside its table (the N-th `[[array]]` block for an index), or
/// the table's header when the key is not written (a default).
pub(super) fn locate_path(text: &str, path: &str) -> Option<usize> {
    let parts: Vec<&str> = path.split('.').collect();
    let key = *parts.last()?;
    let lines: Vec<&str> = text.lines().collect();
    let is_key = |l: &str| {
        let t = l.trim_start();
        t.starts_with(key) && t[key.len()..].trim_start().starts_with('=')
    };
    for n in (1..parts.len()).rev() {
        // The header and, for `name.N`, which occurrence of `[[name]]`.
        let (header, nth) = match parts[n - 1].parse::<usize>() {
            Ok(idx) if n >= 2 => (parts[..n - 1].join("."), Some(idx)),
            _ => (parts[..n].join("."), None),
        };
        let mut seen = 0;
        let h = lines.iter().position(|l| {
            let t = l.trim();
            if t == format!("[[{header}]]") {
                seen += 1;
                nth.is_none_or(|k| seen == k + 1)
            } else {
                nth.is_none() && t == format!("[{header}]")
            }
        });
        if let Some(h) = h {
            for (i, l) in lines.iter().enumerate().skip(h + 1) {
                if l.trim_start().starts_with('[') {
                    break;
                }
                if n + 1 == parts.len() && is_key(l) {
                    return Some(i + 1);
                }
            }
            return Some(h + 1);
        }
    }
    text.lines().position(is_key).map(|i| i + 1)
}
