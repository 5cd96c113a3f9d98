//! `deposit`: colloidal particles in a drying sessile droplet, as an ECS
//! simulation (Kolegov & Barash, Phys. Rev. E 100, 033304, 2019; the model with
//! every open choice fixed is `MODEL.md`, summarised in the README).
//!
//! One tick, in order (each step one system in `systems/`):
//! 1. fixing radius `R_f(t)`;
//! 2. state transitions (green, yellow, black, red);
//! 3. diffusion;
//! 4. advection;
//! 5. capillary attraction.
//!
//! Units: micrometres (um) and seconds (s) throughout.
#![warn(missing_docs)]

pub mod alloc_counter;
pub mod bench;
pub mod cell_list;
pub mod components;
pub mod convergence;
pub mod domain;
pub mod ensemble;
pub mod movement;
pub mod observe;
pub mod output;
pub mod physics;
pub mod plot;
pub mod reference;
pub mod resources;
pub mod run;
pub mod run_folder;
pub mod scene;
pub mod schedule;
pub mod setup;
pub mod sweep;
pub mod trajectory;

// The systems live in a top-level `systems/` folder beside `src/`, one file per
// system, but are compiled into this one crate: `cargo test`, `cargo fmt` and
// packaging see them, and they reach `crate::components` without a dependency
// cycle between crates.
#[path = "../systems/mod.rs"]
pub mod systems;
