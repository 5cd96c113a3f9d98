//! The deposition front as an interface (MODEL.md "The front's roughness";
//! Yunker et al., PRL 110, 035501, 2013): the ring's inner front measured
//! along the contact line, `r_in(phi)` in sectors a few diameters wide, its
//! width `w = sd over phi of r_in(phi)`, and the growth exponent `beta` of
//! `w ~ t^beta`, fitted by least squares on `log w` against `log t`, with
//! its standard error.

use glam::DVec2;

/// Arc length of a sector at the front's outer radius, in particle
/// diameters.
pub const SECTOR_DP: f64 = 4.0;

/// Sub-cells per radial cell: a sector's front is placed to a quarter of a
/// cell, not a whole one.
pub const SUBCELLS: usize = 4;

/// A sparse stretch of up to this many cells inside a sector's dense run
/// (a void of a loose ring) is bridged rather than read as its front.
pub const BRIDGED_CELLS: usize = 3;

/// Where and how a front is read: around `centre`, radial windows of width
/// `width_um` sliding inward from `outer_um` by a quarter of it; a window
/// is dense when the area of the counted discs inside it reaches
/// `threshold` of its area.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FrontWindows {
    /// The drop's centre, um.
    pub centre: DVec2,
    /// Where the outermost window starts, um from the centre.
    pub outer_um: f64,
    /// Each window's radial width, um.
    pub width_um: f64,
    /// The covered fraction of a window's area that makes it dense.
    pub threshold: f64,
}

/// A sector's sub-cells: sub-cell `k` spans `outer_um - (k + 1) step_um ..
/// outer_um - k step_um`.
#[derive(Debug, Clone, Copy)]
struct SubCells {
    outer_um: f64,
    step_um: f64,
}

/// Fixed-point units of disc area per um^2 held in a sub-cell: 2^30, so a
/// share is kept to 1e-9 um^2 and a sub-cell saturates only past 8.6e9 um^2
/// (8.6 cm^2 of discs).
pub const AREA_UNITS_PER_UM2: f64 = (1u64 << 30) as f64;

/// The sub-cells of an angular front (per sector, the disc area each of
/// its radial sub-cells holds), to which discs are added one at a time,
/// and the front they give.
///
/// The areas are integers (fixed point, [`AREA_UNITS_PER_UM2`]), so their
/// sums are exact and do not depend on the order the discs are added in: a
/// run adds each red disc once, when it turns red (it never moves again),
/// and the others to a copy at every sample, and gets the bits of a sum of
/// all of them at once, after a resume too. Adds saturate, so that no sum
/// wraps (and, the shares being positive, the saturated sums too are the
/// same in any order).
#[derive(Debug, Clone)]
pub struct FrontCells {
    windows: FrontWindows,
    sectors: usize,
    cells: usize,
    sub_cells: SubCells,
    /// Sector `s`'s sub-cells at `s * cells ..`, outermost first, area units.
    areas: Vec<i64>,
    /// Per sector, one past its deepest sub-cell ever written: the ones
    /// beyond hold nothing, so no window there is dense and a front's scan
    /// stops at it (an empty sector costs nothing).
    reached: Vec<usize>,
    /// Per window (its outermost sub-cell `k`), its area in one sector, um^2.
    window_area_um2: Vec<f64>,
    /// Per window, the fewest area units that make it dense (`threshold`
    /// of its area; `i64::MAX` for a window of no area: never dense).
    dense_units: Vec<i64>,
}

/// The shares of some discs in a [`FrontCells`]' sub-cells, computed
/// ([`FrontCells::shares`], read-only: threads compute those of different
/// discs side by side) apart from being put in, as integers.
#[derive(Debug, Clone, Default)]
pub struct DiscShares {
    /// Per disc, where its units go.
    discs: Vec<SharedDisc>,
    /// The discs' units, disc after disc, each disc's outermost first.
    units: Vec<i64>,
}

impl DiscShares {
    /// Forgets every disc (keeping the buffers).
    pub fn clear(&mut self) {
        self.discs.clear();
        self.units.clear();
    }

    /// The discs held.
    pub fn len(&self) -> usize {
        self.discs.len()
    }

    /// Whether no disc is held.
    pub fn is_empty(&self) -> bool {
        self.discs.is_empty()
    }
}

/// Where one disc's units go: `count` consecutive sub-cells of `sector`
/// ending before `end` (what [`spread_radially`] returns, which a
/// sector's scan must reach).
#[derive(Debug, Clone, Copy)]
struct SharedDisc {
    sector: usize,
    end: usize,
    count: usize,
}

impl FrontCells {
    /// Empty sub-cells for `sectors` sectors (at least 1) read through
    /// `windows`.
    pub fn new(windows: FrontWindows, sectors: usize) -> Self {
        let sectors = sectors.max(1);
        let step = windows.width_um / SUBCELLS as f64;
        let sub_cells = SubCells {
            outer_um: windows.outer_um,
            step_um: step,
        };
        // The cells reach inward at most far enough for a front; a sparse
        // file of far-apart points keeps the grid bounded (MAX_FRONT_CELLS
        // in all).
        let cells = ((windows.outer_um / step).ceil() as usize)
            .clamp(1, (MAX_FRONT_CELLS / sectors).max(1));
        let wedge = std::f64::consts::TAU / sectors as f64;
        let edge = |k: usize| (windows.outer_um - k as f64 * step).max(0.0);
        let window_area_um2: Vec<f64> = (0..cells)
            .map(|k| {
                let (hi, lo) = (edge(k), edge((k + SUBCELLS).min(cells)));
                0.5 * wedge * (hi * hi - lo * lo)
            })
            .collect();
        let dense_units = window_area_um2
            .iter()
            .map(|&area| match area > 0.0 {
                true => (windows.threshold.max(0.0) * area * AREA_UNITS_PER_UM2).ceil() as i64,
                false => i64::MAX,
            })
            .collect();
        Self {
            windows,
            sectors,
            cells,
            sub_cells,
            areas: vec![0; sectors * cells],
            reached: vec![0; sectors],
            window_area_um2,
            dense_units,
        }
    }

    /// Adds a disc of area `area_um2` centred at `position`: its shares of
    /// its sector's sub-cells.
    pub fn add(&mut self, position: DVec2, area_um2: f64) {
        let (sector, d) = self.sector_of(position);
        let cells = &mut self.areas[sector * self.cells..][..self.cells];
        let end = spread_radially(d, area_um2, self.sub_cells, self.cells, |k, units| {
            cells[k] = cells[k].saturating_add(units)
        });
        self.reached[sector] = self.reached[sector].max(end);
    }

    /// The sector of a disc centred at `position`, and the centre's
    /// distance from the windows' centre, um.
    fn sector_of(&self, position: DVec2) -> (usize, f64) {
        let q = position - self.windows.centre;
        let angle = q.y.atan2(q.x).rem_euclid(std::f64::consts::TAU);
        let sector =
            ((angle / std::f64::consts::TAU * self.sectors as f64) as usize).min(self.sectors - 1);
        (sector, q.length())
    }

    /// Appends to `into` the shares that [`FrontCells::add`] would add for
    /// a disc of area `area_um2` centred at `position`, without adding
    /// them: the same integers, to be put in by [`FrontCells::add_shares`]
    /// (read-only, so that threads compute the shares of different discs
    /// side by side).
    pub fn shares(&self, position: DVec2, area_um2: f64, into: &mut DiscShares) {
        let (sector, d) = self.sector_of(position);
        let start = into.units.len();
        let end = spread_radially(d, area_um2, self.sub_cells, self.cells, |_, units| {
            into.units.push(units)
        });
        into.discs.push(SharedDisc {
            sector,
            end,
            count: into.units.len() - start,
        });
    }

    /// Adds the discs of `shares` (as [`FrontCells::add`] adds each).
    pub fn add_shares(&mut self, shares: &DiscShares) {
        let mut units = shares.units.iter();
        for disc in &shares.discs {
            let cells = &mut self.areas[disc.sector * self.cells..][..self.cells];
            let written = &mut cells[disc.end - disc.count..disc.end];
            for (cell, &share) in written.iter_mut().zip(units.by_ref().take(disc.count)) {
                *cell = cell.saturating_add(share);
            }
            self.reached[disc.sector] = self.reached[disc.sector].max(disc.end);
        }
    }

    /// Makes these sub-cells hold what `other`'s hold (both made by
    /// [`FrontCells::new`] with the same windows and sectors): each
    /// sector's cells are copied up to the deeper of the two reaches only,
    /// as beyond both every cell holds nothing.
    pub fn copy_from(&mut self, other: &FrontCells) {
        assert!(
            self.windows == other.windows && self.sectors == other.sectors,
            "sub-cells of another front"
        );
        for s in 0..self.sectors {
            let cells = s * self.cells..s * self.cells + self.reached[s].max(other.reached[s]);
            self.areas[cells.clone()].copy_from_slice(&other.areas[cells]);
        }
        self.reached.copy_from_slice(&other.reached);
    }

    /// Each sector's `r_in` into `front` (one per sector, as many as
    /// [`FrontCells::new`] was given).
    pub fn front(&self, front: &mut [f64]) {
        for (s, r_in) in front.iter_mut().enumerate().take(self.sectors) {
            let areas = &self.areas[s * self.cells..(s + 1) * self.cells];
            // With no threshold an empty window is dense too: scan them all.
            let scanned = match self.windows.threshold > 0.0 {
                true => self.reached[s],
                false => self.cells,
            };
            *r_in = self.sector_front(areas, scanned);
        }
    }

    /// The covered fraction of window `k` holding `units` of area.
    fn fraction(&self, k: usize, units: i128) -> f64 {
        match self.window_area_um2[k] > 0.0 {
            true => units as f64 / AREA_UNITS_PER_UM2 / self.window_area_um2[k],
            false => 0.0,
        }
    }

    /// One sector's `r_in` from its sub-cells, outermost first: the inner
    /// edge of its last dense window, moved on toward the next window's in
    /// proportion to how far the area fraction falls past `threshold`
    /// between them. One pass, each window's area a running sum (exact in
    /// integers) of the one before it, over the first `scanned` windows
    /// (the others hold nothing and are not dense).
    fn sector_front(&self, areas: &[i64], scanned: usize) -> f64 {
        let (outer, step) = (self.sub_cells.outer_um, self.sub_cells.step_um);
        let cells = areas.len();
        let edge = |k: usize| (outer - k as f64 * step).max(0.0);
        let bridged = BRIDGED_CELLS * SUBCELLS;
        let mut window: i128 = areas.iter().take(SUBCELLS).map(|&a| a as i128).sum();
        // The last dense window and its units, and the units of the one after it.
        let mut last_dense: Option<(usize, i128)> = None;
        let mut after_last = 0i128;
        for k in 0..scanned.min(cells) {
            if let Some((last, _)) = last_dense {
                if k > last + bridged {
                    break;
                }
                if k == last + 1 {
                    after_last = window;
                }
            }
            if window >= self.dense_units[k] as i128 {
                last_dense = Some((k, window));
            }
            window -= areas[k] as i128;
            if let Some(&entering) = areas.get(k + SUBCELLS) {
                window += entering as i128;
            }
        }
        let Some((last, dense_units)) = last_dense else {
            return outer;
        };
        let inner = edge((last + SUBCELLS).min(cells));
        if last + 1 >= cells {
            return inner;
        }
        let (dense, sparse) = (
            self.fraction(last, dense_units),
            self.fraction(last + 1, after_last),
        );
        let moved = ((dense - self.windows.threshold) / (dense - sparse)).clamp(0.0, 1.0);
        (inner - moved * step).max(0.0)
    }
}

/// The angular front of a configuration: per sector (sector `k` spans
/// angles `[2 pi k / m, 2 pi (k + 1) / m)` around the windows' centre),
/// the [`FrontWindows`] (each disc's area shared among the sub-cells it
/// covers). The sector's `r_in` is the inner edge of the last window of
/// its dense run: from its first dense window (stray discs and a ragged
/// outer row beyond the ring are skipped) inward, across sparse stretches
/// of up to [`BRIDGED_CELLS`] cells; `outer_um` where no window is dense.
/// `counted(i)` says whether particle `i` counts (in a run: the ones that
/// are not green). A run keeps its front's sub-cells from sample to
/// sample instead (`crate::sim::run_front`).
pub fn angular_front(
    positions: &[DVec2],
    disc_area: impl Fn(usize) -> f64,
    counted: impl Fn(usize) -> bool,
    windows: FrontWindows,
    front: &mut [f64],
) {
    let mut cells = FrontCells::new(windows, front.len());
    for (i, p) in positions.iter().enumerate() {
        if counted(i) {
            cells.add(*p, disc_area(i));
        }
    }
    cells.front(front);
}

/// Shares a disc of area `area` centred `d` from the centre among the
/// sub-cells it covers of a sector's `sector_cells` (sub-cell `k` spans
/// `outer - (k + 1) step .. outer - k step`; the part beyond `outer` goes
/// to sub-cell 0), in proportion to its area in each, in area units handed
/// to `put(k, units)` for consecutive `k`, outermost first: the area of a
/// disc of radius `a` within `x a` of a line through its centre, as if the
/// circles were straight across the disc (an error of order `a / d`).
/// Returns one past the deepest sub-cell it wrote (0 for none; a disc
/// beyond the sector's cells, which are cut short only past
/// [`MAX_FRONT_CELLS`], gives `sector_cells` though it wrote nothing).
fn spread_radially(
    d: f64,
    area: f64,
    cells: SubCells,
    sector_cells: usize,
    mut put: impl FnMut(usize, i64),
) -> usize {
    let (outer, step) = (cells.outer_um, cells.step_um);
    let a = (area / std::f64::consts::PI).sqrt();
    let index = |r: f64| ((outer - r) / step).max(0.0) as usize;
    // Truncated toward zero (a share is under one unit, 1e-9 um^2, low).
    let units = |share_um2: f64| (share_um2 * AREA_UNITS_PER_UM2) as i64;
    // A disc of no (or no finite) area lands whole in its centre's sub-cell.
    if a.is_nan() || a <= 0.0 {
        let k = index(d);
        return match k < sector_cells {
            true => {
                put(k, units(area));
                k + 1
            }
            false => 0,
        };
    }
    // The share of the disc below the offset x a from its centre.
    let below = |x: f64| {
        let x = x.clamp(-1.0, 1.0);
        0.5 + (x * (1.0 - x * x).sqrt() + x.asin()) / std::f64::consts::PI
    };
    let (first, last) = (index(d + a), index(d - a));
    // A sub-cell's outer edge is the inner edge of the one before it (the
    // same expression, `outer - k step`), so each edge's share is computed
    // once.
    let mut below_outer_edge = match first {
        0 => below(f64::INFINITY),
        k => below((outer - k as f64 * step - d) / a),
    };
    let end = (last + 1).min(sector_cells);
    for k in first..end {
        let lo = outer - (k + 1) as f64 * step;
        let below_inner_edge = below((lo - d) / a);
        put(k, units(area * (below_outer_edge - below_inner_edge)));
        below_outer_edge = below_inner_edge;
    }
    end
}

/// Most cells of an angular front, sectors times radial cells.
pub const MAX_FRONT_CELLS: usize = 10_000_000;

/// How many sectors a front of radius `outer_um` has for discs of diameter
/// `diameter_um`: each about [`SECTOR_DP`] diameters of arc, at least 8.
pub fn sector_count(outer_um: f64, diameter_um: f64) -> usize {
    ((std::f64::consts::TAU * outer_um / (SECTOR_DP * diameter_um)) as usize).clamp(8, 1 << 16)
}

/// The width of a front: the standard deviation of its sectors' `r_in`.
pub fn width(front: &[f64]) -> f64 {
    let n = front.len().max(1) as f64;
    let mean = front.iter().sum::<f64>() / n;
    (front.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt()
}

/// A power law `w = A t^beta` fitted to a front's growth.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GrowthFit {
    /// The growth exponent.
    pub beta: f64,
    /// Its standard error from the fit's residuals.
    pub beta_se: f64,
    /// Samples fitted.
    pub samples: usize,
}

/// Fits `log w = log A + beta log t` by least squares to the `(t, w)`
/// samples with `t` and `w` positive; `None` with fewer than 5.
pub fn fit_growth(samples: impl IntoIterator<Item = (f64, f64)>) -> Option<GrowthFit> {
    let logs: Vec<(f64, f64)> = samples
        .into_iter()
        .filter(|(t, w)| *t > 0.0 && *w > 0.0)
        .map(|(t, w)| (t.ln(), w.ln()))
        .collect();
    let n = logs.len();
    if n < 5 {
        return None;
    }
    let (mx, my) = (
        logs.iter().map(|l| l.0).sum::<f64>() / n as f64,
        logs.iter().map(|l| l.1).sum::<f64>() / n as f64,
    );
    let sxx: f64 = logs.iter().map(|(x, _)| (x - mx).powi(2)).sum();
    if sxx <= 0.0 {
        return None;
    }
    let beta = logs.iter().map(|(x, y)| (x - mx) * (y - my)).sum::<f64>() / sxx;
    let residual: f64 = logs
        .iter()
        .map(|(x, y)| (y - my - beta * (x - mx)).powi(2))
        .sum();
    Some(GrowthFit {
        beta,
        beta_se: (residual / (n - 2) as f64 / sxx).sqrt(),
        samples: n,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Lcg;

    /// The paper's particle radius, um.
    const RP: f64 = 0.35;
    const DP: f64 = 2.0 * RP;

    /// Touching discs of radius [`RP`] on a triangular lattice (turned and
    /// offset so that no row runs along a cut), kept where `keep(p)`.
    fn lattice_deposit(keep: impl Fn(DVec2) -> bool) -> Vec<DVec2> {
        let turn = DVec2::from_angle(0.41);
        let mut points = Vec::new();
        for j in -100..=100 {
            for i in -100..=100 {
                let p = DVec2::new(
                    i as f64 + 0.5 * (j as f64).rem_euclid(2.0) + 0.29,
                    j as f64 * 3f64.sqrt() / 2.0 + 0.13,
                ) * DP;
                let p = turn.rotate(p);
                if keep(p) {
                    points.push(p);
                }
            }
        }
        points
    }

    /// The front of discs of radius [`RP`] as `deposit analyse` measures it:
    /// from the outermost disc edge, cells of one diameter, about 4
    /// diameters of arc per sector.
    fn analysed_front(points: &[DVec2]) -> Vec<f64> {
        let outer = points.iter().map(|p| p.length() + RP).fold(0.0, f64::max);
        let mut front = vec![0.0; sector_count(outer, DP)];
        let windows = FrontWindows {
            centre: DVec2::ZERO,
            outer_um: outer,
            width_um: DP,
            threshold: crate::analysis::annuli::DENSE_AREA_FRACTION,
        };
        angular_front(
            points,
            |_| std::f64::consts::PI * RP * RP,
            |_| true,
            windows,
            &mut front,
        );
        front
    }

    #[test]
    fn a_scan_stopped_past_the_deepest_written_cell_reads_the_whole_scan_s_front() {
        // A packed ring from 20 to 30 um (the front at its inner edge, near
        // the deepest cells written) under loose random discs out to 60 um,
        // and nothing inside 20 um.
        let mut rng = Lcg(9);
        let windows = FrontWindows {
            centre: DVec2::ZERO,
            outer_um: 60.0,
            width_um: DP,
            threshold: 0.3,
        };
        let mut cells = FrontCells::new(windows, 64);
        for p in lattice_deposit(|p| (20.0..30.0).contains(&p.length())) {
            cells.add(p, std::f64::consts::PI * RP * RP);
        }
        for _ in 0..300 {
            let r = 30.0 + 30.0 * rng.next().sqrt();
            let p = DVec2::from_angle(std::f64::consts::TAU * rng.next()) * r;
            cells.add(p, std::f64::consts::PI * RP * RP);
        }
        let sector = |s: usize| &cells.areas[s * cells.cells..(s + 1) * cells.cells];
        let stopped: Vec<f64> = (0..64)
            .map(|s| cells.sector_front(sector(s), cells.reached[s]))
            .collect();
        let whole: Vec<f64> = (0..64)
            .map(|s| cells.sector_front(sector(s), cells.cells))
            .collect();
        assert_eq!(stopped, whole);
        assert!(cells.reached.iter().all(|&r| r < cells.cells * 7 / 10));
        assert!(
            whole.iter().all(|&r| (19.0..20.5).contains(&r)),
            "{whole:?}"
        );
    }

    /// 400 random discs within 34 um of `windows`' centre (some beyond
    /// its outer edge), one at the centre, and one of no area.
    fn scattered_discs(rng: &mut Lcg, windows: &FrontWindows) -> Vec<(DVec2, f64)> {
        let mut discs: Vec<(DVec2, f64)> = (0..400)
            .map(|_| {
                let r = 34.0 * rng.next();
                let p = DVec2::from_angle(std::f64::consts::TAU * rng.next()) * r;
                (p, std::f64::consts::PI * RP * RP * (0.5 + rng.next()))
            })
            .collect();
        discs.extend([(windows.centre, 1.0), (DVec2::new(10.0, 3.0), 0.0)]);
        discs
    }

    /// Sub-cells 30 um out from near the origin, 16 sectors.
    const WINDOWS: FrontWindows = FrontWindows {
        centre: DVec2::new(0.3, -0.2),
        outer_um: 30.0,
        width_um: DP,
        threshold: 0.3,
    };

    #[test]
    fn shares_computed_apart_add_what_add_adds() {
        // Discs inside the windows, beyond their outer edge, past their
        // innermost cell, at the centre, and of no area: the shares of each,
        // put in by add_shares, must leave every sub-cell and every sector's
        // reach as add leaves them.
        let mut rng = Lcg(4);
        let (mut added, mut shared) = (FrontCells::new(WINDOWS, 16), FrontCells::new(WINDOWS, 16));
        let discs = scattered_discs(&mut rng, &WINDOWS);
        let mut shares = DiscShares::default();
        for &(p, area) in &discs {
            added.add(p, area);
            shared.shares(p, area, &mut shares);
        }
        assert_eq!(shares.len(), discs.len());
        shared.add_shares(&shares);
        assert!(added.areas.iter().any(|&a| a > 0));
        assert_eq!(shared.areas, added.areas);
        assert_eq!(shared.reached, added.reached);
    }

    #[test]
    fn a_copy_holds_the_other_s_cells_whichever_reaches_deeper() {
        // The discs of a copy's earlier sample must all go, those reaching
        // deeper than the original's too (copying only the original's
        // reach would leave them).
        let mut rng = Lcg(8);
        let discs = scattered_discs(&mut rng, &WINDOWS);
        let (deep, shallow): (Vec<_>, Vec<_>) = discs.iter().partition(|(p, _)| p.length() < 20.0);
        let mut original = FrontCells::new(WINDOWS, 16);
        let mut copy = FrontCells::new(WINDOWS, 16);
        for (from, onto) in [(&shallow, &deep), (&deep, &shallow)] {
            original = FrontCells::new(WINDOWS, 16);
            for &&(p, area) in from.iter() {
                original.add(p, area);
            }
            for &&(p, area) in onto.iter() {
                copy.add(p, area);
            }
            copy.copy_from(&original);
            assert_eq!(copy.areas, original.areas);
            assert_eq!(copy.reached, original.reached);
        }
        let mut front = [0.0; 16];
        original.front(&mut front);
        assert!(front.iter().any(|&r| r < WINDOWS.outer_um), "{front:?}");
    }

    /// A ring of touching discs from `r_in(phi)` out to 60 um.
    fn ring(r_in: impl Fn(f64) -> f64) -> Vec<DVec2> {
        lattice_deposit(|p| p.length() + RP <= 60.0 && p.length() - RP >= r_in(p.to_angle()))
    }

    #[test]
    fn a_front_of_touching_discs_reads_its_true_width() {
        // Regression (issue 30): through `deposit analyse`, the sinusoid
        // r_in = 48 + 2 sin 5 phi um (sd 1.414 um) read 2.365 um and a flat
        // front (sd about 0.2 um) 1.909 um (here 4.37 and 4.23 um): a
        // sector whose outermost cell was below 0.3 area fraction read the
        // outer edge.
        let sinusoid = |phi: f64| 48.0 + 2.0 * (5.0 * phi).sin();
        let wavy = width(&analysed_front(&ring(sinusoid)));
        let truth = 2.0 / 2f64.sqrt();
        assert!(
            (wavy - truth).abs() < 0.1 * truth,
            "sinusoid: {wavy} um, not {truth}"
        );
        let flat = width(&analysed_front(&ring(|_| 48.0)));
        assert!(flat <= 0.3 * DP, "flat front: {flat} um");
        // One stray disc 1.5 um beyond the ring's edge emptied every
        // sector's first cell: the width read 0.
        let mut strayed = ring(sinusoid);
        strayed.push(DVec2::from_angle(1.0) * (60.0 + 1.5 + RP));
        let with_stray = width(&analysed_front(&strayed));
        assert!(
            (with_stray - wavy).abs() < 0.1 * wavy,
            "{with_stray} um with a stray disc, {wavy} um without"
        );
    }

    #[test]
    fn voids_inside_a_loose_ring_are_not_read_as_its_front() {
        // Regression (issue 30): a loose ring from a flat front at 40 um
        // out to 60 um, a quarter of the lattice's sites empty at random
        // and voids about 3 d_p across (area fraction about 0.6), read a
        // width of 5.6 um: an unbroken run from the edge stopped at the
        // first sparse cell, deep inside the ring.
        let mut rng = Lcg(99);
        // Voids in four rows 4 um apart, 6 um of arc apart along a row.
        let holes: Vec<DVec2> = [44.0, 48.0, 52.0, 56.0]
            .iter()
            .enumerate()
            .flat_map(|(row, &r)| {
                let count = (std::f64::consts::TAU * r / 6.0) as usize;
                (0..count).map(move |k| {
                    let phi = (k as f64 + 0.5 * row as f64) / count as f64;
                    DVec2::from_angle(std::f64::consts::TAU * phi) * r
                })
            })
            .collect();
        let loose: Vec<DVec2> = ring(|_| 40.0)
            .into_iter()
            .filter(|p| holes.iter().all(|h| (*p - *h).length() > DP))
            .filter(|_| rng.next() > 0.25)
            .collect();
        let front = analysed_front(&loose);
        let deepest = front.iter().copied().fold(f64::INFINITY, f64::min);
        let shallowest = front.iter().copied().fold(0.0, f64::max);
        assert!(
            shallowest < 40.0 + 2.0 * DP,
            "a sector reads {shallowest} um: {front:?}"
        );
        assert!(
            deepest > 40.0 - 2.0 * DP,
            "a sector reads {deepest} um: {front:?}"
        );
        assert!(width(&front) <= 0.5 * DP, "{} um: {front:?}", width(&front));
    }

    #[test]
    fn random_deposition_grows_with_beta_one_half() {
        // Random deposition (the Poisson class): each arrival lands in a
        // random sector and fills the next cell inward there, so sectors
        // grow independently and the width grows as t^(1/2), exactly. The
        // deposit is measured as a run measures its front.
        let mut rng = Lcg(7);
        let sectors = 400;
        let (outer, cell) = (400.0, 0.5);
        let mut depth = vec![0usize; sectors];
        let mut points = Vec::new();
        let mut front = vec![0.0; sectors];
        let mut samples = Vec::new();
        for t in 1..=200 {
            for _ in 0..sectors {
                let k = (rng.next() * sectors as f64) as usize;
                let angle = std::f64::consts::TAU * (k as f64 + 0.5) / sectors as f64;
                let r = outer - cell * (depth[k] as f64 + 0.5);
                points.push(DVec2::from_angle(angle) * r);
                depth[k] += 1;
            }
            if t % 10 == 0 {
                let area = |_| std::f64::consts::PI; // radius 1: two cells deep
                let windows = FrontWindows {
                    centre: DVec2::ZERO,
                    outer_um: outer,
                    width_um: cell,
                    threshold: 0.3,
                };
                angular_front(&points, area, |_| true, windows, &mut front);
                samples.push((t as f64, width(&front)));
            }
        }
        let fit = fit_growth(samples).unwrap();
        assert!((fit.beta - 0.5).abs() < 3.0 * fit.beta_se + 0.05, "{fit:?}");
        assert!(fit.beta_se < 0.05, "{fit:?}");
        // A known power law is returned exactly.
        let exact = fit_growth((1..20).map(|t| (t as f64, 3.0 * (t as f64).powf(0.33)))).unwrap();
        assert!((exact.beta - 0.33).abs() < 1e-12 && exact.beta_se < 1e-12);
        assert!(fit_growth([(1.0, 1.0), (2.0, 2.0)]).is_none());
    }
}
