//! The Pareto front of cost against error: the methods no other method beats on both.

/// The indices of `points` (cost, error) on the Pareto front, cheapest first: the points no
/// other point dominates, i.e. no other is at most as costly with at most as large an
/// |error|, and better in one of the two. Equal points are both on it. A point with a
/// non-finite coordinate is never on it and dominates nothing.
pub fn front(points: &[(f64, f64)]) -> Vec<usize> {
    let ok = |&(c, e): &(f64, f64)| c.is_finite() && e.is_finite();
    let dominates = |a: (f64, f64), b: (f64, f64)| {
        let (ea, eb) = (a.1.abs(), b.1.abs());
        a.0 <= b.0 && ea <= eb && (a.0 < b.0 || ea < eb)
    };
    let mut on: Vec<usize> = (0..points.len())
        .filter(|&i| ok(&points[i]))
        .filter(|&i| !points.iter().any(|&q| ok(&q) && dominates(q, points[i])))
        .collect();
    on.sort_by(|&a, &b| {
        points[a]
            .0
            .total_cmp(&points[b].0)
            .then(points[a].1.abs().total_cmp(&points[b].1.abs()))
    });
    on
}
