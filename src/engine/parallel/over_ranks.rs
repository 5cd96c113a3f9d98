//! A sweep whose domains are shared out over MPI ranks
//! ([`crate::engine::domains::ranks`]): the phases of a one-process sweep in the same
//! order, each rank running the tasks of its own domains (or blocks) of a
//! phase, then the exchange of the rows they changed and of their records.
//!
//! A phase is a colour of domains (or of blocks) when the rows are grouped
//! and the reach fits the colouring, exactly when one process may run that
//! colour's tasks side by side: then the tasks of one phase touch disjoint
//! regions on every rank, as they do on every thread. Otherwise a phase is
//! one domain (or block), in the sweep order: the one-process order, one
//! exchange per domain.

use std::ops::Range;
use std::sync::atomic::Ordering;

use glam::DVec2;

use super::crew::{Crew, Lent};
use super::order::TaskFactory;
use super::task::{Beside, DomainTask};
use super::view::SweepView;
use crate::engine::domains::ranks::{PhaseRows, Ranks};
use crate::engine::domains::{Domains, SweepRecord};
use crate::engine::grid::{EMPTY, Occupancy};
use crate::model::components::ColourState;

impl PhaseRows for SweepView<'_> {
    fn row(&self, row: usize) -> (DVec2, ColourState, bool) {
        assert!(row < self.rows);
        // SAFETY: in bounds; called between phases, when no task runs.
        let landed = !self.landed.is_null() && unsafe { *self.landed.add(row) };
        (self.position(row as u32), self.state(row as u32), landed)
    }

    fn apply(&self, row: usize, position: DVec2, state: ColourState, landed: bool) {
        assert!(row < self.rows);
        let from = self.position(row as u32);
        let (old, new) = (self.grid.cell_of(from), self.grid.cell_of(position));
        assert!(old < self.cell_count && new < self.cell_count);
        // SAFETY: in bounds; between phases no task runs, and the rows of
        // one phase's tasks (on every rank) touch disjoint cells, so the
        // other ranks' moves, applied in their row order, find each cell as
        // their tasks did.
        unsafe {
            // A row aloft (passing over) is in no cell: its position alone.
            if old != new && *self.cells.add(old) == row as u32 + 1 {
                debug_assert_eq!(*self.cells.add(new), EMPTY, "cell taken: overlap");
                *self.cells.add(old) = EMPTY;
                *self.cells.add(new) = row as u32 + 1;
                let bits = |cell: usize| &*self.bits.add(cell / 64);
                bits(old).fetch_and(!(1u64 << (old % 64)), Ordering::Relaxed);
                bits(new).fetch_or(1u64 << (new % 64), Ordering::Relaxed);
            }
            (*self.positions.add(row)).0 = position;
            *self.states.add(row) = state;
            if landed && !self.landed.is_null() {
                *self.landed.add(row) = true;
            }
        }
    }
}

/// What every phase of one sweep shares.
struct Phases<'s, 'f, 'v, 'a, E, V> {
    tasks: &'s TaskFactory<'f, 'v, 'a>,
    view: &'s SweepView<'a>,
    visit: &'s V,
    extras: Lent<'s, E>,
    /// Several threads on this rank, which run a phase's tasks side by side.
    crew: Option<&'f Crew>,
}

/// [`super::sweep_domains`] over ranks: this rank's tasks of each phase,
/// then the exchange.
///
/// # Safety
///
/// As [`super::sweep_domains`]; `view` is the view `tasks` was built on.
pub(super) unsafe fn sweep_over_ranks<E: Send>(
    ranks: &mut Ranks,
    tasks: &TaskFactory,
    view: &SweepView,
    records: &mut [SweepRecord],
    extras: &mut [E],
    visit: &(impl Fn(&mut DomainTask, &mut E) + Sync),
) {
    let domains = tasks.domains();
    let phases = Phases {
        tasks,
        view,
        visit,
        extras: Lent::of(extras),
        crew: tasks.plan().crew,
    };
    let side_by_side = tasks.plan().concurrent.is_some();
    let block = tasks.plan().block;
    ranks.start_sweep(side_by_side);
    for colour in 0..4 {
        if block == 1 {
            let range = domains.colour(colour);
            match side_by_side {
                true => phases.domains(ranks, records, colour, range.clone()),
                false => range.for_each(|d| phases.domains(ranks, records, colour, d..d + 1)),
            }
        } else {
            let blocks = domains.blocks_per_side(block).pow(2);
            let of_colour = (0..blocks).filter(|&b| domains.block_colour(b, block) == colour);
            match side_by_side {
                true => phases.blocks(ranks, records, colour, of_colour),
                false => of_colour.for_each(|b| phases.blocks(ranks, records, colour, b..b + 1)),
            }
        }
    }
}

impl<E: Send, V: Fn(&mut DomainTask, &mut E) + Sync> Phases<'_, '_, '_, '_, E, V> {
    /// One phase of a sweep of the domains' colours: this rank's domains of
    /// `phase` (of colour `colour`), then the exchange.
    fn domains(
        &self,
        ranks: &mut Ranks,
        records: &mut [SweepRecord],
        colour: usize,
        phase: Range<usize>,
    ) {
        let domains = self.tasks.domains();
        let range = domains.colour(colour);
        for d in phase.clone() {
            if ranks.owns(d) {
                ranks.remember(domains.rows(d), self.view);
            }
        }
        let colour_rows = match range.is_empty() {
            true => 0..0,
            false => domains.rows(range.start).start..domains.rows(range.end - 1).end,
        };
        {
            let (earlier, this_and_later) = records.split_at_mut(range.start);
            let earlier: &[SweepRecord] = earlier;
            let ranks: &Ranks = ranks;
            let run = |d: usize, record: &mut SweepRecord| {
                let earlier_longest_um = domains
                    .neighbourhood(d)
                    .filter(|&k| k < range.start)
                    .map(|k| earlier[k].longest_move_um)
                    .fold(0.0, f64::max);
                // SAFETY: domain `d` runs once per sweep: nothing else holds its extra.
                let extra = unsafe { self.extras.get(d) };
                let beside = Beside::Rows(colour_rows.clone());
                (self.visit)(
                    &mut self.tasks.task(d, record, earlier_longest_um, beside),
                    extra,
                );
            };
            let offset = phase.start - range.start;
            let records = &mut this_and_later[offset..offset + phase.len()];
            match self.crew {
                Some(crew) => {
                    let records = Lent::of(records);
                    crew.for_each(phase.len(), &|k| {
                        if ranks.owns(phase.start + k) {
                            // SAFETY: the crew runs each item `k` once.
                            run(phase.start + k, unsafe { records.get(k) });
                        }
                    });
                }
                None => records
                    .iter_mut()
                    .enumerate()
                    .map(|(k, record)| (phase.start + k, record))
                    .filter(|(d, _)| ranks.owns(*d))
                    .for_each(|(d, record)| run(d, record)),
            }
        }
        ranks.send(self.view, phase, records);
        ranks.receive(self.view, records);
    }

    /// Remembers the rows of this rank's blocks of `phase` as they are
    /// before it, so that the exchange after it sends those it changed.
    fn remember_blocks(&self, ranks: &mut Ranks, phase: impl Iterator<Item = usize>) {
        let (domains, k) = (self.tasks.domains(), self.tasks.plan().block);
        for b in phase {
            if owned_block(ranks, domains, b, k) {
                for d in domains.domains_of_block(b, k) {
                    ranks.remember(domains.rows(d), self.view);
                }
            }
        }
    }

    /// One phase of a sweep of blocks' colours: this rank's blocks of
    /// `phase`, each block's record kept at its first domain, then the
    /// exchange.
    fn blocks(
        &self,
        ranks: &mut Ranks,
        records: &mut [SweepRecord],
        colour: usize,
        phase: impl Iterator<Item = usize> + Clone + Send,
    ) {
        let (domains, k) = (self.tasks.domains(), self.tasks.plan().block);
        let first = |b: usize| {
            domains
                .domains_of_block(b, k)
                .next()
                .expect("a block has a domain")
        };
        self.remember_blocks(ranks, phase.clone());
        let run_block = |b: usize| {
            let mut record = SweepRecord::default();
            for d in domains.domains_of_block(b, k) {
                // SAFETY: domain `d` belongs to block `b` alone, and each
                // block runs once per sweep: nothing else holds its extra.
                let extra = unsafe { self.extras.get(d) };
                let beside = Beside::Blocks {
                    domains,
                    block: k,
                    of: b,
                    colour,
                };
                (self.visit)(
                    &mut self.tasks.task(d, &mut record, f64::INFINITY, beside),
                    extra,
                );
            }
            (first(b), record)
        };
        {
            let owner: &Ranks = ranks;
            let mine = |b: &usize| owned_block(owner, domains, *b, k);
            let lent = Lent::of(records);
            let store = |(d, record): (usize, SweepRecord)| {
                // SAFETY: `d` is the first domain of one block of this
                // phase, each run once: no other reference to its record.
                unsafe { *lent.get(d) = record };
            };
            match self.crew {
                Some(crew) => {
                    // With a crew the blocks run side by side: the phase is
                    // every block of the colour.
                    let blocks = domains.blocks_per_side(k).pow(2);
                    crew.for_each(blocks, &|b| {
                        if domains.block_colour(b, k) == colour && mine(&b) {
                            store(run_block(b));
                        }
                    });
                }
                None => phase.clone().filter(mine).map(run_block).for_each(store),
            }
        }
        ranks.send(self.view, phase.map(&first), records);
        ranks.receive(self.view, records);
    }
}

/// Whether this rank runs every domain of block `b` (of `k x k` domains);
/// a block shared by two ranks is refused (the ownership units are whole
/// blocks, `Ranks::along_curve`).
fn owned_block(ranks: &Ranks, domains: &Domains, b: usize, k: usize) -> bool {
    let mut owners = domains.domains_of_block(b, k).map(|d| ranks.owner(d));
    let owner = owners.next().expect("a block has a domain");
    assert!(
        owners.all(|o| o == owner),
        "block {b} of {k} x {k} domains spans two ranks: the ownership units are smaller than the blocks"
    );
    owner == ranks.rank()
}
