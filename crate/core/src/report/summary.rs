//! Summary: the stable, machine-readable description of a plan that
//! `summary.json`, `--json`, the web page and QGIS all read.
//!
//! Keys are a contract: add, never rename. Coverage keys are filled by the
//! coverage stage when it runs.

use crate::config::sensor::SensorConfig;
use crate::coverage::CoverageStats;
use crate::input::avoid::AvoidSummary;
use crate::input::crs::{to_wgs84, Crs, CrsError};
use crate::planners::{CellLayout, Plan};
use crate::report::s44::Compliance;
use crate::route::legs::Leg;
use crate::route::repair::Repair;
use crate::route::runin::RunReport;
use crate::safety::SafetyReport;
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
    /// The lower bound of path length over the survey area
    /// ([`crate::report::ideal::path_lower_bound_m`]), metres; filled by
    /// `pipeline::plan`.
    pub path_lower_bound_m: f64,
    /// `path_length_m / path_lower_bound_m`: 1 would be a perfect plan; `null`
    /// when the area has no water to survey.
    pub path_over_lower_bound: Option<f64>,
    /// `path_lower_bound_m / path_length_m` (≤ 1 for a plan that covers
    /// the area; 1 would be perfect); `null` like `path_over_lower_bound`.
    pub path_efficiency: Option<f64>,
    pub survey_length_m: f64,
    pub survey_time_s: f64,
    pub plan_ms: f64,
    pub face_side_m: f64,
    pub mesh_faces: usize,
    pub heading_deg: f64,
    pub parts: usize,
    /// The smallest and largest angle the planner could set (both the fixed
    /// angle for a fixed-angle head).
    pub aperture_min_deg: f64,
    pub aperture_max_deg: f64,
    /// The one opening angle of a fixed-angle head (`--aperture`); `null`
    /// when the aperture was chosen per depth between the limits.
    pub aperture_fixed_deg: Option<f64>,
    pub speed_ms: f64,
    /// The sonar's top ping rate, Hz, and the sound speed, m/s: survey legs
    /// sail at `min(speed_ms, r·min(ping_rate_max_hz, c/2R))`.
    pub ping_rate_max_hz: f64,
    pub sound_speed_ms: f64,
    /// Survey legs slowed below `speed_ms` by the ping rate.
    pub slowed_survey_legs: usize,
    /// The slowest survey leg's speed, m/s (`null` without survey legs).
    pub min_survey_speed_ms: Option<f64>,
    pub draft_m: f64,
    pub tide_m: f64,
    pub min_depth_m: f64,
    pub epsg: Option<u32>,
    pub value_convention: Option<String>,
    pub warnings: Vec<String>,
    /// Where to set the aperture: the first leg and every leg where it
    /// changes (filled by `pipeline::plan`, which knows the CRS).
    pub aperture_schedule: Vec<ApertureStep>,
    /// Mission items in the autopilot files (home, waypoints, speed
    /// changes); `null` when none were written.
    pub waypoints: Option<usize>,
    /// Path vertices the autopilot thinning removed.
    pub waypoints_dropped: Option<usize>,
    /// Douglas–Peucker tolerance of the autopilot thinning at the widest
    /// swath, metres (the largest a survey vertex got).
    pub thinning_tolerance_m: Option<f64>,
    /// How that tolerance narrows with the local swath `w`: a vertex may
    /// move `tolerance · (w / w_widest)^exponent` (0.5: with the square
    /// root of the swath; 0: one tolerance everywhere).
    pub thinning_swath_exponent: Option<f64>,
    /// Swath coverage lost by the thinned autopilot path, percentage points;
    /// `null` when not thinned or not evaluated.
    pub thinning_coverage_cost_pp: Option<f64>,
    /// Coverage figures, present when the plan was evaluated.
    #[serde(flatten, skip_serializing_if = "Option::is_none")]
    pub coverage: Option<CoverageSummary>,
    /// Heading changes of more than 45° along the whole path (see
    /// [`turn_count`]).
    pub turns: usize,
    /// S-44 compliance (`--order`), when an order was given and the plan
    /// was evaluated.
    pub compliance: Option<Compliance>,
    /// Infill figures (`swathplan infill`).
    pub infill: Option<InfillSummary>,
    /// Crossline figures (`--crosslines`), absent without crosslines.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crosslines: Option<CrosslineSummary>,
    /// Sorties and fleets (`--endurance`, `--vessels`), absent without.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sorties: Option<crate::route::sorties::SortieReport>,
    /// What the safety check saw along the whole path, and what the path
    /// repair changed before it.
    pub safety: SafetySummary,
    /// The run-ins and run-outs (`--run-in`, `--run-out`): lengths asked,
    /// how many were added, shortened (and the shortest) or left out.
    pub run_in_out: RunReport,
    /// The no-go areas (`--avoid`) and the survey area each removed.
    pub avoid: Vec<AvoidSummary>,
    /// The cells the area was split into, each with its line heading
    /// (the adaptive planner; empty for the others). Filled by
    /// `pipeline::plan`, which knows the CRS.
    pub cells: Vec<CellSummary>,
    /// The plan sailed in the opposite order (`reverse`).
    pub reversed: bool,
    /// Where the survey was started (`first_line`: a survey leg number or
    /// a corner, `ne`…), `null` when not asked.
    pub first_line: Option<String>,
    /// The leg of the full plan a resumed plan starts at (`resume_from`);
    /// the legs keep the full plan's ids, leg 0 is the transit from the
    /// vessel's position. `null` for a full plan.
    pub resumed_from_leg: Option<u32>,
    /// Lanes of the back-and-forth planners visited in a skip order so
    /// every U-turn fits the turn radius (`skip_lanes`).
    pub skip_lanes: bool,
}

/// `summary.json` → `cells`: one cell of the area decomposition.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CellSummary {
    pub id: u32,
    /// Line direction, degrees clockwise from grid north.
    pub heading_deg: f64,
    /// Survey area of the cell, m².
    pub area_m2: f64,
    /// Survey lines swept in the cell (its infill included).
    pub lines: usize,
    /// A point on the cell (WGS 84), where `plan.png` labels it.
    pub at_lon: f64,
    pub at_lat: f64,
}

/// `summary.json` → `safety`: the check's figures ([`SafetyReport`]) and
/// the repair's ([`Repair`]), metres rounded to the millimetre.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct SafetySummary {
    /// Samples checked along survey legs, turns and transits.
    pub samples: u64,
    /// Shallowest water under any sample after tide, metres.
    pub min_depth_m: Option<f64>,
    /// The minimum depth checked against, metres.
    pub required_depth_m: f64,
    /// Closest approach to land, nodata, shallows or a no-go area, metres
    /// (to about half a DEM cell; `null` when nothing unsafe is on the grid).
    pub closest_approach_m: Option<f64>,
    /// The clearance checked against, metres.
    pub clearance_m: f64,
    /// Largest distance between consecutive samples, metres.
    pub max_sample_spacing_m: f64,
    /// Runs of the planner's path that left safe water and were cut.
    pub runs_cut: usize,
    /// Track cut out by the repair, metres.
    pub cut_m: f64,
    /// Routed transits the repair added.
    pub reroutes: usize,
    /// Pieces left out: no safe water reaches them from the rest of the path.
    pub pieces_dropped: usize,
    /// Their length, metres.
    pub dropped_m: f64,
}

impl SafetySummary {
    pub fn new(s: &SafetyReport, r: &Repair) -> Self {
        let finite = |v: f64| (v.is_finite() && v < f64::MAX / 2.0).then(|| r3(v));
        SafetySummary {
            samples: s.samples,
            min_depth_m: finite(s.min_depth_m),
            required_depth_m: r3(s.required_depth_m),
            closest_approach_m: finite(s.closest_approach_m),
            clearance_m: r3(s.clearance_m),
            max_sample_spacing_m: r3(s.max_sample_spacing_m),
            runs_cut: r.runs_cut,
            cut_m: r3(r.cut_m),
            reroutes: r.reroutes,
            pieces_dropped: r.pieces_dropped,
            dropped_m: r3(r.dropped_m),
        }
    }
}

/// `summary.json` → `crosslines`: the check lines across the main scheme.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct CrosslineSummary {
    /// The share asked for, % of the main scheme's survey length.
    pub requested_pct: f64,
    /// Crossline heading, degrees from grid north (0–180).
    pub heading_deg: f64,
    /// Crossline legs (pieces of straight lines on safe water).
    pub legs: usize,
    /// Total crossline (logging) length, metres.
    pub length_m: f64,
    /// Main-scheme survey (logging) length, metres.
    pub main_scheme_m: f64,
    /// Crossline length over main-scheme length, %.
    pub share_pct: f64,
    /// Main survey legs at least `min_line_m` long.
    pub main_lines: usize,
    /// Of those, the legs some crossline crosses.
    pub main_lines_crossed: usize,
    /// The `leg_id`s of those no crossline crosses (no straight line at
    /// the crossline heading reaches them on safe water).
    pub not_crossed: Vec<u32>,
    /// Shortest crossline piece kept and shortest main leg counted, metres.
    pub min_line_m: f64,
    /// Depth range under the crosslines, metres.
    pub depth_min_m: Option<f64>,
    pub depth_max_m: Option<f64>,
}

/// What an infill plan adds to the coverage it was planned for.
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct InfillSummary {
    /// Gaps of the given coverage raster, m².
    pub gap_area_before_m2: f64,
    /// Swath coverage of the given raster and the infill lines together,
    /// % of the valid cells (`null` when not evaluated).
    pub combined_coverage_pct: Option<f64>,
    pub combined_gap_area_m2: Option<f64>,
}

/// Distance the heading must hold to within [`TURN_SETTLE_DEG`] for a turn
/// to end, metres.
pub const TURN_SETTLE_M: f64 = 10.0;
/// Heading wobble that still counts as settled, degrees.
pub const TURN_SETTLE_DEG: f64 = 10.0;

/// Heading changes within this of a threshold count as on it: a mesh
/// tour's zigzag along a straight edge turns by exactly 45°, and the last
/// bits of `atan2` differ between the Linux and Windows builds, which made
/// their turn counts differ.
const ANGLE_EPS_DEG: f64 = 1e-6;

/// Turns of the path: the heading (of each path segment, all legs in
/// order, transits included) leaving its settled direction by more than
/// 45°. The settled direction is the last heading held within
/// [`TURN_SETTLE_DEG`] for [`TURN_SETTLE_M`]. One turn lasts until the heading has held within
/// [`TURN_SETTLE_DEG`] for [`TURN_SETTLE_M`], so a U-turn made of one arc
/// counts once, a U-turn with a long straight between two 90° corners
/// counts twice, and a zig-zag counts every corner.
pub fn turn_count(legs: &[Leg]) -> usize {
    let mut pts: Vec<[f64; 2]> = Vec::new();
    for l in legs {
        for &p in &l.points_proj {
            if !pts
                .last()
                .is_some_and(|q| (q[0] - p[0]).hypot(q[1] - p[1]) <= 1e-6)
            {
                pts.push(p);
            }
        }
    }
    let diff = |a: f64, b: f64| {
        let d = (a - b).rem_euclid(360.0);
        d.min(360.0 - d)
    };
    let (mut turns, mut reference, mut turning) = (0usize, None::<f64>, false);
    let (mut anchor, mut held) = (0.0, 0.0);
    for w in pts.windows(2) {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        let len = dx.hypot(dy);
        let h = dx.atan2(dy).to_degrees();
        let Some(r) = reference else {
            reference = Some(h);
            (anchor, held) = (h, len);
            continue;
        };
        if diff(h, anchor) <= TURN_SETTLE_DEG + ANGLE_EPS_DEG {
            held += len;
        } else {
            (anchor, held) = (h, len);
        }
        if !turning && diff(h, r) > 45.0 + ANGLE_EPS_DEG {
            turns += 1;
            turning = true;
        }
        if held >= TURN_SETTLE_M {
            reference = Some(anchor);
            turning = false;
        }
    }
    turns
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

/// Coverage keys of `summary.json` (docs/algorithm.md §5).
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
    pub fn new(s: &CoverageStats, evaluate_ms: f64) -> Self {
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
            path_lower_bound_m: 0.0,
            path_over_lower_bound: None,
            path_efficiency: None,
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
            aperture_min_deg: c.sensor.aperture.limits().0,
            aperture_max_deg: c.sensor.aperture.limits().1,
            aperture_fixed_deg: c.sensor.aperture.fixed_deg(),
            speed_ms: c.speed_ms,
            ping_rate_max_hz: c.ping_rate_max_hz,
            sound_speed_ms: c.sound_speed_ms,
            slowed_survey_legs: plan
                .legs
                .iter()
                .filter(|l| l.logging && l.speed_ms < c.speed_ms - 1e-9)
                .count(),
            min_survey_speed_ms: plan
                .legs
                .iter()
                .filter(|l| l.logging)
                .map(|l| r3(l.speed_ms))
                .reduce(f64::min),
            draft_m: c.draft_m,
            tide_m: c.tide_m,
            min_depth_m: c.min_depth_m,
            reversed: c.reverse,
            first_line: c.first_line.map(|f| match f {
                crate::config::FirstLine::Leg(n) => n.to_string(),
                crate::config::FirstLine::Corner(k) => format!("{k:?}").to_lowercase(),
            }),
            resumed_from_leg: plan.resumed_from_leg,
            skip_lanes: c.skip_lanes,
            epsg: None,
            value_convention: None,
            warnings: plan.warnings.clone(),
            aperture_schedule: Vec::new(),
            waypoints: None,
            waypoints_dropped: None,
            thinning_tolerance_m: None,
            thinning_swath_exponent: None,
            thinning_coverage_cost_pp: None,
            coverage: None,
            turns: turn_count(&plan.legs),
            compliance: None,
            infill: None,
            crosslines: None,
            sorties: None,
            safety: SafetySummary::new(&plan.safety, &plan.repair),
            run_in_out: plan.runs.clone(),
            avoid: Vec::new(),
            cells: Vec::new(),
        }
    }
}

/// The aperture schedule: where the operator (or the sonar's automation)
/// must change the opening angle along the path.
///
/// One step at the first leg and one at every leg whose aperture differs
/// from the previous leg's (the same test as
/// [`crate::route::legs::aperture_changes`], so there are `aperture_changes + 1`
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

/// The cells of `layout` for the summary, their label points in WGS 84
/// (`to_projected`: local metres → the raster's CRS).
pub fn cell_summaries(
    layout: &CellLayout,
    to_projected: impl Fn([f64; 2]) -> [f64; 2],
    crs: &Crs,
) -> Result<Vec<CellSummary>, CrsError> {
    let mut pts: Vec<[f64; 2]> = layout
        .cells
        .iter()
        .map(|c| to_projected(c.label_at))
        .collect();
    to_wgs84(crs, &mut pts)?;
    Ok(layout
        .cells
        .iter()
        .zip(pts)
        .enumerate()
        .map(|(i, (c, p))| CellSummary {
            id: i as u32 + 1,
            heading_deg: r3(c.heading_deg.rem_euclid(360.0)),
            area_m2: c.area_m2.round(),
            lines: c.lines,
            at_lon: (p[0] * 1e8).round() / 1e8,
            at_lat: (p[1] * 1e8).round() / 1e8,
        })
        .collect())
}

/// The comparison table of `swathplan compare` and the web page's compare
/// mode (Markdown), one row per planner.
pub fn compare_table(rows: &[Summary]) -> String {
    let mut t = String::from("| planner | coverage % | sounding coverage % | overlap % | path length (m) | path / lower bound | survey time (min) | legs | aperture changes | turns | plan (ms) | evaluate (ms) |\n|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for s in rows {
        let c = s.coverage.as_ref();
        let f = |x: Option<f64>| x.map_or("–".to_string(), |v| format!("{v:.2}"));
        t += &format!(
            "| {} | {} | {} | {} | {:.0} | {} | {:.1} | {} | {} | {} | {:.0} | {} |\n",
            s.planner,
            f(c.map(|c| c.coverage_pct)),
            f(c.map(|c| c.sounding_coverage_pct)),
            f(c.map(|c| c.overlap_pct)),
            s.path_length_m,
            f(s.path_over_lower_bound),
            s.survey_time_s / 60.0,
            s.legs,
            s.aperture_changes,
            s.turns,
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
    sensor: &SensorConfig,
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;

    fn leg(points: Vec<[f64; 2]>) -> Leg {
        let mut l = testutil::legs()[0].clone();
        l.points_proj = points;
        l
    }

    #[test]
    fn safety_summary_rounds_and_writes_unbounded_figures_as_null() {
        let report = SafetyReport {
            samples: 12,
            min_depth_m: 3.123_456,
            required_depth_m: 2.0,
            closest_approach_m: f64::INFINITY,
            clearance_m: 0.0,
            max_sample_spacing_m: 0.499_999_9,
        };
        let repair = Repair {
            runs_cut: 2,
            cut_m: 10.000_4,
            reroutes: 3,
            pieces_dropped: 0,
            dropped_m: 0.0,
        };
        let j = serde_json::to_value(SafetySummary::new(&report, &repair)).unwrap();
        assert_eq!(j["samples"], 12);
        assert_eq!(j["min_depth_m"], 3.123);
        assert!(j["closest_approach_m"].is_null());
        assert_eq!(j["max_sample_spacing_m"], 0.5);
        assert_eq!(j["runs_cut"], 2);
        assert_eq!(j["cut_m"], 10.0);
        assert_eq!(j["reroutes"], 3);
    }

    #[test]
    fn turns_count_heading_changes_over_45_degrees() {
        // A U-turn as one 10 m arc between two long lines: one turn.
        let mut p = vec![[0.0, 0.0], [100.0, 0.0]];
        for i in 1..=18 {
            let a = std::f64::consts::PI * (i as f64 / 18.0 - 0.5);
            p.push([100.0 + 10.0 * a.cos(), 10.0 + 10.0 * a.sin()]);
        }
        p.push([0.0, 20.0]);
        assert_eq!(turn_count(&[leg(p)]), 1);
        // Two 90° corners 30 m apart: two turns; 30° bends: none.
        let sq = vec![[0.0, 0.0], [100.0, 0.0], [100.0, 30.0], [0.0, 30.0]];
        assert_eq!(turn_count(&[leg(sq)]), 2);
        let bends = vec![[0.0, 0.0], [50.0, 0.0], [93.3, 25.0], [143.3, 25.0]];
        assert_eq!(turn_count(&[leg(bends)]), 0);
        // Across legs: the corner between two legs counts.
        let (a, b) = (
            leg(vec![[0.0, 0.0], [50.0, 0.0]]),
            leg(vec![[50.0, 0.0], [50.0, 50.0]]),
        );
        assert_eq!(turn_count(&[a, b]), 1);
    }

    #[test]
    fn one_step_at_the_start_and_per_change() {
        let legs = testutil::legs();
        let s = aperture_schedule(&legs, &testutil::crs()).unwrap();
        assert_eq!(s.len(), crate::route::legs::aperture_changes(&legs) + 1);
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
