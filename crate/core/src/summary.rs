//! Summary: the stable, machine-readable description of a plan that
//! `summary.json`, `--json`, the web page and QGIS all read.
//!
//! Keys are a contract: add, never rename. Coverage keys are filled by the
//! coverage stage when it runs.

use crate::crs::{to_wgs84, Crs, CrsError};
use crate::legs::Leg;
use crate::plan::Plan;
use serde::Serialize;

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct RegionSummary {
    pub id: u32,
    pub depth_min_m: f64,
    pub depth_mean_m: f64,
    pub depth_max_m: f64,
    pub aperture_deg: f64,
    pub faces: usize,
    /// The aperture hit its maximum: the real swath is narrower than W.
    pub clamped: bool,
    pub swath_mean_m: f64,
    /// Leg of the region's faces (mdnuc+ refines depth-limited regions).
    pub face_side_m: f64,
}

#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Summary {
    pub planner: String,
    pub resolution_m: f64,
    pub beams: u32,
    pub footprint_width_m: f64,
    pub regions: Vec<RegionSummary>,
    pub gates: usize,
    pub aperture_changes: usize,
    pub legs: usize,
    pub survey_legs: usize,
    pub path_length_m: f64,
    pub survey_length_m: f64,
    pub survey_time_s: f64,
    pub plan_ms: f64,
    pub face_side_m: f64,
    pub mesh_faces: usize,
    pub heading_deg: f64,
    pub parts: usize,
    pub aperture_min_deg: f64,
    pub aperture_max_deg: f64,
    pub speed_ms: f64,
    pub draft_m: f64,
    pub tide_m: f64,
    pub min_depth_m: f64,
    pub epsg: Option<u32>,
    pub value_convention: Option<String>,
    pub warnings: Vec<String>,
    /// Where to set the aperture: the first leg and every leg where it
    /// changes (filled by [`crate::pipeline::plan`], which knows the CRS).
    pub aperture_schedule: Vec<ApertureStep>,
    /// Mission items in the autopilot files (home, waypoints, speed
    /// changes); `null` when none were written.
    pub waypoints: Option<usize>,
    /// Path vertices the autopilot thinning removed.
    pub waypoints_dropped: Option<usize>,
    /// Douglas–Peucker tolerance of the autopilot thinning, metres.
    pub thinning_tolerance_m: Option<f64>,
    /// Swath coverage lost by the thinned autopilot path, percentage points;
    /// `null` when not thinned or not evaluated.
    pub thinning_coverage_cost_pp: Option<f64>,
    /// Coverage figures, present when the plan was evaluated.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<CoverageSummary>,
}

/// One entry of the aperture schedule: from the start of leg `leg_id`
/// (at WGS 84 `at_lon`, `at_lat`), set the aperture to `aperture_deg`.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct ApertureStep {
    pub leg_id: u32,
    pub aperture_deg: f64,
    pub at_lon: f64,
    pub at_lat: f64,
}

/// Coverage keys of `summary.json` (ALGORITHM.md §5).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CoverageSummary {
    pub coverage_pct: f64,
    pub sounding_coverage_pct: f64,
    pub overlap_pct: f64,
    pub soundings_per_cell: f64,
    pub valid_cells: u64,
    pub gap_area_m2: f64,
    pub evaluate_ms: f64,
}

impl CoverageSummary {
    pub fn new(s: &crate::coverage::CoverageStats, evaluate_ms: f64) -> Self {
        CoverageSummary {
            coverage_pct: r3(s.coverage_pct),
            sounding_coverage_pct: r3(s.sounding_coverage_pct),
            overlap_pct: r3(s.overlap_pct),
            soundings_per_cell: r3(s.soundings_per_cell),
            valid_cells: s.valid_cells,
            gap_area_m2: r3(s.gap_area_m2),
            evaluate_ms: r3(evaluate_ms),
        }
    }
}

/// Rounds for stable, readable JSON (centimetres, milli-degrees).
fn r3(x: f64) -> f64 {
    if x.is_finite() {
        (x * 1000.0).round() / 1000.0
    } else {
        x
    }
}

impl Summary {
    pub fn from_plan(plan: &Plan) -> Summary {
        let c = &plan.config;
        Summary {
            planner: c.planner.as_str().to_string(),
            resolution_m: c.sensor.resolution_m,
            beams: c.sensor.beams,
            footprint_width_m: r3(plan.footprint_width_m),
            regions: plan
                .regions
                .iter()
                .map(|r| RegionSummary {
                    id: r.id,
                    depth_min_m: r3(r.depth_min_m),
                    depth_mean_m: r3(r.depth_mean_m),
                    depth_max_m: r3(r.depth_max_m),
                    aperture_deg: r3(r.aperture_deg),
                    faces: r.faces,
                    clamped: r.clamped,
                    swath_mean_m: r3(r.swath_mean_m),
                    face_side_m: r3(r.face_side_m),
                })
                .collect(),
            gates: plan.gates.len(),
            aperture_changes: plan.aperture_changes,
            legs: plan.legs.len(),
            survey_legs: plan.legs.iter().filter(|l| l.logging).count(),
            path_length_m: r3(plan.path_length_m),
            survey_length_m: r3(plan
                .legs
                .iter()
                .filter(|l| l.logging)
                .map(|l| l.length_m)
                .sum()),
            survey_time_s: r3(plan.survey_time_s),
            plan_ms: r3(plan.plan_ms),
            face_side_m: r3(plan.mesh.face_side_m),
            mesh_faces: plan.mesh.len(),
            heading_deg: r3(plan.heading_deg),
            parts: plan.parts,
            aperture_min_deg: c.sensor.aperture_min_deg,
            aperture_max_deg: c.sensor.aperture_max_deg,
            speed_ms: c.speed_ms,
            draft_m: c.draft_m,
            tide_m: c.tide_m,
            min_depth_m: c.min_depth_m,
            epsg: None,
            value_convention: None,
            warnings: plan.warnings.clone(),
            aperture_schedule: Vec::new(),
            waypoints: None,
            waypoints_dropped: None,
            thinning_tolerance_m: None,
            thinning_coverage_cost_pp: None,
            coverage: None,
        }
    }
}

/// The aperture schedule: where the operator (or the sonar's automation)
/// must change the opening angle along the path.
///
/// One step at the first leg and one at every leg whose aperture differs
/// from the previous leg's (the same test as
/// [`crate::legs::aperture_changes`], so there are `aperture_changes + 1`
/// steps for a non-empty plan). Positions are the legs' first points in
/// WGS 84, degrees to 1e-8; apertures are rounded to 0.01°.
pub fn aperture_schedule(legs: &[Leg], crs: &Crs) -> Result<Vec<ApertureStep>, CrsError> {
    let mut steps = Vec::new();
    let mut prev: Option<f64> = None;
    for l in legs {
        if prev.is_some_and(|a| (a - l.aperture_deg).abs() <= 1e-9) {
            continue;
        }
        prev = Some(l.aperture_deg);
        let Some(&p) = l.points_proj.first() else {
            continue;
        };
        let mut p = [p];
        to_wgs84(crs, &mut p)?;
        steps.push(ApertureStep {
            leg_id: l.leg_id,
            aperture_deg: (l.aperture_deg * 100.0).round() / 100.0,
            at_lon: (p[0][0] * 1e8).round() / 1e8,
            at_lat: (p[0][1] * 1e8).round() / 1e8,
        });
    }
    Ok(steps)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::testutil;

    #[test]
    fn one_step_at_the_start_and_per_change() {
        let legs = testutil::legs();
        let s = aperture_schedule(&legs, &testutil::crs()).unwrap();
        assert_eq!(s.len(), crate::legs::aperture_changes(&legs) + 1);
        assert_eq!(
            (
                s[0].leg_id,
                s[0].aperture_deg,
                s[1].leg_id,
                s[1].aperture_deg
            ),
            (1, 122.6, 3, 131.25)
        );
        assert!((s[0].at_lon + 0.9).abs() < 0.5 && (s[0].at_lat - 37.5).abs() < 0.5);
        assert!(aperture_schedule(&[], &testutil::crs()).unwrap().is_empty());
    }
}

/// The comparison table of `swathplan compare` and the web page's compare
/// mode (Markdown), one row per planner.
pub fn compare_table(rows: &[Summary]) -> String {
    let mut t = String::from("| planner | coverage % | sounding coverage % | overlap % | path length (m) | survey time (min) | legs | aperture changes | plan (ms) | evaluate (ms) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for s in rows {
        let c = s.coverage.as_ref();
        let f = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.2}"));
        t += &format!(
            "| {} | {} | {} | {} | {:.0} | {:.1} | {} | {} | {:.0} | {} |\n",
            s.planner,
            f(c.map(|c| c.coverage_pct)),
            f(c.map(|c| c.sounding_coverage_pct)),
            f(c.map(|c| c.overlap_pct)),
            s.path_length_m,
            s.survey_time_s / 60.0,
            s.legs,
            s.aperture_changes,
            s.plan_ms,
            c.map_or("–".to_string(), |c| format!("{:.0}", c.evaluate_ms)),
        );
    }
    t
}

/// The report of `swathplan evaluate` (`evaluation.json`, `--json`) and of
/// the wasm `evaluate`: what was scored and its coverage figures.
pub fn evaluation_report(
    plan_name: &str,
    sensor: &crate::sensor::SensorConfig,
    legs: &[Leg],
    coverage: &CoverageSummary,
) -> serde_json::Value {
    serde_json::json!({
        "plan": plan_name,
        "resolution_m": sensor.resolution_m,
        "beams": sensor.beams,
        "legs": legs.len(),
        "path_length_m": legs.iter().map(|l| l.length_m).sum::<f64>(),
        "coverage": coverage,
    })
}
