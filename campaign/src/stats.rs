//! Statistical model checking: exact Clopper–Pearson intervals and the sequential rule of
//! `--runs auto`.
//!
//! Clopper & Pearson (1934): with k successes in n runs, the two-sided interval at confidence
//! 1 − α is `[B(α/2; k, n − k + 1), B(1 − α/2; k + 1, n − k)]`, B the beta quantile (statrs),
//! with the lower end 0 when k = 0 and the upper end 1 when k = n. A rule `P(φ) >= θ` is
//! PASS when the lower end is ≥ θ, FAIL when the upper end is < θ, INCONCLUSIVE otherwise.
//!
//! `--runs auto` is a group-sequential test: runs are flown in fixed batches ([`BATCH`]); after
//! each batch every probabilistic rule's interval is computed at the per-look confidence
//! `1 − α / L`, L the largest number of looks `--max-runs` allows, and the campaign stops when
//! every rule is decided. By the union bound over the L looks, the probability that any
//! reported decision is wrong is at most α, as for one fixed-n test (Bonferroni; conservative,
//! but exact and deterministic: the stopping point depends only on the outcomes, not on timing
//! or thread count).

use serde::Serialize;
use statrs::distribution::{Beta, ContinuousCDF};

/// Runs per batch of `--runs auto`.
pub const BATCH: u64 = 100;

/// The exact two-sided Clopper–Pearson interval of a binomial proportion.
pub fn clopper_pearson(k: u64, n: u64, confidence: f64) -> (f64, f64) {
    assert!(k <= n, "k = {k} > n = {n}");
    if n == 0 {
        return (0.0, 1.0);
    }
    let alpha = 1.0 - confidence;
    let (kf, nf) = (k as f64, n as f64);
    let lo = if k == 0 {
        0.0
    } else {
        Beta::new(kf, nf - kf + 1.0)
            .expect("beta parameters are positive")
            .inverse_cdf(alpha / 2.0)
    };
    let hi = if k == n {
        1.0
    } else {
        Beta::new(kf + 1.0, nf - kf)
            .expect("beta parameters are positive")
            .inverse_cdf(1.0 - alpha / 2.0)
    };
    (lo, hi)
}

/// The verdict of a probabilistic rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Decision {
    Pass,
    Fail,
    Inconclusive,
}

impl Decision {
    pub fn as_str(self) -> &'static str {
        match self {
            Decision::Pass => "PASS",
            Decision::Fail => "FAIL",
            Decision::Inconclusive => "INCONCLUSIVE",
        }
    }
}

/// PASS when the interval's lower end clears `threshold`, FAIL when its upper end is below it.
pub fn decide(interval: (f64, f64), threshold: f64) -> Decision {
    if interval.0 >= threshold {
        Decision::Pass
    } else if interval.1 < threshold {
        Decision::Fail
    } else {
        Decision::Inconclusive
    }
}

/// The number of looks of `--runs auto` with at most `max_runs` runs.
pub fn looks(max_runs: u64) -> u64 {
    max_runs.div_ceil(BATCH).max(1)
}

/// The confidence of each look so that all looks together keep `confidence`.
pub fn per_look_confidence(confidence: f64, max_runs: u64) -> f64 {
    1.0 - (1.0 - confidence) / looks(max_runs) as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The binomial upper tail P(X ≥ k) for X ~ Bin(n, p), summed directly (log-space terms).
    fn tail_ge(k: u64, n: u64, p: f64) -> f64 {
        let ln_choose = |n: u64, r: u64| -> f64 {
            (1..=r)
                .map(|i| ((n - r + i) as f64).ln() - (i as f64).ln())
                .sum()
        };
        (k..=n)
            .map(|j| (ln_choose(n, j) + j as f64 * p.ln() + (n - j) as f64 * (-p).ln_1p()).exp())
            .sum()
    }

    /// Oracle independent of statrs: the defining equations of the interval,
    /// P(X ≥ k; p_lo) = α/2 and P(X ≤ k; p_hi) = α/2, solved by bisection on a direct sum.
    fn by_bisection(k: u64, n: u64, confidence: f64) -> (f64, f64) {
        let a2 = (1.0 - confidence) / 2.0;
        let solve = |f: &dyn Fn(f64) -> f64| {
            let (mut lo, mut hi) = (0.0f64, 1.0f64);
            for _ in 0..200 {
                let mid = 0.5 * (lo + hi);
                if f(mid) < 0.0 { lo = mid } else { hi = mid }
            }
            0.5 * (lo + hi)
        };
        let lower = if k == 0 {
            0.0
        } else {
            solve(&|p| tail_ge(k, n, p) - a2)
        };
        let upper = if k == n {
            1.0
        } else {
            solve(&|p| a2 - (1.0 - tail_ge(k + 1, n, p)))
        };
        (lower, upper)
    }

    #[test]
    fn agrees_with_the_defining_equations() {
        for &(k, n) in &[
            (0, 5),
            (1, 10),
            (3, 17),
            (50, 100),
            (99, 100),
            (100, 100),
            (7, 1000),
        ] {
            for conf in [0.9, 0.95, 0.99] {
                let (a, b) = clopper_pearson(k, n, conf);
                let (x, y) = by_bisection(k, n, conf);
                assert!(
                    (a - x).abs() < 1e-9 && (b - y).abs() < 1e-9,
                    "{k}/{n} @ {conf}: ({a}, {b}) vs ({x}, {y})"
                );
            }
        }
    }

    /// Published 95 % Clopper–Pearson intervals (the exact-interval tables reproduced in e.g.
    /// Newcombe, Stat. Med. 17 (1998), Table II: 0/10, 1/10, 5/10, 10/10; and 0/20, 10/20), to the
    /// four decimals printed; k = 0 and k = n also in closed form 1 − (α/2)^{1/n}.
    #[test]
    fn matches_the_small_n_table() {
        let table = [
            (0, 10, 0.0, 0.3085),
            (1, 10, 0.0025, 0.4450),
            (5, 10, 0.1871, 0.8129),
            (10, 10, 0.6915, 1.0),
            (0, 20, 0.0, 0.1684),
            (10, 20, 0.2720, 0.7280),
        ];
        for (k, n, lo, hi) in table {
            let (a, b) = clopper_pearson(k, n, 0.95);
            assert!(
                (a - lo).abs() < 5e-5 && (b - hi).abs() < 5e-5,
                "{k}/{n}: ({a:.4}, {b:.4})"
            );
        }
        let n = 10.0f64;
        assert!((clopper_pearson(0, 10, 0.95).1 - (1.0 - 0.025f64.powf(1.0 / n))).abs() < 1e-12);
    }

    /// Coverage by simulation: Bernoulli(p) with known p, n = 50 trials, 10⁴ repetitions: the
    /// 95 % interval covers p in at least 95 % of them (Clopper–Pearson is conservative).
    #[test]
    fn covers_at_least_the_confidence() {
        use crate::draw::{stream, unit};
        for p in [0.05, 0.3, 0.9, 0.99] {
            let mut covered = 0;
            let reps = 10_000u64;
            for r in 0..reps {
                let mut rng = stream(11, r, "coverage");
                let k = (0..50).filter(|_| unit(&mut rng) < p).count() as u64;
                let (lo, hi) = clopper_pearson(k, 50, 0.95);
                if lo <= p && p <= hi {
                    covered += 1;
                }
            }
            let rate = covered as f64 / reps as f64;
            assert!(rate >= 0.95, "p = {p}: coverage {rate}");
        }
    }

    #[test]
    fn decisions() {
        assert_eq!(decide((0.991, 1.0), 0.99), Decision::Pass);
        assert_eq!(decide((0.9, 0.98), 0.99), Decision::Fail);
        assert_eq!(decide((0.98, 0.999), 0.99), Decision::Inconclusive);
        // 300 of 300 at 95 %: lower end (0.025)^(1/300) = 0.98778 — not enough for 0.99.
        assert_eq!(
            decide(clopper_pearson(300, 300, 0.95), 0.99),
            Decision::Inconclusive
        );
        assert_eq!(
            decide(clopper_pearson(400, 400, 0.95), 0.99),
            Decision::Pass
        );
    }
}
