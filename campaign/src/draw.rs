//! Draws of uncertain values: run *i*'s value of a distribution is a pure function of (mission
//! seed, run index, the value's path).
//!
//! The ChaCha8 key is the 32 bytes `seed ‖ run ‖ FNV-1a(path) ‖ "sortieMC"` (little-endian), so
//! no two (seed, run, path) share a stream, adding a distribution elsewhere leaves every other
//! value's draws unchanged, and the draws are independent of the engine's entity noise streams
//! (keyed by `seed_from_u64(seed)` and the entity name). One uniform `u ∈ (0, 1)` per draw, mapped
//! by inverse CDF (statrs' normal quantile), so a truncated normal needs no rejection loop.

use rand_chacha::ChaCha8Rng;
use rand_chacha::rand_core::{Rng, SeedableRng};
use sortie_plan::Distribution;
use statrs::distribution::{ContinuousCDF, Normal};

/// 64-bit FNV-1a.
pub fn fnv1a(s: &str) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in s.bytes() {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

/// The generator of (seed, run, path).
pub fn stream(seed: u64, run: u64, path: &str) -> ChaCha8Rng {
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    key[8..16].copy_from_slice(&run.to_le_bytes());
    key[16..24].copy_from_slice(&fnv1a(path).to_le_bytes());
    key[24..].copy_from_slice(b"sortieMC");
    ChaCha8Rng::from_seed(key)
}

/// Uniform in the open interval (0, 1).
pub fn unit(rng: &mut ChaCha8Rng) -> f64 {
    ((rng.next_u64() >> 11) as f64 + 0.5) * (1.0 / (1u64 << 53) as f64)
}

/// One drawn value: SI, and for `choice` the index of the chosen argument.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drawn {
    pub value: f64,
    pub choice: Option<usize>,
}

fn std_normal() -> Normal {
    Normal::new(0.0, 1.0).expect("standard normal")
}

/// Map `u ∈ (0, 1)` through the distribution's inverse CDF.
pub fn from_unit(dist: &Distribution, u: f64) -> Drawn {
    let plain = |value| Drawn {
        value,
        choice: None,
    };
    match dist {
        Distribution::Normal { mean, sd } => plain(mean + sd * std_normal().inverse_cdf(u)),
        Distribution::Uniform { lo, hi } => plain((lo + (hi - lo) * u).clamp(*lo, *hi)),
        Distribution::TruncNormal { mean, sd, lo, hi } => {
            let n = std_normal();
            let a = n.cdf((lo - mean) / sd);
            let b = n.cdf((hi - mean) / sd);
            let x = if b > a {
                mean + sd * n.inverse_cdf(a + (b - a) * u)
            } else {
                // The whole interval lies in a tail beyond f64's CDF resolution: uniform on it.
                lo + (hi - lo) * u
            };
            plain(if x.is_finite() {
                x.clamp(*lo, *hi)
            } else {
                0.5 * (lo + hi)
            })
        }
        Distribution::Choice { values } => {
            let i = ((u * values.len() as f64) as usize).min(values.len() - 1);
            Drawn {
                value: values[i],
                choice: Some(i),
            }
        }
    }
}

/// Run `run`'s draw of the value at `path`.
pub fn draw(seed: u64, run: u64, path: &str, dist: &Distribution) -> Drawn {
    let mut rng = stream(seed, run, path);
    from_unit(dist, unit(&mut rng))
}

/// The engine seed of run `run` (its entity noise): SplitMix64 of the mission seed and the run,
/// kept below 2^53 like every seed the compiler accepts.
pub fn run_seed(seed: u64, run: u64) -> u64 {
    let mut z = seed ^ run.wrapping_add(1).wrapping_mul(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    (z ^ (z >> 31)) >> 11
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn draws_depend_on_seed_run_and_path_only() {
        let d = Distribution::Normal {
            mean: 3000.0,
            sd: 200.0,
        };
        let a = draw(7, 3, "map.threat.radar.mean.x", &d);
        assert_eq!(a, draw(7, 3, "map.threat.radar.mean.x", &d));
        assert_ne!(a, draw(7, 4, "map.threat.radar.mean.x", &d));
        assert_ne!(a, draw(8, 3, "map.threat.radar.mean.x", &d));
        assert_ne!(a, draw(7, 3, "map.threat.radar.mean.y", &d));
    }

    /// Oracle: the moments of 20 000 draws against the distributions' closed forms (mean,
    /// variance of a uniform (b−a)²/12, of a normal sd²), within 4 standard errors.
    #[test]
    fn moments_match_the_closed_forms() {
        let n = 20_000u64;
        let cases = [
            (Distribution::Normal { mean: 5.0, sd: 2.0 }, 5.0, 4.0),
            (
                Distribution::Uniform { lo: 10.0, hi: 20.0 },
                15.0,
                100.0 / 12.0,
            ),
        ];
        for (d, mean, var) in cases {
            let xs: Vec<f64> = (0..n).map(|i| draw(1, i, "p", &d).value).collect();
            let m = xs.iter().sum::<f64>() / n as f64;
            let v = xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1) as f64;
            let se = (var / n as f64).sqrt();
            assert!((m - mean).abs() < 4.0 * se, "{d:?}: mean {m} vs {mean}");
            assert!((v / var - 1.0).abs() < 0.05, "{d:?}: var {v} vs {var}");
        }
    }

    /// A truncated normal stays inside its bounds; its mean for a symmetric truncation at ±1 sd
    /// is the mean (closed form: symmetric).
    #[test]
    fn truncnormal_stays_inside() {
        let d = Distribution::TruncNormal {
            mean: 0.0,
            sd: 1.0,
            lo: -1.0,
            hi: 1.0,
        };
        let xs: Vec<f64> = (0..10_000u64).map(|i| draw(2, i, "t", &d).value).collect();
        assert!(xs.iter().all(|x| (-1.0..=1.0).contains(x)));
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        assert!(m.abs() < 0.03, "mean {m}");
        // Var of N(0,1) truncated to [-1, 1]: 1 − 2·φ(1)/(Φ(1) − Φ(−1)) = 0.290 65.
        let v = xs.iter().map(|x| x * x).sum::<f64>() / xs.len() as f64;
        assert!((v - 0.29065).abs() < 0.015, "var {v}");
    }

    #[test]
    fn choice_is_uniform_over_its_values() {
        let d = Distribution::Choice {
            values: vec![1.0, 2.0, 3.0],
        };
        let mut count = [0usize; 3];
        for i in 0..30_000u64 {
            count[draw(3, i, "c", &d).choice.unwrap()] += 1;
        }
        for c in count {
            // 10 000 expected, sd ≈ 82.
            assert!((c as f64 - 10_000.0).abs() < 400.0, "{count:?}");
        }
    }
}
