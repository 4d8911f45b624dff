//! Memory held by recorded flights (issue 16: "≈ 18 MiB per UAV per 10 h → ≤ 2 MiB per UAV per
//! 10 h at a 3 s step"). `cargo bench -p sortie-engine --bench trajectory_memory`.
//!
//! Not a timing: the bytes are deterministic, so this binary flies every shipped spec once and
//! prints, per vehicle, the heap bytes its `Trajectory` holds (samples + decisions), counted from
//! capacities (`Vec::capacity × size_of`, string capacities, the interners' tables: what the
//! allocator was asked for, without its per-chunk overhead), divided by the number of recorded
//! rows and scaled to 10 h at a 3 s step (12 000 rows, one guidance decision each). A counting
//! global allocator would need `unsafe impl GlobalAlloc`, which the workspace forbids.
//!
//! Beside it, the row form the trajectory had before issue 16 (`Vec<Sample>` with a `String`
//! state per sample, `Vec<Decision>` with two `String`s per factor), rebuilt from the same rows
//! with exact capacities (a lower bound: the vectors it replaced grew by doubling), and that
//! row form's glibc estimate (a request of n bytes takes max(32, round_up(n + 8, 16)) bytes),
//! which is what RSS showed. The "≈ 18 MiB per UAV per 10 h" is the median of the
//! latter. `cargo test -p sortie-engine --bench trajectory_memory` runs the same binary
//! unoptimised (same bytes).
use sortie_engine::fly;
use sortie_engine::trajectory::EntityKind;

#[path = "../tests/common/memory.rs"]
mod memory;
#[path = "../tests/common/specs.rs"]
mod specs;
use memory::{mib_per_10h, row_form};

fn main() {
    let names = specs::spec_names();
    println!(
        "{:<20} {:<11} {:>5} {:>5} {:>9} {:>7} {:>8} {:>9} {:>9}",
        "spec", "vehicle", "rows", "decis", "bytes", "B/row", "MiB/10h", "rows MiB", "glibc MiB"
    );
    let mut per_10h = Vec::new();
    for name in &names {
        let plan = specs::spec_plan(name);
        let flight = match fly(&plan) {
            Ok(f) => f,
            Err(e) => {
                println!("{name}: cannot fly ({e})");
                continue;
            }
        };
        for tr in flight
            .trajectories
            .iter()
            .filter(|t| t.kind == EntityKind::Vehicle && !t.samples.is_empty())
        {
            let now = tr.heap_bytes();
            let (cap, glibc) = row_form(tr);
            let rows = tr.samples.len();
            let per = |b: usize| mib_per_10h(b, rows);
            per_10h.push((per(now), per(cap), per(glibc)));
            println!(
                "{:<20} {:<11} {:>5} {:>5} {:>9} {:>7.1} {:>8.3} {:>9.2} {:>9.2}",
                name,
                tr.entity,
                tr.samples.len(),
                tr.decisions.len(),
                now,
                now as f64 / rows as f64,
                per(now),
                per(cap),
                per(glibc)
            );
        }
    }
    let n = per_10h.len();
    let median = |k: usize| {
        let mut v: Vec<f64> = per_10h.iter().map(|r| [r.0, r.1, r.2][k]).collect();
        v.sort_by(f64::total_cmp);
        (v[n / 2], v[n - 1])
    };
    let (now, rows, glibc) = (median(0), median(1), median(2));
    println!(
        "MiB per UAV per 10 h at 3 s ({n} vehicles), median / max: columns {:.3} / {:.3}; \
         row form {:.2} / {:.2} (glibc {:.2} / {:.2})",
        now.0, now.1, rows.0, rows.1, glibc.0, glibc.1
    );
}
