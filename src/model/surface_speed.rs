//! The drop's resolved flow over a run and the fastest speed along its free
//! surface (MODEL.md "Automatic time step", the vertical's `dt_M`): what
//! the automatic time step follows under a Marangoni stress and what
//! `deposit check` measures a given step against, one scan for both.

use crate::model::contact_line::{ContactLine, LineLaw, flow_law};
use crate::model::flow::Flow;
use crate::model::lubrication::{MarangoniStress, ResolvedFlow, film_now};
use crate::model::physics;
use crate::model::resources::Droplet;

/// Times scanned for the fastest surface speed, per `t_max`: `k t_max /
/// SURFACE_SCAN_TIMES` for `k` from 0.
pub const SURFACE_SCAN_TIMES: usize = 200;
/// Radii scanned for it at each time, evenly inside the band's inner edge.
pub const SURFACE_SCAN_RADII: usize = 2000;

/// What the resolved flow of a run is made of: the drop, a moving line's
/// law (`None` for the pinned drop), the flat flow of its flux and the
/// Marangoni stress (`Uniform(0.0)` without one).
#[derive(Debug, Clone)]
pub struct DropFlow {
    /// The droplet resource.
    pub droplet: Droplet,
    /// The moving line's `R(t)` and `theta(t)`.
    pub line: Option<LineLaw>,
    /// The flat flow of the scene's evaporation flux.
    pub flow: Flow,
    /// `tau / (mu r)`, 1/(s um).
    pub stress_over_viscosity_radius: MarangoniStress,
}

/// The fastest speed along the free surface over a run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SurfaceSpeed {
    /// `max |u_r(r, h, t)|`, um/s (0 when no time of the scan is wet).
    pub speed_um_per_s: f64,
    /// The time it is reached at, per `t_max`.
    pub time_fraction: f64,
}

impl DropFlow {
    /// The resolved flow at `time_s` (none once the drop has dried) and the
    /// fixing radius then, um: the flat flow of the scene's flux and line,
    /// the film, the Marangoni stress, as the resolved advection uses them.
    pub fn at(&self, time_s: f64) -> (Option<ResolvedFlow<impl Fn(f64) -> f64 + '_>>, f64) {
        let droplet = self.droplet;
        let line = self.line.as_ref().map(|law| ContactLine {
            law: law.clone(),
            now: law.at(time_s),
        });
        let film = film_now(&droplet, time_s, line.as_ref());
        let fixing_radius_um = physics::fixing_radius(
            film.contact_radius_um,
            droplet.particle_radius_um,
            film.angle_rad,
        )
        .radius_um;
        let (radius_um, clock) = flow_law(&droplet, line.as_ref(), time_s);
        let flow = &self.flow;
        let inverse_radius_squared = 1.0 / (radius_um * radius_um);
        let wet = time_s < droplet.drying_time_s && film.angle_rad > 0.0 && radius_um > 0.0;
        let resolved = wet.then_some(ResolvedFlow {
            film,
            mean_over_radius: move |s: f64| {
                clock.velocity_over_radius(flow, s * inverse_radius_squared)
            },
            stress_over_viscosity_radius: self.stress_over_viscosity_radius,
        });
        (resolved, fixing_radius_um)
    }

    /// The fastest surface speed `max |u_r(r, h, t)|` over
    /// [`SURFACE_SCAN_TIMES`] times of the run while the drop is wet and
    /// [`SURFACE_SCAN_RADII`] radii inside the band's inner edge (`R_f - r_p`,
    /// where free particles move), with the first time it is reached at.
    pub fn fastest_surface_speed(&self) -> SurfaceSpeed {
        let (t_max, rp) = (self.droplet.drying_time_s, self.droplet.particle_radius_um);
        let mut fastest = SurfaceSpeed {
            speed_um_per_s: 0.0,
            time_fraction: 0.0,
        };
        for k in 0..SURFACE_SCAN_TIMES {
            let f = k as f64 / SURFACE_SCAN_TIMES as f64;
            let (Some(flow), fixing_radius_um) = self.at(f * t_max) else {
                break;
            };
            let inner = (fixing_radius_um - rp).max(0.0);
            for j in 1..=SURFACE_SCAN_RADII {
                let r = inner * j as f64 / SURFACE_SCAN_RADII as f64;
                let speed = (r * flow.surface_over_radius(r * r)).abs();
                if speed > fastest.speed_um_per_s {
                    fastest = SurfaceSpeed {
                        speed_um_per_s: speed,
                        time_fraction: f,
                    };
                }
            }
        }
        fastest
    }
}
