//! The report of `deposit check`: the schedule a scene would build, the
//! derived quantities, and the numerical and physical assessment
//! ([`regime`]). Built here, printed by the CLI, so tests
//! can read it.

pub mod lab_inputs;
pub mod regime;
pub mod vertical;

use std::fmt::Write as _;

use bevy_ecs::prelude::World;

use crate::engine::grid::GridGeometry;
use crate::scene::text::Num;
use crate::scene::{Derived, Scene, ValidScene};
use crate::systems::schedule::{build_schedule, system_names};

/// Appends one formatted line to a `String` (writing to a `String` cannot fail).
macro_rules! say {
    ($out:expr, $($arg:tt)*) => {{
        let _ = writeln!($out, $($arg)*);
    }};
}

/// The whole report for a validated scene.
pub fn report(loaded: &ValidScene) -> anyhow::Result<String> {
    let scene = loaded.scene();
    let d = loaded.derived();
    let mut schedule = build_schedule(scene);
    schedule
        .initialize(&mut World::new())
        .map_err(|e| anyhow::anyhow!("schedule does not build: {e:?}"))?;
    let mut out = String::new();
    say!(out, "scene `{}` ({}) is valid", scene.name, loaded.origin());
    say!(
        out,
        "schedule, in order: {}",
        system_names(&schedule).join(" -> ")
    );
    say!(out, "derived quantities:");
    geometry(&mut out, scene, d);
    species(&mut out, scene, d);
    contact_line(&mut out, scene, d);
    movement(&mut out, scene, d);
    for line in vertical::lines(loaded) {
        say!(out, "  {line}");
    }
    cost(&mut out, scene, d);
    needs(&mut out, loaded);
    lab_conditions(&mut out, loaded);
    assessment(&mut out, loaded);
    Ok(out)
}

/// `R_f(0)` and how many particles fit.
fn geometry(out: &mut String, scene: &Scene, d: &Derived) {
    let rf0 = d.droplet.initial_fixing_radius_um;
    let r = d.droplet.contact_radius_um;
    say!(
        out,
        "  R_f(0)                      {:.4} um  (R = {} um, R_f(0)/R = {:.4})",
        Num(rf0),
        Num(r),
        Num(rf0 / r)
    );
    say!(
        out,
        "  particles                   {} of at most ~{} by random sequential addition (area fraction {:.3})",
        scene.particles.total_count(),
        d.rsa_capacity,
        scene
            .particles
            .kinds()
            .iter()
            .map(|k| k.count as f64 * k.radius_um * k.radius_um)
            .sum::<f64>()
            / (d.placement_radius_um * d.placement_radius_um)
    );
}

/// Each species' fixing radius at `t = 0`, count and diffusion step (several
/// species only; MODEL.md "Particle sizes").
fn species(out: &mut String, scene: &Scene, d: &Derived) {
    let Some(table) = &d.species else {
        return;
    };
    let r = d.droplet.contact_radius_um;
    let grid = d.grid;
    say!(
        out,
        "  species                     {} (cells of {:.4} um from the smallest; overlap scans of {} x {} cells)",
        table.len(),
        grid.side_um(),
        2 * GridGeometry::block_half_for(&table.radius_um) + 1,
        2 * GridGeometry::block_half_for(&table.radius_um) + 1
    );
    for (k, kind) in scene.particles.kinds().iter().enumerate() {
        let rf0 = table.fixing_radius_um[k];
        let step = if scene.effects.diffusion {
            format!(", diffusion step {:.4e} um", table.diffusion_step_um[k])
        } else {
            String::new()
        };
        say!(
            out,
            "    {:<24}  {} of r = {} um: R_f,i(0) = {rf0:.4} um = {:.4} R{step}",
            kind.name,
            kind.count,
            kind.radius_um,
            rf0 / r
        );
    }
}

/// A moving line: its mode and the radii it is pinned at in turn.
fn contact_line(out: &mut String, scene: &Scene, d: &Derived) {
    let Some(law) = &d.line else {
        return;
    };
    let r0 = scene.droplet.contact_radius_um;
    let radii: Vec<f64> = law.pinned_radii_um().iter().map(|r| r / r0).collect();
    say!(
        out,
        "  contact line                {} ({} phases; pinned at r / R0 = [{}]); the step below is the pinned drop's",
        scene.droplet.contact_line.label(),
        law.phase_count(),
        first_and_last(&radii, 4)
    );
}

/// `values` to 3 decimals, comma-separated: all of them when there are at
/// most `2 few + 1`, else the first and last `few` around how many are left
/// out (a stick-jump line may be pinned at hundreds of radii).
fn first_and_last(values: &[f64], few: usize) -> String {
    let show = |v: &[f64]| -> Vec<String> { v.iter().map(|x| format!("{:.3}", Num(*x))).collect() };
    if values.len() <= 2 * few + 1 {
        return show(values).join(", ");
    }
    let (head, tail) = (&values[..few], &values[values.len() - few..]);
    format!(
        "{}, ... {} more ..., {}",
        show(head).join(", "),
        values.len() - 2 * few,
        show(tail).join(", ")
    )
}

/// Step lengths of the enabled effects, the ordering time and the reach.
fn movement(out: &mut String, scene: &Scene, d: &Derived) {
    let rp = d.droplet.particle_radius_um;
    if scene.effects.diffusion {
        say!(
            out,
            "  diffusion step              {:.4e} um = {:.4} r_p",
            d.diffusion_step_um,
            Num(d.diffusion_step_um / rp)
        );
    }
    if scene.effects.advection {
        advection_step(out, scene, d);
    }
    if let Some(a) = scene.adsorption.filter(|_| scene.vertical.is_some()) {
        say!(
            out,
            "  adsorption                  k = {} /s, on contact with the substrate only (the vertical; its layer below)",
            Num(a.rate_per_s)
        );
    } else if let Some(a) = scene.adsorption {
        let t_max = d.droplet.drying_time_s;
        say!(
            out,
            "  adsorption                  k = {} /s: {:.4e} per tick; {:.4} of the free particles adsorbed by t_max if nothing else happened",
            Num(a.rate_per_s),
            -(-a.rate_per_s * scene.time_step_s).exp_m1(),
            Num(-(-a.rate_per_s * t_max).exp_m1())
        );
    }
    if let Some(diffusion) = scene.diffusion.filter(|_| scene.effects.diffusion) {
        let ordering = Num((2.0 * rp).powi(2) / diffusion.diffusivity_um2_per_s);
        say!(
            out,
            "  ordering time d_p^2 / D     {ordering:.4} s  (t_max = {} s: {})",
            Num(d.droplet.drying_time_s),
            if d.droplet.drying_time_s > ordering.0 {
                "particles have time to order"
            } else {
                "faster than ordering"
            }
        );
    }
    if let Some(cap) = scene
        .capillary
        .filter(|_| scene.effects.capillary_attraction)
    {
        say!(
            out,
            "  capillary reach R_n         {} um = {:.2} r_p",
            Num(cap.reach_um),
            Num(cap.reach_um / rp)
        );
    }
}

/// The flow's step in one tick at `t = 0`, at `R/2` and at the fixing band.
fn advection_step(out: &mut String, scene: &Scene, d: &Derived) {
    let rp = d.droplet.particle_radius_um;
    let r = d.droplet.contact_radius_um;
    let dt = scene.time_step_s;
    let t_max = d.droplet.drying_time_s;
    let flow = (scene.droplet.evaporation).flow(d.droplet.initial_contact_angle_rad);
    let flux = flow.label();
    let mid = flow.velocity(0.5 * r, r, 0.0, t_max) * dt;
    let edge = flow.velocity(d.droplet.initial_fixing_radius_um - rp, r, 0.0, t_max) * dt;
    say!(
        out,
        "  advection step at t = 0     {mid:.4e} um at r = R/2, {edge:.4e} um = {:.4} r_p at the band ({flux} flux: v_r(R/2) = {:.4e} um/s)",
        Num(edge / rp),
        mid / dt
    );
}

/// Ticks and particle-steps.
fn cost(out: &mut String, scene: &Scene, d: &Derived) {
    let steps = d.total_ticks as f64 * scene.particles.total_count() as f64;
    say!(
        out,
        "  ticks                       {} (dt = {} s)",
        d.total_ticks,
        Num(scene.time_step_s)
    );
    say!(
        out,
        "  particle-steps              {steps:.4e} per repeat, {:.4e} for {} repeats",
        steps * scene.repeats as f64,
        scene.repeats
    );
}

/// The pre-flight estimate: memory, threads, time.
fn needs(out: &mut String, scene: &ValidScene) {
    use crate::run::preflight::{Preflight, available_memory_bytes, bytes};
    let p = Preflight::of(scene);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let threads = p.threads(cores);
    say!(
        out,
        "  grid                        {:.3e} cells ({} per world)",
        p.cells,
        bytes(p.world_bytes)
    );
    say!(
        out,
        "  memory                      about {} on {threads} threads ({})",
        bytes(p.peak_bytes(threads)),
        available_memory_bytes().map_or("available memory unknown".into(), |a| {
            format!("{} available", bytes(a))
        })
    );
    say!(
        out,
        "  run time                    about {:.0} s on {threads} threads (at about {:.0} ns per particle-step per thread, from the measured runs)",
        Num(p.estimated_seconds(threads)),
        p.ns_per_step
    );
    if let Some(Err(e)) = available_memory_bytes().map(|a| p.fits(threads, a)) {
        say!(out, "  WARNING: `deposit run` would refuse it: {e}");
    }
    over_ranks(out, scene, &p);
}

/// The run's core-hours, and one repeat's wall time over MPI ranks by the
/// model of docs/SCALING.md: in the scene's domain layout while its units
/// over the drop give every rank work, else in the coarsest finer one that
/// does.
fn over_ranks(out: &mut String, scene: &ValidScene, p: &crate::run::preflight::Preflight) {
    use crate::run::cost_model::{
        ASSUMED_BANDWIDTH_BYTES_PER_S, ASSUMED_LATENCY_S, LayoutInputs, TickExchange, over_ranks,
    };
    say!(
        out,
        "  core-hours                  about {:.3e} for the run ({} repeat(s))",
        p.estimated_seconds(1) / 3600.0,
        p.repeats
    );
    let e = scene.effects;
    let moving = [e.diffusion, e.advection, e.capillary_attraction];
    let moving = moving.iter().filter(|&&m| m).count() as u32;
    let particles = scene.particles.total_count() as f64;
    let derived = scene.derived();
    let inputs = LayoutInputs::of(derived);
    let own = inputs.layout(derived.domains_per_side);
    say!(
        out,
        "  one repeat over MPI ranks   by docs/SCALING.md's model of this version (every rank receives every other rank's message; {} GB/s and {} us assumed); the scene's {:.0} domains, in {:.0} blocks along a Hilbert curve, share out to at most {:.0} ranks ({:.0} of the blocks over the drop):",
        ASSUMED_BANDWIDTH_BYTES_PER_S / 1e9,
        ASSUMED_LATENCY_S * 1e6,
        own.domains(),
        own.units(),
        own.units(),
        own.units_over_drop()
    );
    for ranks in [16, 64, 256, 1024] {
        let Some(layout) = inputs.for_ranks(own.per_side, f64::from(ranks)) else {
            say!(
                out,
                "                              {ranks:>4} ranks: more than any layout's blocks over the drop give work to (at most {:.0})",
                inputs.most_ranks(own.per_side)
            );
            continue;
        };
        let tick = TickExchange::of(particles, moving, e.capillary_attraction, &layout);
        let r = over_ranks(particles, p.ticks as f64, p.ns_per_step, &tick, ranks);
        let finer = match layout == own {
            true => String::new(),
            false => format!(
                " (numerics.domain_side_um: Some({:.2}): {:.0} domains)",
                (layout.side_um * 100.0).floor() / 100.0,
                layout.domains()
            ),
        };
        say!(
            out,
            "                              {ranks:>4} ranks: {:.3e} s ({:.3e} h), {:.0}% of it in the exchange, {} received per tick{finer}",
            r.wall_s(),
            r.wall_s() / 3600.0,
            100.0 * r.exchange_share(),
            crate::run::preflight::bytes(r.received_bytes_per_tick)
        );
    }
}

/// The model's inputs the lab conditions imply, each with its law.
fn lab_conditions(out: &mut String, loaded: &ValidScene) {
    say!(
        out,
        "the run's inputs, each with the law that gave it (MODEL.md \"The scene's lab forms\"):"
    );
    for line in lab_inputs::derived_lines(loaded, loaded.lab()) {
        say!(out, "  {line}");
    }
    say!(
        out,
        "from the lab conditions (materials; MODEL.md \"Lab conditions\"):"
    );
    for line in lab_inputs::lines(loaded) {
        say!(out, "  {line}");
    }
}

/// The numerical warnings and validity estimates.
fn assessment(out: &mut String, scene: &ValidScene) {
    let mut findings = regime::assess(scene);
    findings.extend(
        vertical::surface_step_warning(scene).map(|text| regime::Finding {
            warning: true,
            text,
        }),
    );
    say!(out, "numerics and the model's domain of validity:");
    for f in &findings {
        say!(
            out,
            "  {} {}",
            if f.warning { "WARNING:" } else { "-" },
            f.text
        );
    }
    let warnings = findings.iter().filter(|f| f.warning).count();
    say!(out, "{warnings} warning(s)");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_paper_scene_reports_its_schedule_and_derived_numbers() {
        let loaded = crate::scene::load_scene(Some(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/scenes/paper/adc-1s.ron"
        ))))
        .unwrap();
        let text = report(&loaded).unwrap();
        assert!(text.contains(
            "schedule, in order: sort_rows_by_domain -> update_fixing_radius -> apply_transitions -> diffuse -> advect -> attract_capillary"
        ));
        assert!(text.contains("R_f(0)                      55.8"), "{text}");
        assert!(text.contains("ticks                       10000 (dt = 0.0001 s)"));
        assert!(text.contains("0 warning(s)"), "{text}");
        // 10 repeats of 9000 particles over 10^4 ticks at 70 ns: 63 core-seconds.
        assert!(
            text.contains("core-hours                  about 1.750e-2 for the run (10 repeat(s))"),
            "{text}"
        );
        assert!(text.contains("1024 ranks: "), "{text}");
    }
}
