//! The model's data: the components of a particle entity, the resources of a
//! world, the closed-form formulas, the spatial grid, the domain
//! decomposition and the clearance certificates the systems share. Nothing
//! here runs a tick; `systems/` does.

pub mod clearance;
pub mod components;
pub mod domains;
pub mod flow;
pub mod grid;
pub mod physics;
pub mod resources;
pub mod species;
pub mod stream;
