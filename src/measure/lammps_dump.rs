//! Particles from a LAMMPS or LIGGGHTS `dump custom` text frame (`ITEM: TIMESTEP`, `ITEM:
//! NUMBER OF ATOMS`, `ITEM: BOX BOUNDS`, `ITEM: ATOMS` with its column names), as spheres
//! `[x, y, z, r]` to measure: another code's frames measured by the same silhouettes
//! (`repose measure-drum`). The columns `x`, `y`, `z` and `radius` (or `diameter`) are read
//! by name, in any order among others.

/// One frame: its step and its spheres `[x, y, z, r]` (m).
#[derive(Clone, Debug)]
pub struct DumpFrame {
    pub step: u64,
    pub spheres: Vec<[f64; 4]>,
}

/// Why a frame cannot be read: the line (1-based) and what is wrong there.
#[derive(Debug, thiserror::Error)]
#[error("line {line}: {message}")]
pub struct DumpError {
    pub line: usize,
    pub message: String,
}

fn bad<T>(line: usize, message: impl Into<String>) -> Result<T, DumpError> {
    Err(DumpError {
        line,
        message: message.into(),
    })
}

/// The frame in `text`: exactly one `dump custom` frame, every sphere finite with r > 0.
pub fn parse(text: &str) -> Result<DumpFrame, DumpError> {
    let lines: Vec<&str> = text.lines().collect();
    let item = |name: &str| lines.iter().position(|l| l.trim_start().starts_with(name));
    let number = |at: Option<usize>, what: &str| -> Result<u64, DumpError> {
        let Some(i) = at else {
            return bad(
                0,
                format!("no `{what}` item: not a LAMMPS `dump custom` text frame"),
            );
        };
        let v = lines.get(i + 1).map(|l| l.trim()).unwrap_or("");
        v.parse().or_else(|_| {
            bad(
                i + 2,
                format!("`{v}` is not the whole number `{what}` wants"),
            )
        })
    };
    let step = number(item("ITEM: TIMESTEP"), "ITEM: TIMESTEP")?;
    let count = number(item("ITEM: NUMBER OF ATOMS"), "ITEM: NUMBER OF ATOMS")? as usize;
    let Some(head) = item("ITEM: ATOMS") else {
        return bad(
            0,
            "no `ITEM: ATOMS` item: not a LAMMPS `dump custom` text frame",
        );
    };
    let names: Vec<&str> = lines[head]
        .trim_start()
        .trim_start_matches("ITEM: ATOMS")
        .split_whitespace()
        .collect();
    let col = |n: &str| names.iter().position(|c| *c == n);
    let (Some(x), Some(y), Some(z)) = (col("x"), col("y"), col("z")) else {
        return bad(
            head + 1,
            format!("the ATOMS columns {names:?} lack x, y or z (dump them as `x y z`)"),
        );
    };
    let (r, scale) = match (col("radius"), col("diameter")) {
        (Some(r), _) => (r, 1.0),
        (None, Some(d)) => (d, 0.5),
        (None, None) => {
            return bad(
                head + 1,
                format!("the ATOMS columns {names:?} lack radius or diameter"),
            )
        }
    };
    let rows = &lines[head + 1..];
    if rows.len() < count {
        return bad(
            lines.len(),
            format!(
                "{count} atoms announced, {} rows follow (a cut-off file?)",
                rows.len()
            ),
        );
    }
    let mut spheres = Vec::with_capacity(count);
    for (k, row) in rows.iter().take(count).enumerate() {
        let line = head + 2 + k;
        let v: Vec<&str> = row.split_whitespace().collect();
        let get = |c: usize| -> Result<f64, DumpError> {
            let s = v.get(c).copied().unwrap_or("");
            match s.parse::<f64>() {
                Ok(f) if f.is_finite() => Ok(f),
                _ => bad(
                    line,
                    format!("`{s}` in column {} is not a finite number", c + 1),
                ),
            }
        };
        let s = [get(x)?, get(y)?, get(z)?, scale * get(r)?];
        if s[3] <= 0.0 {
            return bad(line, format!("a radius of {} m: must be > 0", s[3]));
        }
        spheres.push(s);
    }
    Ok(DumpFrame { step, spheres })
}
