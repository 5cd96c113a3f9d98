//! The tick loop allocates nothing: after a warm-up, running the full schedule
//! (all effects) for many ticks performs zero heap allocations.

mod common;

use deposit::sim::Simulation;
use deposit::studies::alloc_counter::{CountingAllocator, allocations};

#[global_allocator]
static ALLOCATOR: CountingAllocator = CountingAllocator;

#[test]
fn ticks_do_not_allocate() {
    for effects in ["adc", "a", "dc"] {
        let scene = common::small_scene(20.0, 700, 1.0, 1e-4, effects).scene;
        let mut sim = Simulation::new(&scene, 3).unwrap();
        sim.step_to(10);
        let before = allocations();
        sim.step_to(2010);
        let during = allocations() - before;
        assert_eq!(
            during, 0,
            "effects {effects}: {during} allocations in 2000 ticks"
        );
    }
}
