//! The Verlet list's removal (`Neighbours::retain`): dropping particles from a built list
//! gives the list a fresh build over the particles kept would give, slot for slot (owners,
//! partners, the reverse index), with each kept pair's history carried and every pair of a
//! removed particle gone.

use glam::DVec3;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use repose::physics::neighbours::Neighbours;
use repose::physics::Particle;

const RADIUS: f64 = 0.002;
const SKIN: f64 = 0.0004;

/// 400 spheres at random in a 40 mm box: dense enough that most have partners.
fn particles() -> Vec<Particle> {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    (0..400)
        .map(|id| Particle {
            id,
            material: 0,
            fixed: false,
            radius: RADIUS,
            mass: 1e-4,
            inertia: 1e-10,
            pos: DVec3::new(
                rng.gen_range(0.0..0.04),
                rng.gen_range(0.0..0.04),
                rng.gen_range(0.0..0.04),
            ),
            vel: DVec3::ZERO,
            omega: DVec3::ZERO,
            temp: 300.0,
        })
        .collect()
}

/// Every third particle leaves, and the first and the last; then the masks at the ends:
/// none leaves, one leaves, all leave.
#[test]
fn removal_from_the_list_is_a_fresh_build_over_the_kept_particles() {
    let n = particles().len();
    removal_is_a_fresh_build(&|i| i % 3 != 1 && i != 0 && i != n - 1, true);
    removal_is_a_fresh_build(&|_| true, false);
    removal_is_a_fresh_build(&|i| i != 200, true);
    removal_is_a_fresh_build(&|_| false, true);
}

/// `keep(i)` says whether particle i stays; `drops_slots`: whether any slot must go.
fn removal_is_a_fresh_build(keep: &dyn Fn(usize) -> bool, drops_slots: bool) {
    let parts = particles();
    let cell = 2.0 * RADIUS;
    let mut nb = Neighbours::new(SKIN);
    nb.rebuild(&parts, cell, 1);
    // A history on every slot, marked by its slot, to follow it through the removal.
    for (s, h) in nb.hist.iter_mut().enumerate() {
        h.overlap_m = s as f64;
    }
    nb.touching.iter_mut().for_each(|t| *t = true);
    let before: Vec<(u32, u32, f64)> = (0..nb.hist.len())
        .map(|s| {
            let (a, b) = (nb.owner[s] as usize, nb.partner[s] as usize);
            (parts[a].id, parts[b].id, nb.hist[s].overlap_m)
        })
        .collect();
    assert!(
        before.len() > 300,
        "{} slots: too sparse a test",
        before.len()
    );

    let keep: Vec<bool> = (0..parts.len()).map(keep).collect();
    let kept: Vec<Particle> = parts
        .iter()
        .zip(&keep)
        .filter(|(_, &k)| k)
        .map(|(p, _)| *p)
        .collect();
    nb.retain(&keep);
    let mut fresh = Neighbours::new(SKIN);
    fresh.rebuild(&kept, cell, 1);

    assert!(nb.built_for(kept.len()) && !nb.stale(kept.len(), 0.0));
    assert_eq!(nb.start, fresh.start);
    assert_eq!(nb.owner, fresh.owner);
    assert_eq!(nb.partner, fresh.partner);
    assert_eq!(nb.rev_start, fresh.rev_start);
    assert_eq!(nb.rev_slot, fresh.rev_slot);
    assert_eq!(nb.out.len(), fresh.out.len());
    assert_eq!(nb.touch.len(), fresh.touch.len());
    // Each kept pair's history is the one it had, found by the pair's ids.
    let ids =
        |s: usize, l: &Neighbours| (kept[l.owner[s] as usize].id, kept[l.partner[s] as usize].id);
    let kept_ids: std::collections::HashSet<u32> = kept.iter().map(|p| p.id).collect();
    let expected: Vec<(u32, u32, f64)> = before
        .iter()
        .copied()
        .filter(|(a, b, _)| kept_ids.contains(a) && kept_ids.contains(b))
        .collect();
    let got: Vec<(u32, u32, f64)> = (0..nb.hist.len())
        .map(|s| {
            let (a, b) = ids(s, &nb);
            (a, b, nb.hist[s].overlap_m)
        })
        .collect();
    assert_eq!(got, expected);
    assert!(nb.touching.iter().all(|&t| t));
    assert_eq!(
        expected.len() < before.len(),
        drops_slots,
        "{} of {} slots kept",
        expected.len(),
        before.len()
    );
}
