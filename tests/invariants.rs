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

#[test]
fn a_bidisperse_drop_keeps_every_invariant_at_its_own_radii() {
    // Small and large discs (ratio 2) at a dense area fraction, every effect:
    // no overlap at r_i + r_j, nobody beyond the largest R_f,i(0) + r_i.
    let scene = common::SceneBuilder::new("bidisperse")
        .species(&[("small", 300, 0.25), ("large", 120, 0.5)])
        .effects("adc")
        .diffusion(0.3, deposit::scene::StepConvention::Paper)
        .capillary_reach_um(7.0)
        .seed(3)
        .parse_as("bidisperse test")
        .unwrap();
    let states = run_checked(&scene, 250);
    assert!(
        states
            .iter()
            .all(|s| matches!(s, ColourState::Red | ColourState::Black)),
        "{states:?}"
    );
}
