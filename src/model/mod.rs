//! The model's data: the components of a particle entity, the resources of a
//! world, the closed-form formulas (film, flow, fixing radius) and the random
//! streams. Nothing here runs a tick (`systems/` does), and nothing here is
//! there for speed (`engine/` is).

pub mod components;
pub mod contact_line;
pub mod flow;
pub mod lab;
pub mod lubrication;
pub mod particle;
pub mod physics;
pub mod resources;
pub mod species;
pub mod stream;
pub mod surface_speed;
