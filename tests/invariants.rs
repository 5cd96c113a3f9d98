//! Full small runs: physical invariants at every tick (MODEL.md "Where the
//! numerics bite"): no overlap, particle count conserved, no NaN, nobody beyond
//! `R_f(0) + r_p`, red particles never move or change, states change only as
//! the model allows, and every particle black or red at the end.

mod common;

use common::*;
use deposit::model::components::ColourState;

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
