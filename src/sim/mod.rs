//! Running the model: building the world of one repeat from a scene
//! ([`setup`]), advancing it one tick at a time ([`Simulation::step`]), and the
//! run loop that samples the observables ([`run`]).

pub mod run;
pub mod setup;
