//! A team of threads that stay awake between parallel regions.
//!
//! The integrator's parallel regions are short (a block solve of B1 at N = 1000 takes
//! about 60 µs) and come one after another with serial work between them. A rayon
//! pool's idle threads go to sleep, and waking one on this project's VM takes longer
//! than half such a region saves: a pass over 19,000 states took 25.5 µs on one
//! thread, 30 µs split in halves with `rayon::ThreadPool::broadcast` and 12.7 µs with a
//! worker that spins between regions. So the team's workers spin for a while after a
//! region (about [`SPIN_BEFORE_SLEEP`]), and only then sleep; the thread that calls
//! [`Team::run`] takes part too. A region has one part per member, and each part is
//! claimed by whoever comes first: the caller takes part 0, then any part no worker
//! has claimed, so a worker that is asleep, or not scheduled on a loaded machine,
//! never holds the caller up for longer than a part it has begun.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Condvar, Mutex, PoisonError};
use std::time::{Duration, Instant};

/// How long an idle worker spins before it sleeps: longer than the serial work between
/// two regions of one integration step, far shorter than anything a user would notice.
const SPIN_BEFORE_SLEEP: Duration = Duration::from_millis(2);

/// `next` when no part is left to claim: far from both ends, so that the claims of
/// late workers, which add to it, neither wrap nor reach a real part.
const NONE_LEFT: usize = usize::MAX / 2;

/// The threads of a team: `members - 1` workers and the caller of [`Team::run`].
pub(super) struct Team {
    shared: Arc<Shared>,
    workers: Vec<std::thread::JoinHandle<()>>,
}

/// A region's task with its lifetime erased: `call(data, part)` runs it.
#[derive(Clone, Copy)]
struct Task {
    data: *const (),
    call: unsafe fn(*const (), usize),
}

// SAFETY: a `Task` is made only from a `&F` with `F: Sync` (see `Team::run`), so
// calling it from another thread is what `Sync` allows.
unsafe impl Send for Task {}

struct Shared {
    /// Counts the regions; a worker runs a region when it sees the count move.
    region: AtomicU64,
    /// The current region's task, set before `next` is reset.
    task: Mutex<Option<Task>>,
    /// The next part to claim; at `parts` or beyond, none is left.
    next: AtomicUsize,
    /// Parts a region has: the team's members, set once its workers are started.
    parts: AtomicUsize,
    /// Parts of the current region finished.
    finished: AtomicUsize,
    /// What a worker's task panicked with in the current region.
    panicked: Mutex<Option<Box<dyn std::any::Any + Send>>>,
    /// Workers asleep (or about to be) on `wake`.
    sleeping: AtomicUsize,
    sleep: Mutex<()>,
    wake: Condvar,
    exit: AtomicBool,
}

impl Team {
    /// A team of `members` threads (at least one: the caller alone).
    pub(super) fn new(members: usize) -> Team {
        let shared = Arc::new(Shared {
            region: AtomicU64::new(0),
            task: Mutex::new(None),
            next: AtomicUsize::new(NONE_LEFT),
            parts: AtomicUsize::new(0),
            finished: AtomicUsize::new(0),
            panicked: Mutex::new(None),
            sleeping: AtomicUsize::new(0),
            sleep: Mutex::new(()),
            wake: Condvar::new(),
            exit: AtomicBool::new(false),
        });
        let workers: Vec<_> = (1..members.max(1))
            .filter_map(|member| {
                let shared = Arc::clone(&shared);
                std::thread::Builder::new()
                    .name(format!("ae-team-{member}"))
                    .spawn(move || shared.work())
                    .ok()
            })
            .collect();
        shared.parts.store(workers.len() + 1, Ordering::SeqCst);
        Team { shared, workers }
    }

    /// Threads that take part in a region (those that could be started).
    pub(super) fn members(&self) -> usize {
        self.workers.len() + 1
    }

    /// Runs `task(part)` once for each part `0..members()`, part 0 on this thread, the
    /// others on whichever thread claims them first, and returns when all have
    /// finished. A panic in a task on a worker is resumed here, as rayon does.
    pub(super) fn run<F: Fn(usize) + Sync>(&self, task: &F) {
        let parts = self.members();
        if parts == 1 {
            task(0);
            return;
        }
        /// # Safety
        /// `data` must point to a live `F`.
        unsafe fn call<F: Fn(usize)>(data: *const (), part: usize) {
            // SAFETY: `run` passes the `&F` it holds, and waits below until every
            // claimed part has finished.
            unsafe { (*data.cast::<F>())(part) }
        }
        let shared = &self.shared;
        *shared.task.lock().unwrap_or_else(PoisonError::into_inner) = Some(Task {
            data: (task as *const F).cast(),
            call: call::<F>,
        });
        shared.finished.store(0, Ordering::SeqCst);
        shared.next.store(1, Ordering::SeqCst);
        shared.region.fetch_add(1, Ordering::SeqCst);
        if shared.sleeping.load(Ordering::SeqCst) > 0 {
            let _guard = shared.sleep.lock().unwrap_or_else(PoisonError::into_inner);
            shared.wake.notify_all();
        }
        // This thread's parts; a panic in one waits for the others first, for they
        // may still be reading what `task` borrows.
        let own = catch_unwind(AssertUnwindSafe(|| {
            task(0);
            shared.finished.fetch_add(1, Ordering::SeqCst);
            while let Some(part) = shared.claim() {
                task(part);
                shared.finished.fetch_add(1, Ordering::SeqCst);
            }
        }));
        // No part can be claimed from here on; `claimed` were (part 0 among them). A
        // part this thread panicked in never finishes: the others must.
        let claimed = shared.next.swap(NONE_LEFT, Ordering::SeqCst).min(parts);
        let unfinished_here = usize::from(own.is_err());
        while shared.finished.load(Ordering::SeqCst) + unfinished_here < claimed {
            std::hint::spin_loop();
        }
        *shared.task.lock().unwrap_or_else(PoisonError::into_inner) = None;
        if let Err(payload) = own {
            std::panic::resume_unwind(payload);
        }
        let panicked = shared
            .panicked
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        if let Some(payload) = panicked {
            std::panic::resume_unwind(payload);
        }
    }
}

impl Shared {
    /// A worker's life: wait for a region (spinning, then asleep), run its part.
    fn work(&self) {
        let mut seen = 0;
        loop {
            let mut idle_since = Instant::now();
            let mut spins = 0u32;
            loop {
                if self.exit.load(Ordering::SeqCst) {
                    return;
                }
                let region = self.region.load(Ordering::SeqCst);
                if region != seen {
                    seen = region;
                    break;
                }
                spins = spins.wrapping_add(1);
                if !spins.is_multiple_of(64) || idle_since.elapsed() < SPIN_BEFORE_SLEEP {
                    std::hint::spin_loop();
                    continue;
                }
                // Asleep until `run` or `drop` moves something: `run` looks at
                // `sleeping` after moving `region`, this thread at `region` after
                // counting itself in `sleeping`, so one of the two sees the other.
                let guard = self.sleep.lock().unwrap_or_else(PoisonError::into_inner);
                self.sleeping.fetch_add(1, Ordering::SeqCst);
                let _guard = self
                    .wake
                    .wait_while(guard, |_| {
                        self.region.load(Ordering::SeqCst) == seen
                            && !self.exit.load(Ordering::SeqCst)
                    })
                    .unwrap_or_else(PoisonError::into_inner);
                self.sleeping.fetch_sub(1, Ordering::SeqCst);
                idle_since = Instant::now();
            }
            while let Some(part) = self.claim() {
                // The task is the claimed region's: `run` sets it before it resets
                // `next`, and keeps it until this part has finished.
                let task = *self.task.lock().unwrap_or_else(PoisonError::into_inner);
                if let Some(task) = task {
                    // SAFETY: as above, `run` keeps the task alive meanwhile.
                    let outcome = catch_unwind(|| unsafe { (task.call)(task.data, part) });
                    if let Err(payload) = outcome {
                        *self.panicked.lock().unwrap_or_else(PoisonError::into_inner) =
                            Some(payload);
                    }
                }
                self.finished.fetch_add(1, Ordering::SeqCst);
            }
        }
    }

    /// The next unclaimed part of the current region, if any is left.
    fn claim(&self) -> Option<usize> {
        let part = self.next.fetch_add(1, Ordering::SeqCst);
        (part < self.parts.load(Ordering::SeqCst)).then_some(part)
    }
}

impl Drop for Team {
    fn drop(&mut self) {
        self.shared.exit.store(true, Ordering::SeqCst);
        {
            let _guard = self
                .shared
                .sleep
                .lock()
                .unwrap_or_else(PoisonError::into_inner);
            self.shared.wake.notify_all();
        }
        for worker in self.workers.drain(..) {
            // A worker only ends by returning: its tasks' panics are caught.
            let _ = worker.join();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_part_runs_once_a_region_and_sees_what_came_before() {
        let team = Team::new(2);
        assert_eq!(team.members(), 2);
        let counts: Vec<AtomicUsize> = (0..2).map(|_| AtomicUsize::new(0)).collect();
        let mut halves = vec![0.0f64; 1000];
        for region in 1..=300 {
            // The serial work between regions: what the next region must see.
            halves[0] = region as f64;
            let parts: Vec<Mutex<&mut [f64]>> = halves.chunks_mut(500).map(Mutex::new).collect();
            team.run(&|index: usize| {
                counts[index].fetch_add(1, Ordering::SeqCst);
                let mut part = parts[index].lock().unwrap();
                let first = part[0];
                part.iter_mut().for_each(|x| *x += 1.0);
                part[0] = first + 1.0;
            });
            // Long enough, now and then, for the worker to fall asleep.
            if region % 100 == 0 {
                std::thread::sleep(SPIN_BEFORE_SLEEP * 3);
            }
        }
        assert_eq!(counts[0].load(Ordering::SeqCst), 300);
        assert_eq!(counts[1].load(Ordering::SeqCst), 300);
        // Element 0 is reset to the region each time, then incremented once: 301.
        assert_eq!(halves[0], 301.0);
        // Every other element was incremented once per region.
        assert_eq!(halves[1], 300.0);
        assert_eq!(halves[999], 300.0);
    }

    #[test]
    fn a_panic_in_a_part_is_raised_on_the_caller() {
        let team = Team::new(2);
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            team.run(&|part: usize| assert_ne!(part, 1, "part 1 fails"));
        }));
        assert!(outcome.is_err());
        // The team goes on working after it.
        let ran = AtomicUsize::new(0);
        team.run(&|_| {
            ran.fetch_add(1, Ordering::SeqCst);
        });
        assert_eq!(ran.load(Ordering::SeqCst), 2);
    }
}
