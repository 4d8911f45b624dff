//! A list of test flights run on the machine's two cores: two workers take the jobs in order,
//! and the results come back in job order whoever ran them (so the outcome does not depend on
//! the scheduling). One thread per flight would hold every flight's memory at once.
#![allow(dead_code)]

use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

/// `f` of every job, in the order of `jobs`, computed by two worker threads.
pub fn on_two_workers<J: Sync, R: Send>(jobs: &[J], f: impl Fn(&J) -> R + Sync) -> Vec<R> {
    let next = AtomicUsize::new(0);
    let outs: Vec<Mutex<Option<R>>> = jobs.iter().map(|_| Mutex::new(None)).collect();
    std::thread::scope(|sc| {
        for _ in 0..2 {
            sc.spawn(|| {
                loop {
                    let i = next.fetch_add(1, Ordering::Relaxed);
                    let Some(j) = jobs.get(i) else { break };
                    let r = f(j);
                    *outs[i].lock().unwrap() = Some(r);
                }
            });
        }
    });
    outs.into_iter()
        .map(|m| m.into_inner().unwrap().expect("every job ran"))
        .collect()
}
