//! Components of a particle entity: where it is, what state (colour) it is in,
//! and its fixed index in the sweep order.

use bevy_ecs::prelude::Component;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Disc centre in the substrate plane, um, origin on the droplet axis.
#[derive(Component, Debug, Clone, Copy, PartialEq)]
pub struct Position(pub DVec2);

/// Index of the particle in the fixed sweep order (0-based), and its slot in the
/// [`CellList`](crate::model::cell_list::CellList) mirror arrays.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct ParticleIndex(pub u32);

/// The paper's colour of a particle: which mechanisms can move it
/// (MODEL.md "Particle states"). Kept as one enum component so that a state
/// change is a byte write, never an archetype move.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum ColourState {
    /// Free in the bulk liquid: moved by diffusion and advection.
    Green = 0,
    /// Blocked by the deposit: the flow no longer moves it, diffusion still does.
    Yellow = 1,
    /// Inside the fixing band `|r - R_f| <= r_p`, held by the meniscus: moved only
    /// by capillary attraction.
    Black = 2,
    /// Pinned to the substrate for good: never moves again.
    Red = 3,
}

impl ColourState {
    /// All states, in the order of their integer codes.
    pub const ALL: [ColourState; 4] = [Self::Green, Self::Yellow, Self::Black, Self::Red];

    /// Lower-case name used in CSV files and reports.
    pub fn name(self) -> &'static str {
        match self {
            Self::Green => "green",
            Self::Yellow => "yellow",
            Self::Black => "black",
            Self::Red => "red",
        }
    }

    /// Black or red: held by the meniscus or the substrate. A green particle
    /// blocked by one of these turns yellow; capillary attraction pulls towards them.
    pub fn is_pinned(self) -> bool {
        matches!(self, Self::Black | Self::Red)
    }
}
