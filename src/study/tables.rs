//! The study's tables as the report uses them: Table 1's frictions (the scene's own
//! defaults, which are Table 1) and Table 2's seeds.

use crate::scene::Material;

/// Table 1's sliding and rolling friction (mu_s, mu_r), where eq. 13 is evaluated along the
/// other parameters: the defaults of `scene::Material`.
pub fn table1_frictions() -> (f64, f64) {
    let m = Material::default();
    (m.sliding_friction, m.rolling_friction)
}

/// Table 2 (docs/procedure.md 3): seed, experimental angle (deg), rolling friction.
pub const TABLE2: [(&str, f64, f64); 4] = [
    ("rapeseed", 26.0, 3.0),
    ("rye", 21.0, 1.5),
    ("wheat", 27.0, 3.1),
    ("faba-bean", 28.0, 3.3),
];
