//! Components of a particle entity: who it is, where it is, what state
//! (colour) it is in, in a drop of several sizes which species it is, and
//! with a trajectory when it was captured. [`crate::model::particle`] lists
//! them once, as the columns of a row.
//!
//! All particles live in one table whose rows are the sweep order (grouped by
//! domain, see [`crate::engine::domains`]); a renumbering moves a particle's
//! components to another row together, so its [`ParticleId`] names it for
//! good while its row may change.

use bevy_ecs::prelude::Component;
use glam::DVec2;
use serde::{Deserialize, Serialize};

/// Disc centre in the substrate plane, um, origin on the droplet axis.
/// `repr(transparent)`, so that a column of positions is a slice of points.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[repr(transparent)]
pub struct Position(pub DVec2);

impl Position {
    /// A column of positions as plain points.
    pub fn points(column: &[Position]) -> &[DVec2] {
        // SAFETY: `Position` is `repr(transparent)` over `DVec2`, so the two
        // slices have the same layout.
        unsafe { std::slice::from_raw_parts(column.as_ptr().cast::<DVec2>(), column.len()) }
    }
}

/// The particle's permanent identity (0-based, the order of initial
/// placement): the row of the outputs and trajectories, whatever its row in
/// the sweep order.
#[derive(
    Component, Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, Serialize, Deserialize,
)]
pub struct ParticleId(pub u32);

/// Which of the scene's species a particle is (its index in
/// `particles.species`; MODEL.md "Particle sizes"): its radius, diffusivity
/// and fixing radius. Only in worlds of several species; with one, no
/// particle has it and every size is the scene's one `r_p`.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
#[repr(transparent)]
pub struct Species(pub u8);

/// The tick at which a particle turned red ([`CaptureTick::FREE`] while it
/// has not): the `capture_tick` column of a trajectory. Only in worlds that
/// write a trajectory; elsewhere no particle has it.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(transparent)]
pub struct CaptureTick(pub u32);

impl CaptureTick {
    /// Not captured yet.
    pub const FREE: Self = Self(u32::MAX);
}

impl Default for CaptureTick {
    fn default() -> Self {
        Self::FREE
    }
}

/// The paper's colour of a particle: which mechanisms can move it
/// (MODEL.md "Particle states"). Kept as one enum component so that a state
/// change is a byte write, never an archetype move.
#[derive(Component, Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[repr(u8)]
pub enum ColourState {
    /// Free in the bulk liquid: moved by diffusion and advection.
    #[default]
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

/// A particle's height: its centre's distance from the substrate, um, in
/// `[r_p, h(r, t) - r_p]`, and whether the free surface has captured it
/// (MODEL.md "The vertical"). Only in a scene with a `vertical` section;
/// elsewhere no particle has it and the model is flat.
#[derive(Component, Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Height {
    /// `z`, um.
    pub z_um: f64,
    /// Held at `z = h - r_p` by the free surface.
    pub captured: bool,
    /// Captured by the free surface at some tick of the run (it stays so
    /// after the surface releases it onto the substrate).
    #[serde(default)]
    pub surface_carried: bool,
    /// Above the bottom layer, out of the exclusion grid: it passes over
    /// the deposit (MODEL.md "Passing over"; always false without it).
    #[serde(default)]
    pub aloft: bool,
}
