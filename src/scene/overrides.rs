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

/// The table header (`a.b` of `[a.b]` or `[[a.b]]`) that line `line` (1-based) sits under.
pub(super) fn table_above(text: &str, line: usize) -> String {
    text.lines()
        .take(line)
        .filter_map(|l| {
            let t = l.trim();
            t.strip_prefix("[[")
                .and_then(|r| r.strip_suffix("]]"))
                .or_else(|| t.strip_prefix('[').and_then(|r| r.strip_suffix(']')))
                .map(|h| h.trim().to_string())
        })
        .last()
        .unwrap_or_default()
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
