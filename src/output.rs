//! The run folder: every output written under a temporary name beside the
//! target, then renamed into place, so that a failed or interrupted run leaves
//! no half-written folder; an existing non-empty folder is replaced only when
//! asked (`--force`).

use std::fs;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::ensemble::{Ensemble, Stat};
use crate::plot::{self, Structure};
use crate::run::{RepeatOutput, Snapshot};
use crate::scene::{Scene, to_ron};

/// A run folder being written.
#[derive(Debug)]
pub struct RunFolder {
    target: PathBuf,
    partial: PathBuf,
    replace: bool,
}

fn is_nonempty_dir(path: &Path) -> bool {
    fs::read_dir(path)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false)
}

/// `runs/<name>`, or the first of `runs/<name>-2`, `-3`, ... that does not
/// exist yet, so that a run without `--out` never touches an earlier one.
pub fn default_out_dir(name: &str) -> PathBuf {
    let base = Path::new("runs").join(name);
    if !base.exists() {
        return base;
    }
    (2..)
        .map(|k| Path::new("runs").join(format!("{name}-{k}")))
        .find(|p| !p.exists())
        .expect("some suffix is free")
}

impl RunFolder {
    /// Checks that `target` may be written (refusing a non-empty folder unless
    /// `force`) and creates the temporary folder beside it.
    pub fn create(target: &Path, force: bool) -> Result<Self> {
        if target.exists() && !target.is_dir() {
            bail!(
                "output path {} exists and is not a folder; choose another --out",
                target.display()
            );
        }
        let replace = is_nonempty_dir(target);
        if replace && !force {
            bail!(
                "output folder {} already holds files; pass --force to replace it, or choose another --out",
                target.display()
            );
        }
        let parent = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        fs::create_dir_all(parent)
            .with_context(|| format!("cannot create {}", parent.display()))?;
        let name = target
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| "run".into());
        let partial = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if partial.exists() {
            fs::remove_dir_all(&partial)?;
        }
        fs::create_dir(&partial).with_context(|| format!("cannot create {}", partial.display()))?;
        Ok(Self {
            target: target.to_path_buf(),
            partial,
            replace,
        })
    }

    /// Path of a file inside the (temporary) folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.partial.join(name)
    }

    /// Moves the finished folder into place.
    pub fn commit(self) -> Result<PathBuf> {
        if self.target.exists() {
            if self.replace || !is_nonempty_dir(&self.target) {
                fs::remove_dir_all(&self.target)
                    .with_context(|| format!("cannot replace {}", self.target.display()))?;
            } else {
                bail!(
                    "output folder {} appeared while the run was going on",
                    self.target.display()
                );
            }
        }
        fs::rename(&self.partial, &self.target)
            .with_context(|| format!("cannot move the outputs to {}", self.target.display()))?;
        Ok(self.target.clone())
    }

    /// Removes the temporary folder (after a failure).
    pub fn abandon(self) {
        let _ = fs::remove_dir_all(&self.partial);
    }
}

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

/// The structure picture of one snapshot.
fn snapshot_picture<'a>(
    scene: &Scene,
    snap: &'a Snapshot,
    title: String,
    pixels_per_contact_radius: f64,
) -> Structure<'a> {
    Structure {
        positions: &snap.positions,
        states: &snap.states,
        contact_radius_um: scene.droplet.contact_radius_um,
        particle_radius_um: scene.particles.radius_um,
        title,
        pixels_per_contact_radius,
    }
}

/// Writes every output of a finished run into `folder`.
pub fn write_outputs(
    folder: &RunFolder,
    scene: &Scene,
    repeats: &[RepeatOutput],
    ensemble: &Ensemble,
) -> Result<()> {
    write_text(&folder.file("scene.ron"), |out| {
        writeln!(
            out,
            "// The scene exactly as run by deposit {}.",
            env!("CARGO_PKG_VERSION")
        )?;
        writeln!(out, "// Seeds of the repeats (derived from `seed`):")?;
        for r in repeats {
            writeln!(out, "//   repeat {}: {}", r.repeat, r.seed)?;
        }
        write!(out, "{}", to_ron(scene))?;
        writeln!(out)
    })?;
    let bins = scene.outputs.profile_bins as usize;
    write_text(&folder.file("profile.csv"), |out| {
        writeln!(
            out,
            "time_fraction,time_s,bin,rt_low,rt_high,density_mean,density_sd"
        )?;
        for (fraction, profile) in scene.outputs.profile_times.iter().zip(&ensemble.profiles) {
            for (b, s) in profile.iter().enumerate() {
                writeln!(
                    out,
                    "{fraction},{},{b},{},{},{},{}",
                    fraction * scene.droplet.drying_time_s,
                    b as f64 / bins as f64,
                    (b + 1) as f64 / bins as f64,
                    s.mean,
                    sd_field(s)
                )?;
            }
        }
        Ok(())
    })?;
    write_text(&folder.file("front.csv"), |out| {
        writeln!(
            out,
            "time_s,time_fraction,fixing_radius_um,inner_front_mean_um,inner_front_sd_um,deegan_inner_front_um"
        )?;
        for row in &ensemble.front {
            writeln!(
                out,
                "{},{},{},{},{},{}",
                row.time_s,
                row.time_s / scene.droplet.drying_time_s,
                row.fixing_radius_um,
                row.inner_front_um.mean,
                sd_field(&row.inner_front_um),
                row.deegan_inner_front_um
                    .map(|v| v.to_string())
                    .unwrap_or_default()
            )?;
        }
        Ok(())
    })?;
    write_text(&folder.file("summary.json"), |out| {
        serde_json::to_writer_pretty(&mut *out, &ensemble.summary)
            .map_err(std::io::Error::other)?;
        writeln!(out)
    })?;
    if scene.outputs.final_positions {
        for r in repeats {
            write_text(
                &folder.file(&format!("particles-{}.csv", r.repeat)),
                |out| {
                    writeln!(out, "x_um,y_um,state")?;
                    for (p, s) in r.final_positions.iter().zip(&r.final_states) {
                        writeln!(out, "{},{},{}", p.x, p.y, s.name())?;
                    }
                    Ok(())
                },
            )?;
        }
    }
    if scene.outputs.picture {
        let first = &repeats[0];
        let structure = Structure {
            positions: &first.final_positions,
            states: &first.final_states,
            contact_radius_um: scene.droplet.contact_radius_um,
            particle_radius_um: scene.particles.radius_um,
            title: format!(
                "{}: final deposit, repeat 0 (seed {})",
                scene.name, first.seed
            ),
            pixels_per_contact_radius: 1200.0,
        };
        structure.write_png(&folder.file("final.png"))?;
        structure.write_svg(&folder.file("final.svg"))?;
        if !scene.outputs.profile_times.is_empty() {
            plot::write_profile_png(
                &folder.file("profile.png"),
                &format!(
                    "{}: radial density, mean +- sd of {} repeats",
                    scene.name,
                    repeats.len()
                ),
                &scene.outputs.profile_times,
                &ensemble.profiles,
            )?;
            let panels: Vec<Structure> = first
                .snapshots
                .iter()
                .map(|snap| {
                    snapshot_picture(
                        scene,
                        snap,
                        format!("t = {} t_max", snap.time_fraction),
                        400.0,
                    )
                })
                .collect();
            Structure::write_panels_png(&panels, &folder.file("evolution.png"))?;
        }
        plot::write_front_png(
            &folder.file("front.png"),
            &format!(
                "{}: fixing radius and ring front, {} repeats",
                scene.name,
                repeats.len()
            ),
            scene.droplet.drying_time_s,
            &ensemble.front,
            ensemble
                .summary
                .observables
                .critical_time_fraction
                .map(|s| s.mean),
        )?;
    }
    let first = &repeats[0];
    if !first.animation.is_empty() {
        let frames: Vec<Structure> = first
            .animation
            .iter()
            .map(|snap| {
                let title = format!("{}: t = {:.2} t_max", scene.name, snap.time_fraction);
                snapshot_picture(scene, snap, title, 300.0)
            })
            .collect();
        Structure::write_gif(&frames, &folder.file("animation.gif"), 120)?;
    }
    Ok(())
}

/// Runs every repeat of `scene` and writes the outputs to `target` atomically.
/// Refuses an occupied `target` (unless `force`) before running anything.
pub fn run_to_folder(
    scene: &Scene,
    threads: usize,
    target: &Path,
    force: bool,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(PathBuf, Ensemble)> {
    // The folder is created first so that trajectories can stream into it; it
    // only gets its final name once everything is written.
    let folder = RunFolder::create(target, force)?;
    let result = crate::run::run_scene(scene, threads, Some(&folder.partial), progress).and_then(
        |(repeats, performance)| {
            let ensemble = crate::ensemble::aggregate(scene, &repeats, performance);
            write_outputs(&folder, scene, &repeats, &ensemble).map(|_| ensemble)
        },
    );
    match result {
        Ok(ensemble) => Ok((folder.commit()?, ensemble)),
        Err(e) => {
            folder.abandon();
            Err(e)
        }
    }
}
