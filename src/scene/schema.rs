//! The scene schema: one run's droplet, particles, effects, numerics and
//! outputs, with units in the field names (MODEL.md's parameters). Every
//! default is written once, in the `Default` of its section.

use serde::{Deserialize, Serialize};

/// One run: droplet, particles, effects, numerics and outputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// Short name; the default output folder is `runs/<name>`.
    pub name: String,
    /// The drying droplet.
    pub droplet: DropletSpec,
    /// The colloidal particles.
    pub particles: ParticleSpec,
    /// Which movement mechanisms run (fixing radius and transitions always do).
    pub effects: Effects,
    /// Diffusion parameters; required when `effects.diffusion` is true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diffusion: Option<DiffusionSpec>,
    /// Capillary attraction parameters; required when `effects.capillary_attraction` is true.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub capillary: Option<CapillarySpec>,
    /// Substrate adsorption (beyond the paper; MODEL.md "Substrate
    /// adsorption"): absent, no particle adsorbs.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub adsorption: Option<AdsorptionSpec>,
    /// The drop's third dimension (beyond the paper; MODEL.md "The
    /// vertical"): absent, the model is flat.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub vertical: Option<VerticalSpec>,
    /// Time step `dt`, s (paper: 1e-4), or `Auto` (MODEL.md "The scene's
    /// lab forms"). The run has `round(t_max / dt)` ticks.
    #[serde(deserialize_with = "super::lab_words::seconds_or_auto")]
    pub time_step_s: f64,
    /// Seed of the Mersenne Twister; repeat `k` uses a seed derived from it
    /// (see [`repeat_seed`]).
    pub seed: u64,
    /// Independent repeats (default [`DEFAULT_REPEATS`]); they run in parallel.
    #[serde(default = "default_repeats")]
    pub repeats: u32,
    /// What to measure and write.
    #[serde(default)]
    pub outputs: OutputSpec,
    /// Numerical safeguards.
    #[serde(default)]
    pub numerics: NumericsSpec,
    /// Material constants, used only by `deposit check` to test the model's
    /// domain of validity (default: silica in water at room temperature).
    #[serde(default)]
    pub materials: Materials,
}

/// Material constants for the validity estimates of `deposit check` (SI units,
/// named in the fields). Not used by the simulation itself.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Materials {
    /// Particle density, kg/m^3 (default 2200, silica).
    pub particle_density_kg_m3: f64,
    /// Liquid density, kg/m^3 (default 998, water).
    pub liquid_density_kg_m3: f64,
    /// Liquid dynamic viscosity, Pa s (default 1.0e-3, water at 20 C), or
    /// `FromTemperature`: water's, by Vogel's equation.
    #[serde(deserialize_with = "super::lab_words::viscosity_or_from_temperature")]
    pub viscosity_pa_s: f64,
    /// Temperature, K (default 293.15).
    pub temperature_k: f64,
    /// Diffusivity of the vapour in air, m^2/s (default 2.4e-5, water), or
    /// `FromTemperature`: water vapour's in air at one atmosphere, by Marrero
    /// & Mason's power law.
    #[serde(deserialize_with = "super::lab_words::vapour_diffusivity_or_from_temperature")]
    pub vapour_diffusivity_m2_s: f64,
    /// Saturated vapour density, kg/m^3 (default 17.3e-3, water at 20 C), or
    /// `FromTemperature`: water's, by Buck's pressure in the ideal gas.
    #[serde(deserialize_with = "super::lab_words::density_or_from_temperature")]
    pub saturated_vapour_density_kg_m3: f64,
    /// Relative humidity of the air, in [0, 1) (default 0.4).
    pub relative_humidity: f64,
}

impl Default for Materials {
    fn default() -> Self {
        Self {
            particle_density_kg_m3: 2200.0,
            liquid_density_kg_m3: 998.0,
            viscosity_pa_s: 1.0e-3,
            temperature_k: 293.15,
            vapour_diffusivity_m2_s: 2.4e-5,
            saturated_vapour_density_kg_m3: 17.3e-3,
            relative_humidity: 0.4,
        }
    }
}

/// The evaporation flux over the drop's surface, which sets the capillary
/// flow (MODEL.md "The evaporation profile").
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum Evaporation {
    /// Deegan's diffusion-limited flux, `J ~ (1 - rt^2)^(-1/2)` (the paper's).
    #[default]
    Deegan,
    /// The same flux everywhere: `v_r = r / (4 (t_max - t))`.
    Uniform,
    /// A tabulated flux shape for masked evaporation: `(rt, relative_flux)`
    /// points, `rt` strictly increasing in `[0, 1]`, linear between them and
    /// constant beyond; only the shape matters.
    Profile {
        /// The `(rt, relative_flux)` points.
        flux: Vec<(f64, f64)>,
    },
    /// Deegan's flux with his exact exponent at the drop's current angle,
    /// `lambda = (pi - 2 theta) / (2 pi - 2 theta)` (a pinned line only).
    DeeganExact,
}

impl Evaporation {
    /// Whether this is the paper's flux (then the scene text leaves it out).
    pub fn is_deegan(&self) -> bool {
        *self == Self::Deegan
    }

    /// The flow this flux drives on a drop of initial angle `theta0` (rad):
    /// the table built for a profile, the angle kept for the exact exponent.
    pub fn flow(&self, initial_angle_rad: f64) -> crate::model::flow::Flow {
        use crate::model::flow::{Flow, FlowTable};
        match self {
            Evaporation::DeeganExact => Flow::DeeganExact { initial_angle_rad },
            Evaporation::Deegan => Flow::Deegan,
            Evaporation::Uniform => Flow::Uniform,
            Evaporation::Profile { flux } => Flow::Tabulated(FlowTable::new(flux)),
        }
    }
}

/// How the contact line moves as the drop dries (MODEL.md "The moving
/// contact line"). Angles in degrees.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum ContactLine {
    /// Constant radius (CR, the paper's): `R` fixed, `theta` falls.
    #[default]
    Pinned,
    /// Constant angle (CA): `theta` fixed, `R` falls.
    ConstantAngle,
    /// Stick-slide (SS): pinned until `theta` reaches the receding angle,
    /// then constant angle at it.
    StickSlide {
        /// The receding angle, degrees, in (0, `contact_angle_deg`).
        receding_angle_deg: f64,
    },
    /// Stick-jump (SJ): pinned until `theta` reaches the receding angle,
    /// then the line jumps in to where `theta` is the initial angle again at
    /// the same volume, and pins again; repeated.
    StickJump {
        /// The receding angle, degrees, in (0, `contact_angle_deg`).
        receding_angle_deg: f64,
    },
}

impl ContactLine {
    /// Whether this is the paper's pinned line (then the scene text leaves it out).
    pub fn is_pinned(&self) -> bool {
        *self == Self::Pinned
    }

    /// The receding angle of a stick-slide or stick-jump line, degrees.
    pub fn receding_angle_deg(&self) -> Option<f64> {
        match *self {
            Self::StickSlide { receding_angle_deg } | Self::StickJump { receding_angle_deg } => {
                Some(receding_angle_deg)
            }
            Self::Pinned | Self::ConstantAngle => None,
        }
    }

    /// A short name for reports: CR, CA, SS or SJ.
    pub fn label(&self) -> &'static str {
        match self {
            Self::Pinned => "CR",
            Self::ConstantAngle => "CA",
            Self::StickSlide { .. } => "SS",
            Self::StickJump { .. } => "SJ",
        }
    }
}

/// Droplet geometry (MODEL.md "Geometry and units").
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropletSpec {
    /// Contact-line radius `R` (initial, with a moving line), um (paper: 60);
    /// left out when `volume_ul` gives it.
    #[serde(default = "super::lab_words::absent")]
    pub contact_radius_um: f64,
    /// The drop's volume, uL, instead of `contact_radius_um`: `R` is the
    /// spherical cap's of this volume and `contact_angle_deg`. Resolved into
    /// `contact_radius_um` at load (the loaded scene's lab forms keep it).
    #[serde(default, skip_serializing)]
    pub volume_ul: Option<f64>,
    /// Initial contact angle `theta0`, degrees, in (0, 90) (paper: 10).
    pub contact_angle_deg: f64,
    /// Drying time `t_max`, s (paper: 1 and 10), or `FromMaterials`: Hu &
    /// Larson's rate over the drop's cap in the scene's `materials`.
    #[serde(deserialize_with = "super::lab_words::seconds_or_from_materials")]
    pub drying_time_s: f64,
    /// The evaporation flux: `Deegan` (the paper's, the default), `Uniform`
    /// or `Profile(flux: [(rt, relative_flux), ...])`.
    #[serde(default, skip_serializing_if = "Evaporation::is_deegan")]
    pub evaporation: Evaporation,
    /// How the contact line moves: `Pinned` (the paper's, the default),
    /// `ConstantAngle`, `StickSlide(receding_angle_deg: X)` or
    /// `StickJump(receding_angle_deg: X)`.
    #[serde(default, skip_serializing_if = "ContactLine::is_pinned")]
    pub contact_line: ContactLine,
}

/// The particles.
/// Either one size, `(count, radius_um)`, or a list of `species` (MODEL.md
/// "Particle sizes"); exactly one of the two forms.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Number of particles `N_p`, at least 1 (paper: 9000); one size only.
    #[serde(default, skip_serializing_if = "is_zero_count")]
    pub count: u32,
    /// Disc radius `r_p`, um (paper: 0.35); one size only.
    #[serde(default, skip_serializing_if = "is_zero_radius")]
    pub radius_um: f64,
    /// The species of a polydisperse drop, 1 to 8 of them (beyond the paper).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub species: Option<Vec<SpeciesSpec>>,
    /// The particles' volume fraction in the drop, instead of `count`:
    /// `N = phi V / v_p`. Resolved into `count` at load.
    #[serde(default, skip_serializing)]
    pub volume_fraction: Option<f64>,
    /// Their mass fraction, instead of `count`, with the materials'
    /// densities. Resolved into `count` at load.
    #[serde(default, skip_serializing)]
    pub mass_fraction: Option<f64>,
    /// Where the particles start: `UniformArea` (the paper's, the default)
    /// or `UniformVolume`.
    #[serde(default, skip_serializing_if = "ParticleStart::is_uniform_area")]
    pub start: ParticleStart,
}

/// How the initial centres are spread over the drop (MODEL.md "Initial
/// state").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ParticleStart {
    /// Uniform in the disc of the centres (the paper's).
    #[default]
    UniformArea,
    /// Uniform in the cap's volume: an areal density proportional to the
    /// local height `h(r)`, as a well-mixed drop has.
    UniformVolume,
}

impl ParticleStart {
    /// Whether this is the paper's start (then the scene text leaves it out).
    pub fn is_uniform_area(&self) -> bool {
        *self == Self::UniformArea
    }
}

/// One species of a polydisperse drop.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpeciesSpec {
    /// Short name, for the outputs' columns and legends.
    pub name: String,
    /// How many particles of it, at least 1.
    pub count: u32,
    /// Disc radius, um.
    pub radius_um: f64,
    /// Its diffusivity, um^2/s; when absent, Stokes-Einstein from the
    /// scene's `diffusion.diffusivity_um2_per_s` (the first species'):
    /// `D r_1 / r_i`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub diffusivity_um2_per_s: Option<f64>,
}

fn is_zero_count(count: &u32) -> bool {
    *count == 0
}

fn is_zero_radius(radius: &f64) -> bool {
    *radius == 0.0
}

/// The particles of one species as the simulation sees them (the single-size
/// form is one species named "particles").
#[derive(Debug, Clone, PartialEq)]
pub struct Kind {
    /// Its name.
    pub name: String,
    /// How many.
    pub count: u32,
    /// Radius, um.
    pub radius_um: f64,
    /// Its own diffusivity, um^2/s, if the scene sets one.
    pub diffusivity_um2_per_s: Option<f64>,
}

impl ParticleSpec {
    /// The species list, empty for the single-size form.
    pub fn species_list(&self) -> &[SpeciesSpec] {
        self.species.as_deref().unwrap_or(&[])
    }

    /// The species, in the scene's order: one for the single-size form.
    pub fn kinds(&self) -> Vec<Kind> {
        if self.species_list().is_empty() {
            return vec![Kind {
                name: "particles".into(),
                count: self.count,
                radius_um: self.radius_um,
                diffusivity_um2_per_s: None,
            }];
        }
        self.species_list()
            .iter()
            .map(|s| Kind {
                name: s.name.clone(),
                count: s.count,
                radius_um: s.radius_um,
                diffusivity_um2_per_s: s.diffusivity_um2_per_s,
            })
            .collect()
    }

    /// Whether the drop has several species (then each particle carries a
    /// [`Species`](crate::model::components::Species) component).
    pub fn several(&self) -> bool {
        self.species_list().len() > 1
    }

    /// Number of particles `N_p`, of every species.
    pub fn total_count(&self) -> u32 {
        if self.species.is_none() {
            self.count
        } else {
            self.species_list()
                .iter()
                .map(|s| s.count)
                .fold(0u32, u32::saturating_add)
        }
    }

    /// The reference radius `r_p`, um: the one size, or the first species'
    /// (the unit of the outputs' ring widths and of `max_substep_rp`).
    pub fn radius_um(&self) -> f64 {
        self.species_list()
            .first()
            .map_or(self.radius_um, |s| s.radius_um)
    }

    /// The radius of every species, um, in order.
    pub fn radii_um(&self) -> Vec<f64> {
        self.kinds().iter().map(|k| k.radius_um).collect()
    }

    /// The smallest radius, um.
    pub fn smallest_radius_um(&self) -> f64 {
        self.radii_um().into_iter().fold(f64::INFINITY, f64::min)
    }

    /// The largest radius, um.
    pub fn largest_radius_um(&self) -> f64 {
        self.radii_um().into_iter().fold(0.0, f64::max)
    }
}

/// Effects to enable; a disabled effect's system is not in the schedule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Effects {
    /// Brownian motion of green and yellow particles.
    pub diffusion: bool,
    /// Capillary flow carrying green particles outward.
    pub advection: bool,
    /// Black particles snapping to their nearest black or red neighbour.
    pub capillary_attraction: bool,
}

/// An effect that can be switched off by name (`--without`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Effect {
    /// Brownian motion.
    Diffusion,
    /// Capillary flow.
    Advection,
    /// Capillary attraction.
    Capillary,
}

/// Diffusion parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DiffusionSpec {
    /// Diffusivity `D`, um^2/s (paper: 0.2), or `StokesEinstein`: `k_B T /
    /// (6 pi eta r_p)` with the scene's materials.
    #[serde(deserialize_with = "super::lab_words::diffusivity_or_stokes_einstein")]
    pub diffusivity_um2_per_s: f64,
    /// Step-length convention (default `Paper`).
    #[serde(default)]
    pub step: StepConvention,
}

/// How the diffusion step length follows from `D` (MODEL.md "Diffusion check").
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum StepConvention {
    /// The paper's `sqrt(2 D dt)`: mean squared displacement `2 D t` in the plane
    /// (an effective planar diffusivity of `D / 2`).
    #[default]
    Paper,
    /// `sqrt(4 D dt)`: mean squared displacement `4 D t`, the planar Einstein relation.
    Planar,
}

impl StepConvention {
    /// Mean squared displacement per unit time per unit `D`: 2 (paper) or 4 (planar).
    pub fn msd_factor(self) -> f64 {
        match self {
            Self::Paper => 2.0,
            Self::Planar => 4.0,
        }
    }
}

/// Capillary attraction parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CapillarySpec {
    /// Reach `R_n` of the attraction, um, at least `2 r_p` (paper: 20 r_p = 7).
    pub reach_um: f64,
}

/// Substrate adsorption parameters.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct AdsorptionSpec {
    /// Rate `k` at which a free (green or yellow) particle adsorbs onto the
    /// substrate, 1/s: probability `1 - exp(-k dt)` per tick.
    pub rate_per_s: f64,
}

/// The vertical's parameters (MODEL.md "The vertical").
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct VerticalSpec {
    /// `Ma = Delta_gamma theta0 t_max / (mu R)` (default 0: a stress-free
    /// surface); positive drives the surface inward.
    pub marangoni_number: f64,
    /// A Marangoni stress from a named surface-tension model instead of
    /// `marangoni_number` (MODEL.md "Thermal Marangoni"); absent, none.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub marangoni: Option<MarangoniSource>,
    /// Stokes settling from the `materials` densities and viscosity.
    pub sedimentation: bool,
    /// The free surface captures the particles that reach it.
    pub surface_capture: bool,
    /// Particles above the bottom layer pass over the deposit and each
    /// other (MODEL.md "Passing over"); off, every disc excludes every
    /// other in the plane whatever its height (and the field is left out of
    /// the scenes written, as before it existed).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub passing_over: bool,
}

/// Where the surface-tension gradient comes from (MODEL.md "Thermal
/// Marangoni").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub enum MarangoniSource {
    /// Latent-heat cooling conducted through the film onto an isothermal
    /// substrate: `T_s - T = L_v J h / k_l`, `tau = S gamma_T dT/dr`. Every
    /// field is optional (water's at 20 C; `S = 0.01`).
    Thermal {
        /// `S`, the multiplier of the clean-interface stress, in [0, 1e3]
        /// (default 0.01: real water's weak Marangoni flow).
        #[serde(default = "default_thermal_strength")]
        strength: f64,
        /// `gamma_T = d gamma / dT`, N/(m K) (default -1.51e-4, water).
        #[serde(default = "default_surface_tension_slope")]
        surface_tension_slope_n_per_m_k: f64,
        /// `L_v`, J/kg (default 2.44e6, water).
        #[serde(default = "default_latent_heat")]
        latent_heat_j_per_kg: f64,
        /// `k_l`, W/(m K) (default 0.598, water).
        #[serde(default = "default_liquid_conductivity")]
        liquid_conductivity_w_per_m_k: f64,
    },
}

fn default_thermal_strength() -> f64 {
    0.01
}

fn default_surface_tension_slope() -> f64 {
    -1.51e-4
}

fn default_latent_heat() -> f64 {
    2.44e6
}

fn default_liquid_conductivity() -> f64 {
    0.598
}

/// What a run measures and writes. A missing field takes its value from
/// [`OutputSpec::default`], the one place the defaults are written.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OutputSpec {
    /// Times of the density profiles, as fractions of `t_max` in [0, 1]
    /// (default 0.2, 0.4, 0.6, 0.8, 1.0).
    pub profile_times: Vec<f64>,
    /// Equal-width bins of `rt = r / R` on [0, 1] (default 20).
    pub profile_bins: u32,
    /// Number of samples of `R_f` and the ring front over the run, at least 100
    /// (default 1000, every 0.1% of `t_max`).
    pub front_samples: u32,
    /// Write `final.png` and `final.svg` of the first repeat and `profile.png` (default true).
    pub picture: bool,
    /// Write `particles-<repeat>.csv` with every final position and state (default true).
    pub final_positions: bool,
    /// Write `<name>.svg` beside every `<name>.png` (default false).
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub vector: bool,
    /// Frames of `animation.gif` (repeat 0, evenly spaced over the run,
    /// coloured by state); none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub animation_frames: Option<u32>,
    /// Stream trajectories (`trajectory-<repeat>.xyz`, `.gsd`); none by default.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<TrajectorySpec>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            profile_times: vec![0.2, 0.4, 0.6, 0.8, 1.0],
            profile_bins: 20,
            front_samples: 1000,
            picture: true,
            final_positions: true,
            vector: false,
            animation_frames: None,
            trajectory: None,
        }
    }
}

/// A trajectory file format.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum TrajectoryFormat {
    /// Extended XYZ text.
    Xyz,
    /// HOOMD-schema GSD.
    Gsd,
}

impl TrajectoryFormat {
    /// Both formats (the default).
    pub fn both() -> Vec<TrajectoryFormat> {
        vec![TrajectoryFormat::Xyz, TrajectoryFormat::Gsd]
    }
}

/// Which trajectories to write.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TrajectorySpec {
    /// A frame every this many ticks (at least 1).
    pub every_ticks: u64,
    /// Formats to write (default both).
    #[serde(default = "TrajectoryFormat::both")]
    pub formats: Vec<TrajectoryFormat>,
}

/// Numerical safeguards (MODEL.md "Where the numerics bite"). A missing field
/// takes its value from [`NumericsSpec::default`].
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NumericsSpec {
    /// Longest collision-checked sub-step of one move, in units of `r_p`, in
    /// (0, 1] (default 0.5; see `systems/movement.rs` for why).
    pub max_substep_rp: f64,
    /// Stop stepping once nothing can change any more (all particles red, or
    /// `R_f` clamped and a tick without any change); results are identical to
    /// stepping on (default true).
    pub stop_when_frozen: bool,
    /// Side of the square domains of the decomposition, um (MODEL.md
    /// "Sweep order"): absent, the default layout (domains of at least 16
    /// um, at most 8 per side); set, domains of about this side (never
    /// below four times the halo), for more domains than MPI ranks. The
    /// results depend on it (the sweep order does), never on the ranks.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub domain_side_um: Option<f64>,
}

impl Default for NumericsSpec {
    fn default() -> Self {
        Self {
            max_substep_rp: 0.5,
            stop_when_frozen: true,
            domain_side_um: None,
        }
    }
}

/// Repeats of a scene that does not say (one).
pub const DEFAULT_REPEATS: u32 = 1;

fn default_repeats() -> u32 {
    DEFAULT_REPEATS
}

/// Seed of repeat `repeat` (0-based): SplitMix64 of `seed + repeat * golden`,
/// so neighbouring repeats get unrelated Mersenne Twister states.
pub fn repeat_seed(seed: u64, repeat: u32) -> u64 {
    crate::model::physics::split_mix(
        seed.wrapping_add((repeat as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15)),
    )
}

/// What a field accepts, for parse errors located at it (the validators
/// say it again for values that parse but are out of range).
pub fn expected_value(field: &str) -> Option<&'static str> {
    Some(match field {
        "name" => "a short name in quotes, one path component: \"adc-1s\"",
        "particles.count" => {
            "a whole number of particles, from 1 to 2147483647 (no sign, no decimal point)"
        }
        "seed" => "a whole number from 0 to 18446744073709551615",
        "repeats" => "a whole number of repeats, from 1 to 1000000",
        "outputs.profile_bins" => "a whole number of bins, from 1 to 100000",
        "outputs.front_samples" => "a whole number of samples, from 100 to 1000000",
        "outputs.animation_frames" => "a whole number of frames, from 2 to 1000",
        "outputs.trajectory.every_ticks" => "a whole number of ticks, at least 1",
        "outputs.profile_times" => "a list of fractions of t_max in [0, 1]: [0.5, 1.0]",
        "outputs.trajectory.formats" => "a list of Xyz and Gsd: [Xyz, Gsd]",
        "diffusion.step" => "Paper or Planar",
        "particles.start" => "UniformArea or UniformVolume",
        "droplet.drying_time_s" => "a number of seconds, like 1.0, or FromMaterials",
        "diffusion.diffusivity_um2_per_s" => "a number of um^2/s, like 0.2, or StokesEinstein",
        "time_step_s" => "a number of seconds, like 1e-4, or Auto",
        "materials.saturated_vapour_density_kg_m3" => {
            "a number of kg/m^3, like 0.0173, or FromTemperature"
        }
        "materials.vapour_diffusivity_m2_s" => "a number of m^2/s, like 2.4e-5, or FromTemperature",
        "materials.viscosity_pa_s" => "a number of Pa s, like 1.0e-3, or FromTemperature",
        "droplet.evaporation" => {
            "Deegan, DeeganExact, Uniform or Profile(flux: [(rt, relative_flux), ...]): Profile(flux: [(0.0, 1.0), (0.5, 0.2), (1.0, 1.0)])"
        }
        "effects.diffusion"
        | "effects.advection"
        | "effects.capillary_attraction"
        | "outputs.picture"
        | "outputs.final_positions"
        | "outputs.vector"
        | "numerics.stop_when_frozen" => "true or false",
        f if f.ends_with("_um")
            || f.ends_with("_s")
            || f.ends_with("_deg")
            || f.ends_with("_rp")
            || f.starts_with("materials.")
            || f.ends_with("_per_s") =>
        {
            "a number, like 60.0 or 1e-4"
        }
        _ => return None,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeat_seeds_differ() {
        let seeds: std::collections::HashSet<_> = (0..100).map(|r| repeat_seed(1, r)).collect();
        assert_eq!(seeds.len(), 100);
    }
}
