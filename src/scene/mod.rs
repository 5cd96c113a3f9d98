//! Scene files: the RON description of one run (MODEL.md's parameters with
//! units in the field names), their loading, defaults and validation.
//!
//! Every error names the file, the field, the line and column where known, and
//! what would be valid; nothing here panics on bad input.

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::model::physics;

/// The built-in default scene (also `scenes/default.ron`).
pub const DEFAULT_SCENE: &str = include_str!("../../scenes/default.ron");
/// Name under which the built-in scene is reported.
pub const DEFAULT_SCENE_NAME: &str = "<built-in default scene>";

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
    /// Time step `dt`, s (paper: 1e-4). The run has `round(t_max / dt)` ticks.
    pub time_step_s: f64,
    /// Seed of the Mersenne Twister; repeat `k` uses a seed derived from it
    /// (see [`repeat_seed`]).
    pub seed: u64,
    /// Independent repeats (default 1); they run in parallel.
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
    /// Liquid dynamic viscosity, Pa s (default 1.0e-3, water at 20 C).
    pub viscosity_pa_s: f64,
    /// Temperature, K (default 293.15).
    pub temperature_k: f64,
    /// Diffusivity of the vapour in air, m^2/s (default 2.4e-5, water).
    pub vapour_diffusivity_m2_s: f64,
    /// Saturated vapour density, kg/m^3 (default 17.3e-3, water at 20 C).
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

/// Droplet geometry (MODEL.md "Geometry and units").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DropletSpec {
    /// Pinned contact-line radius `R`, um (paper: 60).
    pub contact_radius_um: f64,
    /// Initial contact angle `theta0`, degrees, in (0, 90) (paper: 10).
    pub contact_angle_deg: f64,
    /// Drying time `t_max`, s (paper: 1 and 10).
    pub drying_time_s: f64,
}

/// The particles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ParticleSpec {
    /// Number of particles `N_p`, at least 1 (paper: 9000).
    pub count: u32,
    /// Disc radius `r_p`, um (paper: 0.35).
    pub radius_um: f64,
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

/// An effect, as named on the command line (`--without`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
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
    /// Diffusivity `D`, um^2/s (paper: 0.2, Stokes-Einstein for 0.35 um silica in water).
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

/// What a run measures and writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    /// Times of the density profiles, as fractions of `t_max` in [0, 1]
    /// (default 0.2, 0.4, 0.6, 0.8, 1.0).
    #[serde(default = "default_profile_times")]
    pub profile_times: Vec<f64>,
    /// Equal-width bins of `rt = r / R` on [0, 1] (default 20).
    #[serde(default = "default_profile_bins")]
    pub profile_bins: u32,
    /// Number of samples of `R_f` and the ring front over the run, at least 100
    /// (default 1000, every 0.1% of `t_max`).
    #[serde(default = "default_front_samples")]
    pub front_samples: u32,
    /// Write `final.png` and `final.svg` of the first repeat and `profile.png` (default true).
    #[serde(default = "yes")]
    pub picture: bool,
    /// Write `particles-<repeat>.csv` with every final position and state (default true).
    #[serde(default = "yes")]
    pub final_positions: bool,
    /// Frames of `animation.gif` (repeat 0, evenly spaced over the run,
    /// coloured by state); none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub animation_frames: Option<u32>,
    /// Stream trajectories (`trajectory-<repeat>.xyz`, `.gsd`); none by default.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trajectory: Option<crate::io::trajectory::TrajectorySpec>,
}

impl Default for OutputSpec {
    fn default() -> Self {
        Self {
            profile_times: default_profile_times(),
            profile_bins: default_profile_bins(),
            front_samples: default_front_samples(),
            picture: true,
            final_positions: true,
            animation_frames: None,
            trajectory: None,
        }
    }
}

/// Numerical safeguards (MODEL.md "Where the numerics bite").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NumericsSpec {
    /// Longest collision-checked sub-step of one move, in units of `r_p`, in
    /// (0, 1] (default 0.5; see `src/movement.rs` for why).
    #[serde(default = "default_max_substep_rp")]
    pub max_substep_rp: f64,
    /// Stop stepping once nothing can change any more (all particles red, or
    /// `R_f` clamped and a tick without any change); results are identical to
    /// stepping on (default true).
    #[serde(default = "yes")]
    pub stop_when_frozen: bool,
}

impl Default for NumericsSpec {
    fn default() -> Self {
        Self {
            max_substep_rp: default_max_substep_rp(),
            stop_when_frozen: true,
        }
    }
}

fn default_repeats() -> u32 {
    1
}
fn default_profile_times() -> Vec<f64> {
    vec![0.2, 0.4, 0.6, 0.8, 1.0]
}
fn default_profile_bins() -> u32 {
    20
}
fn default_front_samples() -> u32 {
    1000
}
fn default_max_substep_rp() -> f64 {
    0.5
}
fn yes() -> bool {
    true
}

/// Seed of repeat `repeat` (0-based): SplitMix64 of `seed + repeat * golden`,
/// so neighbouring repeats get unrelated Mersenne Twister states.
pub fn repeat_seed(seed: u64, repeat: u32) -> u64 {
    let mut z = seed.wrapping_add((repeat as u64 + 1).wrapping_mul(0x9E37_79B9_7F4A_7C15));
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

/// A scene error: where, which field, what is wrong and what would be valid.
#[derive(Debug, Clone, PartialEq)]
pub struct SceneError {
    /// The scene file (or the built-in scene's name).
    pub file: String,
    /// Dotted path of the field, when known (`droplet.contact_angle_deg`).
    pub field: Option<String>,
    /// 1-based line and column, when known.
    pub location: Option<(usize, usize)>,
    /// What is wrong and what would be valid.
    pub message: String,
}

impl fmt::Display for SceneError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.file)?;
        if let Some((line, col)) = self.location {
            write!(f, ":{line}:{col}")?;
        }
        write!(f, ": ")?;
        if let Some(field) = &self.field {
            write!(f, "field `{field}`: ")?;
        }
        write!(f, "{}", self.message)
    }
}

impl std::error::Error for SceneError {}

/// A scene with the text it came from, so that later errors can point at lines.
#[derive(Debug, Clone)]
pub struct LoadedScene {
    /// The parsed, validated scene.
    pub scene: Scene,
    /// Where it came from (a path or [`DEFAULT_SCENE_NAME`]).
    pub origin: String,
    source: String,
}

impl LoadedScene {
    /// An error about `field` (dotted path), located in the source text.
    pub fn error(&self, field: &str, message: impl Into<String>) -> SceneError {
        field_error(&self.origin, &self.source, field, message.into())
    }

    /// Re-validates after command-line overrides.
    pub fn revalidate(&self) -> Result<(), SceneError> {
        validate(&self.scene, &self.origin, &self.source)
    }
}

pub(crate) fn ron_options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parses and validates scene text; `origin` names it in errors.
pub fn parse_scene(source: &str, origin: &str) -> Result<LoadedScene, SceneError> {
    let scene: Scene = ron_options().from_str(source).map_err(|e| SceneError {
        file: origin.to_string(),
        field: None,
        location: Some((e.span.start.line, e.span.start.col)),
        message: describe_ron_error(&e.code),
    })?;
    validate(&scene, origin, source)?;
    Ok(LoadedScene {
        scene,
        origin: origin.to_string(),
        source: source.to_string(),
    })
}

/// Loads a scene file, or the built-in default scene when `path` is `None`.
pub fn load_scene(path: Option<&Path>) -> Result<LoadedScene, SceneError> {
    match path {
        None => parse_scene(DEFAULT_SCENE, DEFAULT_SCENE_NAME),
        Some(path) => {
            let origin = path.display().to_string();
            let source = std::fs::read_to_string(path).map_err(|e| SceneError {
                file: origin.clone(),
                field: None,
                location: None,
                message: format!("cannot read the scene file: {e}"),
            })?;
            parse_scene(&source, &origin)
        }
    }
}

/// The scene as RON text that loads back to the same scene.
pub fn to_ron(scene: &Scene) -> String {
    let config = ron::ser::PrettyConfig::new()
        .struct_names(true)
        .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
    ron_options()
        .to_string_pretty(scene, config)
        .expect("a Scene always serialises: it holds only numbers, strings and booleans")
}

fn describe_ron_error(code: &ron::Error) -> String {
    match code {
        ron::Error::NoSuchStructField {
            expected,
            found,
            outer,
        } => format!(
            "unknown field `{found}`{}; valid fields are: {}",
            outer
                .as_ref()
                .map(|o| format!(" in `{o}`"))
                .unwrap_or_default(),
            expected.join(", ")
        ),
        ron::Error::MissingStructField { field, outer } => format!(
            "missing required field `{field}`{}",
            outer
                .as_ref()
                .map(|o| format!(" in `{o}`"))
                .unwrap_or_default()
        ),
        other => format!("{other} (see scenes/default.ron for a complete, commented scene)"),
    }
}

/// Finds the line and column of the last path component of `field` in `source`,
/// searching after the earlier components (best effort: RON keeps no spans
/// after parsing).
fn locate(source: &str, field: &str) -> Option<(usize, usize)> {
    let mut from = 0;
    for part in field.split('.') {
        let found = find_key(&source[from..], part)?;
        from += found;
    }
    let line = source[..from].matches('\n').count() + 1;
    let col = from - source[..from].rfind('\n').map(|i| i + 1).unwrap_or(0) + 1;
    Some((line, col))
}

/// Byte offset of `key` used as a field name (`key:`), outside comments.
fn find_key(text: &str, key: &str) -> Option<usize> {
    let mut offset = 0;
    for line in text.split_inclusive('\n') {
        let code = line.split("//").next().unwrap_or("");
        let mut search = 0;
        while let Some(pos) = code[search..].find(key) {
            let start = search + pos;
            let end = start + key.len();
            let before_ok = start == 0 || !is_ident(code.as_bytes()[start - 1]);
            let after = code[end..].trim_start();
            if before_ok
                && after.starts_with(':')
                && (end == code.len() || !is_ident(code.as_bytes()[end]))
            {
                return Some(offset + start);
            }
            search = end;
        }
        offset += line.len();
    }
    None
}

fn is_ident(b: u8) -> bool {
    b.is_ascii_alphanumeric() || b == b'_'
}

fn field_error(origin: &str, source: &str, field: &str, message: String) -> SceneError {
    SceneError {
        file: origin.to_string(),
        field: Some(field.to_string()),
        location: locate(source, field),
        message,
    }
}

/// Checks every value against what the model can run.
fn validate(scene: &Scene, origin: &str, source: &str) -> Result<(), SceneError> {
    let err = |field: &str, message: String| Err(field_error(origin, source, field, message));
    let positive = |field: &str, value: f64, unit: &str| {
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            err(
                field,
                format!("is {value}; must be a positive, finite number of {unit}"),
            )
        }
    };
    let d = &scene.droplet;
    positive("droplet.contact_radius_um", d.contact_radius_um, "um")?;
    if !(d.contact_angle_deg > 0.0 && d.contact_angle_deg < 90.0) {
        return err(
            "droplet.contact_angle_deg",
            format!(
                "is {}; must lie strictly between 0 and 90 degrees (thin-cap model)",
                d.contact_angle_deg
            ),
        );
    }
    positive("droplet.drying_time_s", d.drying_time_s, "seconds")?;
    let p = &scene.particles;
    if p.count == 0 {
        return err(
            "particles.count",
            "is 0; a scene needs at least 1 particle".into(),
        );
    }
    positive("particles.radius_um", p.radius_um, "um")?;
    positive("time_step_s", scene.time_step_s, "seconds")?;
    if scene.time_step_s >= d.drying_time_s {
        return err(
            "time_step_s",
            format!(
                "is {} s, not shorter than droplet.drying_time_s = {} s; the run needs at least one tick (paper: 1e-4 s)",
                scene.time_step_s, d.drying_time_s
            ),
        );
    }
    let ticks = (d.drying_time_s / scene.time_step_s).round();
    if ticks > 1e12 {
        return err(
            "time_step_s",
            format!("gives {ticks:e} ticks; at most 1e12 are supported"),
        );
    }
    if scene.effects.diffusion {
        match &scene.diffusion {
            None => {
                return err(
                    "effects.diffusion",
                    "is true but the scene has no `diffusion: (diffusivity_um2_per_s: ..)` section"
                        .into(),
                );
            }
            Some(spec) => positive(
                "diffusion.diffusivity_um2_per_s",
                spec.diffusivity_um2_per_s,
                "um^2/s",
            )?,
        }
    }
    if scene.effects.capillary_attraction {
        match &scene.capillary {
            None => {
                return err(
                    "effects.capillary_attraction",
                    "is true but the scene has no `capillary: (reach_um: ..)` section".into(),
                );
            }
            Some(spec) => {
                if !(spec.reach_um.is_finite() && spec.reach_um >= 2.0 * p.radius_um) {
                    return err(
                        "capillary.reach_um",
                        format!(
                            "is {}; must be at least the contact distance 2 r_p = {} um (paper: 20 r_p)",
                            spec.reach_um,
                            2.0 * p.radius_um
                        ),
                    );
                }
            }
        }
    }
    if scene.repeats == 0 {
        return err("repeats", "is 0; must be at least 1".into());
    }
    let o = &scene.outputs;
    if let Some(bad) = o.profile_times.iter().find(|t| !(**t >= 0.0 && **t <= 1.0)) {
        return err(
            "outputs.profile_times",
            format!("contains {bad}; every time is a fraction of t_max in [0, 1]"),
        );
    }
    if o.profile_bins == 0 {
        return err(
            "outputs.profile_bins",
            "is 0; must be at least 1 (paper: 20)".into(),
        );
    }
    if o.front_samples < 100 {
        return err(
            "outputs.front_samples",
            format!(
                "is {}; must be at least 100 (one sample per 1% of t_max)",
                o.front_samples
            ),
        );
    }
    if let Some(frames) = o.animation_frames.filter(|f| !(2..=1000).contains(f)) {
        return err(
            "outputs.animation_frames",
            format!("is {frames}; must lie in 2..=1000"),
        );
    }
    if let Some(t) = &o.trajectory {
        if t.every_ticks == 0 {
            return err(
                "outputs.trajectory.every_ticks",
                "is 0; must be at least 1 (a frame every that many ticks)".into(),
            );
        }
        if t.formats.is_empty() {
            return err(
                "outputs.trajectory.formats",
                "is empty; list Xyz, Gsd or both".into(),
            );
        }
    }
    let n = &scene.numerics;
    if !(n.max_substep_rp > 0.0 && n.max_substep_rp <= 1.0) {
        return err(
            "numerics.max_substep_rp",
            format!("is {}; must lie in (0, 1] (default 0.5)", n.max_substep_rp),
        );
    }
    let m = &scene.materials;
    positive(
        "materials.particle_density_kg_m3",
        m.particle_density_kg_m3,
        "kg/m^3",
    )?;
    positive(
        "materials.liquid_density_kg_m3",
        m.liquid_density_kg_m3,
        "kg/m^3",
    )?;
    positive("materials.viscosity_pa_s", m.viscosity_pa_s, "Pa s")?;
    positive("materials.temperature_k", m.temperature_k, "K")?;
    positive(
        "materials.vapour_diffusivity_m2_s",
        m.vapour_diffusivity_m2_s,
        "m^2/s",
    )?;
    positive(
        "materials.saturated_vapour_density_kg_m3",
        m.saturated_vapour_density_kg_m3,
        "kg/m^3",
    )?;
    if !(m.relative_humidity >= 0.0 && m.relative_humidity < 1.0) {
        return err(
            "materials.relative_humidity",
            format!("is {}; must lie in [0, 1)", m.relative_humidity),
        );
    }
    let theta0 = d.contact_angle_deg.to_radians();
    match physics::initial_fixing_radius(d.contact_radius_um, p.radius_um, theta0) {
        Some(rf0) if rf0 >= 2.0 * p.radius_um => {}
        value => {
            let shown = value
                .map(|v| format!("{v:.4} um"))
                .unwrap_or_else(|| "not real".into());
            return err(
                "particles.radius_um",
                format!(
                    "the droplet is too thin for its particles: R_f(0) = sqrt(R^2 - 4 r_p R / theta0) is {shown}, \
                     below 2 r_p = {} um; use smaller particles (r_p < R theta0 / 4 = {:.4} um roughly), \
                     a larger droplet.contact_angle_deg or a larger droplet.contact_radius_um",
                    2.0 * p.radius_um,
                    d.contact_radius_um * theta0 / 4.0
                ),
            );
        }
    }
    Ok(())
}

/// Applies `--without` to a scene: the effect is switched off.
pub fn disable(scene: &mut Scene, effect: Effect) {
    match effect {
        Effect::Diffusion => scene.effects.diffusion = false,
        Effect::Advection => scene.effects.advection = false,
        Effect::Capillary => scene.effects.capillary_attraction = false,
    }
}

/// Applies `--set path.to.field=value` overrides (the value in RON syntax; a
/// bare word that is not RON is taken as a string, so `diffusion.step=Planar`
/// works) and validates the result exactly like a file.
pub fn apply_overrides(loaded: &mut LoadedScene, overrides: &[String]) -> Result<(), SceneError> {
    if overrides.is_empty() {
        return Ok(());
    }
    let origin = format!("{} (with --set)", loaded.origin);
    let fail = |field: Option<&str>, message: String| SceneError {
        file: origin.clone(),
        field: field.map(str::to_string),
        location: None,
        message,
    };
    let mut tree = serde_json::to_value(&loaded.scene).map_err(|e| fail(None, e.to_string()))?;
    for item in overrides {
        let Some((path, text)) = item.split_once('=') else {
            return Err(fail(
                None,
                format!("--set {item}: expected path.to.field=value"),
            ));
        };
        let path = path.trim();
        let text = text.trim();
        let bare_word = text.chars().next().is_some_and(|c| c.is_ascii_alphabetic())
            && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
            && !matches!(text, "true" | "false");
        let value: serde_json::Value = if bare_word {
            // An enum variant (`Planar`) or a name: a string to serde.
            serde_json::Value::String(text.to_string())
        } else {
            ron_options()
                .from_str(text)
                .unwrap_or_else(|_| serde_json::Value::String(text.to_string()))
        };
        let mut node = &mut tree;
        let parts: Vec<&str> = path.split('.').collect();
        for (k, part) in parts.iter().enumerate() {
            if node.is_null() {
                *node = serde_json::Value::Object(Default::default());
            }
            let Some(object) = node.as_object_mut() else {
                return Err(fail(
                    Some(path),
                    format!("`{}` is not a section", parts[..k].join(".")),
                ));
            };
            if k + 1 == parts.len() {
                object.insert(part.to_string(), value.clone());
                break;
            }
            if !object.contains_key(*part) {
                let valid: Vec<&String> = object.keys().collect();
                return Err(fail(
                    Some(path),
                    format!(
                        "no section `{part}`; valid here: {}",
                        valid
                            .iter()
                            .map(|s| s.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                ));
            }
            node = object.get_mut(*part).expect("checked above");
        }
        // Check the key at once, so that a typo names itself.
        serde_json::from_value::<Scene>(tree.clone())
            .map_err(|e| fail(Some(path), format!("--set {item}: {e}")))?;
    }
    let scene: Scene = serde_json::from_value(tree).map_err(|e| fail(None, e.to_string()))?;
    validate(&scene, &origin, &loaded.source)?;
    loaded.scene = scene;
    Ok(())
}

/// One line describing a scene, for `deposit scenes`.
pub fn describe(scene: &Scene) -> String {
    let e = &scene.effects;
    let effects: String = [
        (e.advection, 'A'),
        (e.diffusion, 'D'),
        (e.capillary_attraction, 'C'),
    ]
    .iter()
    .filter(|(on, _)| *on)
    .map(|(_, c)| *c)
    .collect();
    format!(
        "{:<10} effects {:<3} N_p {:>7}  R {:>6} um  theta0 {:>4} deg  t_max {:>5} s  dt {:>7} s  {} repeats",
        scene.name,
        if effects.is_empty() { "-" } else { &effects },
        scene.particles.count,
        scene.droplet.contact_radius_um,
        scene.droplet.contact_angle_deg,
        scene.droplet.drying_time_s,
        scene.time_step_s,
        scene.repeats
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_scene_parses_and_round_trips() {
        let loaded = parse_scene(DEFAULT_SCENE, "default").unwrap();
        let text = to_ron(&loaded.scene);
        let again = parse_scene(&text, "again").unwrap();
        assert_eq!(again.scene, loaded.scene);
    }

    #[test]
    fn locate_finds_nested_fields_and_skips_comments() {
        let src = "Scene(\n  // droplet: no\n  droplet: (\n    contact_angle_deg: 95.0,\n  ),\n)";
        assert_eq!(locate(src, "droplet.contact_angle_deg"), Some((4, 5)));
        assert_eq!(locate(src, "droplet"), Some((3, 3)));
    }

    #[test]
    fn repeat_seeds_differ() {
        let seeds: std::collections::HashSet<_> = (0..100).map(|r| repeat_seed(1, r)).collect();
        assert_eq!(seeds.len(), 100);
    }
}
