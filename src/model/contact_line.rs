//! The moving contact line (MODEL.md "The moving contact line"): the drop's
//! radius `R(t)` and angle `theta(t)` in the constant-angle (CA), stick-slide
//! (SS) and stick-jump (SJ) modes, phase by phase, from the volume loss
//! `d(theta R^3)/dt = -K R^n` (`n` = 1 for Deegan's flux, 2 for a uniform
//! one), and the rates `-theta'/theta` and `-R'/R` the flow needs. A pinned
//! drop (CR, the paper's) has no [`ContactLine`]: its closed forms are in
//! [`crate::model::physics`].
//!
//! Everything is a function of time alone, built once from the scene: a
//! checkpoint needs nothing of it, and the outputs can evaluate it again.

use bevy_ecs::prelude::Resource;

use crate::model::flow::Flow;
use crate::model::physics;
use crate::model::resources::Droplet;

/// Most pinned phases of a stick-jump drop (the jumps stop long before: each
/// shrinks `R` by `(theta_r / theta0)^(1/3)`, and they stop once the next
/// drop would be thinner than its particles or the next jump shorter than a
/// particle's diameter).
const MAX_PHASES: usize = 10_000;

/// How the line moves (the pinned mode has no [`LineLaw`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum LineMode {
    /// CA: `theta` fixed, `R` falls.
    ConstantAngle,
    /// SS: pinned until `theta = receding_angle_rad`, then CA at it.
    StickSlide {
        /// The receding angle, rad.
        receding_angle_rad: f64,
    },
    /// SJ: pinned until `theta = receding_angle_rad`, then a jump inward at
    /// constant volume back to the initial angle; repeated.
    StickJump {
        /// The receding angle, rad.
        receding_angle_rad: f64,
    },
}

/// One phase of the line: pinned (`theta` falls at fixed `R`) or receding
/// (`R` falls at fixed `theta`), from `start_s` on.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Phase {
    start_s: f64,
    /// `R` at the phase's start, um.
    radius_um: f64,
    /// `theta` at the phase's start, rad.
    angle_rad: f64,
    receding: bool,
}

/// The line at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LineState {
    /// `R(t)`, um.
    pub radius_um: f64,
    /// `theta(t)`, rad.
    pub angle_rad: f64,
    /// `a = -theta'/theta`, 1/s (0 while the line recedes).
    pub angle_rate_per_s: f64,
    /// `b = -R'/R`, 1/s (0 while the line is pinned).
    pub radius_rate_per_s: f64,
    /// Jumps so far (stick-jump), or 1 once a stick-slide line slides.
    pub phase: u32,
}

/// `R(t)` and `theta(t)` of a drop whose line moves: its phases and the
/// volume-loss constant `K` that makes it dry at `t_max`.
#[derive(Debug, Clone, PartialEq)]
pub struct LineLaw {
    /// The mode.
    mode: LineMode,
    /// `n` of the volume loss `-K R^n` (1 Deegan, 2 Uniform).
    flux_exponent: i32,
    /// `K`, in `um^(3-n) rad / s`.
    k: f64,
    phases: Vec<Phase>,
    drying_time_s: f64,
}

/// Duration of a pinned phase at `R` from `theta_a` to `theta_b`, at `K = 1`.
fn pinned_duration(radius_um: f64, theta_a: f64, theta_b: f64, n: i32) -> f64 {
    (theta_a - theta_b) * radius_um.powi(3 - n)
}

/// Duration of a receding phase from `R` to 0 at `theta`, at `K = 1`.
fn receding_duration(radius_um: f64, theta: f64, n: i32) -> f64 {
    3.0 * theta * radius_um.powi(3 - n) / (3 - n) as f64
}

/// Whether a stick-jump line pinned at `radius` jumps on to `next` (um):
/// only if the drop there is thick enough for its particles (`R_f(0)` of
/// `next` at least `2 r_p`), and the jump is at least a particle's diameter
/// long; a shorter one would pin the line at radii no deposit can tell
/// apart (MODEL.md "The moving contact line").
fn jump_goes_on(radius: f64, next: f64, largest_particle_um: f64, theta0: f64) -> bool {
    let diameter = 2.0 * largest_particle_um;
    let thick_enough = physics::initial_fixing_radius(next, largest_particle_um, theta0)
        .is_some_and(|rf| rf >= diameter);
    thick_enough && radius - next >= diameter
}

/// The phases of a line at `K = 1`: each one's start radius and angle,
/// whether it recedes, and its duration.
fn plan_phases(
    mode: LineMode,
    n: i32,
    r0: f64,
    theta0: f64,
    largest_particle_um: f64,
) -> Vec<(f64, f64, bool, f64)> {
    let mut plan = Vec::new();
    match mode {
        LineMode::ConstantAngle => plan.push((r0, theta0, true, receding_duration(r0, theta0, n))),
        LineMode::StickSlide {
            receding_angle_rad: theta_r,
        } => {
            plan.push((r0, theta0, false, pinned_duration(r0, theta0, theta_r, n)));
            plan.push((r0, theta_r, true, receding_duration(r0, theta_r, n)));
        }
        LineMode::StickJump {
            receding_angle_rad: theta_r,
        } => {
            let shrink = (theta_r / theta0).cbrt();
            let mut radius = r0;
            loop {
                let next = radius * shrink;
                if !jump_goes_on(radius, next, largest_particle_um, theta0)
                    || plan.len() + 1 >= MAX_PHASES
                {
                    plan.push((
                        radius,
                        theta0,
                        false,
                        pinned_duration(radius, theta0, 0.0, n),
                    ));
                    break;
                }
                plan.push((
                    radius,
                    theta0,
                    false,
                    pinned_duration(radius, theta0, theta_r, n),
                ));
                radius = next;
            }
        }
    }
    plan
}

impl LineLaw {
    /// The law of a drop of initial radius `R0` and angle `theta0` drying in
    /// `t_max` with flux exponent `n`, whose largest particle radius is
    /// `largest_particle_um` (a stick-jump stops jumping once the next drop
    /// would be too thin for it).
    pub fn new(
        mode: LineMode,
        flux_exponent: i32,
        (initial_radius_um, initial_angle_rad): (f64, f64),
        drying_time_s: f64,
        largest_particle_um: f64,
    ) -> Self {
        let plan = plan_phases(
            mode,
            flux_exponent,
            initial_radius_um,
            initial_angle_rad,
            largest_particle_um,
        );
        let total: f64 = plan.iter().map(|p| p.3).sum();
        let k = total / drying_time_s;
        let mut start_s = 0.0;
        let phases = plan
            .iter()
            .map(|&(radius_um, angle_rad, receding, duration)| {
                let phase = Phase {
                    start_s,
                    radius_um,
                    angle_rad,
                    receding,
                };
                start_s += duration / k;
                phase
            })
            .collect();
        Self {
            mode,
            flux_exponent,
            k,
            phases,
            drying_time_s,
        }
    }

    /// The number of phases (pinned stretches and slides).
    pub fn phase_count(&self) -> usize {
        self.phases.len()
    }

    /// The radii at which the line is pinned in turn (stick-jump: `R0`, then
    /// each jump's landing radius), um.
    pub fn pinned_radii_um(&self) -> Vec<f64> {
        self.phases
            .iter()
            .filter(|p| !p.receding)
            .map(|p| p.radius_um)
            .collect()
    }

    /// The line at time `time_s` (in `[0, t_max)`; at and beyond `t_max` the
    /// drop is gone: `theta = 0` pinned, or `R = 0` receding).
    pub fn at(&self, time_s: f64) -> LineState {
        let index = self.phases.partition_point(|p| p.start_s <= time_s).max(1) - 1;
        let phase = self.phases[index];
        let (n, k) = (self.flux_exponent, self.k);
        let elapsed = time_s.min(self.drying_time_s) - phase.start_s;
        if phase.receding {
            let theta = phase.angle_rad;
            let power = phase.radius_um.powi(3 - n) - (3 - n) as f64 * k * elapsed / (3.0 * theta);
            let radius = if power > 0.0 {
                if n == 1 { power.sqrt() } else { power }
            } else {
                0.0
            };
            LineState {
                radius_um: radius,
                angle_rad: theta,
                angle_rate_per_s: 0.0,
                radius_rate_per_s: k * radius.powi(n - 3) / (3.0 * theta),
                phase: index as u32,
            }
        } else {
            let radius = phase.radius_um;
            let theta = (phase.angle_rad - k * radius.powi(n - 3) * elapsed).max(0.0);
            LineState {
                radius_um: radius,
                angle_rad: theta,
                angle_rate_per_s: k * radius.powi(n - 3) / theta,
                radius_rate_per_s: 0.0,
                phase: index as u32,
            }
        }
    }
}

/// The line of a world whose contact line moves: its law and its state at
/// the current tick. A resource only in such worlds (a pinned scene's
/// schedule and resources are the paper's).
#[derive(Resource, Debug, Clone, PartialEq)]
pub struct ContactLine {
    /// `R(t)` and `theta(t)`.
    pub law: LineLaw,
    /// The line at the current tick's time.
    pub now: LineState,
}

/// The contact radius, um, and the flow's time dependence of the tick
/// evaluated at `time_s`.
pub(crate) fn flow_law(
    droplet: &Droplet,
    line: Option<&ContactLine>,
    time_s: f64,
) -> (f64, FlowClock) {
    match line {
        Some(line) => (
            line.now.radius_um,
            FlowClock::Moving {
                angle_rate_per_s: line.now.angle_rate_per_s,
                radius_rate_per_s: line.now.radius_rate_per_s,
            },
        ),
        None => (
            droplet.contact_radius_um,
            FlowClock::Pinned {
                time_s,
                drying_time_s: droplet.drying_time_s,
            },
        ),
    }
}

/// What sets the flow's time dependence this tick.
#[derive(Debug, Clone, Copy)]
pub(crate) enum FlowClock {
    /// The paper's pinned drop: the closed forms in `t` and `t_max`.
    Pinned { time_s: f64, drying_time_s: f64 },
    /// A moving line (MODEL.md "The moving contact line"): `a = -theta'/theta`
    /// and `b = -R'/R`, 1/s.
    Moving {
        angle_rate_per_s: f64,
        radius_rate_per_s: f64,
    },
}

impl FlowClock {
    /// `v_r / r`, 1/s, of `flow` at `x^2 = (r / R)^2`.
    #[inline]
    pub(crate) fn velocity_over_radius(self, flow: &Flow, scaled_radius_squared: f64) -> f64 {
        match self {
            FlowClock::Pinned {
                time_s,
                drying_time_s,
            } => flow.velocity_over_radius(scaled_radius_squared, time_s, drying_time_s),
            FlowClock::Moving {
                angle_rate_per_s,
                radius_rate_per_s,
            } => flow.moving_velocity_over_radius(
                scaled_radius_squared,
                angle_rate_per_s,
                radius_rate_per_s,
            ),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const R0: f64 = 60.0;
    const RP: f64 = 0.35;

    fn theta0() -> f64 {
        10f64.to_radians()
    }

    fn law(mode: LineMode, n: i32) -> LineLaw {
        LineLaw::new(mode, n, (R0, theta0()), 1.0, RP)
    }

    /// `theta R^3` over time, from the law.
    fn volume(l: &LineLaw, t: f64) -> f64 {
        let s = l.at(t);
        s.angle_rad * s.radius_um.powi(3)
    }

    #[test]
    fn a_constant_angle_drop_follows_its_closed_forms() {
        let deegan = law(LineMode::ConstantAngle, 1);
        let uniform = law(LineMode::ConstantAngle, 2);
        for t in [0.0, 0.1, 0.5, 0.9, 0.999] {
            let d = deegan.at(t);
            assert!(
                (d.radius_um - R0 * (1.0 - t).sqrt()).abs() < 1e-9 * R0,
                "t {t}"
            );
            assert_eq!(d.angle_rad, theta0());
            // b = 1 / (2 (t_max - t)) and 1 / (t_max - t).
            assert!((d.radius_rate_per_s * 2.0 * (1.0 - t) - 1.0).abs() < 1e-9);
            let u = uniform.at(t);
            assert!((u.radius_um - R0 * (1.0 - t)).abs() < 1e-9 * R0, "t {t}");
            assert!((u.radius_rate_per_s * (1.0 - t) - 1.0).abs() < 1e-9);
        }
    }

    #[test]
    fn the_volume_falls_as_the_flux_says() {
        // d(theta R^3)/dt = -K R^n in every mode: a centred difference.
        let modes = [
            LineMode::ConstantAngle,
            LineMode::StickSlide {
                receding_angle_rad: 4f64.to_radians(),
            },
        ];
        for n in [1, 2] {
            for mode in modes {
                let l = law(mode, n);
                for t in [0.05, 0.3, 0.6, 0.8] {
                    let h = 1e-6;
                    let rate = (volume(&l, t + h) - volume(&l, t - h)) / (2.0 * h);
                    let expected = -l.k * l.at(t).radius_um.powi(n);
                    assert!(
                        (rate / expected - 1.0).abs() < 1e-5,
                        "{mode:?} n {n} t {t}: {rate} vs {expected}"
                    );
                }
                assert!(volume(&l, 1.0) < 1e-9 * volume(&l, 0.0));
            }
        }
    }

    #[test]
    fn stick_slide_slides_at_the_receding_angle_at_the_volume_it_reached() {
        let theta_r = 4f64.to_radians();
        let l = law(
            LineMode::StickSlide {
                receding_angle_rad: theta_r,
            },
            1,
        );
        // Deegan: pinned (theta0 - theta_r) R0^2 / K, then receding 3 theta_r R0^2 / (2 K).
        let (pinned, sliding) = (theta0() - theta_r, 1.5 * theta_r);
        let switch = pinned / (pinned + sliding);
        let before = l.at(switch * (1.0 - 1e-9));
        assert_eq!(before.radius_um, R0);
        assert!((before.angle_rad - theta_r).abs() < 1e-9);
        let after = l.at(switch * (1.0 + 1e-9));
        assert_eq!(after.angle_rad, theta_r);
        assert!(after.radius_um < R0 && after.radius_um > R0 * (1.0 - 1e-6));
        assert_eq!((before.phase, after.phase), (0, 1));
    }

    #[test]
    fn stick_jump_jumps_at_exactly_the_receding_angle_at_constant_volume() {
        let theta_r = 5f64.to_radians();
        let l = law(
            LineMode::StickJump {
                receding_angle_rad: theta_r,
            },
            1,
        );
        let radii = l.pinned_radii_um();
        assert!(radii.len() >= 3, "several rings: {radii:?}");
        let shrink = 0.5f64.cbrt();
        for pair in radii.windows(2) {
            assert!((pair[1] / pair[0] - shrink).abs() < 1e-12);
        }
        for phase in 1..l.phases.len() {
            let jump = l.phases[phase].start_s;
            let before = l.at(jump - 1e-12);
            let after = l.at(jump);
            assert!((before.angle_rad - theta_r).abs() < 1e-9, "phase {phase}");
            assert_eq!(after.angle_rad, theta0());
            assert_eq!(after.phase as usize, phase);
            let (v0, v1) = (
                before.angle_rad * before.radius_um.powi(3),
                after.angle_rad * after.radius_um.powi(3),
            );
            assert!((v1 / v0 - 1.0).abs() < 1e-8, "the jump keeps the volume");
        }
        // The last drop stays pinned to the end and is gone at t_max.
        assert_eq!(l.at(1.0).angle_rad, 0.0);
        let last = *radii.last().unwrap();
        let too_thin = physics::initial_fixing_radius(last * shrink, RP, theta0())
            .is_none_or(|rf| rf < 2.0 * RP);
        assert!(
            too_thin,
            "the jumps stop only when the next drop is too thin"
        );
    }

    #[test]
    fn stick_jump_stops_jumping_once_a_jump_is_shorter_than_a_particle() {
        // theta_r 9.9 of 10 degrees: each jump shrinks R by 0.33%, under
        // d_p = 0.7 um below R = 210 um. From R0 = 1000 um the line used to
        // jump on down to the thin-drop limit near 8 um (about 1440 phases).
        let theta_r = 9.9f64.to_radians();
        let mode = LineMode::StickJump {
            receding_angle_rad: theta_r,
        };
        let l = LineLaw::new(mode, 1, (1000.0, theta0()), 1.0, RP);
        let radii = l.pinned_radii_um();
        for pair in radii.windows(2) {
            assert!(pair[0] - pair[1] >= 2.0 * RP, "{pair:?}");
        }
        let last = *radii.last().unwrap();
        let next = last * (theta_r / theta0()).cbrt();
        assert!(last - next < 2.0 * RP, "it stopped early: {last} um");
        assert!((400..600).contains(&radii.len()), "{} phases", radii.len());
    }
}
