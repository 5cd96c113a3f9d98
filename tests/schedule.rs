//! The schedule holds exactly the enabled systems, in the paper's order, and
//! the world holds only the resources those systems need.

mod common;

use deposit::model::clearance::Clearances;
use deposit::model::resources::{CapillaryReach, DiffusionStep, DomainStreams};
use deposit::sim::setup::build_world;
use deposit::systems::schedule::{build_schedule, system_names};

#[test]
fn schedule_has_exactly_the_enabled_systems_in_paper_order() {
    for effects in ["", "a", "d", "c", "ad", "ac", "dc", "adc"] {
        let loaded = common::small_scene(12.0, 20, 1.0, 1e-3, effects);
        let mut schedule = build_schedule(&loaded.scene.effects);
        let mut world = build_world(&loaded.scene, 1).unwrap();
        schedule.initialize(&mut world).unwrap();
        let mut expected = vec![
            "sort_rows_by_domain",
            "update_fixing_radius",
            "apply_transitions",
        ];
        if effects.contains('d') {
            expected.push("diffuse");
        }
        if effects.contains('a') {
            expected.push("advect");
        }
        if effects.contains('c') {
            expected.push("attract_capillary");
        }
        assert_eq!(system_names(&schedule), expected, "effects {effects:?}");
        assert_eq!(
            world.contains_resource::<DiffusionStep>(),
            effects.contains('d'),
            "{effects:?}"
        );
        assert_eq!(
            world.contains_resource::<DomainStreams>(),
            effects.contains('d'),
            "{effects:?}: random streams only for diffusion"
        );
        assert_eq!(
            world.contains_resource::<Clearances>(),
            effects.contains('d') || effects.contains('a'),
            "{effects:?}: certificates only for diffusion and advection"
        );
        assert_eq!(
            world.contains_resource::<CapillaryReach>(),
            effects.contains('c'),
            "{effects:?}"
        );
        // And it runs.
        schedule.run(&mut world);
    }
}
