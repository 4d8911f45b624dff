//! [Z] Ch. 3 — the PTEM (claims 1–4 of the reference's §4.1), each against an oracle written
//! here from the source's equations, not from the engine:
//!
//! - forall map m, point p. f(p) = Σ_i pdf_i(p) (Eq. 3.10/3.11, the pdf written with the full
//!   covariance K = R diag(σ²) Rᵀ), and adding a threat adds exactly its pdf;
//! - forall map m (fmax < fr), point p. p is in exactly one of A1, A2, A3 (3.13–3.15), and with
//!   fixed means and σ the region of every grid cell is the same at every t;
//! - forall p with ∇f ≠ 0. the dense sweep of the central-difference directional derivative is
//!   least at ψ_min = atan2(−f_y, −f_x) with value −‖∇f‖ (3.21, 3.24), and ≤ 0 within ±90°;
//! - forall disk D. the engine's minimum (§3.6) is no worse than a dense polar grid, each interior
//!   minimiser passes (3.32) and each boundary minimiser (3.37) by finite differences, and the
//!   designed cases give an interior minimum, a boundary minimum and two minimisers.
//!
//! The cases are drawn by a small deterministic generator (no engine code), so the measured
//! figures in `docs/fidelity.md` (section `ch3`, `SORTIE_BLESS=1 cargo test -p sortie-engine
//! --test ch3`) are the same every run.

#[path = "common/fidelity.rs"]
mod fidelity;

use sortie_engine::plan::*;
use sortie_engine::{MinimumKind, Ptem, Region};
use std::f64::consts::PI;

const KM: f64 = 1000.0;

/// Uniform in [0, 1) (a 64-bit LCG, Knuth's constants).
struct Lcg(u64);
impl Lcg {
    fn unit(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn range(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }
}

/// One term of the oracle: a Gaussian (mean, σ along its axes, rotation) or a uniform rectangle.
#[derive(Clone, Copy, Debug)]
enum Oracle {
    Gauss {
        mean: [f64; 2],
        sigma: [f64; 2],
        rot: f64,
    },
    Rect {
        lo: [f64; 2],
        hi: [f64; 2],
    },
}

impl Oracle {
    /// Eq. 3.10 as written: 1/(2π sqrt(det K)) exp(−½ dᵀ K⁻¹ d), K = R diag(σx², σy²) Rᵀ
    /// (the engine evaluates in the term's own axes instead); Eq. 3.11 with the Z-1 fix.
    fn pdf(&self, p: [f64; 2]) -> f64 {
        match *self {
            Oracle::Gauss { mean, sigma, rot } => {
                let (c, s) = (rot.cos(), rot.sin());
                let (a, b) = (sigma[0] * sigma[0], sigma[1] * sigma[1]);
                let k = [
                    [c * c * a + s * s * b, c * s * (a - b)],
                    [c * s * (a - b), s * s * a + c * c * b],
                ];
                let det = k[0][0] * k[1][1] - k[0][1] * k[1][0];
                let d = [p[0] - mean[0], p[1] - mean[1]];
                let q = (k[1][1] * d[0] * d[0] - 2.0 * k[0][1] * d[0] * d[1]
                    + k[0][0] * d[1] * d[1])
                    / det;
                (-0.5 * q).exp() / (2.0 * PI * det.sqrt())
            }
            Oracle::Rect { lo, hi } => {
                if p[0] >= lo[0] && p[0] <= hi[0] && p[1] >= lo[1] && p[1] <= hi[1] {
                    1.0 / ((hi[0] - lo[0]) * (hi[1] - lo[1]))
                } else {
                    0.0
                }
            }
        }
    }
    fn threat(&self, name: &str) -> Threat {
        let kind = match *self {
            Oracle::Gauss { mean, sigma, rot } => ThreatKind::Gaussian {
                mean: MeanLaw::Fixed { at_m: mean },
                sigma: SigmaLaw::Fixed { sigma_m: sigma },
                rotation_rad: rot,
            },
            Oracle::Rect { lo, hi } => ThreatKind::Uniform {
                x_min_m: lo[0],
                x_max_m: hi[0],
                y_min_m: lo[1],
                y_max_m: hi[1],
            },
        };
        Threat {
            name: name.into(),
            kind,
            active: None,
        }
    }
}

fn sum(terms: &[Oracle], p: [f64; 2]) -> f64 {
    terms.iter().map(|t| t.pdf(p)).sum()
}

fn map_of(terms: &[Oracle]) -> ThreatMap {
    ThreatMap {
        fmax_per_m2: Some(per_km2_to_per_m2(0.0001)),
        fr_per_m2: per_km2_to_per_m2(0.005),
        threats: terms
            .iter()
            .enumerate()
            .map(|(i, t)| t.threat(&format!("t{i}")))
            .collect(),
        zones: vec![],
        collision: None,
    }
}

fn gauss(g: &mut Lcg, rotated: bool) -> Oracle {
    Oracle::Gauss {
        mean: [g.range(-10.0, 10.0) * KM, g.range(-10.0, 10.0) * KM],
        sigma: [g.range(0.5, 3.0) * KM, g.range(0.5, 3.0) * KM],
        rot: if rotated { g.range(-1.5, 1.5) } else { 0.0 },
    }
}

fn random_map(g: &mut Lcg, n_max: usize, rect: bool) -> Vec<Oracle> {
    let n = 1 + (g.unit() * n_max as f64) as usize;
    let mut v: Vec<Oracle> = (0..n).map(|_| gauss(g, true)).collect();
    if rect {
        let (x, y) = (g.range(-8.0, 4.0) * KM, g.range(-8.0, 4.0) * KM);
        v.push(Oracle::Rect {
            lo: [x, y],
            hi: [x + g.range(1.0, 4.0) * KM, y + g.range(1.0, 4.0) * KM],
        });
    }
    v
}

// ------------------------------------------------------------------------------------------------
// Claim 1: a sum of pdfs, one term per threat
// ------------------------------------------------------------------------------------------------

struct SumMeasure {
    maps: usize,
    points: usize,
    /// Largest |f_engine − Σ pdf| / Σ pdf.
    rel_sum: f64,
    /// Largest |(f with the added threat − f without) − pdf of the added threat| / f with.
    rel_added: f64,
}

fn measure_sum() -> SumMeasure {
    let mut g = Lcg(31);
    let (mut rel_sum, mut rel_added, mut points) = (0.0_f64, 0.0_f64, 0);
    let maps = 200;
    for k in 0..maps {
        let terms = random_map(&mut g, 7, k % 2 == 0);
        let extra = gauss(&mut g, true);
        let mut with = terms.clone();
        with.push(extra);
        let (m0, m1) = (Ptem::new(&map_of(&terms)), Ptem::new(&map_of(&with)));
        for _ in 0..50 {
            let p = [g.range(-12.0, 12.0) * KM, g.range(-12.0, 12.0) * KM];
            let (f0, f1) = (m0.value(p, 0.0), m1.value(p, 0.0));
            let oracle = sum(&terms, p);
            if oracle > 1e-300 {
                rel_sum = rel_sum.max((f0 - oracle).abs() / oracle);
            }
            if f1 > 1e-300 {
                rel_added = rel_added.max(((f1 - f0) - extra.pdf(p)).abs() / f1);
            }
            points += 1;
        }
    }
    SumMeasure {
        maps,
        points,
        rel_sum,
        rel_added,
    }
}

/// Claim 1 (§3.2): f is the sum of the pdfs (Gaussian, 3.10, and uniform, 3.11, alike: a threat,
/// an obstacle or a no-fly zone is one more term), and adding a threat adds exactly its term.
#[test]
fn the_ptem_is_a_sum_of_pdfs_one_term_per_threat() {
    let m = measure_sum();
    assert!(
        m.rel_sum < 1e-12,
        "relative deviation from Σ pdf {}",
        m.rel_sum
    );
    assert!(m.rel_added < 1e-12, "added term {}", m.rel_added);
}

// ------------------------------------------------------------------------------------------------
// Claim 2: the regions partition the plane and are fixed in time for fixed means and σ
// ------------------------------------------------------------------------------------------------

struct RegionMeasure {
    cells: usize,
    /// Cells whose engine region is not the oracle's classification (3.13–3.15).
    misclassified: usize,
    /// Cells in A1 / A2 / A3 (summed over the maps).
    counts: [usize; 3],
    /// Cells whose region changed between t = 0 and t ∈ {600, 3600, 86400} s, fixed laws.
    changed_fixed: usize,
    /// The same with one mean moving at 10 m/s (the control): changed cells.
    changed_moving: usize,
}

fn measure_regions() -> RegionMeasure {
    let mut g = Lcg(47);
    let (fmax, fr) = (per_km2_to_per_m2(0.0001), per_km2_to_per_m2(0.005));
    let mut r = RegionMeasure {
        cells: 0,
        misclassified: 0,
        counts: [0; 3],
        changed_fixed: 0,
        changed_moving: 0,
    };
    for k in 0..20 {
        let terms = random_map(&mut g, 7, k % 2 == 1);
        let map = map_of(&terms);
        let ptem = Ptem::new(&map);
        let mut moving = map.clone();
        if let ThreatKind::Gaussian { mean, .. } = &mut moving.threats[0].kind {
            let at = match mean {
                MeanLaw::Fixed { at_m } => *at_m,
                _ => unreachable!(),
            };
            *mean = MeanLaw::Velocity {
                at_m: at,
                velocity_mps: [10.0, 0.0],
            };
        }
        let ptem_moving = Ptem::new(&moving);
        for i in 0..60 {
            for j in 0..60 {
                let p = [
                    (-12.0 + 24.0 * (i as f64 + 0.5) / 60.0) * KM,
                    (-12.0 + 24.0 * (j as f64 + 0.5) / 60.0) * KM,
                ];
                let f = sum(&terms, p);
                let want = if f >= fr {
                    Region::A3
                } else if f <= fmax {
                    Region::A1
                } else {
                    Region::A2
                };
                let got = ptem.region(p, 0.0);
                r.cells += 1;
                r.misclassified += usize::from(got != want);
                r.counts[match got {
                    Region::A1 => 0,
                    Region::A2 => 1,
                    Region::A3 => 2,
                }] += 1;
                for t in [600.0, 3600.0, 86400.0] {
                    r.changed_fixed += usize::from(ptem.region(p, t) != got);
                    r.changed_moving +=
                        usize::from(ptem_moving.region(p, t) != ptem_moving.region(p, 0.0));
                }
            }
        }
    }
    r
}

/// Claim 2 (§3.4): for fmax < fr every point is in exactly one region, the one (3.13)–(3.15)
/// give for the oracle's f; with fixed means and σ no cell changes region over a day, while one
/// moving mean (the control) changes some.
#[test]
fn regions_partition_the_plane_and_are_fixed_in_time() {
    let r = measure_regions();
    assert_eq!(r.misclassified, 0);
    assert_eq!(r.counts.iter().sum::<usize>(), r.cells);
    assert!(r.counts.iter().all(|&c| c > 0), "{:?}", r.counts);
    assert_eq!(r.changed_fixed, 0);
    assert!(r.changed_moving > 0);
}

// ------------------------------------------------------------------------------------------------
// Claim 3: the minimising direction
// ------------------------------------------------------------------------------------------------

struct AngleMeasure {
    points: usize,
    /// Largest |argmin of the swept D_u f − ψ_min|, degrees (sweep step 0.05°).
    argmin_err_deg: f64,
    /// Largest |min of the swept D_u f + ‖∇f‖| / ‖∇f‖.
    value_rel_err: f64,
    /// Directions within ±(90° − 0.05°) of ψ_min with a swept D_u f > 0.
    positive_inside: usize,
    /// Directions beyond ±(90° + 0.05°) with D_u f ≤ 0.
    nonpositive_outside: usize,
}

fn measure_angles() -> AngleMeasure {
    let mut g = Lcg(59);
    let mut m = AngleMeasure {
        points: 0,
        argmin_err_deg: 0.0,
        value_rel_err: 0.0,
        positive_inside: 0,
        nonpositive_outside: 0,
    };
    let n_dir = 7200;
    for _ in 0..40 {
        let terms = random_map(&mut g, 5, false);
        let ptem = Ptem::new(&map_of(&terms));
        for _ in 0..5 {
            let p = [g.range(-10.0, 10.0) * KM, g.range(-10.0, 10.0) * KM];
            let grad = ptem.gradient(p, 0.0);
            let norm = grad[0].hypot(grad[1]);
            let f = sum(&terms, p);
            if norm < 1e-6 * f || f < 1e-200 {
                // Near a stationary point (‖∇f‖ < 1e-6 f per m) the differences' rounding
                // (≈ 1e-16 f / h) is no longer small against ‖∇f‖: not a comparison.
                continue;
            }
            let psi_min = ptem.minimizing_angle(p, 0.0).unwrap();
            // The directional derivative by central differences of the oracle, with a step of
            // 1e-3 of the length f / ‖∇f‖ over which f changes (within 0.1 mm .. 0.1 m): both the
            // rounding (≈ 1e-16 f / h) and the truncation (h² f''' / 6) stay below 1e-6 ‖∇f‖.
            let h = (1e-3 * f / norm).clamp(1e-4, 0.1);
            let d = |psi: f64| {
                let u = [psi.cos(), psi.sin()];
                (sum(&terms, [p[0] + h * u[0], p[1] + h * u[1]])
                    - sum(&terms, [p[0] - h * u[0], p[1] - h * u[1]]))
                    / (2.0 * h)
            };
            let (mut best, mut best_psi) = (f64::INFINITY, 0.0);
            for k in 0..n_dir {
                let psi = -PI + 2.0 * PI * k as f64 / n_dir as f64;
                let v = d(psi);
                if v < best {
                    best = v;
                    best_psi = psi;
                }
                let off = sortie_engine::vehicle::wrap_pi(psi - psi_min).abs();
                let margin = 0.05f64.to_radians();
                // A tolerance of the differences' rounding, 1e-7 ‖∇f‖.
                if off < PI / 2.0 - margin && v > 1e-7 * norm {
                    m.positive_inside += 1;
                }
                if off > PI / 2.0 + margin && v <= -1e-7 * norm {
                    m.nonpositive_outside += 1;
                }
            }
            let err = sortie_engine::vehicle::wrap_pi(best_psi - psi_min)
                .abs()
                .to_degrees();
            m.argmin_err_deg = m.argmin_err_deg.max(err);
            m.value_rel_err = m.value_rel_err.max((best + norm).abs() / norm);
            m.points += 1;
        }
    }
    m
}

/// Claim 3 (§3.5): the engine's ψ_min (3.21) is where a 0.05° sweep of the oracle's
/// central-difference D_u f is least, the least value is −‖∇f‖ (3.24), and D_u f ≤ 0 exactly
/// within ±90° of ψ_min.
#[test]
fn directional_derivative_is_least_at_psi_min_with_minus_the_gradient_norm() {
    let m = measure_angles();
    assert!(m.points >= 150, "{} points", m.points);
    assert!(
        m.argmin_err_deg <= 0.05,
        "argmin off by {}°",
        m.argmin_err_deg
    );
    assert!(m.value_rel_err < 1e-6, "value {}", m.value_rel_err);
    assert_eq!(m.positive_inside, 0);
    assert_eq!(m.nonpositive_outside, 0);
}

// ------------------------------------------------------------------------------------------------
// Claim 4: the minimum over a closed disk
// ------------------------------------------------------------------------------------------------

struct DiskMeasure {
    disks: usize,
    /// Disks whose engine minimum is above the dense grid's by more than 1e-9 relative.
    worse_than_grid: usize,
    /// Largest (grid − engine) / grid: how much better than the grid the engine's minimum is.
    gain_over_grid: f64,
    /// Disks with an interior / a boundary global minimiser.
    interior: usize,
    boundary: usize,
    /// Minimisers failing their condition by finite differences: (3.32) for interior points
    /// (∇f ≈ 0, Hessian positive definite), (3.37) for boundary points (f_θ ≈ 0, f_θθ > 0).
    failed_condition: usize,
    /// Disks with more than one minimiser.
    several: usize,
}

/// The dense brute force over the disk: 160 radii × 720 angles and 3600 boundary points of the
/// oracle's f; returns (least value, where).
fn grid_minimum(terms: &[Oracle], c: [f64; 2], rd: f64) -> (f64, [f64; 2]) {
    let mut best = (sum(terms, c), c);
    let mut visit = |q: [f64; 2]| {
        let v = sum(terms, q);
        if v < best.0 {
            best = (v, q);
        }
    };
    for i in 1..=160 {
        let r = rd * i as f64 / 160.0;
        for k in 0..720 {
            let th = 2.0 * PI * k as f64 / 720.0;
            visit([c[0] + r * th.cos(), c[1] + r * th.sin()]);
        }
    }
    for k in 0..3600 {
        let th = 2.0 * PI * k as f64 / 3600.0;
        visit([c[0] + rd * th.cos(), c[1] + rd * th.sin()]);
    }
    best
}

/// (3.32) or (3.37) for a minimiser `at` of kind `kind`, by central differences of the oracle.
fn condition_holds(
    terms: &[Oracle],
    c: [f64; 2],
    rd: f64,
    at: [f64; 2],
    kind: MinimumKind,
) -> bool {
    let f = |q: [f64; 2]| sum(terms, q);
    let scale = f(at).max(1e-300);
    match kind {
        MinimumKind::Interior => {
            let h = 0.1; // m
            let fx = (f([at[0] + h, at[1]]) - f([at[0] - h, at[1]])) / (2.0 * h);
            let fy = (f([at[0], at[1] + h]) - f([at[0], at[1] - h])) / (2.0 * h);
            let h2 = 20.0;
            let f0 = f(at);
            let fxx = (f([at[0] + h2, at[1]]) - 2.0 * f0 + f([at[0] - h2, at[1]])) / (h2 * h2);
            let fyy = (f([at[0], at[1] + h2]) - 2.0 * f0 + f([at[0], at[1] - h2])) / (h2 * h2);
            let fxy = (f([at[0] + h2, at[1] + h2])
                - f([at[0] + h2, at[1] - h2])
                - f([at[0] - h2, at[1] + h2])
                + f([at[0] - h2, at[1] - h2]))
                / (4.0 * h2 * h2);
            // Stationary: the Newton step ‖∇f‖ / ‖H‖ left is below 1 cm; Hessian positive
            // definite (3.32).
            let hn = fxx.abs() + fyy.abs() + fxy.abs();
            hn > 0.0 && fx.hypot(fy) / hn <= 0.01 && fxx > 0.0 && fxx * fyy - fxy * fxy > 0.0
        }
        MinimumKind::Boundary => {
            let th = (at[1] - c[1]).atan2(at[0] - c[0]);
            let on = |t: f64| f([c[0] + rd * t.cos(), c[1] + rd * t.sin()]);
            let h = 1e-5;
            let ft = (on(th + h) - on(th - h)) / (2.0 * h);
            let h2 = 1e-3;
            let ftt = (on(th + h2) - 2.0 * on(th) + on(th - h2)) / (h2 * h2);
            // f_θ = 0 to 1e-6 of f per radian, f_θθ ≥ 0 (3.37; = 0 only on a flat circle).
            ft.abs() <= 1e-6 * scale && ftt >= -1e-9 * scale
        }
    }
}

fn measure_disks() -> DiskMeasure {
    let mut g = Lcg(71);
    let mut m = DiskMeasure {
        disks: 0,
        worse_than_grid: 0,
        gain_over_grid: 0.0,
        interior: 0,
        boundary: 0,
        failed_condition: 0,
        several: 0,
    };
    for _ in 0..60 {
        let terms = random_map(&mut g, 6, false);
        let ptem = Ptem::new(&map_of(&terms));
        let c = [g.range(-8.0, 8.0) * KM, g.range(-8.0, 8.0) * KM];
        let rd = g.range(0.5, 5.0) * KM;
        let mins = ptem.disk_minima(c, rd, 0.0);
        let e = mins.iter().map(|d| d.value).fold(f64::INFINITY, f64::min);
        let (b, _) = grid_minimum(&terms, c, rd);
        m.disks += 1;
        m.worse_than_grid += usize::from(e > b * (1.0 + 1e-9) + 1e-300);
        if b > 0.0 {
            m.gain_over_grid = m.gain_over_grid.max((b - e) / b);
        }
        m.several += usize::from(mins.len() > 1);
        for d in &mins {
            match d.kind {
                MinimumKind::Interior => m.interior += 1,
                MinimumKind::Boundary => m.boundary += 1,
            }
            let inside = (d.at[0] - c[0]).hypot(d.at[1] - c[1]) <= rd * (1.0 + 1e-9);
            if !inside || !condition_holds(&terms, c, rd, d.at, d.kind) {
                m.failed_condition += 1;
            }
        }
    }
    m
}

/// A designed disk: its map, centre, radius and the analytic minimisers with their kinds.
type Designed = (Vec<Oracle>, [f64; 2], f64, Vec<([f64; 2], MinimumKind)>);

/// Three designed disks with analytic minimisers: (a) three equal circular Gaussians on a
/// ring of radius d = 2σ about the origin (d > √2 σ makes the centre a strict local minimum,
/// Hessian n f₀ (d²/2σ⁴ − 1/σ²) I) and a disk of radius σ/2 there: S_min = {(0, 0)}, interior;
/// (b) a disk of radius σ/2 centred 3σ from one circular Gaussian: S_min = the farthest boundary
/// point; (c) a disk of radius r centred on an axis-aligned Gaussian with σx = 2σy: S_min = the
/// two boundary points (0, ±r).
fn designed_disks() -> Vec<Designed> {
    let s = 1.0 * KM;
    let ring: Vec<Oracle> = (0..3)
        .map(|k| {
            let a = 2.0 * PI * k as f64 / 3.0;
            Oracle::Gauss {
                mean: [2.0 * s * a.cos(), 2.0 * s * a.sin()],
                sigma: [s, s],
                rot: 0.0,
            }
        })
        .collect();
    let single = vec![Oracle::Gauss {
        mean: [0.0, 0.0],
        sigma: [s, s],
        rot: 0.0,
    }];
    let elongated = vec![Oracle::Gauss {
        mean: [0.0, 0.0],
        sigma: [2.0 * s, s],
        rot: 0.0,
    }];
    vec![
        (
            ring,
            [0.0, 0.0],
            0.5 * s,
            vec![([0.0, 0.0], MinimumKind::Interior)],
        ),
        (
            single,
            [3.0 * s, 0.0],
            0.5 * s,
            vec![([3.5 * s, 0.0], MinimumKind::Boundary)],
        ),
        (
            elongated,
            [0.0, 0.0],
            1.5 * s,
            vec![
                ([0.0, -1.5 * s], MinimumKind::Boundary),
                ([0.0, 1.5 * s], MinimumKind::Boundary),
            ],
        ),
    ]
}

/// The largest distance between a designed case's analytic minimisers and the engine's (m), and
/// whether every case has the analytic kinds and count.
fn measure_designed() -> (f64, bool) {
    let (mut worst, mut ok) = (0.0_f64, true);
    for (terms, c, rd, want) in designed_disks() {
        let mins = Ptem::new(&map_of(&terms)).disk_minima(c, rd, 0.0);
        ok &= mins.len() == want.len();
        for (at, kind) in &want {
            let near = mins
                .iter()
                .min_by(|a, b| {
                    let da = (a.at[0] - at[0]).hypot(a.at[1] - at[1]);
                    let db = (b.at[0] - at[0]).hypot(b.at[1] - at[1]);
                    da.total_cmp(&db)
                })
                .unwrap();
            worst = worst.max((near.at[0] - at[0]).hypot(near.at[1] - at[1]));
            ok &= near.kind == *kind;
        }
    }
    (worst, ok)
}

/// Claim 4 (§3.6): the minimum over a closed disk exists and is an interior local minimum (3.32)
/// or on the boundary (3.37), possibly several: against a dense polar grid of the oracle's f on
/// 60 random disks, finite-difference checks of (3.32)/(3.37) at every minimiser, and three
/// designed disks with analytic minimisers.
#[test]
fn disk_minimum_is_interior_or_boundary_and_no_worse_than_a_dense_grid() {
    let m = measure_disks();
    assert_eq!(m.worse_than_grid, 0, "engine above the grid on some disk");
    assert_eq!(m.failed_condition, 0);
    assert!(
        m.interior > 0 && m.boundary > 0,
        "{} / {}",
        m.interior,
        m.boundary
    );
    let (dist, ok) = measure_designed();
    assert!(ok, "designed disks: wrong kinds or counts");
    assert!(dist < 0.01, "designed minimisers off by {dist} m");
}

#[test]
fn fidelity_rows_of_ch3() {
    use fidelity::Claim;
    let s = measure_sum();
    let r = measure_regions();
    let a = measure_angles();
    let d = measure_disks();
    let (dd, dok) = measure_designed();
    let rows = vec![
        Claim {
            id: "1",
            source: "[Z] §3.2, Eq. 3.10–3.11",
            source_figure: "the PTEM is a sum of pdfs; adding a threat adds one term; threats, obstacles and no-fly zones need not be distinguished",
            measured: format!(
                "{} random maps (1–7 rotated Gaussians, half with a uniform rectangle), {} points: largest relative deviation from Σ pdf (full-covariance oracle) {:.1e}; adding a Gaussian changes f by exactly its pdf to {:.1e}",
                s.maps, s.points, s.rel_sum, s.rel_added
            ),
            reproduced: s.rel_sum < 1e-12 && s.rel_added < 1e-12,
            cause: "",
            test: "ch3::the_ptem_is_a_sum_of_pdfs_one_term_per_threat",
        },
        Claim {
            id: "2",
            source: "[Z] §3.4, Eq. 3.13–3.15",
            source_figure: "A1, A2, A3 partition the plane for fmax < fr; they are fixed in time when the means and σ are fixed",
            measured: format!(
                "{} cells of 20 maps (A1 / A2 / A3: {} / {} / {}): {} in a region other than the oracle's; fixed laws, t = 600 s, 1 h, 1 day: {} cells changed; one mean moving at 10 m/s (control): {} changed",
                r.cells,
                r.counts[0],
                r.counts[1],
                r.counts[2],
                r.misclassified,
                r.changed_fixed,
                r.changed_moving
            ),
            reproduced: r.misclassified == 0 && r.changed_fixed == 0 && r.changed_moving > 0,
            cause: "",
            test: "ch3::regions_partition_the_plane_and_are_fixed_in_time",
        },
        Claim {
            id: "3",
            source: "[Z] §3.5, Eq. 3.21, 3.24",
            source_figure: "D_u f is least at ψ_min = atan2(−f_y, −f_x), with value −‖∇f‖; every direction within ±90° of ψ_min has D_u f ≤ 0",
            measured: format!(
                "{} points, 0.05° sweep of the central-difference D_u f: argmin within {:.3}° of ψ_min, least value −‖∇f‖ to {:.1e}; directions inside ±90° with D_u f > 0: {}, outside with D_u f ≤ 0: {}",
                a.points,
                a.argmin_err_deg,
                a.value_rel_err,
                a.positive_inside,
                a.nonpositive_outside
            ),
            reproduced: a.argmin_err_deg <= 0.05
                && a.value_rel_err < 1e-6
                && a.positive_inside == 0
                && a.nonpositive_outside == 0,
            cause: "",
            test: "ch3::directional_derivative_is_least_at_psi_min_with_minus_the_gradient_norm",
        },
        Claim {
            id: "4",
            source: "[Z] §3.6, Eq. 3.32, 3.37",
            source_figure: "the minimum over a closed disk exists and lies at an interior local minimum (3.32) or on the boundary (3.37); several minimisers are possible",
            measured: format!(
                "{} random disks against a 160 × 720 polar grid + 3600 boundary points: engine above the grid on {}, at most {:.1e} below it; minimisers interior {} / boundary {}, failing (3.32)/(3.37) by finite differences {}; disks with several minimisers {}; designed ring (interior at the centre), offset disk (farthest boundary point), σx = 2σy (two points (0, ±r)): {}, within {:.1e} m",
                d.disks,
                d.worse_than_grid,
                d.gain_over_grid,
                d.interior,
                d.boundary,
                d.failed_condition,
                d.several,
                if dok {
                    "kinds and counts as derived"
                } else {
                    "kinds or counts differ"
                },
                dd
            ),
            reproduced: d.worse_than_grid == 0
                && d.failed_condition == 0
                && d.interior > 0
                && d.boundary > 0
                && dok,
            cause: "",
            test: "ch3::disk_minimum_is_interior_or_boundary_and_no_worse_than_a_dense_grid",
        },
    ];
    fidelity::check_section("ch3", "[Z] Ch. 3 — the PTEM (library: `Ptem`)", &rows);
}
