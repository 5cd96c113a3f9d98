//! The engine's own tests: the executor alone, on hand-built worlds of
//! several domains.

use std::sync::Mutex;

use bevy_ecs::prelude::*;
use bevy_ecs::system::RunSystemOnce;
use glam::DVec2;

use super::*;
use crate::engine::domains::LayoutError as LayoutErrorKind;
use crate::model::components::ParticleId;
use crate::scene::parse_scene;
use crate::sim::setup::build_world_with;

/// A drop of 90 um with free particles on a square lattice of pitch
/// 4 um, rows grouped by domain (domains of at least 16 um: 9 or more).
fn wide_world() -> World {
    let scene = parse_scene(
        "Scene(name: \"engine\", droplet: (contact_radius_um: 90.0, contact_angle_deg: 30.0, \
         drying_time_s: 1.0), particles: (count: 1, radius_um: 0.5), effects: (diffusion: true, \
         advection: false, capillary_attraction: false), diffusion: (diffusivity_um2_per_s: 0.2), \
         time_step_s: 1e-3, seed: 1)",
        "engine test",
    )
    .unwrap();
    let mut positions = Vec::new();
    for i in -20..=20 {
        for j in -20..=20 {
            let p = DVec2::new(i as f64, j as f64) * 4.0;
            if p.length() < 80.0 {
                positions.push(p);
            }
        }
    }
    let states = vec![ColourState::Green; positions.len()];
    let mut world = build_world_with(&scene, &positions, &states, 1).unwrap();
    world
        .run_system_once(crate::systems::sort_rows_by_domain)
        .unwrap();
    let domains = world.resource::<Domains>();
    assert!(domains.count() >= 9 && domains.grouping().is_some());
    world
}

/// Runs one sweep of `visit` over `world` on `threads` threads.
fn sweep_world(
    world: &mut World,
    threads: usize,
    reach: Reach,
    visit: impl Fn(&mut DomainTask, &mut ()) + Sync + Send,
) -> Ran {
    let mut grid = world.remove_resource::<CellGrid>().unwrap();
    let mut domains = world.remove_resource::<Domains>().unwrap();
    let mut clearances = world.remove_resource::<Clearances>();
    let (mut counters, mut activity) = (NumericsCounters::default(), TickActivity::default());
    let mut query = world.query::<(&mut Position, &mut ColourState, Option<&Species>)>();
    let mut table = query.contiguous_iter_mut(world).unwrap();
    let (mut p, mut s, species) = table.next().unwrap();
    let columns = SweepColumns {
        positions: p.bypass_change_detection(),
        states: s.bypass_change_detection(),
        species: species.unwrap_or(&[]),
    };
    let mut units = vec![(); domains.count()];
    let crew = Crew::new(threads);
    let parts = SweepParts {
        grid: &mut grid,
        domains: &mut domains,
        clearances: clearances.as_mut(),
        counters: &mut counters,
        activity: &mut activity,
        crew: Some(&crew),
    };
    let ran = sweep(parts, columns, reach, &mut units, visit);
    world.insert_resource(grid);
    world.insert_resource(domains);
    if let Some(c) = clearances {
        world.insert_resource(c);
    }
    ran
}

#[test]
fn a_sweep_runs_concurrently_only_when_its_halo_fits_the_allowance() {
    let mut world = wide_world();
    let (allowance, block) = (
        world.resource::<Domains>().allowance_um(),
        world.resource::<CellGrid>().geometry().block_reach_um(),
    );
    let fits = Reach::Steps {
        longest_um: allowance - block,
    };
    assert_eq!(
        sweep_world(&mut world, 2, fits, |_, _| {}),
        Ran::Concurrently
    );
    // A hair more, and the halo (step plus block) no longer fits.
    let beyond = Reach::Steps {
        longest_um: allowance - block + 1e-3,
    };
    assert_eq!(
        sweep_world(&mut world, 2, beyond, |_, _| {}),
        Ran::Sequentially
    );
    assert_eq!(
        sweep_world(&mut world, 1, fits, |_, _| {}),
        Ran::Sequentially
    );
    // A capillary reach as wide as the allowance leaves no room for the
    // landing's neighbourhood in the domains' colours, but blocks of domains
    // keep it apart: the jumps run concurrently, block by block.
    let jumps = Reach::Jumps {
        reach_um: allowance,
    };
    let grid = *world.resource::<CellGrid>().geometry();
    let block = world.resource::<Domains>().block_for(jumps.halo_um(&grid));
    assert!(block.is_some_and(|k| k > 1), "{block:?}");
    assert_eq!(
        sweep_world(&mut world, 2, jumps, |_, _| {}),
        Ran::Concurrently
    );
    // Steps as long are counted in the certificates' drift, which follows
    // the domains' colours: they run one domain at a time instead.
    let long_steps = Reach::Steps {
        longest_um: allowance,
    };
    assert_eq!(
        sweep_world(&mut world, 2, long_steps, |_, _| {}),
        Ran::Sequentially
    );
    // A reach beyond every block's allowance: one domain at a time.
    let wide = Reach::Jumps { reach_um: 1e3 };
    assert_eq!(
        world.resource::<Domains>().block_for(wide.halo_um(&grid)),
        None
    );
    assert_eq!(
        sweep_world(&mut world, 2, wide, |_, _| {}),
        Ran::Sequentially
    );
    assert_eq!(
        sweep_world(&mut world, 2, Reach::InPlace, |_, _| {}),
        Ran::Concurrently
    );
}

#[test]
#[should_panic(expected = "beyond the sweep's declared reach")]
fn a_move_beyond_the_declared_reach_is_refused_before_it_is_written() {
    let mut world = wide_world();
    let declared = Reach::Steps { longest_um: 0.1 };
    sweep_world(&mut world, 2, declared, |task, _| {
        let Some(row) = task.rows().next() else {
            return;
        };
        let from = task.position(row);
        // 1 um: ten times what the sweep was told.
        task.move_to(row, from, from + DVec2::X, 1.0);
    });
}

#[test]
#[should_panic(expected = "beyond the sweep's declared reach")]
fn a_scan_beyond_the_declared_reach_is_refused() {
    let mut world = wide_world();
    sweep_world(
        &mut world,
        2,
        Reach::Steps { longest_um: 0.1 },
        |task, _| {
            let Some(row) = task.rows().next() else {
                return;
            };
            let far = task.position(row) + DVec2::new(0.0, 5.0);
            task.scan_as::<false>(row, far, 1.0);
        },
    );
}

#[test]
fn a_wrong_reach_on_one_thread_is_only_slow() {
    // Sequential sweeps share nothing: no check, no refusal.
    let mut world = wide_world();
    let ran = sweep_world(
        &mut world,
        1,
        Reach::Steps { longest_um: 0.1 },
        |task, _| {
            let Some(row) = task.rows().next() else {
                return;
            };
            let from = task.position(row);
            task.move_to(row, from, from + DVec2::new(1.0, 1.0), 2f64.sqrt());
        },
    );
    assert_eq!(ran, Ran::Sequentially);
}

#[test]
fn every_row_is_visited_once_each_domain_in_row_order() {
    let mut world = wide_world();
    let rows = world.query::<&ParticleId>().iter(&world).count();
    for threads in [1, 2] {
        let visits = Mutex::new(Vec::new());
        sweep_world(&mut world, threads, Reach::InPlace, |task, _| {
            let mine: Vec<usize> = task.rows().map(|r| r.index()).collect();
            visits.lock().unwrap().push(mine);
        });
        let visits = visits.into_inner().unwrap();
        let domains = world.resource::<Domains>();
        assert_eq!(visits.len(), domains.count());
        let mut all: Vec<usize> = visits.iter().flatten().copied().collect();
        if threads == 1 {
            // One after another: exactly the row order.
            assert_eq!(all, (0..rows).collect::<Vec<_>>());
        }
        all.sort_unstable();
        all.dedup();
        assert_eq!(
            all.len(),
            rows,
            "{threads} threads: a row missed or repeated"
        );
    }
}

/// The gap between the homes of domains `a` and `b`, each widened by
/// `widen`, along the axis where they are farthest apart, um (negative when
/// the widened squares overlap).
fn region_gap(domains: &Domains, a: usize, b: usize, widen: DVec2) -> f64 {
    let (lo_a, hi_a) = domains.home(a);
    let (lo_b, hi_b) = domains.home(b);
    (lo_b - widen - (hi_a + widen))
        .max(lo_a - widen - (hi_b + widen))
        .max_element()
}

#[test]
fn the_write_regions_of_one_colour_never_meet() {
    // Two domains of one colour are a domain apart; their regions (home
    // widened by twice the allowance) keep two cells between them.
    let world = wide_world();
    let domains = world.resource::<Domains>();
    let cell = world.resource::<CellGrid>().geometry().side_um();
    let widen = DVec2::splat(2.0 * domains.allowance_um());
    for colour in 0..4 {
        let range = domains.colour(colour);
        for a in range.clone() {
            for b in range.clone().filter(|&b| b > a) {
                let gap = region_gap(domains, a, b, widen);
                assert!(gap >= 2.0 * cell - 1e-9, "domains {a} and {b}: gap {gap}");
            }
        }
    }
}

/// The domains a jump sweep of capillary reach `reach_um` visits, in the
/// order it visits them on `threads` threads (one list per task).
fn jump_visits(world: &mut World, threads: usize, reach_um: f64) -> Vec<usize> {
    let visits = Mutex::new(Vec::new());
    let domains = world.resource::<Domains>().clone();
    sweep_world(world, threads, Reach::Jumps { reach_um }, |task, _| {
        let rows = task.rows().indices();
        // The domain whose rows these are (empty domains share a start).
        let d = (0..domains.count())
            .find(|&d| domains.rows(d) == rows)
            .unwrap();
        visits.lock().unwrap().push(d);
    });
    visits.into_inner().unwrap()
}

#[test]
fn a_jump_sweep_over_blocks_visits_every_domain_once_block_by_block() {
    let mut world = wide_world();
    let allowance = world.resource::<Domains>().allowance_um();
    let grid = *world.resource::<CellGrid>().geometry();
    let domains = world.resource::<Domains>().clone();
    let domains = &domains;
    let reach_um = allowance;
    let k = domains
        .block_for(Reach::Jumps { reach_um }.halo_um(&grid))
        .unwrap();
    // The order MODEL.md states: colour by colour of the blocks, row by
    // row, each block's domains in index order.
    let blocks = domains.blocks_per_side(k).pow(2);
    let expected: Vec<usize> = (0..4)
        .flat_map(|c| (0..blocks).filter(move |&b| domains.block_colour(b, k) == c))
        .flat_map(|b| {
            let of_block: Vec<usize> = domains.domains_of_block(b, k).collect();
            assert!(of_block.is_sorted(), "block {b}: not in index order");
            of_block
        })
        .collect();
    let mut seen = expected.clone();
    seen.sort_unstable();
    assert_eq!(seen, (0..domains.count()).collect::<Vec<_>>());
    // Empty domains are found by their (shared) empty row range: compare
    // the occupied ones.
    let occupied = |v: Vec<usize>| -> Vec<usize> {
        v.into_iter()
            .filter(|&d| !domains.rows(d).is_empty())
            .collect()
    };
    assert_eq!(
        occupied(jump_visits(&mut world, 1, reach_um)),
        occupied(expected.clone())
    );
    let mut two = occupied(jump_visits(&mut world, 2, reach_um));
    two.sort_unstable();
    let mut all = occupied(expected);
    all.sort_unstable();
    assert_eq!(two, all, "2 threads: a domain missed or repeated");
}

#[test]
fn the_write_regions_of_blocks_of_one_colour_never_meet() {
    // Two domains in different blocks of one colour are `k L` apart; their
    // regions (home widened by the allowance and the blocks' reach
    // allowance) keep two cells between them.
    let world = wide_world();
    let domains = world.resource::<Domains>();
    let cell = world.resource::<CellGrid>().geometry().side_um();
    for k in 2..=3 {
        let widen = DVec2::splat(domains.allowance_um() + domains.reach_allowance_um(k));
        let blocks = domains.blocks_per_side(k).pow(2);
        for a_block in 0..blocks {
            for b_block in (a_block + 1..blocks)
                .filter(|&b| domains.block_colour(b, k) == domains.block_colour(a_block, k))
            {
                for a in domains.domains_of_block(a_block, k) {
                    for b in domains.domains_of_block(b_block, k) {
                        let gap = region_gap(domains, a, b, widen);
                        assert!(
                            gap >= 2.0 * cell - 1e-9,
                            "k {k}, domains {a} and {b}: gap {gap}"
                        );
                    }
                }
            }
        }
    }
}

/// The rows of `world` that lie outside the allowance of the domain whose
/// rows hold them, under the layout `row_starts`.
fn rows_astray(world: &mut World, row_starts: &[u32]) -> usize {
    let positions: Vec<DVec2> = world
        .query::<&Position>()
        .iter(world)
        .map(|p| p.0)
        .collect();
    let domains = world.resource::<Domains>();
    (0..domains.count())
        .map(|d| {
            (row_starts[d] as usize..row_starts[d + 1] as usize)
                .filter(|&row| !domains.within_allowance(d, positions[row]))
                .count()
        })
        .sum()
}

#[test]
fn a_shifted_row_layout_is_refused_and_never_swept_concurrently() {
    // The probe: every domain's first row moved 60 rows on. Taken as
    // grouped, its domains' rows would lie in other domains' regions while
    // the domains of one colour run at once.
    let mut world = wide_world();
    let positions: Vec<DVec2> = world
        .query::<&Position>()
        .iter(&world)
        .map(|p| p.0)
        .collect();
    let (good, due) = world.resource::<Domains>().row_layout();
    let good = good.to_vec();
    assert!(!due);
    let count = positions.len() as u32;
    let mut shifted = good.clone();
    let last = shifted.len() - 1;
    for start in &mut shifted[1..last] {
        *start = (*start + 60).min(count);
    }
    let astray = rows_astray(&mut world, &shifted);
    assert!(astray > 500, "only {astray} rows astray");
    let mut domains = world.remove_resource::<Domains>().unwrap();
    let refused = domains.restore_row_layout(&shifted, false, &positions);
    assert!(
        matches!(refused, Err(LayoutErrorKind::NotGrouped { .. })),
        "{refused:?}"
    );
    assert!(refused.unwrap_err().to_string().contains("grouping"));
    assert_eq!(domains.row_layout(), (&good[..], false), "nothing changed");
    // Said to be due for a renumbering, it is taken, and swept one domain
    // at a time until the rows are regrouped.
    assert_eq!(
        domains.restore_row_layout(&shifted, true, &positions),
        Ok(())
    );
    assert!(domains.grouping().is_none());
    world.insert_resource(domains);
    assert_eq!(
        sweep_world(&mut world, 2, Reach::InPlace, |_, _| {}),
        Ran::Sequentially
    );
    // The layout saved by a run is taken as grouped, and swept concurrently.
    let mut domains = world.remove_resource::<Domains>().unwrap();
    assert_eq!(domains.restore_row_layout(&good, false, &positions), Ok(()));
    world.insert_resource(domains);
    assert_eq!(
        sweep_world(&mut world, 2, Reach::InPlace, |_, _| {}),
        Ran::Concurrently
    );
}

#[test]
fn a_sweep_whose_particle_leaves_home_drops_the_grouping() {
    // One particle pushed two domains towards the centre (between two
    // lattice rows), far past its home's allowance: the next sweep runs one
    // domain at a time.
    let mut world = wide_world();
    let side = world.resource::<Domains>().side_um();
    let push = Reach::Steps {
        longest_um: 3.0 * side,
    };
    let first_row = std::sync::atomic::AtomicBool::new(true);
    sweep_world(&mut world, 1, push, |task, _| {
        let Some(row) = task.rows().next() else {
            return;
        };
        if first_row.swap(false, std::sync::atomic::Ordering::Relaxed) {
            let from = task.position(row);
            let to = DVec2::new(from.x - 2.0 * side * from.x.signum(), from.y + 2.0);
            task.move_to(row, from, to, (to - from).length());
        }
    });
    assert!(world.resource::<Domains>().grouping().is_none());
    assert_eq!(
        sweep_world(&mut world, 2, Reach::InPlace, |_, _| {}),
        Ran::Sequentially
    );
}

#[test]
fn the_landing_flags_are_read_eight_at_a_time_and_one_by_one_at_the_end() {
    // A whole word of eight, each flag alone raised, and the short last
    // chunk of every length.
    assert!(!any_flag(&[false; 8]));
    for k in 0..8 {
        let mut eight = [false; 8];
        eight[k] = true;
        assert!(any_flag(&eight), "flag {k} of eight");
    }
    for len in 0..8 {
        assert!(!any_flag(&vec![false; len]));
        for k in 0..len {
            let mut short = vec![false; len];
            short[k] = true;
            assert!(any_flag(&short), "flag {k} of {len}");
        }
    }
}
