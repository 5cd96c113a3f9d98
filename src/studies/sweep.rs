//! Parameter sweeps: a base scene plus lists of values for named fields. Run
//! locally (`deposit sweep`), every point into its own folder, or written as a
//! project for the HPC workflow tool row (`deposit sweep --workspace`), whose
//! finished points `deposit collect` merges. Either way the result is
//! `sweep.csv` (every point's summary numbers) and `sweep.png`.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde::{Deserialize, Serialize};

use crate::scene::{LoadedScene, apply_overrides, load_scene, to_ron};

/// A sweep file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Sweep {
    /// Name of the sweep (default output folder `runs/<name>`).
    pub name: String,
    /// Base scene: a path relative to the sweep file, or `"default"` for the built-in scene.
    pub base: String,
    /// Fields to sweep (dotted paths as in `--set`) and their values (RON);
    /// every combination is a point.
    pub fields: Vec<SweptField>,
    /// Repeats per point (default: the base scene's).
    #[serde(default)]
    pub repeats: Option<u32>,
    /// Summary numbers to plot against the first field (names of
    /// `summary.json`'s `observables`; default plateau packing fraction and ring `|psi6|`).
    #[serde(default = "default_plot")]
    pub plot: Vec<String>,
}

/// One swept field.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SweptField {
    /// Dotted path, e.g. `droplet.drying_time_s`.
    pub field: String,
    /// Values, in RON (numbers, booleans, names, or whole sections such as
    /// a species list).
    pub values: Vec<ron::Value>,
    /// Short names of the values, one each, for the point folders and
    /// `sweep.csv` (default: the values themselves; give them for values
    /// that are lists or sections).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<Vec<String>>,
}

fn default_plot() -> Vec<String> {
    vec![
        "plateau_packing_fraction".into(),
        "ring_hexatic_order".into(),
    ]
}

/// One point of a sweep.
#[derive(Debug, Clone)]
pub struct Point {
    /// Folder name, e.g. `p01-drying_time_s=2.5`.
    pub name: String,
    /// `(field, value as RON text)` of this point.
    pub values: Vec<(String, String)>,
    /// The scene of this point.
    pub scene: LoadedScene,
}

/// The sweep's base scene (`base` is relative to the sweep file).
fn base_scene(path: &Path, sweep: &Sweep) -> Result<LoadedScene> {
    if sweep.base == "default" {
        return Ok(load_scene(None)?);
    }
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&sweep.base);
    load_scene(Some(&base_path)).with_context(|| format!("{}: field `base`", path.display()))
}

/// Most points a sweep may have: every point is a validated scene in memory
/// and a folder on disk.
pub const MAX_POINTS: usize = 100_000;

/// A value as `--set` text: a name (an enum variant such as `Planar`, read
/// from the file as a string) bare, anything else as RON.
fn ron_text(value: &ron::Value) -> String {
    match value {
        ron::Value::String(s) if is_identifier(s) => s.clone(),
        _ => ron::to_string(value).unwrap_or_else(|_| format!("{value:?}")),
    }
}

fn is_identifier(text: &str) -> bool {
    text.chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && text.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
}

/// Refuses plot names that are no observable, and more than [`MAX_POINTS`]
/// combinations.
fn check_plot_and_size(path: &Path, sweep: &Sweep) -> Result<()> {
    if let Some(bad) = sweep
        .plot
        .iter()
        .find(|name| crate::analysis::observables::index_of(name).is_none())
    {
        let valid: Vec<&str> = crate::analysis::observables::OBSERVABLES
            .iter()
            .map(|o| o.name)
            .collect();
        bail!(
            "{}: field `plot`: no observable `{bad}`; valid: {}",
            path.display(),
            valid.join(", ")
        );
    }
    let count = sweep
        .fields
        .iter()
        .try_fold(1usize, |n, f| n.checked_mul(f.values.len()))
        .filter(|&n| n <= MAX_POINTS);
    if count.is_none() {
        bail!(
            "{}: field `fields`: the combinations of the values make more than {MAX_POINTS} points; split the sweep into several files",
            path.display()
        );
    }
    Ok(())
}

/// A field's `labels`, when given, name each value once, in a few safe
/// characters (they become folder names and CSV cells).
fn check_labels(path: &Path, sweep: &Sweep) -> Result<()> {
    for field in &sweep.fields {
        let Some(labels) = &field.labels else {
            continue;
        };
        if labels.len() != field.values.len() {
            bail!(
                "{}: field `{}`: {} labels for {} values; give one label per value",
                path.display(),
                field.field,
                labels.len(),
                field.values.len()
            );
        }
        let safe = |l: &String| {
            !l.is_empty()
                && l.len() <= 40
                && l.chars()
                    .all(|c| c.is_ascii_alphanumeric() || "-_.+".contains(c))
        };
        if let Some(bad) = labels.iter().find(|l| !safe(l)) {
            bail!(
                "{}: field `{}`: label {bad:?} must be 1 to 40 letters, digits, - _ . or +",
                path.display(),
                field.field
            );
        }
    }
    Ok(())
}

/// Loads a sweep file and expands it into its points (validated scenes).
pub fn load(path: &Path) -> Result<(Sweep, Vec<Point>)> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read the sweep file {}", path.display()))?;
    // Enum variants among the values (`[Planar, Paper]`) are read as names:
    // a generic RON value would keep only `()` of them.
    let text = crate::scene::overrides::quote_variants(&text);
    let sweep: Sweep = crate::scene::ron_options().from_str(&text).map_err(|e| {
        anyhow::anyhow!(
            "{}:{}:{}: {}",
            path.display(),
            e.span.start.line,
            e.span.start.col,
            e.code
        )
    })?;
    if sweep.fields.is_empty() || sweep.fields.iter().any(|f| f.values.is_empty()) {
        bail!(
            "{}: field `fields`: list at least one field with at least one value",
            path.display()
        );
    }
    check_labels(path, &sweep)?;
    check_plot_and_size(path, &sweep)?;
    let base = base_scene(path, &sweep)?;
    // Per point: (field, value as `--set` text, value as shown).
    let mut combos: Vec<Vec<(String, String, String)>> = vec![Vec::new()];
    for field in &sweep.fields {
        combos = combos
            .into_iter()
            .flat_map(|prefix| {
                field.values.iter().enumerate().map(move |(k, v)| {
                    let mut c = prefix.clone();
                    let text = ron_text(v);
                    let shown = field.labels.as_ref().map_or(text.clone(), |l| l[k].clone());
                    c.push((field.field.clone(), text, shown));
                    c
                })
            })
            .collect();
    }
    let width = combos.len().to_string().len();
    let mut points = Vec::new();
    for (k, combo) in combos.into_iter().enumerate() {
        let label: Vec<String> = combo
            .iter()
            .map(|(f, _, shown)| format!("{}={shown}", f.rsplit('.').next().unwrap_or(f)))
            .collect();
        let name = format!("p{k:0width$}-{}", label.join(",")).replace(['/', ' ', '"'], "_");
        let mut scene = base.clone();
        let sets: Vec<String> = combo.iter().map(|(f, v, _)| format!("{f}={v}")).collect();
        let values = combo.into_iter().map(|(f, _, shown)| (f, shown)).collect();
        apply_overrides(&mut scene, &sets)
            .with_context(|| format!("{}: point {name}", path.display()))?;
        scene.scene.name = format!("{}-{name}", sweep.name);
        if let Some(r) = sweep.repeats {
            scene.scene.repeats = r;
        }
        scene.revalidate()?;
        points.push(Point {
            name,
            values,
            scene,
        });
    }
    Ok((sweep, points))
}

/// The sweep as RON text.
fn sweep_text(sweep: &Sweep) -> Result<String> {
    let pretty = ron::ser::PrettyConfig::new()
        .struct_names(true)
        .extensions(ron::extensions::Extensions::IMPLICIT_SOME);
    Ok(crate::scene::ron_options().to_string_pretty(sweep, pretty)? + "\n")
}

/// Runs every point locally into `out/<point>/` (repeats in parallel), then
/// collects them.
pub fn run_local(
    sweep: &Sweep,
    points: &[Point],
    out: &Path,
    threads: usize,
    force: bool,
) -> Result<PathBuf> {
    let out = &crate::io::run_folder::prepare_in_place(
        out,
        force,
        crate::io::run_folder::FolderKind::Sweep,
    )?;
    std::fs::write(out.join("sweep.ron"), sweep_text(sweep)?)
        .with_context(|| format!("cannot write {}", out.join("sweep.ron").display()))?;
    preflight_points(sweep, points, threads)?;
    let mut finished = Vec::new();
    for point in points {
        eprintln!(
            "sweep {}: point {} of {}: {}",
            sweep.name,
            points
                .iter()
                .position(|p| p.name == point.name)
                .unwrap_or(0)
                + 1,
            points.len(),
            point.name
        );
        let ran = crate::sim::repeats::run_to_folder(
            &point.scene.scene,
            threads,
            &out.join(&point.name),
            force,
            &|_| {},
        );
        if let Err(e) = ran {
            // What finished is kept and tabulated; the error names the point.
            let kept = match finished.is_empty() {
                true => String::new(),
                false => format!(
                    "; the {} finished points are in {} and its sweep.csv",
                    finished.len(),
                    out.display()
                ),
            };
            if !finished.is_empty() {
                collect_into(sweep, &summary_rows(&finished, out), out)?;
            }
            return Err(e.context(format!("sweep {}: point {}{kept}", sweep.name, point.name)));
        }
        finished.push(point);
    }
    collect_into(sweep, &summary_rows(&finished, out), out)?;
    Ok(out.to_path_buf())
}

/// Every point must fit in memory before the first one runs.
fn preflight_points(sweep: &Sweep, points: &[Point], threads: usize) -> Result<()> {
    for point in points {
        let preflight = crate::sim::preflight::Preflight::of(&point.scene.scene);
        if let Some(available) = crate::sim::preflight::available_memory_bytes() {
            preflight
                .fits(preflight.threads(threads), available)
                .map_err(|e| anyhow::anyhow!("sweep {}: point {}: {e}", sweep.name, point.name))?;
        }
    }
    Ok(())
}

/// `(swept values, summary.json path)` of each point.
fn summary_rows(points: &[&Point], out: &Path) -> Vec<(Vec<(String, String)>, PathBuf)> {
    points
        .iter()
        .map(|p| (p.values.clone(), out.join(&p.name).join("summary.json")))
        .collect()
}

/// Writes a row project into `dir`: `workflow.toml` with a `run` and a
/// `collect` action, and `workspace/<point>/` holding `scene.ron` and
/// `value.json` for each point.
pub fn write_workspace(
    sweep_path: &Path,
    sweep: &Sweep,
    points: &[Point],
    dir: &Path,
    deposit_exe: &Path,
) -> Result<()> {
    if dir.exists()
        && std::fs::read_dir(dir)
            .map(|mut d| d.next().is_some())
            .unwrap_or(false)
    {
        bail!(
            "workspace folder {} already holds files; choose another --workspace",
            dir.display()
        );
    }
    write_point_dirs(&dir.join("workspace"), points)?;
    // The project carries its own copy of the sweep and of its base scene.
    let base = base_scene(sweep_path, sweep)?;
    std::fs::write(dir.join("base.ron"), to_ron(&base.scene) + "\n")?;
    let mut copy = sweep.clone();
    copy.base = "base.ron".into();
    std::fs::write(dir.join("sweep.ron"), sweep_text(&copy)?)?;
    std::fs::write(
        dir.join("workflow.toml"),
        workflow_toml(sweep, points, deposit_exe)?,
    )?;
    Ok(())
}

/// `workspace/<point>/` with the point's `scene.ron` and `value.json` (its
/// swept values, for row's groups and `row show`).
fn write_point_dirs(workspace: &Path, points: &[Point]) -> Result<()> {
    for point in points {
        let pdir = workspace.join(&point.name);
        std::fs::create_dir_all(&pdir)?;
        std::fs::write(pdir.join("scene.ron"), to_ron(&point.scene.scene) + "\n")?;
        let mut value = serde_json::Map::new();
        for (field, text) in &point.values {
            let v: serde_json::Value = match is_identifier(text) {
                true => serde_json::Value::String(text.clone()),
                false => ron::Options::default()
                    .from_str(text)
                    .unwrap_or(serde_json::Value::String(text.clone())),
            };
            value.insert(field.clone(), v);
        }
        std::fs::write(
            pdir.join("value.json"),
            serde_json::to_string_pretty(&value)? + "\n",
        )?;
    }
    Ok(())
}

/// The row workflow: a `run` action per point and a `collect` action after.
fn workflow_toml(sweep: &Sweep, points: &[Point], deposit_exe: &Path) -> Result<String> {
    let exe = deposit_exe.display();
    let mut toml = String::new();
    writeln!(
        toml,
        "# row project written by `deposit sweep --workspace` for sweep `{}`.",
        sweep.name
    )?;
    writeln!(
        toml,
        "# `row submit` runs every point on the cluster; `row submit --cluster=none` runs them here."
    )?;
    writeln!(
        toml,
        "[workspace]\npath = \"workspace\"\nvalue_file = \"value.json\"\n"
    )?;
    writeln!(toml, "[[action]]\nname = \"run\"")?;
    writeln!(
        toml,
        // A point that reaches the job's wall time stops with a checkpoint
        // (exit 75, no product); `row submit` again takes it up (--resume).
        "command = \"{exe} run workspace/{{directory}}/scene.ron --out workspace/{{directory}}/run --force --resume --walltime 03:50:00\""
    )?;
    writeln!(toml, "products = [\"run/summary.json\"]")?;
    writeln!(
        toml,
        "[action.resources]\nthreads_per_process = {}\nwalltime.per_directory = \"04:00:00\"\n",
        points[0].scene.scene.repeats.min(32)
    )?;
    writeln!(toml, "[[action]]\nname = \"collect\"")?;
    writeln!(toml, "command = \"{exe} collect . {{directories}}\"")?;
    writeln!(toml, "previous_actions = [\"run\"]")?;
    writeln!(toml, "products = [\"collected\"]")?;
    writeln!(toml, "[action.group]\nsubmit_whole = true")?;
    Ok(toml)
}

/// `deposit collect DIR [POINTS...]`: merges the finished points of a row
/// project into `DIR/sweep.csv` and `DIR/sweep.png`.
pub fn collect_workspace(dir: &Path, only: &[String]) -> Result<()> {
    let (sweep, points) = load(&dir.join("sweep.ron"))?;
    let mut rows = Vec::new();
    for point in points
        .iter()
        .filter(|p| only.is_empty() || only.contains(&p.name))
    {
        let summary = dir
            .join("workspace")
            .join(&point.name)
            .join("run")
            .join("summary.json");
        if summary.exists() {
            rows.push((point.values.clone(), summary));
        }
    }
    if rows.is_empty() {
        bail!(
            "no finished point in {}/workspace (no run/summary.json yet)",
            dir.display()
        );
    }
    collect_into(&sweep, &rows, dir)?;
    // row's product of the `collect` action: a marker in every collected point.
    for point in points
        .iter()
        .filter(|p| only.is_empty() || only.contains(&p.name))
    {
        let point_dir = dir.join("workspace").join(&point.name);
        if point_dir.join("run").join("summary.json").exists() {
            std::fs::write(point_dir.join("collected"), "")?;
        }
    }
    Ok(())
}

/// One finished point: its swept values and its `summary.json`.
type PointSummary = (Vec<(String, String)>, serde_json::Value);

/// Writes `sweep.csv` and `sweep.png` from the points' `summary.json` files.
fn collect_into(
    sweep: &Sweep,
    rows: &[(Vec<(String, String)>, PathBuf)],
    out: &Path,
) -> Result<()> {
    let mut table: Vec<PointSummary> = Vec::new();
    for (values, path) in rows {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let summary: serde_json::Value = serde_json::from_str(&text)
            .with_context(|| format!("{} is not a summary.json of deposit", path.display()))?;
        if !summary["observables"].is_object() {
            bail!(
                "{} is not a summary.json of deposit (no `observables` object)",
                path.display()
            );
        }
        table.push((values.clone(), summary));
    }
    let observables: Vec<String> = table
        .first()
        .and_then(|(_, summary)| summary["observables"].as_object())
        .map(|o| o.keys().cloned().collect())
        .unwrap_or_default();
    std::fs::write(
        out.join("sweep.csv"),
        sweep_csv(sweep, &observables, &table)?,
    )?;
    let series: Vec<crate::io::plot::Series> = sweep
        .plot
        .iter()
        .map(|o| (o.clone(), plotted_points(&table, o)))
        .collect();
    crate::io::plot::write_sweep_png(
        &out.join("sweep.png"),
        &format!("sweep {}", sweep.name),
        &sweep.fields[0].field,
        &series,
    )
}

/// `sweep.csv`: per point the swept values, the repeats, every observable's
/// mean and sd, and the wall time.
fn sweep_csv(sweep: &Sweep, observables: &[String], table: &[PointSummary]) -> Result<String> {
    let mut csv = String::new();
    let mut header: Vec<String> = sweep.fields.iter().map(|f| f.field.clone()).collect();
    header.push("repeats".into());
    for o in observables {
        header.push(format!("{o}_mean"));
        header.push(format!("{o}_sd"));
    }
    header.push("wall_time_s".into());
    writeln!(csv, "{}", header.join(","))?;
    let number = |v: &serde_json::Value| v.as_f64().map(|x| x.to_string()).unwrap_or_default();
    for (values, summary) in table {
        let mut line: Vec<String> = values.iter().map(|(_, v)| v.clone()).collect();
        line.push(number(&summary["repeats"]));
        for o in observables {
            let stat = &summary["observables"][o];
            line.push(number(&stat["mean"]));
            line.push(number(&stat["sd"]));
        }
        line.push(number(&summary["performance"]["wall_time_s"]));
        writeln!(csv, "{}", line.join(","))?;
    }
    Ok(csv)
}

/// `(first swept value, mean, sd)` of `observable` at every point that has it.
fn plotted_points(table: &[PointSummary], observable: &str) -> Vec<(f64, f64, f64)> {
    table
        .iter()
        .filter_map(|(values, summary)| {
            let x: f64 = values.first()?.1.parse().ok()?;
            let stat = &summary["observables"][observable];
            Some((
                x,
                stat["mean"].as_f64()?,
                stat["sd"].as_f64().unwrap_or(0.0),
            ))
        })
        .collect()
}
