//! The schedule holds exactly the enabled systems, in the paper's order, and
//! the world holds only the resources those systems need.

mod common;

use deposit::engine::clearance::Clearances;
use deposit::model::resources::{Adsorption, CapillaryReach, DiffusionStep, DomainStreams};
use deposit::sim::setup::build_world;
use deposit::systems::schedule::{build_schedule, system_names};

#[test]
fn schedule_has_exactly_the_enabled_systems_in_paper_order() {
    // `s`: with a substrate adsorption section (beyond the paper).
    for effects in ["", "a", "d", "c", "ad", "ac", "dc", "adc", "as", "adcs"] {
        let mut loaded = common::small_scene(12.0, 20, 1.0, 1e-3, effects);
        if effects.contains('s') {
            loaded = loaded
                .with(|s| s.adsorption = Some(deposit::scene::AdsorptionSpec { rate_per_s: 1.0 }))
                .unwrap();
        }
        let mut schedule = build_schedule(&loaded);
        let mut world = build_world(&loaded, 1).unwrap();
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
        if effects.contains('s') {
            expected.push("adsorb");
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
            effects.contains('d') || effects.contains('s'),
            "{effects:?}: random streams only for diffusion and adsorption"
        );
        assert_eq!(
            world.contains_resource::<Adsorption>(),
            effects.contains('s'),
            "{effects:?}"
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

#[test]
fn the_vertical_schedule_adsorbs_on_contact_in_the_flat_adsorptions_place() {
    // ADC with the vertical and adsorption: the vertical's own steps, and
    // adsorption on contact where the flat model has `adsorb`.
    let loaded = common::small_scene(12.0, 20, 1.0, 1e-3, "adc")
        .with(|s| {
            s.vertical = Some(ron::from_str("()").unwrap());
            s.adsorption = Some(deposit::scene::AdsorptionSpec { rate_per_s: 1.0 });
        })
        .unwrap();
    let mut schedule = build_schedule(&loaded);
    let mut world = build_world(&loaded, 1).unwrap();
    schedule.initialize(&mut world).unwrap();
    let expected = [
        "sort_rows_by_domain",
        "update_fixing_radius",
        "apply_transitions",
        "diffuse",
        "diffuse_vertical",
        "advect_resolved",
        "follow_free_surface",
        "adsorb_on_substrate",
        "attract_capillary",
    ];
    assert_eq!(system_names(&schedule), expected);
    assert!(world.contains_resource::<Adsorption>());
    schedule.run(&mut world);
}
