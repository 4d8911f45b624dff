//! [D] §2.2/§2.4 sense-and-avoid: the 500 ft / 10 s computation ([D] §2.4,
//! Eq. D-1–D-8), as pure functions in the source's units (ft, s, ft/s², knots in
//! [`knots_to_fps`]). Not part of any flight: the deliverable uses it to size the detection range.
//!
//! ## Resolutions of ambiguities
//!
//! The crate docs list these with one line and a link each.
//!
//! - **Sense and avoid** ([D] §2.4, D-1–D-8): pure functions in ft/s, g = 32.174 ft/s²,
//!   1 kt = 1.68781 ft/s; t iterates whole seconds (D-7); not part of any flight.

/// g in ft/s² (the [derived] table's value).
pub const G_FTPS2: f64 = 32.174;
/// 1 kt in ft/s.
pub const KT_FPS: f64 = 1.68781;
/// The Near-Mid-Air-Collision bubble, ft.
pub const NMAC_FT: f64 = 500.0;

pub fn knots_to_fps(kt: f64) -> f64 {
    kt * KT_FPS
}

/// Turn radius R = V² / (g tan β), Eq. D-1 (ft, with V in ft/s).
pub fn turn_radius_ft(v_fps: f64, bank_rad: f64) -> f64 {
    v_fps * v_fps / (G_FTPS2 * bank_rad.tan())
}

/// Turn rate γ = g tan β / V, Eq. D-2 (rad/s).
pub fn turn_rate_radps(v_fps: f64, bank_rad: f64) -> f64 {
    G_FTPS2 * bank_rad.tan() / v_fps
}

/// The miss distance d(t) between the manoeuvring and the non-manoeuvring aircraft, Eq. D-7
/// (equal to D-6, the form of D-4/D-5).
pub fn miss_distance_ft(v_fps: f64, bank_rad: f64, t: f64) -> f64 {
    let r = turn_radius_ft(v_fps, bank_rad);
    let g = turn_rate_radps(v_fps, bank_rad) * t;
    (2.0 * r * r * (1.0 - g.cos()) + v_fps * v_fps * t * t - 2.0 * r * v_fps * t * g.sin())
        .max(0.0)
        .sqrt()
}

/// The first whole second t = 0, 1, 2, … with d(t) ≥ `miss_ft` (D-7's iteration), up to
/// `t_max` s.
pub fn manoeuvre_time_s(v_fps: f64, bank_rad: f64, miss_ft: f64, t_max: u32) -> Option<u32> {
    (0..=t_max).find(|&t| miss_distance_ft(v_fps, bank_rad, t as f64) >= miss_ft)
}

/// The detection range (V_UAV + V_traffic)·t, Eq. D-8 (the source's "V_detection", D-4).
pub fn detection_range_ft(v_uav_fps: f64, v_traffic_fps: f64, t: f64) -> f64 {
    (v_uav_fps + v_traffic_fps) * t
}
