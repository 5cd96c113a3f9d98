//! The grid's unit tests.

use super::*;
use crate::model::components::{ColourState, Position, Species};

fn grid_with(points: &[(f64, f64, ColourState)]) -> (CellGrid, Vec<Position>, Vec<ColourState>) {
    let mut grid = CellGrid::new(10.0, 0.5);
    let positions: Vec<Position> = points
        .iter()
        .map(|&(x, y, _)| Position(DVec2::new(x, y)))
        .collect();
    let states: Vec<ColourState> = points.iter().map(|p| p.2).collect();
    for (row, p) in positions.iter().enumerate() {
        assert!(grid.insert(row as u32, p.0));
    }
    (grid, positions, states)
}

#[test]
fn touching_is_allowed_overlap_is_not() {
    let (grid, p, s) = grid_with(&[(0.0, 0.0, ColourState::Green)]);
    let (g, v) = (grid.geometry(), grid.view(&p, &s, &[]));
    assert_eq!(g.blocker(&v, 99, 99, DVec2::new(1.0, 0.0)), None);
    assert_eq!(
        g.blocker(&v, 99, 99, DVec2::new(0.999, 0.0)),
        Some(Blocker::Free)
    );
    assert_eq!(
        g.blocker(&v, 0, 0, DVec2::new(0.5, 0.0)),
        None,
        "never blocks itself"
    );
    // At every angle: the 5 x 5 block sees a disc just inside contact.
    for k in 0..64 {
        let a = k as f64 * std::f64::consts::TAU / 64.0;
        let trial = DVec2::new(a.cos(), a.sin()) * 0.999_999;
        assert_eq!(
            g.blocker(&v, 99, 99, trial),
            Some(Blocker::Free),
            "angle {a}"
        );
    }
}

#[test]
fn pinned_blocker_wins_over_free_one() {
    let (grid, p, s) = grid_with(&[(0.0, 0.0, ColourState::Green), (1.6, 0.0, ColourState::Red)]);
    let (g, v) = (grid.geometry(), grid.view(&p, &s, &[]));
    assert_eq!(
        g.blocker(&v, 99, 99, DVec2::new(0.8, 0.0)),
        Some(Blocker::Pinned)
    );
}

#[test]
fn a_cell_holds_one_particle_and_overlaps_are_refused() {
    let mut grid = CellGrid::new(10.0, 0.5);
    assert!(grid.insert(0, DVec2::new(0.1, 0.1)));
    // Closer than contact, in the same cell: refused.
    assert!(!grid.insert(1, DVec2::new(0.2, 0.15)));
}

#[test]
fn nearest_within_respects_reach_filter_and_ties() {
    let (grid, p, s) = grid_with(&[
        (0.0, 0.0, ColourState::Black),
        (3.0, 0.0, ColourState::Green),
        (0.0, 4.0, ColourState::Red),
        (0.0, -4.0, ColourState::Red),
    ]);
    let (g, v) = (grid.geometry(), grid.view(&p, &s, &[]));
    let pinned = |s: ColourState| s.is_pinned();
    assert_eq!(
        g.nearest_within(&v, 0, DVec2::ZERO, 5.0, pinned),
        Some((2, 4.0))
    );
    assert_eq!(g.nearest_within(&v, 0, DVec2::ZERO, 3.9, pinned), None);
    assert_eq!(
        g.nearest_within(&v, 0, DVec2::ZERO, 5.0, |_| true),
        Some((1, 3.0))
    );
}

#[test]
fn consistency_catches_a_slot_left_behind() {
    let (mut grid, mut p, _) = grid_with(&[(0.0, 0.0, ColourState::Green)]);
    assert_eq!(grid.consistency_error(&p), None);
    // Move the particle but only write its new cell.
    p[0].0 = DVec2::new(5.0, -3.0);
    assert!(grid.insert(0, p[0].0));
    assert!(grid.consistency_error(&p).unwrap().contains("left behind"));
}

/// A grid of 0.25 um and 0.5 um discs with the given `(x, y, state,
/// species)` particles.
fn sized_grid_with(
    points: &[(f64, f64, ColourState, u8)],
) -> (CellGrid, Vec<Position>, Vec<ColourState>, Vec<Species>) {
    let mut grid = CellGrid::with_sizes(10.0, &[0.25, 0.5]);
    let positions: Vec<Position> = points
        .iter()
        .map(|&(x, y, _, _)| Position(DVec2::new(x, y)))
        .collect();
    let states = points.iter().map(|p| p.2).collect();
    let species = points.iter().map(|p| Species(p.3)).collect();
    for (row, p) in positions.iter().enumerate() {
        assert!(grid.insert(row as u32, p.0));
    }
    (grid, positions, states, species)
}

#[test]
fn sized_grids_scan_a_block_reaching_the_largest_contact() {
    // Cells of sqrt(2) 0.25 um; two large discs touch at 1.0 um = 2.83
    // cells, so the block reaches three cells out (7 x 7).
    assert_eq!(GridGeometry::block_half_for(&[0.25, 0.5]), 3);
    assert_eq!(GridGeometry::block_half_for(&[0.35]), 2);
    let g = GridGeometry::with_sizes(10.0, &[0.25, 0.5]);
    assert!(g.sized());
    assert!((g.block_reach_um() - 4.0 * g.side_um()).abs() < 1e-15);
    assert!(!GridGeometry::new(10.0, 0.35).sized());
}

#[test]
fn each_pair_overlaps_below_its_own_contact_distance() {
    // Row 0 small, row 1 large, both at the origin's neighbourhood in turn.
    for (other_species, other_radius) in [(0u8, 0.25), (1u8, 0.5)] {
        let (grid, p, s, sp) = sized_grid_with(&[(0.0, 0.0, ColourState::Green, other_species)]);
        let (g, v) = (grid.geometry(), grid.view(&p, &s, &sp));
        for (own_species, own_radius) in [(0usize, 0.25), (1usize, 0.5)] {
            let contact = other_radius + own_radius;
            for k in 0..64 {
                let a = k as f64 * std::f64::consts::TAU / 64.0;
                let unit = DVec2::new(a.cos(), a.sin());
                let blocker = |d: f64| {
                    g.sized_blocker(&v, g.radius_of(own_species), (u32::MAX, u32::MAX), unit * d)
                };
                assert_eq!(
                    blocker(contact * 0.999_999),
                    Some(Blocker::Free),
                    "angle {a}"
                );
                assert_eq!(blocker(contact * 1.000_001), None, "angle {a}");
            }
            // Placement asks the same question.
            let placed = (&p[..], &sp[..]);
            assert!(grid.overlaps_placed(placed, DVec2::new(contact * 0.999, 0.0), own_species));
            assert!(!grid.overlaps_placed(placed, DVec2::new(contact * 1.001, 0.0), own_species));
        }
    }
}

#[test]
fn a_sized_scan_agrees_with_brute_force() {
    // Random non-overlapping mixtures: the scan's blocker, nearest disc
    // (smallest gap) and margin against every pair computed directly.
    use rand::{RngExt, SeedableRng};
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for round in 0..200 {
        let mut points: Vec<(f64, f64, ColourState, u8)> = Vec::new();
        let radius = |s: u8| if s == 0 { 0.25 } else { 0.5 };
        while points.len() < 40 {
            let (x, y): (f64, f64) = (rng.random_range(-3.0..3.0), rng.random_range(-3.0..3.0));
            let s = rng.random_range(0..2u8);
            let state = if rng.random_range(0..3) == 0 {
                ColourState::Red
            } else {
                ColourState::Green
            };
            let free = points.iter().all(|q| {
                (DVec2::new(q.0, q.1) - DVec2::new(x, y)).length() >= radius(q.3) + radius(s)
            });
            if free {
                points.push((x, y, state, s));
            }
        }
        let (grid, p, st, sp) = sized_grid_with(&points);
        let (g, v) = (grid.geometry(), grid.view(&p, &st, &sp));
        let row = 0u32;
        let trial = p[0].0 + DVec2::new(rng.random_range(-0.3..0.3), rng.random_range(-0.3..0.3));
        let scan = g.scan(&v, row, trial, 10.0);
        let own = radius(points[0].3);
        let mut gaps: Vec<(f64, u32)> = (1..points.len())
            .map(|j| {
                let c = (own + radius(points[j].3)) * (1.0 - OVERLAP_TOLERANCE);
                ((p[j].0 - trial).length() - c, j as u32)
            })
            .collect();
        gaps.sort_by(|a, b| a.0.total_cmp(&b.0));
        let overlapping: Vec<_> = gaps.iter().filter(|g| g.0 < 0.0).collect();
        let expected_blocker = if overlapping.iter().any(|g| st[g.1 as usize].is_pinned()) {
            Some(Blocker::Pinned)
        } else if overlapping.is_empty() {
            None
        } else {
            Some(Blocker::Free)
        };
        assert_eq!(scan.blocker, expected_blocker, "round {round}");
        assert_eq!(
            g.blocker(&v, row, row, trial),
            expected_blocker,
            "round {round}"
        );
        // The nearest (when in the block) is the smallest gap; the margin
        // never exceeds the second smallest gap.
        let in_block = |j: u32| (p[j as usize].0 - trial).length() < 3.0 * g.side_um();
        if in_block(gaps[0].1) {
            assert_eq!(scan.nearest, Some(gaps[0].1), "round {round}");
        }
        assert!(
            scan.margin_um <= gaps[1].0.max(0.0) + 1e-12,
            "round {round}: margin {} beyond gap {}",
            scan.margin_um,
            gaps[1].0
        );
    }
}

#[test]
fn a_scan_finds_what_every_disc_checked_one_by_one_finds() {
    // Discs of r_p = 0.5 (contact 1.0) packed at random in a small drop,
    // green and red mixed, and trial points beside each: the scan's blocker
    // (red over green over none), its nearest disc and its margin against a
    // brute-force pass over every disc, the mover's own disc left out
    // wherever it lies in the block.
    let mut random = crate::analysis::Lcg(7);
    let mut grid = CellGrid::new(6.0, 0.5);
    let (mut positions, mut states) = (Vec::new(), Vec::new());
    for _ in 0..4000 {
        let p = DVec2::new(random.next() - 0.5, random.next() - 0.5) * 10.0;
        let clear = positions
            .iter()
            .all(|q: &Position| (q.0 - p).length_squared() >= 1.0);
        if clear && grid.insert(positions.len() as u32, p) {
            positions.push(Position(p));
            let red = random.next() < 0.3;
            states.push(if red {
                ColourState::Red
            } else {
                ColourState::Green
            });
        }
    }
    assert!(positions.len() > 40, "{} discs", positions.len());
    let (g, v) = (grid.geometry(), grid.view(&positions, &states, &[]));
    let mut blocked = [0usize; 3];
    for (row, p) in positions.iter().enumerate() {
        for _ in 0..8 {
            let step = DVec2::new(random.next() - 0.5, random.next() - 0.5) * 1.2;
            let trial = p.0 + step;
            let scan = g.scan_as::<false>(&v, row as u32, trial, 10.0);
            // Every other disc by its distance from the trial point.
            let mut near: Vec<(f64, usize)> = (0..positions.len())
                .filter(|&k| k != row)
                .map(|k| ((positions[k].0 - trial).length(), k))
                .collect();
            near.sort_by(|a, b| a.0.total_cmp(&b.0));
            let overlapping = near.iter().take_while(|(d, _)| d * d < 1.0);
            let expected = match overlapping.clone().any(|&(_, k)| states[k].is_pinned()) {
                true => Some(Blocker::Pinned),
                false => overlapping.clone().next().map(|_| Blocker::Free),
            };
            assert_eq!(scan.blocker, expected, "row {row}, trial {trial}");
            assert_eq!(scan.blocker, g.blocker(&v, row as u32, row as u32, trial));
            blocked[match expected {
                None => 0,
                Some(Blocker::Free) => 1,
                Some(Blocker::Pinned) => 2,
            }] += 1;
            // Within the block's reach the scan names the nearest disc.
            if let (Some(found), Some(&(d, _))) = (scan.nearest, near.first())
                && d < 1.0
            {
                let found_d = (positions[found as usize].0 - trial).length();
                assert_eq!(found_d, d, "row {row}");
            }
            // The margin (the room past the nearest disc, which the
            // certificate follows by name) never promises room that the
            // second nearest takes.
            let room = near.get(1).map_or(f64::INFINITY, |(d, _)| d - 1.0);
            assert!(scan.margin_um <= room.max(0.0) + 1e-12, "row {row}");
        }
    }
    // Every outcome occurred, so each was checked.
    assert!(blocked.iter().all(|&n| n > 20), "{blocked:?}");
}
