//! The truncated-normal altitude marginal ([B] §2.4; §1.10.8, B-(18)–(22)).
//!
//! `[z_lower, z_upper] = [max(0, μ_z − h1), μ_z + h2]` (B-(18)), `σ_z = (z_upper − z_lower)/4`
//! (B-(19)), `a_z, b_z` (B-(20)), `p(z) = φ((z − μ_z)/σ_z) / (σ_z [Φ(b_z) − Φ(a_z)])` on the band
//! (B-(21)). Discretised into [`ALTITUDE_BINS`] equal bins, each bin's mass the exact Φ
//! difference divided by Φ(b) − Φ(a), then renormalised to sum 1 in index order (§1.10.8:
//! "discretised uniformly and renormalised"). With h1 = 3 m, h2 = 10 m and μ_z ≥ 3 m:
//! σ_z = 3.25 m, Φ(b) − Φ(a) = 0.82097, mean μ_z + 1.018 m.

use super::Altitude;
use super::bridge::{interval_mass, phi_cdf, phi_pdf};

/// Bins of the discretised altitude marginal.
pub const ALTITUDE_BINS: usize = 64;

/// B-(18)–(21) at expected altitude `mu_z` with band `(h1, h2)`.
pub fn altitude(mu_z: f64, h1: f64, h2: f64) -> Altitude {
    let z_lower = (mu_z - h1).max(0.0);
    let z_upper = (mu_z + h2).max(z_lower);
    let sigma = (z_upper - z_lower) / 4.0;
    let n = ALTITUDE_BINS;
    let dz = (z_upper - z_lower) / n as f64;
    if !(sigma > 0.0) {
        let mut masses = vec![0.0; n];
        masses[0] = 1.0;
        return Altitude {
            z_lower_m: z_lower,
            z_upper_m: z_upper,
            sigma_m: 0.0,
            a: 0.0,
            b: 0.0,
            phi_mass: 1.0,
            mean_m: mu_z,
            bin_m: 0.0,
            masses,
        };
    }
    let (a, b) = ((z_lower - mu_z) / sigma, (z_upper - mu_z) / sigma);
    let phi_mass = phi_cdf(b) - phi_cdf(a);
    let raw: Vec<f64> = (0..n)
        .map(|k| {
            let lo = z_lower + k as f64 * dz;
            let hi = if k + 1 == n {
                z_upper
            } else {
                z_lower + (k + 1) as f64 * dz
            };
            interval_mass(lo, hi, mu_z, sigma) / phi_mass
        })
        .collect();
    let total: f64 = raw.iter().sum();
    let masses = raw.iter().map(|m| m / total).collect();
    let mean_m = mu_z + sigma * (phi_pdf(a) - phi_pdf(b)) / phi_mass;
    Altitude {
        z_lower_m: z_lower,
        z_upper_m: z_upper,
        sigma_m: sigma,
        a,
        b,
        phi_mass,
        mean_m,
        bin_m: dz,
        masses,
    }
}
