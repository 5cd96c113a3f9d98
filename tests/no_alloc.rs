//! The tick loop allocates nothing: after a warm-up, running the full schedule
//! (all effects) for many ticks performs zero heap allocations.

mod common;

use bevy_ecs::prelude::*;
use deposit::studies::alloc_counter::{CountingAllocator, allocations};
use deposit::model::resources::Clock;
use deposit::systems::schedule::build_schedule;
use deposit::sim::setup::build_world;

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn ticks_do_not_allocate() {
    for effects in ["adc", "a", "dc"] {
        let scene = common::small_scene(20.0, 700, 1.0, 1e-4, effects).scene;
        let mut world = build_world(&scene, 3).unwrap();
        let mut schedule = build_schedule(&scene.effects);
        let mut tick = 0;
        let mut step = |world: &mut World, schedule: &mut Schedule, n: u64| {
            for _ in 0..n {
                tick += 1;
                world.resource_mut::<Clock>().tick = tick;
                schedule.run(world);
            }
        };
        step(&mut world, &mut schedule, 10);
        let before = allocations();
        step(&mut world, &mut schedule, 2000);
        let during = allocations() - before;
        assert_eq!(
            during, 0,
            "effects {effects}: {during} allocations in 2000 ticks"
        );
    }
}
