//! The sweep of a moving system (diffusion, advection, capillary attraction)
//! over the domains: colour by colour, the domains of one colour in parallel
//! when the decomposition keeps them apart, each domain's rows in order (see
//! `src/engine/domains.rs` for why that is exactly the sequential result).
//! A jump sweep reaching beyond the allowance colours blocks of domains
//! instead ([`Domains::block_for`]), blocks far enough apart for its reach.
//!
//! During a sweep every update goes through a [`DomainTask`]: it reads the
//! particle columns and the grid anywhere, and writes only its own rows, the
//! cells they leave and enter, and the certificates around them. Concurrent
//! tasks share the columns through `SweepView`, whose raw accesses are sound
//! because of the decomposition: two tasks running at once belong to domains
//! of one colour, whose touched regions (every cell, row and certificate they
//! read or write) are disjoint. The one exception is the occupancy bitmap,
//! whose 64-cell words may straddle two regions: its bits are set and cleared
//! atomically.
//!
//! **Sealed.** The one way in is [`sweep`]: the caller says what its updates
//! do ([`Reach`]), and the sweep computes the halo from that itself, runs
//! the domains of a colour concurrently only when the halo fits the
//! allowance, and, when they do run concurrently, refuses (panics before
//! the write) any move, scan or search that goes farther from its particle
//! than the reach declared. A wrong declaration therefore costs speed or a
//! panic, never a data race. The view and the executor are private; debug
//! builds also check that every write of a task lies within its domain's
//! region, the home square widened by twice the allowance, which two
//! domains of one colour never share.

use crate::engine::clearance::{self, Clearances, NO_CERTIFICATE};
use crate::engine::domains::ranks::Ranks;
use crate::engine::domains::{DomainTally, Domains, Grouped, SweepRecord};
use crate::engine::grid::{CellGrid, GridGeometry};
use crate::model::components::{ColourState, Position, Species};
use crate::model::resources::{NumericsCounters, TickActivity};

pub use crew::{Crew, map_chunks};
pub use rows::{OwnRow, OwnRows, SeenRow};
pub use task::{CertifiedOutcome, DomainTask};
use view::SweepView;

/// The particle columns a sweep reads and writes: every row's position and
/// state, and its species (empty with one species).
pub struct SweepColumns<'a> {
    /// Each row's centre.
    pub positions: &'a mut [Position],
    /// Each row's colour state.
    pub states: &'a mut [ColourState],
    /// Each row's species; empty with one species.
    pub species: &'a [Species],
}

impl SweepColumns<'_> {
    /// The columns again, for a shorter borrow.
    fn reborrow(&mut self) -> SweepColumns<'_> {
        SweepColumns {
            positions: self.positions,
            states: self.states,
            species: self.species,
        }
    }
}

/// What the updates of a sweep do, from which [`sweep`] computes how far
/// they reach (the halo) and against which it checks every update of a
/// concurrent sweep.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Reach {
    /// No move: each update changes only its own particle's state
    /// (adsorption).
    InPlace,
    /// Moves of at most `longest_um` each, tested for overlap at their trial
    /// points (diffusion, advection).
    Steps {
        /// Longest move of the sweep, um.
        longest_um: f64,
    },
    /// Capillary jumps: a search within `reach_um` of the particle, a
    /// landing at most that far, its block tested, and the certificates
    /// around the landing dropped.
    Jumps {
        /// The capillary reach `R_n`, um.
        reach_um: f64,
    },
}

impl Reach {
    /// How far (along each axis) an update reads or writes from the particle
    /// it moves, um: a step plus the overlap scan's block, or the capillary
    /// reach plus the landing's block or cleared certificates.
    pub fn halo_um(self, grid: &GridGeometry) -> f64 {
        match self {
            Self::InPlace => 0.0,
            Self::Steps { longest_um } => longest_um + grid.block_reach_um(),
            Self::Jumps { reach_um } => clearance::capillary_halo_um(reach_um, grid),
        }
    }

    /// How far from its particle an update may look or land, um.
    fn bound_um(self) -> f64 {
        match self {
            Self::InPlace => 0.0,
            Self::Steps { longest_um } => longest_um,
            Self::Jumps { reach_um } => reach_um,
        }
    }

    /// Whether the sweep's moves count in the certificates' drift (a jump
    /// drops the certificates near its landing instead).
    fn counts_in_drift(self) -> bool {
        matches!(self, Self::Steps { .. })
    }
}

/// Everything of the world a sweep borrows besides the particle columns.
pub struct SweepParts<'a> {
    /// Which particle occupies which cell.
    pub grid: &'a mut CellGrid,
    /// The decomposition and its tallies.
    pub domains: &'a mut Domains,
    /// The certificates, in worlds that keep them.
    pub clearances: Option<&'a mut Clearances>,
    /// The run's numerics counters (the tallies are added to them).
    pub counters: &'a mut NumericsCounters,
    /// The tick's changes and state counts.
    pub activity: &'a mut TickActivity,
    /// The threads that run a colour's domains side by side (`None`: one
    /// thread).
    pub crew: Option<&'a Crew>,
}

/// How a sweep ran.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Ran {
    /// The domains of each colour at the same time.
    Concurrently,
    /// One domain after another (one thread, a halo beyond the allowance,
    /// or a particle astray from its home).
    Sequentially,
}

/// The one entry point of a sweep: runs `visit` on every domain's task,
/// colour by colour, in the row order, concurrently where `reach` lets the
/// decomposition keep the domains apart and the rows are grouped (the
/// [`Grouped`] proof of the last renumbering holds); then merges the tasks'
/// records into the counters and the certificates' drift, and drops the
/// certificates around the sweep's capillary landings. `extras` holds one
/// value per domain (its random stream). The result is the same either way.
pub fn sweep<E: Send>(
    parts: SweepParts,
    mut columns: SweepColumns,
    reach: Reach,
    extras: &mut [E],
    visit: impl Fn(&mut DomainTask, &mut E) + Sync,
) -> Ran {
    let SweepParts {
        grid,
        domains,
        mut clearances,
        counters,
        activity,
        crew,
    } = parts;
    assert_eq!(extras.len(), domains.count());
    let block = block_of(domains, reach, grid.geometry());
    let mut scratch = domains.take_scratch();
    let mut ranks = domains.take_ranks();
    let concurrent = {
        let crew = crew.filter(|c| c.threads() > 1);
        let grouped = concurrency(domains, block, ranks.is_some(), crew);
        let (drift_um, certificates) = drift_and_certificates(clearances.as_deref_mut());
        let view = SweepView::new(
            columns.reborrow(),
            &mut *grid,
            certificates,
            &mut scratch.landed,
        );
        let plan = Plan {
            drift_um,
            concurrent: grouped,
            crew: crew.filter(|_| grouped.is_some()),
            block: block.unwrap_or(1),
            reach_um: reach.bound_um(),
        };
        let records = (&mut scratch.records[..], ranks.as_deref_mut());
        // SAFETY: concurrent only when the rows are grouped (the proof) and
        // the halo computed from `reach` fits the reach allowance of the
        // blocks coloured (`block_for`); each task refuses updates beyond
        // `reach` (`within_reach`).
        unsafe { sweep_domains(domains, &view, &plan, records, extras, visit) };
        plan.concurrent.is_some()
    };
    domains.put_ranks(ranks);
    if reach.counts_in_drift()
        && let Some(c) = clearances.as_deref_mut()
    {
        c.end_sweep(|d| domains.longest_move_around(&scratch.records, d));
    }
    if scratch.records.iter().any(|r| r.landed) {
        drop_landing_certificates(grid, &columns, clearances, &mut scratch.landed);
    }
    let total = domains.close_sweep(scratch);
    add_to_counters(&total.tally, counters, activity);
    match concurrent {
        true => Ran::Concurrently,
        false => Ran::Sequentially,
    }
}

/// The certificates' drift bounds and the certificates, if the world
/// keeps them (no drift and none otherwise).
fn drift_and_certificates(
    clearances: Option<&mut Clearances>,
) -> (&[f64], Option<clearance::Certificates<'_>>) {
    match clearances {
        Some(c) => {
            let (drift, certificates) = c.parts_mut();
            (drift, Some(certificates))
        }
        None => (&[][..], None),
    }
}

/// The proof to run the domains of one colour concurrently, if they may:
/// with a crew of several threads and several domains (or `over_ranks`:
/// side by side on several ranks, whatever the threads), the rows grouped,
/// and a colouring (`block`) that keeps the tasks' reach apart.
fn concurrency<'d>(
    domains: &'d Domains,
    block: Option<usize>,
    over_ranks: bool,
    crew: Option<&Crew>,
) -> Option<&'d Grouped> {
    let several = over_ranks || (crew.is_some() && domains.count() > 1);
    domains.grouping().filter(|_| several && block.is_some())
}

/// Drops the certificates within [`clearance::certificate_reach_um`] of
/// every row flagged in `landed` (a capillary landing of the sweep just
/// finished, whose own certificate its task dropped), and lowers the flags.
fn drop_landing_certificates(
    grid: &CellGrid,
    columns: &SweepColumns,
    clearances: Option<&mut Clearances>,
    landed: &mut [bool],
) {
    let Some(c) = clearances else {
        return;
    };
    let (_, certificates) = c.parts_mut();
    let geometry = grid.geometry();
    let radius_um = clearance::certificate_reach_um(geometry);
    let view = grid.view(columns.positions, columns.states, columns.species);
    // Eight flags at a time: a jump sweep lands a few particles among
    // thousands of rows.
    for (k, eight) in landed.chunks_mut(8).enumerate() {
        if !any_flag(eight) {
            continue;
        }
        for (i, flag) in eight.iter_mut().enumerate().filter(|(_, f)| **f) {
            *flag = false;
            let row = 8 * k + i;
            let centre = columns.positions[row].0;
            geometry.for_each_within(&view, row as u32, centre, radius_um, |other, _| {
                certificates.budget_um[other as usize] = NO_CERTIFICATE;
            });
        }
    }
}

/// Whether any of `flags` is raised: eight of them as one word.
#[inline]
fn any_flag(flags: &[bool]) -> bool {
    match <&[bool; 8]>::try_from(flags) {
        Ok(eight) => u64::from_ne_bytes(eight.map(u8::from)) != 0,
        Err(_) => flags.contains(&true),
    }
}

/// Adds a sweep's merged tally to the run's counters and the tick's changes.
fn add_to_counters(
    tally: &DomainTally,
    counters: &mut NumericsCounters,
    activity: &mut TickActivity,
) {
    counters.substepped_moves += tally.substepped_moves;
    counters.band_stops += tally.band_stops;
    counters.capillary_jumps += tally.capillary_jumps;
    counters.largest_displacement_squared_um2 = counters
        .largest_displacement_squared_um2
        .max(tally.largest_displacement_squared_um2);
    activity.changes += tally.changes;
    let [green, yellow] = tally.adsorbed;
    activity.counts[ColourState::Green as usize] -= green;
    activity.counts[ColourState::Yellow as usize] -= yellow;
    activity.counts[ColourState::Red as usize] += green + yellow;
}

/// The side, in domains, of the blocks whose colours order a sweep of
/// `reach`, if the domains of one colour can run concurrently. The order
/// depends on the reach and the decomposition, never on the threads: the
/// four colours of the domains, of blocks of domains for jumps that reach
/// beyond the allowance (sweeps counted in the drift keep the domains'
/// colours, whose order the certificates' drift bound follows), or (`None`)
/// the domains' colours one domain at a time.
fn block_of(domains: &Domains, reach: Reach, grid: &GridGeometry) -> Option<usize> {
    match domains.block_for(reach.halo_um(grid)) {
        Some(1) => Some(1),
        Some(k) if !reach.counts_in_drift() => Some(k),
        _ => None,
    }
}

/// How [`sweep_domains`] runs.
struct Plan<'d> {
    /// Drift bound of the completed sweeps, per domain, um (empty without
    /// certificates).
    drift_um: &'d [f64],
    /// The domains (or blocks) of one colour at the same time, on the proof
    /// that the rows are grouped.
    concurrent: Option<&'d Grouped>,
    /// The threads that run them, only when `concurrent` (`None`: this one
    /// alone; over ranks, the tasks of a phase may still be side by side
    /// across the ranks).
    crew: Option<&'d Crew>,
    /// The side, in domains, of the blocks coloured: 1 for the domains'
    /// own colours, more for a jump sweep that reaches beyond the allowance.
    block: usize,
    /// How far from its particle an update may look or land, um.
    reach_um: f64,
}

/// Runs `visit` on every domain, colour by colour, each task writing its
/// own record in `records`; the domains (or blocks of domains) of one
/// colour concurrently when `plan` says so, otherwise one after another in
/// the same order.
///
/// # Safety
///
/// `plan.concurrent` only if every update of a task stays within
/// `plan.reach_um` of its particle and that reach plus the reach of the
/// scans (the halo) is at most [`Domains::reach_allowance_um`] of
/// `plan.block`; the [`Grouped`] proof says every particle lies within the
/// allowance of its home domain: then two tasks of one colour (of domains
/// or blocks) touch disjoint rows, cells and certificates. [`sweep`] makes
/// sure of the first two.
unsafe fn sweep_domains<E: Send>(
    domains: &Domains,
    view: &SweepView,
    plan: &Plan,
    (records, ranks): (&mut [SweepRecord], Option<&mut Ranks>),
    extras: &mut [E],
    visit: impl Fn(&mut DomainTask, &mut E) + Sync,
) {
    let tasks = order::TaskFactory::new(domains, view, plan);
    if let Some(ranks) = ranks {
        // SAFETY: as this function's own promise; `view` is the tasks' view.
        unsafe { over_ranks::sweep_over_ranks(ranks, &tasks, view, records, extras, &visit) };
    } else if plan.block == 1 {
        order::sweep_colours(&tasks, records, extras, &visit);
    } else {
        order::sweep_blocks(&tasks, records, extras, &visit);
    }
}

mod crew;
mod order;
mod over_ranks;
mod rows;
mod task;
mod view;

#[cfg(test)]
mod tests;
