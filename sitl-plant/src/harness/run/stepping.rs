//! The crew that flies the vehicles' part of each step on several threads.
//!
//! The vehicles are cut into small chunks, and every step each thread claims chunks until
//! none is left, the calling thread included: first from its own contiguous group (so a
//! vehicle's state stays in one core's cache from step to step), then from the others'.
//! The calling thread therefore never waits for a thread that has not shown up (on a
//! shared machine a worker is often descheduled for a whole time slice): it flies the
//! remaining chunks itself and waits only for chunks already being flown. A pool that
//! hands each thread a fixed share and joins them all every step (one barrier per 1 ms
//! step) ran slower than one thread whenever the machine was busy. Workers live for the
//! whole run and spin between steps through the step's serial part (tens of µs), then
//! sleep until the next step.
//!
//! Which thread flies a vehicle never changes what it computes: each item's work reads only
//! the item and the step's shared data, so the results are bit-for-bit the serial ones.
//!
//! Each item's work returns a small report (for the vehicles: the next fix and the metric
//! sample), kept beside its chunk's items in one contiguous array: the stepping thread reads
//! the reports of a step in a few sequential cache lines per chunk, where reading them out
//! of the items themselves (kilobytes apart, and on two threads half of them in the other
//! core's cache) missed the cache once or twice per item.

use super::claims::{Claim, Line};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Condvar, Mutex, MutexGuard, RwLock, RwLockReadGuard, RwLockWriteGuard};

/// Idle checks the stepping thread makes, waiting for the chunks still in flight, before
/// it yields its core (≈ 14 µs at ≈ 14 ns a check: on a busy machine the worker it waits
/// for may need that core).
const SPINS: u32 = 1_000;

/// Idle checks a worker makes between steps before it sleeps (≈ 0.3 ms): longer than the
/// step's serial part, so a worker is awake when the next step starts. With a few µs of
/// spinning and yielding, a worker slept through half the steps of an N = 300 run (13,186
/// sleeps in 24,000 steps, each a wake-up system call on the stepping thread and a late
/// start); with this, 655. It does not yield either: whenever another process is waiting
/// for the core, a yield hands it over, and the worker misses the step's start.
const WORKER_SPINS: u32 = 20_000;

/// What a crew's threads share: the items in chunks, the step's data, the claim counter.
pub(super) struct Crew<'j, T, S, O> {
    job: Job<'j, T, S, O>,
    chunks: Vec<Chunk<T, O>>,
    chunk_len: usize,
    step: RwLock<S>,
    /// Per group of chunks (one group per thread), one word ([`Claim`]): the step, the
    /// chunks its owner has claimed from the front and those other threads have claimed
    /// from the back, so a thread still looking at an earlier step can never claim a chunk
    /// of this one.
    claims: Vec<Line<AtomicU64>>,
    /// Chunks per group.
    group_len: usize,
    /// The step under way, set once the claims are: what idle workers watch.
    number: Line<AtomicU64>,
    /// Chunks flown this step (each thread adds its count when it has no more to claim).
    done: Line<AtomicUsize>,
    sleep: (Mutex<()>, Condvar),
    sleepers: AtomicUsize,
    stop: AtomicBool,
    panicked: AtomicBool,
}

/// The work of one item: item, its index, the step's data; returns the item's report.
pub(super) type Job<'a, T, S, O> = &'a (dyn Fn(&mut T, usize, &S) -> O + Sync);

/// Some consecutive items and their reports, `reports[p][k]` being `items[k]`'s of the
/// last step of parity `p`: while the crew flies a step and writes its reports, the
/// stepping thread can read the step before's under their own lock
/// ([`Crew::each_report_before`]).
struct Chunk<T, O> {
    items: Mutex<Vec<T>>,
    reports: [Mutex<Vec<O>>; 2],
}

fn lock<X>(m: &Mutex<X>) -> MutexGuard<'_, X> {
    m.lock().unwrap_or_else(|p| p.into_inner())
}

impl<'j, T: Send, S: Send + Sync, O: Send> Crew<'j, T, S, O> {
    /// Runs `body` with a crew of `threads` (≥ 1, the calling thread one of them) over
    /// `items`, each step's work per item being `job`; `reports` are the items' reports
    /// before the first step, one per item.
    pub(super) fn run<R>(
        items: Vec<T>,
        reports: Vec<O>,
        step: S,
        threads: usize,
        job: Job<'j, T, S, O>,
        body: impl FnOnce(&Crew<'j, T, S, O>) -> R,
    ) -> R {
        assert_eq!(items.len(), reports.len(), "one report per item");
        let threads = threads.max(1);
        // Many small chunks per thread, so a thread that falls behind leaves work to the
        // others, and the step ends at most a few vehicles after the first thread runs out
        // of chunks: with 16 chunks of 19 (N = 300) the other thread was still flying half
        // a chunk on average, ≈ 12 µs of an ≈ 220 µs step.
        let chunk_len = if threads == 1 {
            items.len().max(1)
        } else {
            items.len().div_ceil(threads * 32).max(4)
        }
        .max(items.len().div_ceil(Claim::MAX_CHUNKS));
        let group_len = items.len().div_ceil(chunk_len).div_ceil(threads).max(1);
        let mut chunks = Vec::new();
        let mut items = items.into_iter().peekable();
        let mut reports = reports.into_iter();
        while items.peek().is_some() {
            let first: Vec<O> = reports.by_ref().take(chunk_len).collect();
            chunks.push(Chunk {
                items: Mutex::new(items.by_ref().take(chunk_len).collect()),
                // Step 0 (before the first) is even; the first step's go to the odd side.
                reports: [Mutex::new(first), Mutex::new(Vec::new())],
            });
        }
        let crew = Crew {
            job,
            chunks,
            chunk_len,
            step: RwLock::new(step),
            claims: (0..threads).map(|_| Line(AtomicU64::new(0))).collect(),
            group_len,
            number: Line(AtomicU64::new(0)),
            done: Line(AtomicUsize::new(0)),
            sleep: (Mutex::new(()), Condvar::new()),
            sleepers: AtomicUsize::new(0),
            stop: AtomicBool::new(false),
            panicked: AtomicBool::new(false),
        };
        std::thread::scope(|scope| {
            for me in 1..threads {
                let crew = &crew;
                scope.spawn(move || crew.work(me));
            }
            let _stop = StopOnDrop(&crew);
            body(&crew)
        })
    }

    /// The step's data, to change between steps.
    pub(super) fn step_mut(&self) -> RwLockWriteGuard<'_, S> {
        self.step.write().unwrap_or_else(|p| p.into_inner())
    }

    fn step_ref(&self) -> RwLockReadGuard<'_, S> {
        self.step.read().unwrap_or_else(|p| p.into_inner())
    }

    /// Calls `f` on every item in order, with its index (between steps).
    pub(super) fn each(&self, mut f: impl FnMut(usize, &mut T)) {
        let Ok(()) = self.try_each(|i, item| {
            f(i, item);
            Ok::<(), std::convert::Infallible>(())
        });
    }

    /// Calls `f` on every item in order, with its index, until it fails.
    pub(super) fn try_each<E>(
        &self,
        mut f: impl FnMut(usize, &mut T) -> Result<(), E>,
    ) -> Result<(), E> {
        for (c, chunk) in self.chunks.iter().enumerate() {
            for (k, item) in lock(&chunk.items).iter_mut().enumerate() {
                f(c * self.chunk_len + k, item)?;
            }
        }
        Ok(())
    }

    /// Calls `f` on every item's last report in order (between steps).
    pub(super) fn each_report(&self, f: impl FnMut(&O)) {
        self.reports_of(self.number.load(Ordering::Relaxed), f);
    }

    /// Calls `f` on every item's report of the step before the last one started, in order:
    /// during a step (in [`Crew::step_with`]'s `first`), the step before's.
    pub(super) fn each_report_before(&self, f: impl FnMut(&O)) {
        let number = self.number.load(Ordering::Relaxed);
        self.reports_of(number.saturating_sub(1), f);
    }

    fn reports_of(&self, number: u64, mut f: impl FnMut(&O)) {
        let side = (number % 2) as usize;
        for chunk in &self.chunks {
            lock(&chunk.reports[side]).iter().for_each(&mut f);
        }
    }

    /// Does the job on every item, on every thread of the crew, and returns when all is
    /// done.
    ///
    /// # Panics
    /// If a worker panicked in the job.
    #[cfg(test)]
    pub(super) fn step(&self) {
        self.step_with(|| ());
    }

    /// [`Crew::step`], the calling thread doing `first` (work that reads nothing the job
    /// writes) while the other threads start on the items, before it joins them: serial
    /// work of the caller's overlapped with the step.
    ///
    /// # Panics
    /// If a worker panicked in the job.
    pub(super) fn step_with(&self, first: impl FnOnce()) {
        self.done.store(0, Ordering::Relaxed);
        let number = self.number.load(Ordering::Relaxed) + 1;
        for claim in &self.claims {
            claim.store(Claim::start(number), Ordering::SeqCst);
        }
        // After the claims: a worker that sees the new step sees it in every group.
        self.number.store(number, Ordering::SeqCst);
        if self.sleepers.load(Ordering::SeqCst) > 0 {
            let _g = lock(&self.sleep.0);
            self.sleep.1.notify_all();
        }
        first();
        self.fly(number, 0);
        let mut spins = 0u32;
        while self.done.load(Ordering::Acquire) < self.chunks.len() {
            assert!(
                !self.panicked.load(Ordering::Relaxed),
                "a stepping thread panicked"
            );
            spins = spins.saturating_add(1);
            if spins < SPINS {
                std::hint::spin_loop();
            } else {
                std::thread::yield_now();
            }
        }
    }

    /// Claims and flies chunks of step `number` until none is left, thread `me`'s own
    /// group first. The step's data is locked for reading once, and the chunks flown are
    /// counted once at the end: per chunk, only the claim and the chunk's own lock are
    /// atomic operations (each shared one moved a cache line between the cores).
    fn fly(&self, number: u64, me: usize) {
        let groups = self.claims.len();
        let step = self.step_ref();
        let mut flown = 0;
        for g in (0..groups).map(|k| (me + k) % groups) {
            let claim = &self.claims[g];
            let start = (g * self.group_len).min(self.chunks.len());
            let end = ((g + 1) * self.group_len).min(self.chunks.len());
            loop {
                let v = claim.load(Ordering::Acquire);
                let Some((next, chunk)) = Claim::next(v, number, start, end, g == me) else {
                    break;
                };
                if claim
                    .compare_exchange_weak(v, next, Ordering::AcqRel, Ordering::Acquire)
                    .is_err()
                {
                    continue;
                }
                let chunk_no = chunk;
                let chunk = &self.chunks[chunk_no];
                let mut items = lock(&chunk.items);
                let mut reports = lock(&chunk.reports[(number % 2) as usize]);
                reports.clear();
                for (k, item) in items.iter_mut().enumerate() {
                    reports.push((self.job)(item, chunk_no * self.chunk_len + k, &step));
                }
                flown += 1;
            }
        }
        // Unlocked before the count: the stepping thread, seeing every chunk done, takes
        // the step's data for writing at once.
        drop(step);
        if flown > 0 {
            self.done.fetch_add(flown, Ordering::Release);
        }
    }

    /// A worker: waits for each step and flies what it can claim of it.
    fn work(&self, me: usize) {
        let _flag = PanicFlag(self);
        let mut seen = 0;
        loop {
            let mut spins = 0u32;
            let number = loop {
                if self.stop.load(Ordering::Acquire) {
                    return;
                }
                let number = self.number.load(Ordering::Acquire);
                if number != seen {
                    break number;
                }
                spins += 1;
                if spins < WORKER_SPINS {
                    std::hint::spin_loop();
                    continue;
                }
                let g = lock(&self.sleep.0);
                self.sleepers.fetch_add(1, Ordering::SeqCst);
                // Checked again under the lock the stepping thread notifies under.
                if self.number.load(Ordering::SeqCst) == seen && !self.stop.load(Ordering::Acquire)
                {
                    drop(self.sleep.1.wait(g).unwrap_or_else(|p| p.into_inner()));
                }
                self.sleepers.fetch_sub(1, Ordering::AcqRel);
                spins = 0;
            };
            seen = number;
            self.fly(number, me);
        }
    }
}

/// Ends the workers when the body returns (or unwinds).
struct StopOnDrop<'a, 'j, T, S, O>(&'a Crew<'j, T, S, O>);

impl<T, S, O> Drop for StopOnDrop<'_, '_, T, S, O> {
    fn drop(&mut self) {
        self.0.stop.store(true, Ordering::Release);
        let _g = lock(&self.0.sleep.0);
        self.0.sleep.1.notify_all();
    }
}

/// Tells the stepping thread a worker died, so it does not wait for its chunk forever.
struct PanicFlag<'a, 'j, T, S, O>(&'a Crew<'j, T, S, O>);

impl<T, S, O> Drop for PanicFlag<'_, '_, T, S, O> {
    fn drop(&mut self) {
        if std::thread::panicking() {
            self.0.panicked.store(true, Ordering::Release);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every item is worked on exactly once per step, whatever the number of threads, sees
    /// that step's data, and its report is the one of its own last step.
    #[test]
    fn every_item_once_per_step_on_any_number_of_threads() {
        for threads in [1, 2, 3] {
            let items: Vec<(usize, u64)> = (0..100).map(|i| (i, 0)).collect();
            let job = |item: &mut (usize, u64), index: usize, step: &u64| {
                assert_eq!(item.0, index);
                item.1 += *step;
                (index, item.1)
            };
            let before = (0..100).map(|i| (i, 0)).collect();
            let (total, reports) = Crew::run(items, before, 0u64, threads, &job, |crew| {
                let mut first = Vec::new();
                crew.each_report(|&r| first.push(r));
                assert!(first.iter().enumerate().all(|(i, &r)| r == (i, 0)));
                for k in 1..=500u64 {
                    *crew.step_mut() = k;
                    crew.step();
                }
                let (mut sums, mut reports) = (Vec::new(), Vec::new());
                crew.each(|i, item| sums.push((i, item.1)));
                crew.each_report(|&r| reports.push(r));
                (sums, reports)
            });
            assert_eq!(total.len(), 100);
            assert_eq!(reports, total, "{threads} threads");
            for (i, (index, sum)) in total.iter().enumerate() {
                assert_eq!((*index, *sum), (i, 500 * 501 / 2), "{threads} threads");
            }
        }
    }
}
