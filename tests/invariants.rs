//! Full small runs: physical invariants at every tick (MODEL.md "Where the
//! numerics bite"): no overlap, particle count conserved, no NaN, nobody beyond
//! `R_f(0) + r_p`, red particles never move or change, states change only as
//! the model allows, and every particle black or red at the end.

mod common;

use bevy_ecs::prelude::*;
use common::*;
use deposit::components::ColourState;
use deposit::resources::Clock;
use deposit::schedule::build_schedule;
use deposit::setup::{build_world, derive};

/// Steps a scene's first repeat tick by tick, checking invariants; returns the final states.
fn run_checked(loaded: &deposit::scene::LoadedScene, check_every: u64) -> Vec<ColourState> {
    let scene = &loaded.scene;
    let derived = derive(scene);
    let rp = scene.particles.radius_um;
    let limit = derived.droplet.initial_fixing_radius_um + rp;
    let mut world = build_world(scene, 5).unwrap();
    let mut schedule = build_schedule(&scene.effects);
    let (mut positions, mut states) = snapshot(&mut world);
    assert_eq!(positions.len(), scene.particles.count as usize);
    assert_valid_configuration(&positions, rp, limit, "start");
    assert!(states.iter().all(|s| *s == ColourState::Green));
    for tick in 1..=derived.total_ticks {
        world.resource_mut::<Clock>().tick = tick;
        schedule.run(&mut world);
        let (new_positions, new_states) = snapshot(&mut world);
        assert_eq!(
            new_positions.len(),
            positions.len(),
            "particle count changed at tick {tick}"
        );
        for i in 0..positions.len() {
            assert!(
                allowed_transition(states[i], new_states[i]),
                "tick {tick}: particle {i} went {:?} -> {:?}",
                states[i],
                new_states[i]
            );
            if states[i] == ColourState::Red {
                assert_eq!(
                    new_positions[i], positions[i],
                    "tick {tick}: red particle {i} moved"
                );
            }
        }
        if tick % check_every == 0 || tick == derived.total_ticks {
            assert_valid_configuration(&new_positions, rp, limit, &format!("tick {tick}"));
        }
        positions = new_positions;
        states = new_states;
    }
    states
}

#[test]
fn all_effects_small_droplet_keeps_every_invariant() {
    let scene = small_scene(15.0, 300, 1.0, 1e-4, "adc");
    let states = run_checked(&scene, 250);
    assert!(
        states
            .iter()
            .all(|s| matches!(s, ColourState::Red | ColourState::Black)),
        "{states:?}"
    );
}

#[test]
fn every_effect_combination_keeps_every_invariant() {
    for effects in ["a", "dc", "ac", "ad", "d", "c", ""] {
        let scene = small_scene(12.0, 150, 0.5, 2e-4, effects);
        let states = run_checked(&scene, 500);
        assert!(
            states
                .iter()
                .all(|s| matches!(s, ColourState::Red | ColourState::Black)),
            "effects {effects:?}: not all pinned at the end"
        );
    }
}
