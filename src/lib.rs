//! `deposit`: colloidal particles in a drying sessile droplet, as an ECS
//! simulation (Kolegov & Barash, Phys. Rev. E 100, 033304, 2019; the model with
//! every open choice fixed is `docs/MODEL.md`, summarised in the README).
//!
//! One tick, in order (each step one system in `systems/`):
//! 1. fixing radius `R_f(t)`;
//! 2. state transitions (green, yellow, black, red);
//! 3. diffusion;
//! 4. advection;
//! 5. capillary attraction.
//!
//! The crate is layered; each layer uses only those listed before it (no
//! module cycles):
//! * [`model`]: components, resources, closed-form physics;
//! * [`engine`]: the spatial grid, the domains, the parallel sweep and the
//!   clearance certificates (no rule of the model: speed only);
//! * [`scene`]: the RON description of a run, its validation and overrides;
//! * [`systems`]: what runs inside a tick, and the schedule built from a scene;
//! * [`analysis`]: observables of a configuration, per repeat and over repeats;
//! * [`io`]: output folders, files, trajectories, pictures, reports;
//! * [`sim`]: one simulation in memory: building a world,
//!   [`sim::Simulation::step`], the sampler, the checkpoint state;
//! * [`run`]: a run on disk: its folder, repeats, checkpoints, control, launch;
//! * [`studies`]: `check`, convergence, sweeps, benchmarks;
//! * [`cli`]: the handler of each subcommand (the binary parses and dispatches).
//!
//! Units: micrometres (um) and seconds (s) throughout.
//!
//! # A first run
//!
//! `examples/one_drop.rs` (`cargo run --release --example one_drop`), run
//! here as a doctest too: a scene from RON text, twenty ticks, the particles
//! read by id.
//!
#![doc = concat!("```rust\n", include_str!("../examples/one_drop.rs"), "```")]
#![warn(missing_docs)]

pub mod analysis;
pub mod cli;
pub mod engine;
pub mod io;
pub mod model;
pub mod run;
pub mod scene;
pub mod sim;
pub mod studies;

// The systems live in a top-level `systems/` folder beside `src/`, one file per
// system, but are compiled into this one crate: `cargo test`, `cargo fmt` and
// packaging see them, and they reach `crate::model` without a dependency
// cycle between crates.
#[path = "../systems/mod.rs"]
pub mod systems;
