//! The [B] case study of `specs/bb-delivery.mission` ([B] §3, Table 1) as a Plan, with the
//! grid resolution as a parameter (the full 200 × 200 × 250 grid or a reduced one for tests).
#![allow(dead_code)]

use sortie_engine::plan::*;

/// The spec's six peaks (B-1: the source gives none; see the spec's header).
pub fn bb_terrain() -> Terrain {
    let peak = |c: [f64; 2], h: f64, e: [f64; 2]| Peak {
        height_m: h,
        center_m: c,
        extent_m: e,
    };
    Terrain {
        peaks: vec![
            peak([5000.0, 5500.0], 690.0, [1500.0, 1200.0]),
            peak([3000.0, 7000.0], 450.0, [1000.0, 1000.0]),
            peak([7000.0, 3500.0], 500.0, [1200.0, 900.0]),
            peak([2000.0, 3000.0], 350.0, [1500.0, 1500.0]),
            peak([8000.0, 8000.0], 400.0, [1000.0, 1300.0]),
            peak([5500.0, 1500.0], 300.0, [800.0, 800.0]),
        ],
    }
}

pub fn bb_prediction(cells: [u32; 3]) -> Prediction {
    Prediction {
        name: "delivery".into(),
        from_m: [1000.0, 9000.0, 0.0],
        from_t_s: 0.0,
        to_m: [9000.0, 2000.0, 0.0],
        to_t_s: 767.0,
        cruise_mps: 14.0,
        accel_h_mps2: 4.0,
        accel_v_mps2: 4.0,
        vmax_mps: 17.0,
        clearance_m: 4.0,
        margin_m: 3.0,
        strs_window_s: 30.0,
        grid_area: Area {
            x_min_m: 0.0,
            x_max_m: 10_000.0,
            y_min_m: 0.0,
            y_max_m: 10_000.0,
        },
        grid_z_m: [0.0, 700.0],
        grid_cells: cells,
        altitude_band_m: [3.0, 10.0],
        diffusion_m2ps: 1.0,
        heuristic_weights: [0.1, 0.3, 0.6],
        smoothing_alpha: 0.3,
        smoothing_iterations: 100,
        buffer_cells: 3,
        samples: 400,
        output_step_s: 120.0,
    }
}

pub fn bb_plan(cells: [u32; 3]) -> Plan {
    Plan {
        format_version: PLAN_FORMAT_VERSION,
        name: "bb-delivery".into(),
        seed: 11,
        area: Area {
            x_min_m: 0.0,
            x_max_m: 10_000.0,
            y_min_m: 0.0,
            y_max_m: 10_000.0,
        },
        duration_s: 780.0,
        step_s: 1.0,
        dynamics_step_s: 0.1,
        estimation_period_s: 1.0,
        map: ThreatMap {
            fmax_per_m2: None,
            fr_per_m2: per_km2_to_per_m2(0.025),
            threats: vec![],
            zones: vec![],
            collision: None,
        },
        terrain: Some(bb_terrain()),
        targets: vec![],
        intruders: vec![],
        vehicles: vec![],
        teams: vec![],
        predictions: vec![bb_prediction(cells)],
        rules: vec![],
        checks: vec![],
        expectations: vec![],
        uncertainty: Default::default(),
    }
}
