//! Memory of recorded flights (issue 16: "≤ 2 MiB per UAV per 10 h at a 3 s step"), shared by
//! `tests/trajectory_columns.rs` and `benches/trajectory_memory.rs`: the 10-hour scaling and the
//! row form the trajectory had before issue 16 (`Vec<Sample>` with a `String` state per sample,
//! `Vec<Decision>` with two `String`s per factor), rebuilt from a trajectory's rows.
#![allow(dead_code)]

use sortie_engine::trajectory::{Decision, Sample, Trajectory};

/// Rows in 10 h at a 3 s step.
pub const ROWS_10H: f64 = 36_000.0 / 3.0;
pub const MIB: f64 = 1024.0 * 1024.0;

/// `bytes` held by a trajectory of `rows` recorded rows, scaled to 10 h at a 3 s step, in MiB.
pub fn mib_per_10h(bytes: usize, rows: usize) -> f64 {
    bytes as f64 / rows as f64 * ROWS_10H / MIB
}

/// What glibc's malloc takes for a request of `n` bytes: max(32, round_up(n + 8, 16)).
fn glibc_chunk(n: usize) -> usize {
    if n == 0 {
        0
    } else {
        ((n + 8 + 15) & !15).max(32)
    }
}

/// Heap bytes of the row form of `tr` with exact capacities (a lower bound of what it held, the
/// vectors having grown by doubling), and the same requests as glibc's chunks (what RSS showed).
/// The text of a factor counts its length: it was printed into a `String` that grew.
pub fn row_form(tr: &Trajectory) -> (usize, usize) {
    let (mut cap, mut glibc) = (0, 0);
    let mut add = |n: usize| {
        cap += n;
        glibc += glibc_chunk(n);
    };
    let samples: Vec<Sample> = tr.samples.to_vec();
    let decisions: Vec<Decision> = tr.decisions.to_vec();
    add(samples.len() * size_of::<Sample>());
    for s in &samples {
        if let Some(st) = &s.state {
            add(st.len());
        }
    }
    add(decisions.len() * size_of::<Decision>());
    for d in &decisions {
        add(d.state.len());
        add(d.factors.len() * size_of::<(String, String)>());
        for (k, v) in &d.factors {
            add(k.len());
            add(v.len());
        }
    }
    (cap, glibc)
}
