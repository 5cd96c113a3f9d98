//! The scene's lab forms (MODEL.md "The scene's lab forms"): a drop given
//! by its volume, a particle count by a concentration, the drying time
//! `FromMaterials`, the diffusivity by `StokesEinstein` and the time step
//! `Auto`, water's vapour and viscosity `FromTemperature`, each turned into the number its law gives before the scene is
//! validated. A scene without them is not touched, so it runs as before,
//! byte for byte.
//!
//! The resolved scene holds only numbers (a run folder's `scene.ron` is the
//! explicit scene that reproduces the run); the loaded scene keeps the
//! [`LabForms`] so that `deposit check` can name each law and `--set`, a
//! sweep and Python's `Scene.set` resolve them again after a change.

use serde::Deserialize;
use serde_json::Value;

use super::error::{SceneError, field_error};
use super::lab_words::{AUTO, FROM_MATERIALS, FROM_TEMPERATURE, STOKES_EINSTEIN, Written};
use super::schema::Scene;
pub use super::step_limits::{StepLimit, TimeStepLimits, time_step_limits};
use super::text::show_number;

mod laws;

pub use laws::air_of;
use laws::{
    automatic_time_step, count_from_concentration, drying_time_from_materials,
    exact_exponent_needs_a_pinned_line, radius_from_volume, stokes_einstein,
    water_from_temperature,
};

/// Microlitres in a cubic metre.
const UL_PER_M3: f64 = 1e9;

/// How the scene gave the particles' concentration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Concentration {
    /// `particles.volume_fraction`.
    VolumeFraction(f64),
    /// `particles.mass_fraction` (with the materials' densities).
    MassFraction(f64),
}

/// Which of the materials' water properties are `FromTemperature`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FromTemperature {
    /// `saturated_vapour_density_kg_m3`: Buck's `p_sat M / (R T)`.
    pub vapour_density: bool,
    /// `vapour_diffusivity_m2_s`: Marrero & Mason's `T^2.072` at 1 atm.
    pub vapour_diffusivity: bool,
    /// `viscosity_pa_s`: Vogel's `A 10^(B / (T - C))`.
    pub viscosity: bool,
}

impl FromTemperature {
    /// Whether any of the three is.
    pub fn any(&self) -> bool {
        self.vapour_density || self.vapour_diffusivity || self.viscosity
    }
}

/// Which of a scene's numbers its lab forms gave (all unset: an explicit scene).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LabForms {
    /// `droplet.volume_ul`, uL: `contact_radius_um` is its cap's.
    pub volume_ul: Option<f64>,
    /// `droplet.drying_time_s: FromMaterials`.
    pub drying_time_from_materials: bool,
    /// `diffusion.diffusivity_um2_per_s: StokesEinstein`.
    pub stokes_einstein: bool,
    /// `particles.volume_fraction` or `mass_fraction`: `count` is `phi V / v_p`.
    pub concentration: Option<Concentration>,
    /// `time_step_s: Auto`, with the limit that set it.
    pub auto_time_step: Option<StepLimit>,
    /// The materials' water properties `FromTemperature`.
    pub from_temperature: FromTemperature,
}

impl LabForms {
    /// Whether the scene used none of the lab forms.
    pub fn is_explicit(&self) -> bool {
        *self == Self::default()
    }

    /// The forms of `before` that still hold once it is changed into
    /// `after`: a form whose number the change set by hand is dropped (the
    /// number stands), the others are kept to be resolved again.
    pub(super) fn kept_by(&self, before: &Scene, after: &Scene) -> Self {
        let changed = |a: f64, b: f64| a.to_bits() != b.to_bits();
        let (b, a) = (&before.droplet, &after.droplet);
        let diffusivity = |s: &Scene| s.diffusion.as_ref().map(|d| d.diffusivity_um2_per_s);
        let count_changed = before.particles.count != after.particles.count
            || before.particles.species != after.particles.species;
        Self {
            volume_ul: self
                .volume_ul
                .filter(|_| !changed(b.contact_radius_um, a.contact_radius_um)),
            drying_time_from_materials: self.drying_time_from_materials
                && !changed(b.drying_time_s, a.drying_time_s),
            stokes_einstein: self.stokes_einstein && diffusivity(before) == diffusivity(after),
            concentration: self.concentration.filter(|_| !count_changed),
            auto_time_step: self
                .auto_time_step
                .filter(|_| !changed(before.time_step_s, after.time_step_s)),
            from_temperature: {
                let (t, mb, ma) = (self.from_temperature, &before.materials, &after.materials);
                FromTemperature {
                    vapour_density: t.vapour_density
                        && !changed(
                            mb.saturated_vapour_density_kg_m3,
                            ma.saturated_vapour_density_kg_m3,
                        ),
                    vapour_diffusivity: t.vapour_diffusivity
                        && !changed(mb.vapour_diffusivity_m2_s, ma.vapour_diffusivity_m2_s),
                    viscosity: t.viscosity && !changed(mb.viscosity_pa_s, ma.viscosity_pa_s),
                }
            },
        }
    }
}

/// What a scene wrote where a lab form may stand; every other field is
/// ignored (the schema reads those).
#[derive(Deserialize, Default)]
#[serde(rename = "Scene", default)]
pub(super) struct WrittenForms {
    droplet: WrittenDroplet,
    diffusion: Option<WrittenDiffusion>,
    time_step_s: Option<Written>,
    materials: WrittenMaterials,
}

#[derive(Deserialize, Default)]
#[serde(rename = "Materials", default)]
struct WrittenMaterials {
    saturated_vapour_density_kg_m3: Option<Written>,
    vapour_diffusivity_m2_s: Option<Written>,
    viscosity_pa_s: Option<Written>,
}

#[derive(Deserialize, Default)]
#[serde(rename = "DropletSpec", default)]
struct WrittenDroplet {
    contact_radius_um: Option<Written>,
    drying_time_s: Option<Written>,
}

#[derive(Deserialize, Default)]
#[serde(rename = "DiffusionSpec", default)]
struct WrittenDiffusion {
    diffusivity_um2_per_s: Option<Written>,
}

impl WrittenForms {
    fn says(field: &Option<Written>, word: &str) -> bool {
        field.as_ref().is_some_and(|w| w.is(word))
    }
    fn drying_from_materials(&self) -> bool {
        Self::says(&self.droplet.drying_time_s, FROM_MATERIALS)
    }
    fn stokes_einstein(&self) -> bool {
        self.diffusion
            .as_ref()
            .is_some_and(|d| Self::says(&d.diffusivity_um2_per_s, STOKES_EINSTEIN))
    }
    fn auto_time_step(&self) -> bool {
        Self::says(&self.time_step_s, AUTO)
    }
    fn water_words(&self) -> FromTemperature {
        let m = &self.materials;
        FromTemperature {
            vapour_density: Self::says(&m.saturated_vapour_density_kg_m3, FROM_TEMPERATURE),
            vapour_diffusivity: Self::says(&m.vapour_diffusivity_m2_s, FROM_TEMPERATURE),
            viscosity: Self::says(&m.viscosity_pa_s, FROM_TEMPERATURE),
        }
    }
}

/// Where the scene came from, for located errors.
struct Origin<'a> {
    origin: &'a str,
    source: &'a str,
}

type Resolved<T> = Result<T, SceneError>;

impl Origin<'_> {
    fn fail<T>(&self, field: &str, message: String) -> Resolved<T> {
        Err(field_error(self.origin, self.source, field, message))
    }

    /// A material constant a law needs: positive and finite.
    fn material(&self, field: &str, value: f64, unit: &str, law: &str) -> Resolved<()> {
        if value.is_finite() && value > 0.0 {
            return Ok(());
        }
        self.fail(
            &format!("materials.{field}"),
            format!(
                "is {}; {law} needs a positive, finite number of {unit}",
                show_number(value)
            ),
        )
    }
}

/// Resolves the lab forms of a scene parsed from RON `source`, whose
/// forms as written are `written` (parsed by the loader from the same text).
pub(super) fn resolve_text(
    scene: &mut Scene,
    mut written: WrittenForms,
    origin: &str,
    source: &str,
) -> Resolved<LabForms> {
    let at = Origin { origin, source };
    let fields = [
        ("droplet.drying_time_s", FROM_MATERIALS, "seconds"),
        ("diffusion.diffusivity_um2_per_s", STOKES_EINSTEIN, "um^2/s"),
        ("time_step_s", AUTO, "seconds"),
        (
            "materials.saturated_vapour_density_kg_m3",
            FROM_TEMPERATURE,
            "kg/m^3",
        ),
        (
            "materials.vapour_diffusivity_m2_s",
            FROM_TEMPERATURE,
            "m^2/s",
        ),
        ("materials.viscosity_pa_s", FROM_TEMPERATURE, "Pa s"),
    ];
    for (field, word, unit) in fields {
        let m = &mut written.materials;
        let slot = match field {
            "droplet.drying_time_s" => &mut written.droplet.drying_time_s,
            "time_step_s" => &mut written.time_step_s,
            "materials.saturated_vapour_density_kg_m3" => &mut m.saturated_vapour_density_kg_m3,
            "materials.vapour_diffusivity_m2_s" => &mut m.vapour_diffusivity_m2_s,
            "materials.viscosity_pa_s" => &mut m.viscosity_pa_s,
            _ => match written.diffusion.as_mut() {
                Some(d) => &mut d.diffusivity_um2_per_s,
                None => continue,
            },
        };
        if *slot == Some(Written::Unit) {
            *slot = Some(Written::Word(bare_word(&at, field, word, unit)?));
        }
    }
    resolve(scene, &written, &at)
}

/// The bare word RON gave as a unit at `field`: `word`, or an error saying
/// what the field takes.
fn bare_word(at: &Origin, field: &str, word: &str, unit: &str) -> Resolved<String> {
    let found = super::error::locate(at.source, field)
        .and_then(|place| super::lab_words::word_at(at.source, place));
    match found {
        Some(w) if w == word => Ok(w),
        Some(w) => at.fail(
            field,
            format!(
                "`{}` is not a value here; give a number of {unit} or the word {word}",
                super::text::sanitize(&w, 40)
            ),
        ),
        None => at.fail(
            field,
            format!("expected a number of {unit} or the word {word}"),
        ),
    }
}

/// Resolves the lab forms of a scene built from the JSON `tree` that
/// `--set` edits; errors are located in `source`.
pub(super) fn resolve_tree(
    scene: &mut Scene,
    tree: &Value,
    origin: &str,
    source: &str,
) -> Resolved<LabForms> {
    let written: WrittenForms = serde_json::from_value(tree.clone()).unwrap_or_default();
    resolve(scene, &written, &Origin { origin, source })
}

/// Resolves the lab forms `forms` of a resolved scene (changed since) again:
/// each form's number is given by its law once more, from the scene as it
/// is now; errors are located in `source`.
pub(super) fn resolve_again(
    scene: &mut Scene,
    forms: &LabForms,
    origin: &str,
    source: &str,
) -> Resolved<LabForms> {
    if forms.is_explicit() {
        return Ok(*forms);
    }
    let written = written_as(scene, forms);
    scene.droplet.volume_ul = forms.volume_ul;
    match forms.concentration {
        Some(Concentration::VolumeFraction(phi)) => scene.particles.volume_fraction = Some(phi),
        Some(Concentration::MassFraction(w)) => scene.particles.mass_fraction = Some(w),
        None => {}
    }
    if forms.concentration.is_some() {
        scene.particles.count = 0;
    }
    resolve(scene, &written, &Origin { origin, source })
}

/// What a scene would have written to give `scene` with its lab `forms`:
/// each form's word where it stood, the number elsewhere.
fn written_as(scene: &Scene, forms: &LabForms) -> WrittenForms {
    let word = |on: bool, word: &str, number: f64| {
        Some(match on {
            true => Written::Word(word.to_string()),
            false => Written::Number(number),
        })
    };
    WrittenForms {
        droplet: WrittenDroplet {
            contact_radius_um: match forms.volume_ul {
                Some(_) => None,
                None => Some(Written::Number(scene.droplet.contact_radius_um)),
            },
            drying_time_s: word(
                forms.drying_time_from_materials,
                FROM_MATERIALS,
                scene.droplet.drying_time_s,
            ),
        },
        diffusion: scene.diffusion.as_ref().map(|d| WrittenDiffusion {
            diffusivity_um2_per_s: word(
                forms.stokes_einstein,
                STOKES_EINSTEIN,
                d.diffusivity_um2_per_s,
            ),
        }),
        time_step_s: word(forms.auto_time_step.is_some(), AUTO, scene.time_step_s),
        materials: WrittenMaterials {
            saturated_vapour_density_kg_m3: word(
                forms.from_temperature.vapour_density,
                FROM_TEMPERATURE,
                scene.materials.saturated_vapour_density_kg_m3,
            ),
            vapour_diffusivity_m2_s: word(
                forms.from_temperature.vapour_diffusivity,
                FROM_TEMPERATURE,
                scene.materials.vapour_diffusivity_m2_s,
            ),
            viscosity_pa_s: word(
                forms.from_temperature.viscosity,
                FROM_TEMPERATURE,
                scene.materials.viscosity_pa_s,
            ),
        },
    }
}

/// Writes a resolved scene's lab forms back into its JSON tree, as the
/// scene wrote them, so that `--set` changes what they follow.
pub(super) fn write_forms(tree: &mut Value, forms: &LabForms) {
    let word = |w: &str| Value::String(w.to_string());
    if let Some(volume) = forms.volume_ul {
        if let Some(droplet) = tree["droplet"].as_object_mut() {
            droplet.remove("contact_radius_um");
        }
        tree["droplet"]["volume_ul"] = volume.into();
    }
    if forms.drying_time_from_materials {
        tree["droplet"]["drying_time_s"] = word(FROM_MATERIALS);
    }
    if forms.stokes_einstein && tree["diffusion"].is_object() {
        tree["diffusion"]["diffusivity_um2_per_s"] = word(STOKES_EINSTEIN);
    }
    if let Some(concentration) = forms.concentration {
        if let Some(particles) = tree["particles"].as_object_mut() {
            particles.remove("count");
        }
        let (key, value) = match concentration {
            Concentration::VolumeFraction(phi) => ("volume_fraction", phi),
            Concentration::MassFraction(w) => ("mass_fraction", w),
        };
        tree["particles"][key] = value.into();
    }
    if forms.auto_time_step.is_some() {
        tree["time_step_s"] = word(AUTO);
    }
    let water = forms.from_temperature;
    let fields = [
        (water.vapour_density, "saturated_vapour_density_kg_m3"),
        (water.vapour_diffusivity, "vapour_diffusivity_m2_s"),
        (water.viscosity, "viscosity_pa_s"),
    ];
    for (_, field) in fields.iter().filter(|(set, _)| *set) {
        tree["materials"][*field] = word(FROM_TEMPERATURE);
    }
}

/// Every lab form, in the order of their dependence: the drop's radius, the
/// water's properties, the diffusivity, the count, the drying time, the
/// flux, the time step.
fn resolve(scene: &mut Scene, written: &WrittenForms, at: &Origin) -> Resolved<LabForms> {
    let mut forms = LabForms {
        volume_ul: radius_from_volume(scene, written, at)?,
        from_temperature: water_from_temperature(scene, written.water_words(), at)?,
        ..LabForms::default()
    };
    if written.stokes_einstein() {
        stokes_einstein(scene, at)?;
        forms.stokes_einstein = true;
    }
    forms.concentration = count_from_concentration(scene, forms.volume_ul, at)?;
    if written.drying_from_materials() {
        drying_time_from_materials(scene, at)?;
        forms.drying_time_from_materials = true;
    }
    exact_exponent_needs_a_pinned_line(scene, at)?;
    if written.auto_time_step() {
        forms.auto_time_step = Some(automatic_time_step(scene, at)?);
    }
    Ok(forms)
}

#[cfg(test)]
#[path = "../lab_forms_tests.rs"]
mod tests;
