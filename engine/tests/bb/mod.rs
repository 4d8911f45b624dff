//! The [B] case study: `specs/bb-delivery.mission`'s Plan (`tests/bb/plan.json`, written by
//! `sortie compile specs/bb-delivery.mission --emit plan`; `compiler/tests/specs` fails when it
//! no longer equals the spec's Plan: one source of truth), with the grid resolution as a
//! parameter (the spec's 200 × 200 × 250 grid or a reduced one for tests).
#![allow(dead_code)]

use sortie_engine::plan::*;

/// The shipped spec's Plan, as compiled.
pub fn spec_plan() -> Plan {
    serde_json::from_str(include_str!("plan.json")).expect("tests/bb/plan.json")
}

/// The spec's designed terrain (B-1: the source gives no peak parameters; see the header).
pub fn bb_terrain() -> Terrain {
    spec_plan().terrain.expect("the spec has terrain")
}

pub fn bb_prediction(cells: [u32; 3]) -> Prediction {
    let mut p = spec_plan().predictions.remove(0);
    p.grid_cells = cells;
    p
}

/// The spec's Plan with the grid `cells`; its checks removed (the tests judge the output).
pub fn bb_plan(cells: [u32; 3]) -> Plan {
    let mut plan = spec_plan();
    plan.predictions[0].grid_cells = cells;
    plan.checks.clear();
    plan
}
