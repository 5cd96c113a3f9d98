//! `deposit analyse`: the morphology and the order profile of any deposit
//! given as particle centres, a finished run's `particles-<k>.csv` or
//! coordinates extracted from a micrograph, so that an experiment and a
//! simulation are measured by the same code.
//!
//! The file is CSV with a header naming at least `x_um` and `y_um` (any other
//! columns are ignored; `radius_um` gives each particle's radius, otherwise
//! `--radius-um` must). Every value must be a finite number; radii positive;
//! no two discs may overlap by more than [`OVERLAP_TOLERANCE`] of their
//! contact distance (a duplicate point overlaps fully). Errors name the line.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use glam::DVec2;

use crate::analysis::morphology::{ComponentClass, Morphology, analyse, for_each_pair_within};
use crate::analysis::order_profile::{OrderRow, order_profile};

/// Deepest overlap accepted, as a fraction of the contact distance
/// `r_i + r_j` (extracted coordinates are noisy; a simulated deposit
/// overlaps by at most 1e-9 of it).
pub const OVERLAP_TOLERANCE: f64 = 0.1;

/// Largest file read, bytes (about ten million particles).
const MAX_FILE_BYTES: u64 = 1 << 30;

/// A deposit read from a file.
#[derive(Debug, Clone)]
pub struct DepositFile {
    /// Where it came from.
    pub path: PathBuf,
    /// Centres, um.
    pub positions: Vec<DVec2>,
    /// Radii, um.
    pub radii: Vec<f64>,
}

/// Reads a deposit CSV (see the module docs); `radius_um` is the radius of
/// every particle when the file has no `radius_um` column.
pub fn read_deposit_csv(path: &Path, radius_um: Option<f64>) -> Result<DepositFile> {
    let size = std::fs::metadata(path)
        .with_context(|| format!("cannot read {}", path.display()))?
        .len();
    if size > MAX_FILE_BYTES {
        bail!(
            "{}: {size} bytes is more than the 1 GiB this reads",
            path.display()
        );
    }
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read {} (as UTF-8 text)", path.display()))?;
    let mut lines = text.lines().enumerate();
    let Some((_, header)) = lines.next() else {
        bail!(
            "{}: the file is empty; expected a header with x_um and y_um",
            path.display()
        );
    };
    let (x, y, r) = columns(path, header, radius_um)?;
    let mut deposit = DepositFile {
        path: path.to_path_buf(),
        positions: Vec::new(),
        radii: Vec::new(),
    };
    for (k, line) in lines {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        let value = |c: usize, name: &str| -> Result<f64> {
            let text = fields.get(c).copied().unwrap_or("");
            match text.parse::<f64>() {
                Ok(v) if v.is_finite() => Ok(v),
                _ => bail!(
                    "{}:{}: column {name}: `{text}` is not a finite number",
                    path.display(),
                    k + 1
                ),
            }
        };
        let radius = match r {
            Some(c) => value(c, "radius_um")?,
            None => radius_um.expect("checked above"),
        };
        if radius <= 0.0 {
            bail!(
                "{}:{}: radius_um {radius} must be positive",
                path.display(),
                k + 1
            );
        }
        deposit
            .positions
            .push(DVec2::new(value(x, "x_um")?, value(y, "y_um")?));
        deposit.radii.push(radius);
    }
    if deposit.positions.is_empty() {
        bail!("{}: no particles after the header", path.display());
    }
    check_overlaps(&deposit)?;
    Ok(deposit)
}

/// The columns of `x_um`, `y_um` and `radius_um` (if any) in the header.
fn columns(
    path: &Path,
    header: &str,
    radius_um: Option<f64>,
) -> Result<(usize, usize, Option<usize>)> {
    let names: Vec<&str> = header.split(',').map(str::trim).collect();
    let column = |name: &str| names.iter().position(|n| *n == name);
    let (Some(x), Some(y)) = (column("x_um"), column("y_um")) else {
        bail!(
            "{}:1: the header `{header}` lacks the column x_um or y_um (centres in um)",
            path.display()
        );
    };
    let r = column("radius_um");
    if r.is_none() && radius_um.is_none() {
        bail!(
            "{}:1: no radius_um column; give the particles' radius with --radius-um",
            path.display()
        );
    }
    Ok((x, y, r))
}

/// Refuses discs overlapping by more than [`OVERLAP_TOLERANCE`].
fn check_overlaps(deposit: &DepositFile) -> Result<()> {
    let largest = deposit.radii.iter().copied().fold(0.0, f64::max);
    let mut worst: Option<(usize, usize, f64)> = None;
    for_each_pair_within(&deposit.positions, 2.0 * largest, |i, j, d2| {
        let contact = deposit.radii[i] + deposit.radii[j];
        let depth = 1.0 - d2.sqrt() / contact;
        if depth > OVERLAP_TOLERANCE && worst.is_none_or(|w| depth > w.2) {
            worst = Some((i, j, depth));
        }
    });
    if let Some((i, j, depth)) = worst {
        // Line numbers: the header is line 1 (blank lines are not counted).
        bail!(
            "{}: the particles of lines {} and {} overlap by {:.0}% of their contact distance (more than {:.0}%): a duplicate point, or a radius too large",
            deposit.path.display(),
            i.min(j) + 2,
            i.max(j) + 2,
            100.0 * depth,
            100.0 * OVERLAP_TOLERANCE
        );
    }
    Ok(())
}

/// The deposits to analyse at `path`: the file itself, or every
/// `particles-<k>.csv` of a run folder (radius from its `scene.ron`, centre
/// the droplet's axis).
pub fn deposits_at(path: &Path, radius_um: Option<f64>) -> Result<(Vec<DepositFile>, bool)> {
    if !path.is_dir() {
        return Ok((vec![read_deposit_csv(path, radius_um)?], false));
    }
    let scene_path = path.join("scene.ron");
    let text = std::fs::read_to_string(&scene_path).with_context(|| {
        format!(
            "{} is a folder but not a run folder (no scene.ron)",
            path.display()
        )
    })?;
    let scene = crate::scene::parse_scene(&text, &scene_path.display().to_string())?.scene;
    let mut files: Vec<(u32, PathBuf)> = std::fs::read_dir(path)?
        .flatten()
        .filter_map(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            let k = name
                .strip_prefix("particles-")?
                .strip_suffix(".csv")?
                .parse()
                .ok()?;
            Some((k, e.path()))
        })
        .collect();
    files.sort();
    if files.is_empty() {
        bail!(
            "{} has no particles-<k>.csv (was final_positions off?)",
            path.display()
        );
    }
    let radius = radius_um.unwrap_or(scene.particles.radius_um());
    let deposits = files
        .iter()
        .map(|(_, f)| read_deposit_csv(f, Some(radius)))
        .collect::<Result<_>>()?;
    Ok((deposits, true))
}

/// The morphology and order profile of one deposit around `centre` (the
/// centroid of the centres when `None`).
pub fn analyse_deposit(
    deposit: &DepositFile,
    centre: Option<DVec2>,
) -> (DVec2, Morphology, Vec<OrderRow>) {
    let centre = centre.unwrap_or_else(|| {
        deposit.positions.iter().sum::<DVec2>() / deposit.positions.len() as f64
    });
    let morphology = analyse(&deposit.positions, &deposit.radii, centre);
    let profile = order_profile(&deposit.positions, &deposit.radii, centre);
    (centre, morphology, profile)
}

/// The printed report of one analysed deposit.
pub fn report(
    deposit: &DepositFile,
    centre: DVec2,
    m: &Morphology,
    profile: &[OrderRow],
) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "{}: {} particles, centre ({:.3}, {:.3}) um",
        deposit.path.display(),
        deposit.positions.len(),
        centre.x,
        centre.y
    );
    let counts: Vec<String> = ComponentClass::ALL
        .iter()
        .map(|c| format!("{} {}", m.count(*c), c.name()))
        .collect();
    let _ = writeln!(out, "  components: {}", counts.join(", "));
    let show = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:.3}"));
    let _ = writeln!(
        out,
        "  mean cluster size (not joined to the ring): {}",
        show(m.mean_cluster_size())
    );
    let _ = writeln!(
        out,
        "  ring inner front r_in: {} um",
        show(m.inner_front_um)
    );
    let _ = writeln!(
        out,
        "  snakes: {}, mean length {} particles",
        m.snake_lengths.len(),
        show(m.mean_snake_length())
    );
    out.push_str(&box_line(m));
    let edge: Vec<String> = profile
        .iter()
        .take(6)
        .map(|r| format!("{}/{:.2}", show(r.hexatic_order), r.area_fraction))
        .collect();
    let _ = writeln!(
        out,
        "  |psi6| / area fraction, first 6 d_p from the edge: {}",
        edge.join("  ")
    );
    out
}

/// The box-counting line of a report.
fn box_line(m: &Morphology) -> String {
    match m.box_dimension {
        Some(b) => format!(
            "  box-counting dimension inside r_in: {:.3} (boxes {:.3} to {:.3} um)\n",
            b.dimension, b.fit_range_um.0, b.fit_range_um.1
        ),
        None => "  box-counting dimension inside r_in: - (too few particles or no ring)\n".into(),
    }
}

/// `morphology.csv` rows of one deposit (`file,class,size,count`).
pub fn morphology_rows(name: &str, m: &Morphology, out: &mut String) {
    for (class, size, count) in &m.histogram {
        let _ = writeln!(out, "{name},{},{size},{count}", class.name());
    }
}
