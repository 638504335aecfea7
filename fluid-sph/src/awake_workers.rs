//! Keeping the pool's workers awake through a short serial stretch of the step.
//!
//! An idle rayon worker spins for a few tens of µs, then sleeps; waking it again goes through
//! the hypervisor and costs this VM 30–40 µs (`cargo run --release -p fluid-sph --example
//! wake_latency`: a parallel loop of 2 × 115 µs loses 38–42 µs against perfect halving when
//! ≥ 20 µs of serial code ran before it, and 6–8 µs when loops follow each other). At 10k
//! particles a two-thread step lasts ≈ 3.4 ms and has several such stretches (the buffer
//! replay and the counting sort, the extrapolated values, the body-force sums).
//!
//! [`serial_with_workers_awake`] runs the serial code on the calling worker while the others
//! spin on a flag, so that the parallel pass after it finds them awake (the example's `warm`
//! rows: 8–12 µs lost instead of 38–42). The wake-up of the spinners themselves overlaps the
//! serial code. The spin is bounded ([`MAX_SPIN`]): a stretch longer than that costs the
//! wake-up again but never burns a core for long.

use rayon::prelude::*;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// The longest a worker spins waiting for the serial code (it then returns to rayon's idle
/// loop and may sleep). Every stretch wrapped in the step is far shorter.
pub const MAX_SPIN: Duration = Duration::from_micros(500);

/// Sets the flag when dropped, also when the serial code panics (the spinners then stop).
struct Release<'a>(&'a AtomicBool);

impl Drop for Release<'_> {
    fn drop(&mut self) {
        self.0.store(true, Ordering::Release);
    }
}

fn spin_until(done: &AtomicBool) {
    let start = Instant::now();
    while !done.load(Ordering::Acquire) {
        std::hint::spin_loop();
        if start.elapsed() > MAX_SPIN {
            return;
        }
    }
}

/// Runs `serial` on the calling thread and returns its result, while the other workers of the
/// current rayon pool spin (at most [`MAX_SPIN`]) instead of going to sleep. Outside a pool
/// or in a one-thread pool it just calls `serial`. `serial` must not run parallel loops of
/// its own (the other workers are busy spinning: they would run on this thread alone).
pub fn serial_with_workers_awake<R: Send>(serial: impl FnOnce() -> R + Send) -> R {
    let threads = rayon::current_num_threads();
    if threads < 2 || rayon::current_thread_index().is_none() {
        return serial();
    }
    let done = AtomicBool::new(false);
    let (result, ()) = rayon::join(
        || {
            let _release = Release(&done);
            serial()
        },
        || {
            (0..threads - 1)
                .into_par_iter()
                .with_min_len(1)
                .for_each(|_| spin_until(&done))
        },
    );
    result
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pool(threads: usize) -> rayon::ThreadPool {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .expect("thread pool")
    }

    #[test]
    fn returns_the_serial_result_on_any_thread_count_and_outside_a_pool() {
        let sum = || (1..=100u64).sum::<u64>();
        assert_eq!(serial_with_workers_awake(sum), 5050);
        for threads in [1, 2, 3] {
            assert_eq!(
                pool(threads).install(|| serial_with_workers_awake(sum)),
                5050
            );
        }
    }

    #[test]
    fn the_serial_code_runs_on_the_calling_worker() {
        let p = pool(2);
        let (caller, inside) = p.install(|| {
            let caller = rayon::current_thread_index();
            (
                caller,
                serial_with_workers_awake(rayon::current_thread_index),
            )
        });
        assert_eq!(caller, inside);
    }

    #[test]
    fn a_panic_in_the_serial_code_reaches_the_caller_and_the_pool_still_works() {
        let p = pool(2);
        let outcome = p.install(|| {
            std::panic::catch_unwind(|| serial_with_workers_awake(|| panic!("serial failed")))
        });
        assert!(outcome.is_err());
        assert_eq!(
            p.install(|| (0..1000u64).into_par_iter().sum::<u64>()),
            499_500
        );
    }

    #[test]
    fn a_stretch_longer_than_the_spin_bound_still_completes() {
        let p = pool(2);
        let r = p.install(|| {
            serial_with_workers_awake(|| {
                std::thread::sleep(MAX_SPIN * 3);
                7
            })
        });
        assert_eq!(r, 7);
    }
}
