//! The crew: the threads that run the domains of one colour side by side,
//! kept for the whole run. A sweep hands the crew one colour at a time
//! ([`Crew::for_each`]); each thread takes the domains of its own
//! contiguous share in order, then helps the others from the far end of
//! theirs, and the colour ends when every member is done. Contiguous shares
//! matter: the rows (and cells) of neighbouring domains lie side by side in
//! memory, and domains dealt out one by one in turn put two threads on the
//! cache lines at every boundary (measured: 11% slower on two threads than a
//! rayon fork-join, against 7% faster with shares). Between colours (and
//! between the systems of a tick) the members wait spinning for [`SPIN`],
//! then sleep until the next colour: a tick costs a few atomic operations
//! per colour instead of a fork-join of the thread pool, and an
//! oversubscribed machine (MPI tests put several ranks on each core) is not
//! kept busy by members with nothing to do.
//!
//! Which member runs which domain changes from run to run; what a domain's
//! task computes does not (the tasks of one colour touch disjoint rows,
//! `super`'s module comment), so the bytes are those of one thread.

use std::cell::UnsafeCell;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering::SeqCst};
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

/// How long a member spins for the next colour before it sleeps: longer
/// than the serial work between two sweeps of a tick at the paper's size
/// (tens of microseconds), short enough that members of an idle run cost
/// little CPU.
const SPIN: Duration = Duration::from_micros(200);

/// A job of one colour: the work of item `i`, borrowed for the call of
/// [`Crew::for_each`] that published it.
type Job = *const (dyn Fn(usize) + Sync);

/// What the caller and the members share.
struct Shared {
    /// Bumped by every new colour (and by the end of the crew).
    epoch: AtomicU64,
    /// The colour's work; written by the caller before it bumps `epoch`,
    /// read by members after they see the bump.
    job: UnsafeCell<Option<Job>>,
    /// Each thread's share of the colour's items (the caller's first).
    shares: Vec<Share>,
    /// Members still working on the colour.
    busy: AtomicUsize,
    /// Raised when an item panicked on a member.
    panicked: AtomicBool,
    /// Raised when the crew is dropped.
    stop: AtomicBool,
    /// Members asleep, and what wakes them.
    sleepers: AtomicUsize,
    lock: Mutex<()>,
    wake: Condvar,
}

// SAFETY: `job` is written only by the caller while no member reads it (all
// members finished the last colour, `busy == 0`, and wait for the next
// epoch); members read it only after the epoch bump that follows the write.
unsafe impl Sync for Shared {}
// SAFETY: the job pointer is only dereferenced under the same protocol.
unsafe impl Send for Shared {}

/// Threads kept for the run, which run the items of a colour with the
/// caller: a resource of a world swept on several threads.
#[derive(bevy_ecs::prelude::Resource)]
pub struct Crew {
    shared: Arc<Shared>,
    members: Vec<std::thread::JoinHandle<()>>,
}

impl std::fmt::Debug for Crew {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Crew({} threads)", self.threads())
    }
}

impl Crew {
    /// A crew of `threads` (the caller counts as one: `threads - 1` new
    /// threads; one thread runs everything itself).
    pub fn new(threads: usize) -> Self {
        let shared = Arc::new(Shared {
            epoch: AtomicU64::new(0),
            job: UnsafeCell::new(None),
            shares: (0..threads.max(1)).map(|_| Share::default()).collect(),
            busy: AtomicUsize::new(0),
            panicked: AtomicBool::new(false),
            stop: AtomicBool::new(false),
            sleepers: AtomicUsize::new(0),
            lock: Mutex::new(()),
            wake: Condvar::new(),
        });
        let members = (1..threads.max(1))
            .map(|k| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("deposit-crew-{k}"))
                    .spawn(move || serve(&shared, k))
                    .expect("a thread of the crew")
            })
            .collect();
        Self { shared, members }
    }

    /// Threads that run a colour, the caller's included.
    pub fn threads(&self) -> usize {
        self.members.len() + 1
    }

    /// Runs `work(i)` for every `i` in `0..items`, on the members and the
    /// caller, and returns when all are done. A panic of an item on a
    /// member is raised again here, once the others are done.
    pub fn for_each(&self, items: usize, work: &(dyn Fn(usize) + Sync)) {
        if self.members.is_empty() || items <= 1 {
            (0..items).for_each(work);
            return;
        }
        let shared = &*self.shared;
        // SAFETY: the lifetime is erased for the members; `work` outlives
        // every use, as this function returns only when `busy` is 0, after
        // the last member's last call (and members never read `job`
        // between colours).
        let job: Job = unsafe { std::mem::transmute::<&(dyn Fn(usize) + Sync), Job>(work) };
        // SAFETY: no member reads `job` now (the last colour ended with
        // `busy == 0`; the next epoch is not yet published).
        unsafe { *shared.job.get() = Some(job) };
        let threads = shared.shares.len();
        for (t, share) in shared.shares.iter().enumerate() {
            share.set(t * items / threads, (t + 1) * items / threads);
        }
        shared.busy.store(self.members.len(), SeqCst);
        shared.epoch.fetch_add(1, SeqCst);
        wake_sleepers(shared);
        // The members may still hold `work` when an item of the caller's
        // panics: they are waited for before the panic goes on.
        let ran =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| claim_all(shared, 0, work)));
        wait_until_done(shared);
        let member_panicked = shared.panicked.swap(false, SeqCst);
        if let Err(panic) = ran {
            std::panic::resume_unwind(panic);
        }
        if member_panicked {
            panic!("a domain's task panicked on a thread of the crew (its message is above)");
        }
    }
}

/// `work(k, a_k, b_k)` on the `k`-th chunks of `chunk` rows of `a` and of
/// `b` (`b` empty, or as long as `a`: an empty `b` gives empty chunks),
/// side by side on `crew` (one after another without one), the results
/// combined by `add`. `add` must not care about the order (sums of
/// integers): which thread runs which chunk, and so the order of the
/// combining, changes from run to run.
pub fn map_chunks<A: Send, B: Send, R: Default + Send>(
    crew: Option<&Crew>,
    (a, b): (&mut [A], &mut [B]),
    chunk: usize,
    work: impl Fn(usize, &mut [A], &mut [B]) -> R + Sync,
    add: impl Fn(R, R) -> R + Sync,
) -> R {
    assert!(chunk > 0 && (b.is_empty() || b.len() == a.len()));
    let rows = a.len();
    let chunks = rows.div_ceil(chunk);
    let (a, b) = (Lent::of(a), Lent::of(b));
    let of = |k: usize| {
        let range = k * chunk..rows.min((k + 1) * chunk);
        let b_range = match b.1 {
            0 => 0..0,
            _ => range.clone(),
        };
        // SAFETY: the chunks of one call are disjoint and each runs once.
        unsafe { work(k, a.rows(range), b.rows(b_range)) }
    };
    fold_items(crew, chunks, of, add)
}

/// `work(i)` for every `i` in `0..items`, side by side on `crew` (one after
/// another without one), the results combined by `add` from
/// `R::default()`. `add` must not care about the order (sums of integers,
/// maxima): which thread runs which item, and so the order of the
/// combining, changes from run to run.
pub(super) fn fold_items<R: Default + Send>(
    crew: Option<&Crew>,
    items: usize,
    work: impl Fn(usize) -> R + Sync,
    add: impl Fn(R, R) -> R + Sync,
) -> R {
    match crew {
        Some(crew) if crew.threads() > 1 => {
            let total = Mutex::new(R::default());
            crew.for_each(items, &|i| {
                let result = work(i);
                let mut total = total.lock().unwrap_or_else(|e| e.into_inner());
                *total = add(std::mem::take(&mut *total), result);
            });
            total.into_inner().unwrap_or_else(|e| e.into_inner())
        }
        _ => (0..items).map(work).fold(R::default(), &add),
    }
}

impl Drop for Crew {
    fn drop(&mut self) {
        self.shared.stop.store(true, SeqCst);
        self.shared.epoch.fetch_add(1, SeqCst);
        {
            let _guard = self.shared.lock.lock().unwrap_or_else(|e| e.into_inner());
            self.shared.wake.notify_all();
        }
        for member in self.members.drain(..) {
            let _ = member.join();
        }
    }
}

/// Wakes the members that sleep (taking the lock, so that none is between
/// its last look at the epoch and its wait).
fn wake_sleepers(shared: &Shared) {
    if shared.sleepers.load(SeqCst) > 0 {
        let _guard = shared.lock.lock().unwrap_or_else(|e| e.into_inner());
        shared.wake.notify_all();
    }
}

/// One thread's share of a colour's items, `front..back`: its owner takes
/// them from the front, the others (once their own are done) from the back.
/// One word, so that both ends move by compare-and-swap; a cache line of
/// its own, so that two owners' claims do not contend.
#[derive(Default)]
#[repr(align(128))]
struct Share(AtomicU64);

impl Share {
    fn set(&self, front: usize, back: usize) {
        self.0.store((back as u64) << 32 | front as u64, SeqCst);
    }

    /// The front item, if any is left (`from_back`: the back one).
    fn take(&self, from_back: bool) -> Option<usize> {
        let mut word = self.0.load(SeqCst);
        loop {
            let (front, back) = (word & 0xFFFF_FFFF, word >> 32);
            if front >= back {
                return None;
            }
            let (taken, next) = match from_back {
                false => (front, (back << 32) | (front + 1)),
                true => (back - 1, ((back - 1) << 32) | front),
            };
            match self.0.compare_exchange_weak(word, next, SeqCst, SeqCst) {
                Ok(_) => return Some(taken as usize),
                Err(now) => word = now,
            }
        }
    }
}

/// Runs thread `me`'s share of the colour's items, then what is left of
/// the others' from their backs.
fn claim_all(shared: &Shared, me: usize, work: &(dyn Fn(usize) + Sync)) {
    let shares = &shared.shares;
    while let Some(i) = shares[me].take(false) {
        work(i);
    }
    for other in (me + 1..shares.len()).chain(0..me) {
        while let Some(i) = shares[other].take(true) {
            work(i);
        }
    }
}

/// Waits for the members' last items: spinning (they are at work), then
/// yielding the core (an oversubscribed machine may have parked one).
fn wait_until_done(shared: &Shared) {
    let mut spins = 0u32;
    while shared.busy.load(SeqCst) > 0 {
        match spins < 1 << 12 {
            true => std::hint::spin_loop(),
            false => std::thread::yield_now(),
        }
        spins = spins.saturating_add(1);
    }
}

/// Member `me`'s life: wait for a colour, run its share and help with the
/// rest, report done.
fn serve(shared: &Shared, me: usize) {
    let mut seen = 0;
    loop {
        seen = next_epoch(shared, seen);
        if shared.stop.load(SeqCst) {
            return;
        }
        // SAFETY: written before the epoch bump just seen, and not again
        // until this member reports done.
        let job = unsafe { (*shared.job.get()).expect("a published colour") };
        // SAFETY: the caller of `for_each` keeps the work alive until every
        // member reports done.
        let work = unsafe { &*job };
        let ran =
            std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| claim_all(shared, me, work)));
        if ran.is_err() {
            // The rest of the colour's items are left to the others; the
            // caller raises the panic once all are done.
            shared.panicked.store(true, SeqCst);
        }
        shared.busy.fetch_sub(1, SeqCst);
    }
}

/// The epoch after `seen`: spun for up to [`SPIN`], then slept for.
fn next_epoch(shared: &Shared, seen: u64) -> u64 {
    let started = Instant::now();
    let mut spins = 0u32;
    loop {
        let now = shared.epoch.load(SeqCst);
        if now != seen {
            return now;
        }
        std::hint::spin_loop();
        spins = spins.wrapping_add(1);
        if spins.is_multiple_of(64) && started.elapsed() > SPIN {
            break;
        }
    }
    let mut guard = shared.lock.lock().unwrap_or_else(|e| e.into_inner());
    shared.sleepers.fetch_add(1, SeqCst);
    while shared.epoch.load(SeqCst) == seen {
        guard = shared.wake.wait(guard).unwrap_or_else(|e| e.into_inner());
    }
    shared.sleepers.fetch_sub(1, SeqCst);
    shared.epoch.load(SeqCst)
}

/// Per-domain values lent to the items of one colour, each element to the
/// one item that runs it.
pub(super) struct Lent<'a, T>(*mut T, usize, std::marker::PhantomData<&'a mut [T]>);

// SAFETY: each element is reached only through the one item (a domain or a
// block) that holds it, so no two threads touch the same element.
unsafe impl<T: Send> Sync for Lent<'_, T> {}

impl<'a, T> Lent<'a, T> {
    /// The elements of `values`, lent for as long as the borrow.
    pub(super) fn of(values: &'a mut [T]) -> Self {
        Self(values.as_mut_ptr(), values.len(), std::marker::PhantomData)
    }

    /// # Safety
    ///
    /// No other reference to element `d` while the result lives.
    #[allow(
        clippy::mut_from_ref,
        reason = "each element is lent to one item alone (the caller's promise)"
    )]
    pub(super) unsafe fn get(&self, d: usize) -> &mut T {
        assert!(d < self.1);
        // SAFETY: in bounds; exclusive by the caller's promise.
        unsafe { &mut *self.0.add(d) }
    }

    /// # Safety
    ///
    /// No other reference to an element of `range` while the result lives.
    #[allow(
        clippy::mut_from_ref,
        reason = "each range is lent to one item alone (the caller's promise)"
    )]
    unsafe fn rows(&self, range: std::ops::Range<usize>) -> &mut [T] {
        assert!(range.start <= range.end && range.end <= self.1);
        // SAFETY: in bounds; exclusive by the caller's promise.
        unsafe { std::slice::from_raw_parts_mut(self.0.add(range.start), range.len()) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::AtomicU32;

    #[test]
    fn every_item_runs_once_on_any_crew() {
        for threads in 1..=4 {
            let crew = Crew::new(threads);
            for items in [0, 1, 2, 7, 100] {
                let runs: Vec<AtomicU32> = (0..items).map(|_| AtomicU32::new(0)).collect();
                crew.for_each(items, &|i| {
                    runs[i].fetch_add(1, SeqCst);
                });
                assert!(
                    runs.iter().all(|r| r.load(SeqCst) == 1),
                    "{threads} threads, {items} items"
                );
            }
        }
    }

    #[test]
    fn colours_follow_each_other_after_the_members_slept() {
        // Each colour reads what the last one wrote: a colour that began
        // before the last ended would read a stale sum.
        let crew = Crew::new(3);
        let sum = AtomicU64::new(0);
        for colour in 0..50u64 {
            crew.for_each(10, &|_| {
                // Long items: a colour ended before its last item would
                // be seen here.
                std::thread::sleep(Duration::from_micros(100));
                sum.fetch_add(colour + 1, SeqCst);
            });
            let after = colour + 1;
            assert_eq!(
                sum.load(SeqCst),
                after * (after + 1) / 2 * 10,
                "colour {colour}"
            );
            if colour % 10 == 0 {
                // Long enough for every member to fall asleep.
                std::thread::sleep(SPIN * 5);
            }
        }
    }

    #[test]
    fn chunks_cover_the_rows_once_and_their_results_add_up() {
        for threads in [1, 3] {
            let crew = Crew::new(threads);
            let mut a: Vec<u64> = (0..1000).collect();
            let mut b = vec![0u8; 1000];
            let total = map_chunks(
                Some(&crew),
                (&mut a, &mut b),
                64,
                |k, a, b| {
                    assert!(a.len() <= 64 && a.len() == b.len());
                    assert_eq!(a[0], 64 * k as u64);
                    a.iter_mut().for_each(|x| *x *= 2);
                    b.iter_mut().for_each(|x| *x += 1);
                    a.len()
                },
                |x, y| x + y,
            );
            assert_eq!(total, 1000);
            assert!(a.iter().enumerate().all(|(i, &x)| x == 2 * i as u64));
            assert!(b.iter().all(|&x| x == 1));
            // An empty second column gives empty chunks.
            let count = map_chunks(
                Some(&crew),
                (&mut a, &mut [0u8; 0][..]),
                64,
                |_, _, b| b.len(),
                |x, y| x + y,
            );
            assert_eq!(count, 0);
        }
    }

    #[test]
    fn a_panic_on_a_member_reaches_the_caller_and_the_crew_goes_on() {
        let crew = Crew::new(2);
        let caught = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
            // Every item panics: whichever thread claims one, the panic
            // reaches the caller.
            crew.for_each(8, &|i| panic!("item {i} refused"));
        }));
        assert!(caught.is_err());
        let runs = AtomicU32::new(0);
        crew.for_each(8, &|_| {
            runs.fetch_add(1, SeqCst);
        });
        assert_eq!(runs.load(SeqCst), 8);
    }
}
