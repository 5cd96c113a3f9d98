//! A scene built in Rust from named settings, for the tests whose subject is
//! not the scene text (the tests of parsing and of its error messages keep
//! their RON).

use deposit::scene::{
    CapillarySpec, ContactLine, DEFAULT_REPEATS, DiffusionSpec, DropletSpec, Effects, Evaporation,
    Materials, NumericsSpec, OutputSpec, ParticleSpec, ParticleStart, Scene, SceneError,
    SpeciesSpec, StepConvention, ValidScene, parse_scene,
};

/// A scene from named settings:
/// `SceneBuilder::new("tracer").contact_radius_um(60.0).effects("a").load()`.
/// What is not set is a small drop of the paper's particles: `R` = 20 um,
/// 10 degrees, `t_max` = 1 s, `dt` = 1e-4 s, 100 discs of 0.35 um, no
/// effect, seed 1, the default outputs and numerics. It is loaded through
/// the scene's text (`to_ron`), as a file is: validated, its numbers derived.
#[derive(Debug, Clone)]
pub struct SceneBuilder {
    scene: Scene,
}

impl SceneBuilder {
    /// The small drop named `name`.
    pub fn new(name: &str) -> Self {
        let droplet = DropletSpec {
            contact_radius_um: 20.0,
            volume_ul: None,
            contact_angle_deg: 10.0,
            drying_time_s: 1.0,
            evaporation: Evaporation::default(),
            contact_line: ContactLine::default(),
        };
        let particles = ParticleSpec {
            count: 100,
            radius_um: 0.35,
            species: None,
            volume_fraction: None,
            mass_fraction: None,
            start: ParticleStart::default(),
        };
        let effects = Effects {
            diffusion: false,
            advection: false,
            capillary_attraction: false,
        };
        Self {
            scene: Scene {
                name: name.to_string(),
                droplet,
                particles,
                effects,
                diffusion: None,
                capillary: None,
                adsorption: None,
                vertical: None,
                time_step_s: 1e-4,
                seed: 1,
                repeats: DEFAULT_REPEATS,
                outputs: OutputSpec::default(),
                numerics: NumericsSpec::default(),
                materials: Materials::default(),
            },
        }
    }

    /// Contact-line radius `R`, um.
    pub fn contact_radius_um(mut self, radius_um: f64) -> Self {
        self.scene.droplet.contact_radius_um = radius_um;
        self
    }

    /// Initial contact angle `theta0`, degrees.
    pub fn contact_angle_deg(mut self, angle_deg: f64) -> Self {
        self.scene.droplet.contact_angle_deg = angle_deg;
        self
    }

    /// Drying time `t_max`, s.
    pub fn drying_time_s(mut self, t_max: f64) -> Self {
        self.scene.droplet.drying_time_s = t_max;
        self
    }

    /// The evaporation flux.
    pub fn evaporation(mut self, evaporation: Evaporation) -> Self {
        self.scene.droplet.evaporation = evaporation;
        self
    }

    /// How the contact line moves.
    pub fn contact_line(mut self, line: ContactLine) -> Self {
        self.scene.droplet.contact_line = line;
        self
    }

    /// `count` particles of one size, `radius_um` each.
    pub fn particles(mut self, count: u32, radius_um: f64) -> Self {
        self.scene.particles.count = count;
        self.scene.particles.radius_um = radius_um;
        self.scene.particles.species = None;
        self
    }

    /// Several species instead of one size: `(name, count, radius_um)`
    /// each, diffusivities by Stokes-Einstein.
    pub fn species(mut self, species: &[(&str, u32, f64)]) -> Self {
        let species = species
            .iter()
            .map(|&(name, count, radius_um)| SpeciesSpec {
                name: name.to_string(),
                count,
                radius_um,
                diffusivity_um2_per_s: None,
            })
            .collect();
        self.scene.particles.count = 0;
        self.scene.particles.radius_um = 0.0;
        self.scene.particles.species = Some(species);
        self
    }

    /// The effects named by letters: `d` diffusion, `a` advection, `c`
    /// capillary attraction (`"adc"` all three).
    pub fn effects(mut self, letters: &str) -> Self {
        self.scene.effects = Effects {
            diffusion: letters.contains('d'),
            advection: letters.contains('a'),
            capillary_attraction: letters.contains('c'),
        };
        self
    }

    /// The diffusion section: diffusivity `D`, um^2/s, and the step
    /// convention.
    pub fn diffusion(mut self, diffusivity_um2_per_s: f64, step: StepConvention) -> Self {
        self.scene.diffusion = Some(DiffusionSpec {
            diffusivity_um2_per_s,
            step,
        });
        self
    }

    /// The capillary section: the attraction's reach, um.
    pub fn capillary_reach_um(mut self, reach_um: f64) -> Self {
        self.scene.capillary = Some(CapillarySpec { reach_um });
        self
    }

    /// Time step `dt`, s.
    pub fn time_step_s(mut self, dt: f64) -> Self {
        self.scene.time_step_s = dt;
        self
    }

    /// The seed.
    pub fn seed(mut self, seed: u64) -> Self {
        self.scene.seed = seed;
        self
    }

    /// Independent repeats.
    pub fn repeats(mut self, repeats: u32) -> Self {
        self.scene.repeats = repeats;
        self
    }

    /// Any other setting: `change` applied to the scene.
    pub fn with(mut self, change: impl FnOnce(&mut Scene)) -> Self {
        change(&mut self.scene);
        self
    }

    /// The scene's text, as `deposit check --print-scene` writes it.
    pub fn text(&self) -> String {
        deposit::scene::to_ron(&self.scene)
    }

    /// The scene loaded from its text as if from the file `origin`: valid,
    /// or the error a file of that name would get.
    pub fn parse_as(&self, origin: &str) -> Result<ValidScene, SceneError> {
        parse_scene(&self.text(), origin)
    }

    /// The scene loaded, which must be valid.
    pub fn load(&self) -> ValidScene {
        self.parse_as(&self.scene.name)
            .unwrap_or_else(|e| panic!("a valid test scene: {e}"))
    }
}
