//! Resources of the simulation world: the droplet's parameters, the clock, the
//! current fixing radius, the random stream, per-effect parameters (inserted only
//! when the effect is on) and the run's bookkeeping.

use bevy_ecs::prelude::Resource;
use rand_mt::Mt64;
use serde::{Deserialize, Serialize};

use crate::model::stream::RandomStream;

use crate::model::components::ColourState;

/// Droplet and particle parameters every system reads (from the scene).
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct Droplet {
    /// Contact-line radius `R`, um.
    pub contact_radius_um: f64,
    /// Initial contact angle `theta0`, rad.
    pub initial_contact_angle_rad: f64,
    /// Drying time `t_max`, s.
    pub drying_time_s: f64,
    /// Particle radius `r_p`, um.
    pub particle_radius_um: f64,
    /// `R_f(0)`, um.
    pub initial_fixing_radius_um: f64,
}

/// Tick counter, advanced only by [`Simulation::step`](crate::sim::Simulation::step).
/// Tick `j` (1-based) evaluates everything at `t = (j - 1) dt`; after it the
/// clock reads `j dt` (MODEL.md "One tick").
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct Clock {
    /// Time step `dt`, s.
    pub time_step_s: f64,
    /// The tick being run (1-based); 0 before the first.
    pub tick: u64,
}

impl Clock {
    /// Time at which the current tick is evaluated, `(j - 1) dt`, s.
    pub fn tick_time_s(&self) -> f64 {
        self.tick.saturating_sub(1) as f64 * self.time_step_s
    }
}

/// The fixing radius and contact angle of the current tick (tick step 1).
#[derive(Resource, Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FixingRadius {
    /// `R_f(t)`, um.
    pub radius_um: f64,
    /// `theta(t)`, rad.
    pub contact_angle_rad: f64,
    /// True once `R_f` is clamped to `r_p` (it stays so: `theta` only falls).
    pub clamped: bool,
}

/// The Mersenne Twister stream of the initial placement (boxed: 2.5 KB of
/// state); used while a world is built, then dropped.
pub struct SimRng(pub Box<Mt64>);

impl SimRng {
    /// A stream seeded with `seed`.
    pub fn seeded(seed: u64) -> Self {
        Self(Box::new(Mt64::new(seed)))
    }
}

/// One Mersenne Twister stream per domain, seeded from the repeat's seed and
/// the domain's index (MODEL.md "Random numbers"); present only when
/// diffusion draws from them.
#[derive(Resource, Clone)]
pub struct DomainStreams(pub Vec<RandomStream>);

impl DomainStreams {
    /// The streams of `domains` domains for the repeat seeded `seed`: domain
    /// `d`'s seed is the SplitMix64 mix of `seed` and `d`.
    pub fn seeded(seed: u64, domains: usize) -> Self {
        Self(
            (0..domains as u64)
                .map(|d| {
                    RandomStream::seeded(crate::model::physics::split_mix(
                        seed ^ d.wrapping_mul(0xD1B5_4A32_D192_ED03),
                    ))
                })
                .collect(),
        )
    }
}

/// Diffusion parameters; present only when diffusion is on.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct DiffusionStep {
    /// Length of every diffusion step, um: `sqrt(2 D dt)` (paper) or `sqrt(4 D dt)` (planar).
    pub length_um: f64,
}

/// Substrate adsorption; present only when the scene has an `adsorption`
/// section.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct Adsorption {
    /// Probability that a green or yellow particle adsorbs in one tick,
    /// `1 - exp(-k dt)`.
    pub probability_per_tick: f64,
    /// `k`, 1/s: with the vertical, the rate in the film at the axis at
    /// the start, from which the substrate's reaction speed follows.
    pub rate_per_s: f64,
}

/// Capillary attraction parameters; present only when capillarity is on.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct CapillaryReach {
    /// Reach `R_n`: the largest centre distance at which a black particle feels
    /// another black or red one, um.
    pub reach_um: f64,
}

/// How long a single collision-checked sub-step may be.
#[derive(Resource, Debug, Clone, Copy, PartialEq)]
pub struct MoveLimits {
    /// Longest sub-step, um (the scene's `max_substep_rp` times `r_p`).
    pub max_substep_um: f64,
}

/// Counters of what the numerics had to do, per repeat (reported in `summary.json`).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct NumericsCounters {
    /// Square of the largest displacement asked for by one diffusion or
    /// advection move, um^2 (squared: the hot loop compares without a `sqrt`).
    pub largest_displacement_squared_um2: f64,
    /// Moves that had to be split into several sub-steps.
    pub substepped_moves: u64,
    /// Moves that stopped early because they entered the fixing band.
    pub band_stops: u64,
    /// Green or yellow particles that turned red without ever being black: the
    /// band passed over them within one tick.
    pub band_passovers: u64,
    /// Accepted capillary jumps.
    pub capillary_jumps: u64,
    /// Particle-steps of green or yellow particles: over the ticks stepped,
    /// the particles that could move at the start of each tick (the cost
    /// unit of the same-physics benchmark).
    pub mobile_particle_steps: u64,
}

/// Particles per state after the transitions of the current tick, and whether
/// anything changed during the tick (for the fixed-point stop).
#[derive(Resource, Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TickActivity {
    /// Count per state, indexed by the state's integer code.
    pub counts: [u64; 4],
    /// Accepted moves plus state changes during the current tick.
    pub changes: u64,
}

impl NumericsCounters {
    /// Largest displacement asked for by one diffusion or advection move, um.
    pub fn largest_displacement_um(&self) -> f64 {
        self.largest_displacement_squared_um2.sqrt()
    }
}

impl TickActivity {
    /// Count of particles in `state`.
    pub fn count(&self, state: ColourState) -> u64 {
        self.counts[state as usize]
    }
}
