//! The tick schedule, built from the scene's effects: the systems in the
//! paper's order (MODEL.md "One tick") after the rows' bookkeeping, a disabled
//! effect's system absent.

use bevy_ecs::prelude::*;
use bevy_ecs::schedule::{LogLevel, ScheduleBuildSettings, SingleThreadedExecutor};

use crate::scene::Scene;
use crate::systems;

/// The steps of one tick, in order.
#[derive(SystemSet, Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum TickSystems {
    /// Step 0: rows regrouped by domain when a particle strayed from its
    /// home (bookkeeping of the sweep order, no rule of the model).
    SortRows,
    /// 1a. The moving contact line's `R(t)` and `theta(t)` (beyond the paper).
    ContactLine,
    /// 1. `theta(t)` and `R_f(t)`.
    FixingRadius,
    /// 2. Colour-state transitions.
    Transitions,
    /// 3. Diffusion of green and yellow particles.
    Diffusion,
    /// 3b. Diffusion in `z` (the vertical only).
    VerticalDiffusion,
    /// 4. Advection of green particles (by the resolved flow with the vertical).
    Advection,
    /// 4c. Sedimentation (the vertical only).
    Sedimentation,
    /// 4d. The free surface: heights into the film, capture (the vertical only).
    FreeSurface,
    /// 4b. Adsorption onto the substrate (beyond the paper).
    Adsorption,
    /// 5. Capillary attraction of black particles.
    CapillaryAttraction,
    /// 6. The bottom layer's edge: rows in or out of the grid (passing
    ///    over only), after every move and pinning of the tick.
    LayerEdge,
}

/// The vertical's own steps (MODEL.md "The vertical"): diffusion in `z`
/// with diffusion on, sedimentation when asked, the free surface always,
/// the layer's edge with passing over.
fn add_vertical_systems(
    schedule: &mut Schedule,
    scene: &Scene,
    vertical: crate::scene::VerticalSpec,
) {
    if scene.effects.diffusion {
        schedule.add_systems(systems::diffuse_vertical.in_set(TickSystems::VerticalDiffusion));
    }
    if vertical.sedimentation {
        schedule.add_systems(systems::sediment.in_set(TickSystems::Sedimentation));
    }
    schedule.add_systems(systems::follow_free_surface.in_set(TickSystems::FreeSurface));
    if vertical.passing_over {
        schedule.add_systems(systems::settle_layer.in_set(TickSystems::LayerEdge));
    }
}

/// Label of the tick schedule.
#[derive(bevy_ecs::schedule::ScheduleLabel, Debug, Clone, PartialEq, Eq, Hash)]
pub struct Tick;

/// One tick's schedule for the scene's effects: single-threaded (the systems run
/// one after another, each using every core inside its own sweep, and they all
/// share the grid), with ambiguity detection as an error so that two systems
/// touching the same data without an order cannot slip in.
pub fn build_schedule(scene: &Scene) -> Schedule {
    let effects = &scene.effects;
    let mut schedule = Schedule::new(Tick);
    schedule.set_executor(SingleThreadedExecutor::new());
    schedule.set_build_settings(ScheduleBuildSettings {
        ambiguity_detection: LogLevel::Error,
        ..Default::default()
    });
    schedule.configure_sets(
        (
            TickSystems::SortRows,
            TickSystems::ContactLine,
            TickSystems::FixingRadius,
            TickSystems::Transitions,
            TickSystems::Diffusion,
            TickSystems::VerticalDiffusion,
            TickSystems::Advection,
            TickSystems::Sedimentation,
            TickSystems::FreeSurface,
            TickSystems::Adsorption,
            TickSystems::CapillaryAttraction,
            TickSystems::LayerEdge,
        )
            .chain(),
    );
    schedule.add_systems(systems::sort_rows_by_domain.in_set(TickSystems::SortRows));
    if !scene.droplet.contact_line.is_pinned() {
        schedule.add_systems(systems::move_contact_line.in_set(TickSystems::ContactLine));
    }
    schedule.add_systems(systems::update_fixing_radius.in_set(TickSystems::FixingRadius));
    schedule.add_systems(systems::apply_transitions.in_set(TickSystems::Transitions));
    if effects.diffusion {
        schedule.add_systems(systems::diffuse.in_set(TickSystems::Diffusion));
    }
    match (effects.advection, scene.vertical) {
        (true, None) => {
            schedule.add_systems(systems::advect.in_set(TickSystems::Advection));
        }
        (true, Some(_)) => {
            schedule.add_systems(systems::advect_resolved.in_set(TickSystems::Advection));
        }
        (false, _) => {}
    }
    if let Some(v) = scene.vertical {
        add_vertical_systems(&mut schedule, scene, v);
    }
    match (scene.adsorption.is_some(), scene.vertical.is_some()) {
        (true, false) => {
            schedule.add_systems(systems::adsorb.in_set(TickSystems::Adsorption));
        }
        (true, true) => {
            schedule.add_systems(systems::adsorb_on_substrate.in_set(TickSystems::Adsorption));
        }
        (false, _) => {}
    }
    if effects.capillary_attraction {
        schedule.add_systems(systems::attract_capillary.in_set(TickSystems::CapillaryAttraction));
    }
    schedule
}

/// Short names of the systems of an initialised schedule, in execution order.
pub fn system_names(schedule: &Schedule) -> Vec<String> {
    schedule
        .systems()
        .map(|systems| {
            systems
                .map(|(_, system)| {
                    let full = system.name().to_string();
                    full.rsplit("::").next().unwrap_or(&full).to_string()
                })
                .collect()
        })
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::resources::Clock;
    use crate::systems::test_support::*;

    #[test]
    fn a_system_touching_the_tick_data_without_an_order_is_refused() {
        // A system that writes the clock but is in no set: it could run
        // before or after `update_fixing_radius`, which reads it. The
        // schedule must refuse to build rather than pick one.
        let scene = test_scene(3);
        let mut world = world_with(
            15.0,
            &[(0.0, 0.0, crate::model::components::ColourState::Green)],
        );
        let mut schedule = build_schedule(&scene);
        schedule.add_systems(|mut clock: ResMut<Clock>| clock.tick += 1);
        let Err(error) = schedule.initialize(&mut world) else {
            panic!("an ambiguous schedule was built");
        };
        let text = format!("{error:?}").to_lowercase();
        assert!(text.contains("ambigu"), "{text}");
        // The schedule as built is unambiguous.
        let mut schedule = build_schedule(&scene);
        schedule.initialize(&mut world).unwrap();
    }
}
