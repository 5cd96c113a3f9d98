//! The vertical's lines of `deposit check` (MODEL.md "The vertical"): the
//! Marangoni number, given or thermal, and where the surface flow's
//! stagnation point sits over the run.

use crate::model::surface_speed::DropFlow;
use crate::scene::ValidScene;
use crate::scene::derived::drop_flow;
use crate::scene::step_limits::{
    SURFACE_STEP_LIMIT_RP, fastest_surface_speed, surface_limited_time_step_s,
};
use crate::scene::text::Num;

/// Times of the stagnation point's line, fractions of `t_max`.
pub const STAGNATION_TIMES: [f64; 5] = [0.0, 0.25, 0.5, 0.75, 0.9];
/// Radii scanned for the surface velocity's change of sign, per `R(t)`.
const SCAN: usize = 2000;
/// Times scanned for the axis's change of direction, per `t_max`.
const TIME_SCAN: usize = 1000;

/// The vertical's lines (none without a `vertical` section).
pub fn lines(scene: &ValidScene) -> Vec<String> {
    let Some(v) = scene.vertical else {
        return Vec::new();
    };
    let d = scene.derived();
    let ma = match crate::scene::derived::thermal_marangoni(scene, v) {
        Some(thermal) => format!(
            "thermal (strength S = {}): Ma_th(0) = {:.4} at the axis (MODEL.md \"Thermal Marangoni\")",
            Num(thermal.strength),
            Num(thermal.equivalent_number(
                scene.droplet.evaporation.is_deegan(),
                d.droplet.initial_contact_angle_rad,
                d.droplet.contact_radius_um,
            ))
        ),
        None => format!(
            "Ma = {} given (MODEL.md \"Marangoni stress\")",
            Num(v.marangoni_number)
        ),
    };
    let t_max = d.droplet.drying_time_s;
    let points: Vec<String> = STAGNATION_TIMES
        .iter()
        .map(|&f| match stagnation_point(scene, f * t_max) {
            Some(x) => format!("{:.3} at {f} t_max", Num(x)),
            None => format!("none at {f} t_max"),
        })
        .collect();
    let axis = match inward_at_axis_until(scene) {
        Some(0.0) => "the surface flows outward at the axis from the start".to_string(),
        Some(f) => format!(
            "the surface flows inward at the axis until {:.3} t_max",
            Num(f)
        ),
        None => "the surface flows inward at the axis throughout".to_string(),
    };
    let mut lines = vec![
        format!("Marangoni                   {ma}"),
        format!(
            "surface stagnation point    r_s / R(t) = {} (inward inside it, outward beyond; none: outward everywhere); {axis}",
            points.join(", ")
        ),
    ];
    if v.passing_over {
        lines.push(passing_over_line(scene));
    }
    lines
}

/// Where passing over lets a particle be aloft (MODEL.md "Passing
/// over"): the bottom layer's top, and the radius beyond which the film at
/// the start is too thin to hold anything above it.
fn passing_over_line(scene: &ValidScene) -> String {
    let d = scene.derived().droplet;
    let radii: Vec<f64> = scene
        .particles
        .kinds()
        .iter()
        .map(|k| k.radius_um)
        .collect();
    let (rp, largest) = (radii[0], radii.iter().copied().fold(0.0, f64::max));
    let top = crate::systems::settle_layer::layer_top_um(rp, largest, d.initial_contact_angle_rad);
    let (big_r, theta) = (d.contact_radius_um, d.initial_contact_angle_rad);
    let h0 = theta * big_r / 2.0;
    let within = (big_r * big_r - 2.0 * big_r * (top + rp) / theta)
        .max(0.0)
        .sqrt();
    format!(
        "passing over                the bottom layer ends at z_b = {:.4} um ({:.3} r_p{}); above it a particle passes over the deposit, within r = {:.4} um = {:.3} R at the start (the film h0 = {:.4} um at the axis)",
        Num(top),
        Num(top / rp),
        if radii.len() > 1 {
            ", the first species"
        } else {
            ""
        },
        Num(within),
        Num(within / big_r),
        Num(h0)
    )
}

/// The largest step along the free surface in one tick, `|u_r(h)| dt`, um,
/// and the time, per `t_max`, it is taken at: the scan of the automatic
/// time step's surface limit (MODEL.md "Automatic time step"), over the
/// run's times while the drop is wet and the radii inside the band's inner
/// edge (`R_f - r_p`, where free particles move). The Marangoni stress
/// drives the surface far faster than the depth-averaged flow (about `0.1
/// Ma R / t_max` at `t = 0`). `(0, 0)` without a vertical.
pub fn largest_surface_step_um(scene: &ValidScene) -> (f64, f64) {
    fastest_surface_speed(scene).map_or((0.0, 0.0), |fastest| {
        (
            fastest.speed_um_per_s * scene.time_step_s,
            fastest.time_fraction,
        )
    })
}

/// The warning of a surface step over [`SURFACE_STEP_LIMIT_RP`] (none
/// without a vertical, or under the limit). The automatic step meets the
/// limit to rounding, `t_max / ceil(t_max / dt_M)`, so a step within 1e-9
/// of it passes.
pub fn surface_step_warning(scene: &ValidScene) -> Option<String> {
    scene.vertical?;
    let rp = scene.derived().droplet.particle_radius_um;
    let (step, at) = largest_surface_step_um(scene);
    (step > SURFACE_STEP_LIMIT_RP * rp * (1.0 + 1e-9)).then(|| {
        let dt = surface_limited_time_step_s(step / scene.time_step_s, rp);
        format!(
            "the fastest step along the free surface (inside the band) is {step:.3e} um = {:.2} r_p per tick, at {at:.3} t_max: the resolved flow's explicit step crosses more than {SURFACE_STEP_LIMIT_RP} r_p (the Marangoni surface speed); time_step_s <= {:.3e} s keeps it under, and time_step_s: Auto follows it",
            Num(step / rp),
            dt
        )
    })
}

/// `u_r(h)` over `r` at `x = r / R(t)` and time `time_s`, 1/s: `None` once
/// the drop has dried.
fn surface_over_radius(flows: &DropFlow, time_s: f64) -> Option<impl Fn(f64) -> f64 + '_> {
    let (flow, _) = flows.at(time_s);
    flow.map(|flow| {
        let r = flow.film.contact_radius_um;
        move |x: f64| flow.surface_over_radius(x * x * r * r)
    })
}

/// The surface's stagnation point `r_s / R(t)` at `time_s`: where the
/// surface velocity, inward near the axis, turns outward (the first change
/// of sign over `SCAN` radii, refined by bisection to 1e-9). `None` when the
/// surface flows outward at the axis, or the drop has dried (or the scene
/// has no vertical: its surface flows outward, at `3/2` of the mean flow).
pub fn stagnation_point(scene: &ValidScene, time_s: f64) -> Option<f64> {
    let flows = drop_flow(scene)?;
    let u = surface_over_radius(&flows, time_s)?;
    let x_of = |k: usize| k as f64 / SCAN as f64;
    if u(x_of(1)) >= 0.0 {
        return None;
    }
    let k = (2..SCAN).find(|&k| u(x_of(k)) >= 0.0)?;
    let (mut inward, mut outward) = (x_of(k - 1), x_of(k));
    while outward - inward > 1e-9 {
        let mid = 0.5 * (inward + outward);
        match u(mid) < 0.0 {
            true => inward = mid,
            false => outward = mid,
        }
    }
    Some(0.5 * (inward + outward))
}

/// The first time, per `t_max`, from which the surface at the axis flows
/// outward (the first of `TIME_SCAN` times, refined by bisection to 1e-9):
/// `Some(0.0)` when it does from the start, `None` when it never does
/// before the drop dries (a scene without the vertical flows outward).
pub fn inward_at_axis_until(scene: &ValidScene) -> Option<f64> {
    let t_max = scene.derived().droplet.drying_time_s;
    let Some(flows) = drop_flow(scene) else {
        return Some(0.0);
    };
    // Near, not at, the axis: the surface velocity over r there.
    let inward =
        |f: f64| surface_over_radius(&flows, f * t_max).is_some_and(|u| u(1.0 / SCAN as f64) < 0.0);
    let f_of = |k: usize| k as f64 / TIME_SCAN as f64;
    if !inward(0.0) {
        return Some(0.0);
    }
    let k = (1..TIME_SCAN).find(|&k| !inward(f_of(k)))?;
    let (mut inside, mut outside) = (f_of(k - 1), f_of(k));
    while outside - inside > 1e-9 {
        let mid = 0.5 * (inside + outside);
        match inward(mid) {
            true => inside = mid,
            false => outside = mid,
        }
    }
    Some(0.5 * (inside + outside))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's vertical drop (Deegan's flux, pinned) at Marangoni
    /// number `ma`.
    fn drop_at(ma: f64) -> ValidScene {
        let mut loaded = crate::scene::load_scene(Some(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/vertical/adc-1s-vertical.ron"
        ))))
        .unwrap();
        crate::scene::apply_overrides(&mut loaded, &[format!("vertical.marangoni_number={ma}")])
            .unwrap();
        loaded
    }

    /// MODEL.md's closed form: `x*` solves `Ma (1 - t~)^2 = 3 (1/s - s^2) /
    /// (2 x^2 s^2)`, `s = sqrt(1 - x^2)`, by bisection.
    fn closed_form(ma: f64, t: f64) -> f64 {
        let rhs = |x: f64| {
            let s = (1.0 - x * x).sqrt();
            3.0 * (1.0 / s - s * s) / (2.0 * x * x * s * s)
        };
        let (mut lo, mut hi) = (1e-6, 1.0 - 1e-12);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            match rhs(mid) < ma * (1.0 - t) * (1.0 - t) {
                true => lo = mid,
                false => hi = mid,
            }
        }
        lo
    }

    #[test]
    fn passing_over_names_the_layer_top_and_where_a_particle_can_be_aloft() {
        let mut scene = drop_at(0.0);
        assert!(!lines(&scene).iter().any(|l| l.starts_with("passing over")));
        crate::scene::apply_overrides(&mut scene, &["vertical.passing_over=true".into()]).unwrap();
        let line = lines(&scene).pop().unwrap();
        // The paper's drop: z_b = (3 + theta0) r_p, and h0 (1 - x^2) = z_b
        // + r_p at x = sqrt(1 - 1.4611 / 5.2360) = 0.8491.
        assert!(line.contains("z_b = 1.1111 um (3.175 r_p)"), "{line}");
        assert!(line.contains("= 0.849 R"), "{line}");
    }

    #[test]
    fn the_stagnation_point_is_the_closed_forms() {
        for ma in [30.0, 300.0, 3000.0] {
            let scene = drop_at(ma);
            for t in [0.0, 0.5] {
                let x = stagnation_point(&scene, t).unwrap();
                let expected = closed_form(ma, t);
                assert!(
                    (x - expected).abs() < 1e-4,
                    "Ma {ma}, t {t}: {x} vs {expected}"
                );
            }
        }
        // The results/vertical-marangoni table: 0.985 at Ma 300, t = 0.
        assert!((stagnation_point(&drop_at(300.0), 0.0).unwrap() - 0.985).abs() < 5e-4);
        // Below 9/4 the surface flows outward everywhere.
        assert_eq!(stagnation_point(&drop_at(2.0), 0.0), None);
        assert_eq!(stagnation_point(&drop_at(0.0), 0.0), None);
    }

    #[test]
    fn the_axis_turns_outward_when_the_closed_form_says() {
        // Ma (1 - t~)^2 = 9/4: t~ = 1 - sqrt(9 / (4 Ma)).
        for ma in [30.0, 300.0] {
            let f = inward_at_axis_until(&drop_at(ma)).unwrap();
            let expected = 1.0 - (9.0 / (4.0 * ma)).sqrt();
            assert!((f - expected).abs() < 1e-4, "Ma {ma}: {f} vs {expected}");
        }
        assert_eq!(inward_at_axis_until(&drop_at(1.0)), Some(0.0));
    }

    #[test]
    fn check_prints_the_marangoni_number_and_the_stagnation_point() {
        let text = super::super::report(&drop_at(300.0)).unwrap();
        assert!(
            text.contains("Marangoni                   Ma = 300 given"),
            "{text}"
        );
        assert!(
            text.contains("surface stagnation point    r_s / R(t) = 0.985 at 0 t_max, 0.978 at 0.25 t_max, 0.961 at 0.5 t_max"),
            "{text}"
        );
        assert!(
            text.contains("inward at the axis until 0.913 t_max"),
            "{text}"
        );
        // A scene without the vertical has neither line.
        let flat = crate::scene::load_scene(Some(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/paper/adc-1s.ron"
        ))))
        .unwrap();
        let text = super::super::report(&flat).unwrap();
        assert!(!text.contains("stagnation"), "{text}");
    }

    #[test]
    fn a_surface_step_over_half_a_particle_is_a_warning() {
        // The paper's drop at dt = 1e-4 s: the Marangoni surface speed is
        // about 0.096 Ma R / t_max at t = 0, 0.58 um/s per Ma here.
        let (step, _) = largest_surface_step_um(&drop_at(3000.0));
        assert!(
            (step / (0.0962 * 3000.0 * 60.0 * 1e-4) - 1.0).abs() < 0.05,
            "{step}"
        );
        let warning = surface_step_warning(&drop_at(3000.0)).unwrap();
        assert!(warning.contains("r_p per tick"), "{warning}");
        let text = super::super::report(&drop_at(3000.0)).unwrap();
        assert!(
            text.contains("WARNING: the fastest step along the free surface"),
            "{text}"
        );
        // Without Marangoni the surface moves at 3/2 of the mean flow: no warning.
        assert_eq!(surface_step_warning(&drop_at(0.0)), None);
        assert_eq!(surface_step_warning(&drop_at(10.0)), None);
    }

    #[test]
    fn an_automatic_step_follows_the_surface_and_check_does_not_warn() {
        let mut scene = drop_at(3000.0);
        crate::scene::apply_overrides(&mut scene, &["time_step_s=Auto".into()]).unwrap();
        // dt_M = 0.5 r_p / (0.0962 Ma R / t_max) = 1.0e-5 s at Ma = 3000.
        assert!(
            (scene.time_step_s / 1.01e-5 - 1.0).abs() < 0.02,
            "{}",
            scene.time_step_s
        );
        let (step, _) = largest_surface_step_um(&scene);
        assert!(step <= 0.5 * 0.35 * (1.0 + 1e-9), "{step}");
        assert_eq!(surface_step_warning(&scene), None);
        let text = super::super::report(&scene).unwrap();
        assert!(
            !text.contains("fastest step along the free surface"),
            "{text}"
        );
        assert!(
            text.contains("set by the Marangoni surface flow")
                && text.contains("(Auto): t_max over whole ticks under the surface step's 0.5 r_p (Marangoni) limit"),
            "{text}"
        );
    }

    #[test]
    fn a_thermal_scene_prints_its_equivalent_number() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/vertical/adc-1s-vertical.ron"
        );
        let source = std::fs::read_to_string(path)
            .unwrap()
            .replace("marangoni_number: 0.0", "marangoni: Thermal(strength: 1.0)");
        let loaded = crate::scene::parse_scene(&source, "clean water").unwrap();
        let text = lines(&loaded).join("\n");
        // model/lubrication.rs: 6.13 for clean water on the paper's drop at t = 0.
        assert!(text.contains("Ma_th(0) = 6.1296"), "{text}");
        // x* = 0.84 at t = 0, none after 0.28 t_max.
        assert!(text.contains("r_s / R(t) = 0.84"), "{text}");
        assert!(text.contains("none at 0.5 t_max"), "{text}");
    }
}
