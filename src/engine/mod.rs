//! The engine room: what makes a tick fast and lets one repeat use every
//! core, with no rule of the model in it (those are in `systems/`).
//!
//! * [`grid`]: the spatial grid, one particle per cell: its geometry, the
//!   overlap scans, the capillary ring walk and the occupancy views;
//! * [`domains`]: the 2 x 2 checkerboard of square domains, the rows grouped
//!   by domain, and the per-domain tallies of a sweep;
//! * [`clearance`]: the clearance certificates that let a move skip its
//!   overlap scan;
//! * `parallel` (private to the crate): the sweep of a moving system over the
//!   domains, one colour at a time, concurrently where the decomposition
//!   keeps the domains apart and the rows are grouped
//!   ([`domains::Grouped`]). Its `unsafe` code is reachable only through one
//!   safe entry point, `parallel::sweep`, which computes the halo itself
//!   from what the sweep declares it will do (`parallel::Reach`) and refuses
//!   any update that goes farther. Outside the crate there is no way in:
//!
//!   ```compile_fail,E0603
//!   use deposit::engine::parallel::sweep;
//!   ```
//!
//! Each update goes through a [`DomainTask`], whose row tokens the compiler
//! checks: a task writes only the [`OwnRow`]s it hands out, and reads only
//! those and the [`SeenRow`]s its scans found within the declared reach.
//! These types are public so that what they refuse can be shown here; only
//! the crate's sweep makes a task. A moving system's update, as the systems
//! write it:
//!
//! ```no_run
//! use deposit::engine::DomainTask;
//! use deposit::model::components::ColourState;
//!
//! fn pin_greens(task: &mut DomainTask) {
//!     for row in task.rows() {
//!         if task.state(row) == ColourState::Green {
//!             task.set_state(row, ColourState::Red);
//!             task.uncertify(row);
//!         }
//!     }
//! }
//! ```
//!
//! A row is no number: writing row 0's certificate from any task (the probe
//! that once let 48 concurrent tasks write it) does not compile,
//!
//! ```compile_fail,E0308
//! fn write_row_zero(task: &mut deposit::engine::DomainTask) {
//!     task.uncertify(0);
//! }
//! ```
//!
//! nor can a token be made by hand,
//!
//! ```compile_fail,E0451
//! fn forge(task: &mut deposit::engine::DomainTask) {
//!     let row = deposit::engine::OwnRow { row: 0, brand: std::marker::PhantomData };
//!     task.uncertify(row);
//! }
//! ```
//!
//! nor carried from the task that owns it to another (each task's tokens
//! carry its own lifetime),
//!
//! ```compile_fail
//! use deposit::engine::DomainTask;
//!
//! fn hand_over<'a, 'b>(owner: &mut DomainTask<'a, '_>, other: &mut DomainTask<'b, '_>) {
//!     let row = owner.rows().next().unwrap();
//!     other.uncertify(row);
//! }
//! ```
//!
//! nor kept beyond the task, for a later one to use,
//!
//! ```compile_fail
//! use std::sync::Mutex;
//! use deposit::engine::{DomainTask, OwnRow};
//!
//! fn stash<'s>(kept: &'s Mutex<Option<OwnRow<'s>>>) -> impl Fn(&mut DomainTask) + 's {
//!     move |task| *kept.lock().unwrap() = task.rows().next()
//! }
//! ```
//!
//! and a row read must be one the task owns or has seen:
//!
//! ```compile_fail,E0277
//! fn read_any(task: &deposit::engine::DomainTask) -> glam::DVec2 {
//!     task.position(5usize)
//! }
//! ```
//!
//! [`domains::ranks`] shares one repeat's domains out over several MPI ranks (the
//! feature `mpi`): the sweep runs this rank's domains of each phase and
//! exchanges the rows they changed, so every rank holds what one process
//! would.
//!
//! Every result is the same on any number of threads and ranks (MODEL.md
//! "Sweep order"); only the speed depends on them.

// A struct of the engine is all private or all public: a mix (the old
// `Domains`) hid a soundness hole behind fields anyone could write. (Not yet
// crate-wide: `model::contact_line` and `scene::load` mix them.)
#![deny(clippy::partial_pub_fields)]

pub mod clearance;
pub mod domains;
pub mod grid;
pub(crate) mod parallel;

pub use parallel::{CertifiedOutcome, DomainTask, OwnRow, OwnRows, SeenRow};
