//! The output files of a run, written into its [`RunFolder`].

use std::fs;
use std::io::{BufWriter, Write};
use std::path::Path;

use anyhow::{Context, Result};

use crate::analysis::ensemble::{Ensemble, Stat};
use crate::analysis::repeat::{RepeatOutput, Snapshot};
use plotters::style::RGBColor;

use crate::io::plot::{self, Categories, PictureFiles, Structure};
use crate::io::provenance::{self, Provenance};
use crate::io::run_folder::{CHECKPOINT_DIR, RunFolder};
use crate::model::surface_speed::DropFlow;
use crate::scene::derived::drop_flow;
use crate::scene::{ValidScene, to_ron};

fn write_text(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<fs::File>) -> std::io::Result<()>,
) -> Result<()> {
    let file =
        fs::File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    let mut out = BufWriter::new(file);
    write(&mut out)
        .and_then(|_| out.flush())
        .with_context(|| format!("cannot write {}", path.display()))
}

fn sd_field(s: &Stat) -> String {
    s.sd.map(|v| v.to_string()).unwrap_or_default()
}

/// The discs' sizes and species, for the pictures: empty for one species.
struct DiscSizes {
    /// Each particle's radius, um, by id.
    radii: Vec<f64>,
    /// Each particle's species, by id.
    species: Vec<u8>,
    /// Each species' name, size and colour.
    legend: Vec<(String, RGBColor)>,
    /// The smallest radius, um (the pictures' scale unit).
    smallest_um: f64,
}

impl DiscSizes {
    /// The sizes of `repeat`'s particles.
    fn of(scene: &ValidScene, repeat: &RepeatOutput) -> Self {
        let kinds = scene.particles.kinds();
        Self {
            radii: repeat
                .final_species
                .iter()
                .map(|&s| kinds[s as usize].radius_um)
                .collect(),
            species: repeat.final_species.clone(),
            legend: kinds
                .iter()
                .enumerate()
                .map(|(s, k)| {
                    (
                        format!("{} ({} µm)", k.name, k.radius_um),
                        plot::palette::species(s),
                    )
                })
                .collect(),
            smallest_um: scene.particles.smallest_radius_um(),
        }
    }

    /// The species as the picture's categories (none for one species).
    fn categories(&self) -> Option<Categories<'_>> {
        (!self.species.is_empty()).then(|| Categories::named(&self.species, self.legend.clone()))
    }
}

/// The picture of a repeat's final deposit, coloured by state (by species,
/// each disc to its own size, with several).
fn final_picture<'a>(
    scene: &ValidScene,
    repeat: &'a RepeatOutput,
    sizes: &'a DiscSizes,
    title: String,
) -> Structure<'a> {
    Structure {
        positions: &repeat.final_positions,
        states: &repeat.final_states,
        contact_radius_um: scene.droplet.contact_radius_um,
        particle_radius_um: sizes.smallest_um,
        radii: &sizes.radii,
        title,
        pixels_per_contact_radius: 1200.0,
        categories: sizes.categories(),
        circles: pinned_line_circles(scene),
    }
}

/// The radii a stick-jump line was pinned at after its first (the first is
/// the drawn contact line), as circles: where each ring's line stood.
fn pinned_line_circles(scene: &ValidScene) -> Vec<(f64, plotters::style::RGBColor)> {
    let Some(law) = scene.derived().line.as_ref() else {
        return Vec::new();
    };
    let line_grey = crate::io::plot::palette::PINNED_LINE;
    law.pinned_radii_um()
        .into_iter()
        .skip(1)
        .map(|r| (r, line_grey))
        .collect()
}

/// The structure picture of one snapshot, coloured by state.
fn snapshot_picture<'a>(
    scene: &ValidScene,
    snap: &'a Snapshot,
    sizes: &'a DiscSizes,
    title: String,
    pixels_per_contact_radius: f64,
) -> Structure<'a> {
    Structure {
        positions: &snap.positions,
        states: &snap.states,
        contact_radius_um: scene.droplet.contact_radius_um,
        particle_radius_um: sizes.smallest_um,
        radii: &sizes.radii,
        title,
        pixels_per_contact_radius,
        categories: None,
        circles: Vec::new(),
    }
}

/// `summary.json`: the summary, then the program that wrote it (and the
/// program of each part of a resumed run).
#[derive(serde::Serialize)]
struct SummaryFile<'a> {
    #[serde(flatten)]
    summary: &'a crate::analysis::ensemble::Summary,
    program: &'a Provenance,
}

/// Writes every output of a finished run into `folder`; the program of
/// each process that worked on it is read from its checkpoint folder.
pub fn write_outputs(
    folder: &RunFolder,
    scene: &ValidScene,
    repeats: &[RepeatOutput],
    ensemble: &Ensemble,
) -> Result<()> {
    let program = Provenance::of_parts(provenance::parts_of(
        &folder.partial_dir().join(CHECKPOINT_DIR),
    ));
    write_scene(folder, scene, repeats, &program)?;
    write_profile_csv(folder, scene, ensemble)?;
    write_front_csv(folder, scene, ensemble)?;
    write_angular_front_csv(folder, &repeats[0])?;
    write_text(&folder.file("summary.json"), |out| {
        let file = SummaryFile {
            summary: &ensemble.summary,
            program: &program,
        };
        serde_json::to_writer_pretty(&mut *out, &file).map_err(std::io::Error::other)?;
        writeln!(out)
    })?;
    if scene.outputs.final_positions {
        for r in repeats {
            write_particles_csv(folder, scene, r)?;
        }
    }
    write_morphology_csv(folder, repeats)?;
    let profile = order_profile_stats(repeats);
    write_order_profile_csv(folder, &profile)?;
    if scene.outputs.picture {
        write_pictures(folder, scene, repeats, ensemble)?;
        write_morphology_pictures(folder, scene, &repeats[0], &profile)?;
        provenance::stamp_pictures_in(folder.partial_dir())?;
    }
    write_animation(folder, scene, &repeats[0])
}

/// `morphology.csv`: per repeat, how many components of each class and size.
fn write_morphology_csv(folder: &RunFolder, repeats: &[RepeatOutput]) -> Result<()> {
    write_text(&folder.file("morphology.csv"), |out| {
        writeln!(out, "repeat,class,size,count")?;
        for r in repeats {
            for (class, size, count) in &r.morphology.histogram {
                writeln!(out, "{},{},{size},{count}", r.repeat, class.name())?;
            }
        }
        Ok(())
    })
}

/// Per annulus from the outer edge: `|psi6|` and area fraction over repeats.
type OrderProfileStats = Vec<OrderProfileRow>;

/// `|psi6|` (absent where no particle has a neighbour) and area fraction.
type OrderProfileRow = (Option<Stat>, Stat);

fn order_profile_stats(repeats: &[RepeatOutput]) -> OrderProfileStats {
    let annuli = repeats
        .iter()
        .map(|r| r.order_profile.len())
        .max()
        .unwrap_or(0);
    (0..annuli)
        .map(|k| {
            let row = |r: &RepeatOutput| r.order_profile.get(k).copied();
            let order = Stat::of(repeats.iter().map(|r| row(r).and_then(|o| o.hexatic_order)));
            let fraction = Stat::all(
                repeats
                    .iter()
                    .map(|r| row(r).map_or(0.0, |o| o.area_fraction)),
            );
            (order, fraction)
        })
        .collect()
}

/// `order_profile.csv`: annulus `k` spans `k` to `k + 1` diameters in from
/// the deposit's outer edge.
fn write_order_profile_csv(folder: &RunFolder, profile: &OrderProfileStats) -> Result<()> {
    write_text(&folder.file("order_profile.csv"), |out| {
        writeln!(
            out,
            "annulus,from_edge_dp,hexatic_order_mean,hexatic_order_sd,area_fraction_mean,area_fraction_sd"
        )?;
        for (k, (order, fraction)) in profile.iter().enumerate() {
            let (mean, sd) = match order {
                Some(o) => (o.mean.to_string(), sd_field(o)),
                None => (String::new(), String::new()),
            };
            writeln!(
                out,
                "{k},{},{mean},{sd},{},{}",
                k as f64 + 0.5,
                fraction.mean,
                sd_field(fraction)
            )?;
        }
        Ok(())
    })
}

/// `morphology.png` (repeat 0 by component class), `order_map.png`
/// (repeat 0 by `|psi6|`) and `order_profile.png` (over repeats).
fn write_morphology_pictures(
    folder: &RunFolder,
    scene: &ValidScene,
    first: &RepeatOutput,
    profile: &OrderProfileStats,
) -> Result<()> {
    use crate::io::plot::deposit::{DepositPicture, write_morphology_png, write_order_map_png};
    let files = |name: &str| PictureFiles::new(folder.file(name), scene.outputs.vector);
    let sizes = DiscSizes::of(scene, first);
    let radii = match sizes.radii.is_empty() {
        true => vec![scene.particles.radius_um(); first.final_positions.len()],
        false => sizes.radii.clone(),
    };
    let m = &first.morphology;
    let picture = |title: String| DepositPicture {
        positions: &first.final_positions,
        radii: &radii,
        states: &first.final_states,
        contact_radius_um: scene.droplet.contact_radius_um,
        title,
    };
    let title = format!(
        "{}: components of the final deposit, repeat 0 ({} snakes, mean cluster {})",
        scene.name,
        m.snake_lengths.len(),
        m.mean_cluster_size()
            .map_or("-".into(), |v| format!("{v:.1}"))
    );
    write_morphology_png(files("morphology.png"), &picture(title), m)?;
    let title = format!("{}: |psi6| of each disc, repeat 0", scene.name);
    write_order_map_png(files("order_map.png"), &picture(title), &first.final_order)?;
    write_order_profile(folder, scene, profile)
}

/// `order_profile.png`: the repeats' mean `|psi6|` and area fraction of each
/// annulus from the outer edge, with their spreads.
fn write_order_profile(
    folder: &RunFolder,
    scene: &ValidScene,
    profile: &OrderProfileStats,
) -> Result<()> {
    use crate::io::plot::deposit::{MeanAndSpread, OrderProfilePoint, write_order_profile_png};
    let rows: Vec<_> = profile
        .iter()
        .enumerate()
        .map(|(k, (order, fraction))| OrderProfilePoint {
            distance_dp: k as f64 + 0.5,
            hexatic_order: order.as_ref().map(MeanAndSpread::of),
            area_fraction: MeanAndSpread::of(fraction),
        })
        .collect();
    write_order_profile_png(
        PictureFiles::new(folder.file("order_profile.png"), scene.outputs.vector),
        &format!(
            "{}: order and packing from the deposit's outer edge, {}",
            scene.name,
            crate::io::report::plural(profile.first().map_or(0, |(_, f)| f.n), "repeat")
        ),
        &rows,
    )
}

/// `scene.ron`: the scene as run, with the program that finished it and the
/// repeat seeds (a resumed run's parts are in `summary.json`, so that its
/// scene.ron is byte for byte an uninterrupted run's).
fn write_scene(
    folder: &RunFolder,
    scene: &ValidScene,
    repeats: &[RepeatOutput],
    program: &Provenance,
) -> Result<()> {
    write_text(&folder.file("scene.ron"), |out| {
        writeln!(
            out,
            "// The scene exactly as run by {}.",
            program.program.describe()
        )?;
        writeln!(out, "// Seeds of the repeats (derived from `seed`):")?;
        for r in repeats {
            writeln!(out, "//   repeat {}: {}", r.repeat, r.seed)?;
        }
        write!(out, "{}", to_ron(scene))?;
        writeln!(out)
    })
}

/// `profile.csv`: the density profile at every requested time, over
/// repeats. With several species it has a `species` column: `all` for the
/// profiles of every particle at the profile times, then each species' final
/// profile (normalised by its own count) at time fraction 1.
fn write_profile_csv(folder: &RunFolder, scene: &ValidScene, ensemble: &Ensemble) -> Result<()> {
    let bins = scene.outputs.profile_bins as usize;
    let t_max = scene.droplet.drying_time_s;
    let several = !ensemble.species_profiles.is_empty();
    let row = |out: &mut BufWriter<fs::File>, fraction: f64, species: &str, b: usize, s: &Stat| {
        let species = if several {
            format!("{species},")
        } else {
            String::new()
        };
        writeln!(
            out,
            "{fraction},{},{species}{b},{},{},{},{}",
            fraction * t_max,
            b as f64 / bins as f64,
            (b + 1) as f64 / bins as f64,
            s.mean,
            sd_field(s)
        )
    };
    write_text(&folder.file("profile.csv"), |out| {
        let species_column = if several { "species," } else { "" };
        writeln!(
            out,
            "time_fraction,time_s,{species_column}bin,rt_low,rt_high,density_mean,density_sd"
        )?;
        for (fraction, profile) in scene.outputs.profile_times.iter().zip(&ensemble.profiles) {
            for (b, s) in profile.iter().enumerate() {
                row(out, *fraction, "all", b, s)?;
            }
        }
        let kinds = scene.particles.kinds();
        for (kind, profile) in kinds.iter().zip(&ensemble.species_profiles) {
            for (b, s) in profile.iter().enumerate() {
                row(out, 1.0, &kind.name, b, s)?;
            }
        }
        Ok(())
    })
}

/// `front.csv`: `R_f(t)`, the measured ring front and Deegan's prediction.
fn write_front_csv(folder: &RunFolder, scene: &ValidScene, ensemble: &Ensemble) -> Result<()> {
    // With a moving line, its R(t) and theta(t) at each sample too.
    let line = scene.derived().line.as_ref();
    write_text(&folder.file("front.csv"), |out| {
        write!(
            out,
            "time_s,time_fraction,fixing_radius_um,inner_front_mean_um,inner_front_sd_um,deegan_inner_front_um,front_width_mean_um,front_width_sd_um"
        )?;
        match line {
            Some(_) => writeln!(out, ",contact_radius_um,contact_angle_deg")?,
            None => writeln!(out)?,
        }
        for row in &ensemble.front {
            write!(
                out,
                "{},{},{},{},{},{},{},{}",
                row.time_s,
                row.time_s / scene.droplet.drying_time_s,
                row.fixing_radius_um,
                row.inner_front_um.mean,
                sd_field(&row.inner_front_um),
                row.deegan_inner_front_um
                    .map(|v| v.to_string())
                    .unwrap_or_default(),
                row.front_width_um.mean,
                sd_field(&row.front_width_um)
            )?;
            match &line {
                Some(law) => {
                    let now = law.at(row.time_s);
                    writeln!(out, ",{},{}", now.radius_um, now.angle_rad.to_degrees())?
                }
                None => writeln!(out)?,
            }
        }
        Ok(())
    })
}

/// `front_angular.csv`: repeat 0's front along the contact line, `r_in(phi)`
/// per sector at every front sample.
fn write_angular_front_csv(folder: &RunFolder, first: &RepeatOutput) -> Result<()> {
    write_text(&folder.file("front_angular.csv"), |out| {
        writeln!(out, "time_s,sector,phi_rad,inner_front_um")?;
        for (sample, sectors) in first.front.iter().zip(&first.angular_front) {
            let m = sectors.len() as f64;
            for (k, r) in sectors.iter().enumerate() {
                let phi = std::f64::consts::TAU * (k as f64 + 0.5) / m;
                writeln!(out, "{},{k},{phi},{r}", sample.time_s)?;
            }
        }
        Ok(())
    })
}

/// `particles-<k>.csv`: the final position, state and radius of every
/// particle, and its species' name when there are several.
fn write_particles_csv(folder: &RunFolder, scene: &ValidScene, r: &RepeatOutput) -> Result<()> {
    let kinds = scene.particles.kinds();
    let several = !r.final_species.is_empty();
    write_text(
        &folder.file(&format!("particles-{}.csv", r.repeat)),
        |out| {
            let species_column = if several { ",species" } else { "" };
            let vertical = !r.final_heights.is_empty();
            let height_column = if vertical { ",z_um" } else { "" };
            let carried = vertical && scene.derived().vertical.is_some_and(|v| v.surface_capture);
            let carried_column = if carried { ",surface_captured" } else { "" };
            writeln!(
                out,
                "x_um,y_um,state,radius_um,psi6{species_column}{height_column}{carried_column}"
            )?;
            for (k, (p, s)) in r.final_positions.iter().zip(&r.final_states).enumerate() {
                let kind = &kinds[r.final_species.get(k).map_or(0, |&s| s as usize)];
                let psi = r.final_order[k].map(|v| v.to_string()).unwrap_or_default();
                write!(out, "{},{},{},{},{psi}", p.x, p.y, s.name(), kind.radius_um)?;
                if several {
                    write!(out, ",{}", kind.name)?;
                }
                if vertical {
                    write!(out, ",{}", r.final_heights[k])?;
                }
                if carried {
                    write!(out, ",{}", u8::from(r.final_surface_carried[k]))?;
                }
                writeln!(out)?;
            }
            Ok(())
        },
    )
}

/// `final.png`, `final.svg`, `profile.png`, `evolution.png` and `front.png`
/// (each with its `.svg` with `outputs.vector`).
fn write_pictures(
    folder: &RunFolder,
    scene: &ValidScene,
    repeats: &[RepeatOutput],
    ensemble: &Ensemble,
) -> Result<()> {
    let first = &repeats[0];
    let title = format!(
        "{}: final deposit, repeat 0 (seed {})",
        scene.name, first.seed
    );
    let sizes = DiscSizes::of(scene, first);
    let structure = final_picture(scene, first, &sizes, title);
    // final.svg whatever outputs.vector says, as before it existed (a
    // density map, millions of discs, has none).
    structure.write(PictureFiles::new(folder.file("final.png"), true))?;
    write_species_profile_png(folder, scene, ensemble)?;
    let files = |name: &str| PictureFiles::new(folder.file(name), scene.outputs.vector);
    if !scene.outputs.profile_times.is_empty() {
        plot::write_profile_png(
            files("profile.png"),
            &format!(
                "{}: radial density, mean +- sd of {} repeats",
                scene.name,
                repeats.len()
            ),
            &scene
                .outputs
                .profile_times
                .iter()
                .zip(&ensemble.profiles)
                .map(|(f, p)| (format!("t = {f} t_max"), p.clone()))
                .collect::<Vec<_>>(),
        )?;
        let panels: Vec<Structure> = first
            .snapshots
            .iter()
            .map(|snap| {
                let title = format!("t = {} t_max", snap.time_fraction);
                snapshot_picture(scene, snap, &sizes, title, 400.0)
            })
            .collect();
        Structure::write_panels_png(&panels, files("evolution.png"))?;
        write_side_picture(folder, scene, first)?;
    }
    write_front_picture(folder, scene, repeats.len(), ensemble)
}

/// Most panels of `side.png`.
const MAX_SIDE_PANELS: usize = 4;

/// `side.png` (and `side.svg` with `outputs.vector`) of a vertical scene:
/// repeat 0 in the r-z plane at up to [`MAX_SIDE_PANELS`] of its profile
/// times before the drop has dried, evenly chosen.
fn write_side_picture(folder: &RunFolder, scene: &ValidScene, first: &RepeatOutput) -> Result<()> {
    let wet: Vec<&Snapshot> = first
        .snapshots
        .iter()
        .filter(|s| !s.heights.is_empty() && s.time_fraction < 1.0)
        .collect();
    let Some(flows) = drop_flow(scene) else {
        return Ok(());
    };
    if wet.is_empty() {
        return Ok(());
    }
    let picked: Vec<&Snapshot> = match wet.len() <= MAX_SIDE_PANELS {
        true => wet,
        false => (0..MAX_SIDE_PANELS)
            .map(|k| wet[k * (wet.len() - 1) / (MAX_SIDE_PANELS - 1)])
            .collect(),
    };
    let view = side_view(
        scene,
        &flows,
        &picked,
        "repeat 0 at its profile times",
        false,
    );
    view.write(PictureFiles::new(
        folder.file("side.png"),
        scene.outputs.vector,
    ))
}

/// The side view of `snapshots` (a panel each) of a vertical scene whose
/// resolved flow is `flows`, on one scale for all (`one_scale`) or each on
/// its own.
fn side_view<'a>(
    scene: &ValidScene,
    flows: &DropFlow,
    snapshots: &[&'a Snapshot],
    what: &str,
    one_scale: bool,
) -> plot::SideView<'a> {
    let t_max = scene.droplet.drying_time_s;
    let ma = scene.vertical.map_or(0.0, |v| v.marangoni_number);
    let panels = snapshots
        .iter()
        .map(|snap| {
            let time_s = snap.time_fraction * t_max;
            let (flow, fixing_radius_um) = flows.at(time_s);
            let caption = match &flow {
                Some(f) => format!(
                    "t = {:.2} t_max: film h(0) = {:.2} µm, streamlines of that instant",
                    snap.time_fraction,
                    f.film.height_at_squared(0.0)
                ),
                None => format!("t = {:.2} t_max: dried", snap.time_fraction),
            };
            let columns = (&snap.positions[..], &snap.states[..], &snap.heights[..]);
            plot::SidePanel::new(caption, columns, flow.as_ref(), fixing_radius_um)
        })
        .collect();
    plot::SideView {
        title: format!(
            "{}: side view (r-z), {what}; Ma = {ma}, every particle at (sqrt(x² + y²), z)",
            scene.name
        ),
        contact_radius_um: scene.droplet.contact_radius_um,
        particle_radius_um: scene.particles.smallest_radius_um(),
        panels,
        one_scale,
    }
}

/// `front.png`: `R_f(t)`, the ring front and Deegan's, and a moving line's `R(t)`.
fn write_front_picture(
    folder: &RunFolder,
    scene: &ValidScene,
    repeats: usize,
    ensemble: &Ensemble,
) -> Result<()> {
    // A moving line's R(t) at each front sample (t / t_max, um).
    let contact_line: Vec<(f64, f64)> =
        scene.derived().line.as_ref().map_or_else(Vec::new, |law| {
            let t_max = scene.droplet.drying_time_s;
            ensemble
                .front
                .iter()
                .map(|f| (f.time_s / t_max, law.at(f.time_s).radius_um))
                .collect()
        });
    plot::write_front_png(
        PictureFiles::new(folder.file("front.png"), scene.outputs.vector),
        &format!(
            "{}: fixing radius and ring front, {} repeats",
            scene.name, repeats
        ),
        scene.droplet.drying_time_s,
        &ensemble.front,
        ensemble
            .summary
            .observables
            .get("critical_time_fraction")
            .map(|s| s.mean),
        &contact_line,
    )
}

/// `species_profile.png`: each species' final density profile (normalised
/// by its own count), mean +- sd over repeats; only with several species.
fn write_species_profile_png(
    folder: &RunFolder,
    scene: &ValidScene,
    ensemble: &Ensemble,
) -> Result<()> {
    if ensemble.species_profiles.is_empty() {
        return Ok(());
    }
    let bins = scene.outputs.profile_bins as f64;
    let series: Vec<_> = scene
        .particles
        .kinds()
        .iter()
        .zip(&ensemble.species_profiles)
        .map(|(kind, profile)| {
            let points = profile
                .iter()
                .enumerate()
                .map(|(b, s)| ((b as f64 + 0.5) / bins, s.mean, s.sd_or_zero()))
                .collect();
            plot::SweepLine {
                name: format!("{} ({} µm)", kind.name, kind.radius_um),
                points,
            }
        })
        .collect();
    plot::write_sweep_png(
        PictureFiles::new(folder.file("species_profile.png"), scene.outputs.vector),
        &format!(
            "{}: final density of each species (per its own count), {} repeats",
            scene.name, ensemble.summary.repeats
        ),
        &plot::SweepAxes {
            x_label: "r / R".into(),
            y_label: "density (N_p / R², each species' own N_p)".into(),
            log_x: false,
            log_y: false,
        },
        &series,
    )
}

/// `animation.gif` of repeat 0, when the scene asked for frames.
fn write_animation(folder: &RunFolder, scene: &ValidScene, first: &RepeatOutput) -> Result<()> {
    if first.animation.is_empty() {
        return Ok(());
    }
    let sizes = DiscSizes::of(scene, first);
    let frames: Vec<Structure> = first
        .animation
        .iter()
        .map(|snap| {
            let title = format!("{}: t = {:.2} t_max", scene.name, snap.time_fraction);
            snapshot_picture(scene, snap, &sizes, title, 300.0)
        })
        .collect();
    Structure::write_gif(&frames, &folder.file("animation.gif"), 120)?;
    if let Some(flows) = drop_flow(scene) {
        let snapshots: Vec<&Snapshot> = first.animation.iter().collect();
        let view = side_view(scene, &flows, &snapshots, "repeat 0 over the run", true);
        view.write_gif(&folder.file("side.gif"), 120)?;
    }
    Ok(())
}
