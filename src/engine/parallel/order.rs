//! The order of a sweep's domains and who runs them: the domains' colours
//! (`sweep_colours`) or the colours of blocks of domains (`sweep_blocks`,
//! MODEL.md "Sweep order"), and the task of each domain.

use glam::DVec2;

use super::crew::{Lent, fold_items};
use super::task::{Beside, DomainTask};
use super::{Plan, SweepView};
use crate::engine::domains::{Domains, SweepRecord};

/// The domains of each colour in turn, concurrently when the plan says so,
/// each task writing its own domain's record.
pub(super) fn sweep_colours<E: Send>(
    tasks: &TaskFactory,
    records: &mut [SweepRecord],
    extras: &mut [E],
    visit: &(impl Fn(&mut DomainTask, &mut E) + Sync),
) {
    let domains = tasks.domains;
    for colour in 0..4 {
        let range = domains.colour(colour);
        let (earlier, this_and_later) = records.split_at_mut(range.start);
        // The neighbours already swept in this sweep are of earlier
        // colours, whose indices come before this colour's.
        let earlier: &[SweepRecord] = earlier;
        // The rows of this colour's domains: contiguous, as the domains are
        // numbered colour by colour.
        let colour_rows = match range.is_empty() {
            true => 0..0,
            false => domains.rows(range.start).start..domains.rows(range.end - 1).end,
        };
        let run = |d: usize, record: &mut SweepRecord, extra: &mut E| {
            let earlier_longest_um = domains
                .neighbourhood(d)
                .filter(|&k| k < range.start)
                .map(|k| earlier[k].longest_move_um)
                .fold(0.0, f64::max);
            let beside = Beside::Rows(colour_rows.clone());
            visit(
                &mut tasks.task(d, record, earlier_longest_um, beside),
                extra,
            );
        };
        let records = &mut this_and_later[..range.len()];
        let extras = &mut extras[range.clone()];
        let first = range.start;
        match tasks.plan.crew {
            Some(crew) => {
                let (records, extras) = (Lent::of(records), Lent::of(extras));
                crew.for_each(range.len(), &|k| {
                    // SAFETY: the crew runs each item `k` once.
                    let (record, extra) = unsafe { (records.get(k), extras.get(k)) };
                    run(first + k, record, extra);
                });
            }
            None => {
                for (k, (record, extra)) in records.iter_mut().zip(extras.iter_mut()).enumerate() {
                    run(first + k, record, extra);
                }
            }
        }
    }
}

/// The blocks of `plan.block x plan.block` domains of each colour in turn,
/// concurrently when the plan says so; a block's domains one after another
/// in index order. Each block's tasks write one record of the block's own,
/// and the records of a colour's blocks are merged (sums, maxima) into
/// `records[0]` after the colour. Only for sweeps not counted in the drift:
/// no certificate is consulted, and an unbounded drift makes sure none
/// would cover a move.
pub(super) fn sweep_blocks<E: Send>(
    tasks: &TaskFactory,
    records: &mut [SweepRecord],
    extras: &mut [E],
    visit: &(impl Fn(&mut DomainTask, &mut E) + Sync),
) {
    let (domains, k) = (tasks.domains, tasks.plan.block);
    let lent = Lent::of(extras);
    let blocks = domains.blocks_per_side(k).pow(2);
    for colour in 0..4 {
        let run_block = |b: usize| {
            let mut record = SweepRecord::default();
            for d in domains.domains_of_block(b, k) {
                // SAFETY: domain `d` belongs to block `b` alone, and each block
                // runs once per sweep, so nothing else holds its extra.
                let extra = unsafe { lent.get(d) };
                let beside = Beside::Blocks {
                    domains,
                    block: k,
                    of: b,
                    colour,
                };
                visit(
                    &mut tasks.task(d, &mut record, f64::INFINITY, beside),
                    extra,
                );
            }
            record
        };
        let of_colour = |&b: &usize| domains.block_colour(b, k) == colour;
        // The merge is sums and maxima: the same in any order, and a
        // default record (a block of another colour) changes nothing.
        let merged = fold_items(
            tasks.plan.crew,
            blocks,
            |b| match of_colour(&b) {
                true => run_block(b),
                false => SweepRecord::default(),
            },
            merge,
        );
        records[0].merge(&merged);
    }
}

/// Two records merged into one.
fn merge(mut a: SweepRecord, b: SweepRecord) -> SweepRecord {
    a.merge(&b);
    a
}

/// Builds the task of each domain of one sweep.
pub(super) struct TaskFactory<'f, 'v, 'a> {
    domains: &'f Domains,
    view: &'v SweepView<'a>,
    plan: &'f Plan<'f>,
    /// How far a task's writes may lie from its home square, um: the
    /// allowance plus the reach allowed by the blocks coloured.
    region: DVec2,
    /// Square of the declared reach (with a rounding margin), um^2.
    reach_squared_um2: f64,
}

impl<'f, 'v, 'a> TaskFactory<'f, 'v, 'a> {
    pub(super) fn new(domains: &'f Domains, view: &'v SweepView<'a>, plan: &'f Plan<'f>) -> Self {
        // A reach a hair longer than declared: the rounding of `from + step`,
        // relative to the step and absolute to the position (1e-6 um, far inside
        // the two cells by which the regions of one colour stay apart).
        let reach = plan.reach_um * (1.0 + 1e-9) + 1e-6;
        let allowance = domains.allowance_um();
        Self {
            domains,
            view,
            plan,
            region: DVec2::splat(allowance + domains.reach_allowance_um(plan.block)),
            reach_squared_um2: reach * reach,
        }
    }

    /// The decomposition the tasks are of.
    pub(super) fn domains(&self) -> &'f Domains {
        self.domains
    }

    /// How the sweep runs.
    pub(super) fn plan(&self) -> &'f Plan<'f> {
        self.plan
    }

    /// The task of domain `d`, lent a record to write.
    pub(super) fn task<'t>(
        &'t self,
        d: usize,
        record: &'t mut SweepRecord,
        earlier_longest_um: f64,
        beside: Beside<'t>,
    ) -> DomainTask<'t, 'a> {
        let (lo, hi) = self.domains.home(d);
        DomainTask {
            view: self.view,
            rows: self.domains.rows(d),
            record,
            home: self.domains.home_with_allowance(d),
            earlier_longest_um,
            completed_drift_um: self.plan.drift_um.get(d).copied().unwrap_or(0.0),
            concurrent: self.plan.concurrent.is_some(),
            reach_squared_um2: self.reach_squared_um2,
            region: (lo - self.region, hi + self.region),
            beside,
        }
    }
}
