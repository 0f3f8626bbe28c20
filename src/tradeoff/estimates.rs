//! The angle estimates a tradeoff sets against its reference: a heap's two (the equal-area
//! angle and the flank profiles' angle, both from the final silhouettes), a drum's one (the
//! dynamic angle over its steady frames, result.json `angle_deg`, kept in a variant's
//! `equal_area` slot with the heap's first). The verdict, the fronts, the charts and the
//! report's columns go over the list of the tradeoff's kind, so a drum is never judged on
//! an angle it does not measure.

use super::analysis::{Estimate, Variant};
use super::Reference;

/// One angle estimate: its name in the report, its chart's file stem, where a variant keeps it.
#[derive(Clone, Copy)]
pub struct Kind {
    /// As the report and the charts name it ("equal-area").
    pub name: &'static str,
    /// The error chart is `tradeoff_<stem>.png`.
    pub stem: &'static str,
    pub pick: fn(&Variant) -> Estimate,
    pub on_front: fn(&Variant) -> bool,
    pub mark_front: fn(&mut Variant),
}

const EQUAL_AREA: Kind = Kind {
    name: "equal-area",
    stem: "equal_area",
    pick: |v| v.equal_area,
    on_front: |v| v.pareto_equal_area,
    mark_front: |v| v.pareto_equal_area = true,
};

const PROFILE: Kind = Kind {
    name: "profile",
    stem: "profile",
    pick: |v| v.profile,
    on_front: |v| v.pareto_profile,
    mark_front: |v| v.pareto_profile = true,
};

/// The drum's dynamic angle: result.json `angle_deg`, in the first slot.
const DYNAMIC: Kind = Kind {
    name: "dynamic",
    stem: "dynamic",
    ..EQUAL_AREA
};

const HEAP: [Kind; 2] = [EQUAL_AREA, PROFILE];
const DRUM: [Kind; 1] = [DYNAMIC];

/// The estimates of the tradeoff `r`.
pub fn of(r: &Reference) -> &'static [Kind] {
    if r.drum {
        &DRUM
    } else {
        &HEAP
    }
}

/// The error chart's file name of an estimate.
pub fn chart_file(k: &Kind) -> String {
    format!("tradeoff_{}.png", k.stem)
}
