//! The model's data: the components of a particle entity, the resources of a
//! world, the closed-form formulas, and the spatial grid the systems share.
//! Nothing here runs a tick; `systems/` does.

pub mod cell_list;
pub mod components;
pub mod physics;
pub mod resources;
