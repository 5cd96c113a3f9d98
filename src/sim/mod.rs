//! One simulation in memory: building the world of one repeat from a scene
//! ([`setup`]), advancing it one tick at a time ([`Simulation::step`]), the
//! sampler of the observables (`sampler`, its angular front `run_front`)
//! and the state a checkpoint holds ([`checkpoint`]). A run on disk (its
//! folder, repeats, control) is [`crate::run`].

pub mod checkpoint;
pub(crate) mod run_front;
pub(crate) mod sampler;
pub mod setup;
mod simulation;

pub use simulation::{Particles, Simulation};
