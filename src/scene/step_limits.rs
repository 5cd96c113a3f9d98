//! The automatic time step's limits (MODEL.md "Automatic time step",
//! `time_step_s: Auto`): the diffusion step of every species at `0.1 r_i`,
//! the advection step at `0.5 r_p` near the contact line, and with a
//! Marangoni stress the step along the free surface at `0.5 r_p`.

use super::derived::drop_flow;
use super::schema::{Scene, StepConvention};
use crate::model::flow::Flow;
use crate::model::lab;
use crate::model::surface_speed::SurfaceSpeed;

/// The largest step per tick along the free surface, in `r_p`, that the
/// automatic time step allows and `deposit check` lets pass without a
/// warning (the flat flow's advection bound).
pub const SURFACE_STEP_LIMIT_RP: f64 = 0.5;

/// Which limit set an automatic time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepLimit {
    /// The diffusion step at `0.1 r_p`.
    Diffusion,
    /// The advection step at `0.5 r_p` at `R - 2 r_p` until `R_f` clamps.
    Advection,
    /// The step along the free surface at `0.5 r_p` under a Marangoni
    /// stress (the vertical's resolved flow).
    Marangoni,
}

/// The automatic step's limits, s (`None` for an effect that is off).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeStepLimits {
    /// `dt_D`: the diffusion step of every species at `0.1 r_i`.
    pub diffusion: Option<f64>,
    /// `dt_A`: the advection step at `0.5 r_p` at `R - 2 r_p`.
    pub advection: Option<f64>,
    /// `dt_M`: the surface step at `0.5 r_p` (only in a scene with a
    /// vertical, advection and a Marangoni stress).
    pub marangoni: Option<f64>,
}

impl TimeStepLimits {
    /// The smallest limit and which one it is (`None` when none is on); a
    /// tie goes to diffusion, then advection.
    pub fn smallest(&self) -> Option<(f64, StepLimit)> {
        [
            (self.diffusion, StepLimit::Diffusion),
            (self.advection, StepLimit::Advection),
            (self.marangoni, StepLimit::Marangoni),
        ]
        .into_iter()
        .filter_map(|(limit, set_by)| limit.map(|l| (l, set_by)))
        .reduce(|best, next| if next.0 < best.0 { next } else { best })
    }
}

/// The automatic step's limits of `scene` (MODEL.md "Automatic time step").
pub fn time_step_limits(scene: &Scene) -> TimeStepLimits {
    let diffusion = match (&scene.diffusion, scene.effects.diffusion) {
        (Some(d), true) => Some(diffusion_limit(scene, d.diffusivity_um2_per_s, d.step)),
        _ => None,
    };
    let advection = scene.effects.advection.then(|| advection_limit(scene));
    let marangoni = marangoni_limit(scene);
    TimeStepLimits {
        diffusion,
        advection,
        marangoni,
    }
}

/// `(0.1 r_i)^2 / (m D_i)`, the least over the species (`D_i = D r_1 / r_i`
/// unless the species gives its own).
fn diffusion_limit(scene: &Scene, diffusivity: f64, step: StepConvention) -> f64 {
    let kinds = scene.particles.kinds();
    let r1 = kinds.first().map_or(1.0, |k| k.radius_um);
    kinds
        .iter()
        .map(|k| {
            let d = k
                .diffusivity_um2_per_s
                .unwrap_or(diffusivity * r1 / k.radius_um);
            lab::diffusion_limited_time_step_s(k.radius_um, d, step.msd_factor())
        })
        .fold(f64::INFINITY, f64::min)
}

/// `0.5 r_p / |v_r(R - 2 r_p, t_c)|`, `t_c` when the pinned drop's `R_f`
/// reaches its clamp (`v_r` grows like `1 / (t_max - t)`, so the largest it
/// is while particles move near the line).
fn advection_limit(scene: &Scene) -> f64 {
    let rp = scene.particles.radius_um();
    let r = scene.droplet.contact_radius_um;
    let t_max = scene.droplet.drying_time_s;
    let theta0 = scene.droplet.contact_angle_deg.to_radians();
    let clamp = lab::clamp_angle_rad(r, rp);
    let t_clamp = (t_max * (1.0 - clamp / theta0)).max(0.0);
    let flow: Flow = scene.droplet.evaporation.flow(theta0);
    0.5 * rp / flow.velocity(r - 2.0 * rp, r, t_clamp, t_max).abs()
}

/// The fastest speed along the free surface of a scene with a `vertical`
/// section (`None` without one, or without a real `R_f(0)`): the scan
/// that both `dt_M` and `deposit check`'s warning of a given step use.
pub fn fastest_surface_speed(scene: &Scene) -> Option<SurfaceSpeed> {
    drop_flow(scene).map(|flows| flows.fastest_surface_speed())
}

/// The step that keeps a surface speed's step at [`SURFACE_STEP_LIMIT_RP`]
/// particle radii, s.
pub fn surface_limited_time_step_s(speed_um_per_s: f64, particle_radius_um: f64) -> f64 {
    SURFACE_STEP_LIMIT_RP * particle_radius_um / speed_um_per_s
}

/// `dt_M = 0.5 r_p / max |u_r(h)|`: only with advection on, a vertical and
/// a Marangoni stress (a `marangoni_number` other than 0 or the thermal
/// form), and a finite surface speed above zero (a scene whose numbers do
/// not give one is the validator's to name).
fn marangoni_limit(scene: &Scene) -> Option<f64> {
    let v = scene.vertical?;
    let marangoni = v.marangoni.is_some() || v.marangoni_number != 0.0;
    if !(marangoni && scene.effects.advection) {
        return None;
    }
    let speed = fastest_surface_speed(scene)?.speed_um_per_s;
    (speed.is_finite() && speed > 0.0)
        .then(|| surface_limited_time_step_s(speed, scene.particles.radius_um()))
}
