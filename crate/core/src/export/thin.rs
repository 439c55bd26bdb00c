//! Thinning the path for autopilots, which store a limited number of
//! mission items (ArduPilot Rover: 700 on many boards with the default
//! storage): Douglas–Peucker ([`geo::Simplify`]) on each leg in the
//! projected CRS, with the smallest tolerance whose mission fits, and the
//! coverage cost of the thinned path measured with the real coverage model.
//!
//! Each leg is simplified on its own, so its first and last points — where
//! the aperture and speed change — are never removed. A simplified segment
//! that would leave the water (or cross water shallower than the minimum
//! depth) gets back the dropped vertex farthest from it until it stays wet,
//! so thinning never cuts a corner over land. The water is the plan's safe
//! water (minimum depth, no-go areas, clearance), and the thinned mission
//! goes through the same dense safety check as the plan's legs.

use super::ExportError;
use crate::coverage::{rescore_changed, Coverage};
use crate::input::depth::DepthModel;
use crate::load::Inputs;
use crate::pipeline::{coverage_config, EvaluateOptions, PlanOutput};
use crate::progress::{Progress, Stage};
use crate::route::legs::Leg;
use crate::route::transit::Router;
use crate::safety::{SafeWater, SafetyError, SafetyReport};
use geo::{LineString, Simplify};

/// Limits of the autopilot thinning.
#[derive(Clone, Debug, PartialEq)]
pub struct ThinConfig {
    /// Mission items the autopilot stores, home included. Default 700.
    pub max_waypoints: usize,
    /// Coverage the thinning may cost before a warning, percentage points
    /// of swath coverage. Default 0.5.
    pub max_cost_pp: f64,
}

impl Default for ThinConfig {
    fn default() -> Self {
        ThinConfig {
            max_waypoints: 700,
            max_cost_pp: 0.5,
        }
    }
}

/// The thinned legs and what thinning did.
#[derive(Clone, Debug)]
pub struct Thinning {
    pub legs: Vec<Leg>,
    /// Mission items written (home, waypoints and speed changes).
    pub waypoints: usize,
    /// Vertices removed by thinning.
    pub waypoints_dropped: usize,
    /// Douglas–Peucker tolerance used, metres (0 = not thinned).
    pub tolerance_m: f64,
    /// Swath coverage of the unthinned minus the thinned path, percentage
    /// points; `None` when not thinned or not evaluated.
    pub coverage_cost_pp: Option<f64>,
    pub warnings: Vec<String>,
}

/// Simplifies every leg with tolerance `tol_m` (metres). With `water`, a
/// simplified segment that leaves it gets dropped vertices back.
pub fn simplify_legs(legs: &[Leg], tol_m: f64, water: Option<&Water>) -> Vec<Leg> {
    legs.iter()
        .map(|l| {
            if tol_m <= 0.0 || l.points_proj.len() <= 2 {
                return l.clone();
            }
            let ls: LineString<f64> = l.points_proj.iter().map(|p| (p[0], p[1])).collect();
            let mut keep = ls.simplify_idx(tol_m);
            if let Some(w) = water {
                keep = w.repair(&l.points_proj, keep);
            }
            Leg {
                points_proj: keep.iter().map(|&i| l.points_proj[i]).collect(),
                ..l.clone()
            }
        })
        .collect()
}

/// The navigable water of the plan, for keeping thinned segments wet.
pub struct Water<'a> {
    router: Router<'a>,
    depth: &'a DepthModel,
}

impl<'a> Water<'a> {
    /// Water at least `min_depth_m` deep after tide, with no no-go areas
    /// and no clearance.
    pub fn new(depth: &'a DepthModel, min_depth_m: f64, tide_m: f64) -> Self {
        Self::on(SafeWater::new(depth, min_depth_m, tide_m, Vec::new(), 0.0))
    }

    /// The safe water the plan was made on (no-go areas, clearance).
    pub fn on(water: SafeWater<'a>) -> Self {
        let depth = water.depth();
        Water {
            router: Router::on(water),
            depth,
        }
    }

    /// The safety check of the thinned mission: every segment, densely.
    pub fn check(&self, legs: &[Leg]) -> Result<SafetyReport, SafetyError> {
        let water = self.router.safe_water();
        let mut report = water.report();
        for l in legs {
            let pts: Vec<[f64; 2]> = l
                .points_proj
                .iter()
                .map(|q| self.depth.to_local(q[0], q[1]))
                .collect();
            water.check_polyline(&pts, "mission segment", l.leg_id, &mut report)?;
        }
        Ok(report)
    }

    fn clear(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let (a, b) = (
            self.depth.to_local(a[0], a[1]),
            self.depth.to_local(b[0], b[1]),
        );
        self.router.clear(a, b)
    }

    /// Re-inserts dropped vertices until every kept segment stays on water
    /// (segments of the original path that are already dry stay as they
    /// are).
    fn repair(&self, pts: &[[f64; 2]], keep: Vec<usize>) -> Vec<usize> {
        crate::route::path::keep_clear(pts, keep, |a, b| self.clear(a, b))
    }
}

/// The smallest tolerance (to 1 mm, by bisection) whose mission has at most
/// `max` items, with the thinned legs; `None` when even the largest
/// tolerance (every leg reduced to its end points, plus the vertices kept to
/// stay on water) does not fit.
pub fn fit_tolerance(legs: &[Leg], max: usize, water: Option<&Water>) -> Option<(f64, Vec<Leg>)> {
    use super::autopilot::mission_len;
    if mission_len(legs) <= max {
        return Some((0.0, legs.to_vec()));
    }
    let b = extent(legs);
    let mut hi = b.max(1.0);
    let thinned_hi = simplify_legs(legs, hi, water);
    if mission_len(&thinned_hi) > max {
        return None;
    }
    let (mut lo, mut best) = (0.0, thinned_hi);
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        let t = simplify_legs(legs, mid, water);
        if mission_len(&t) <= max {
            hi = mid;
            best = t;
        } else {
            lo = mid;
        }
    }
    Some((hi, best))
}

/// [`fit_tolerance`], or when nothing fits `max`, the smallest mission
/// thinning can make (every leg reduced to its ends plus the vertices that
/// keep it on water) with a warning giving its size: the budget is never
/// met by leaving the water, and the file is never the unthinned path.
pub fn fit_mission(
    legs: &[Leg],
    max: usize,
    water: Option<&Water>,
) -> (f64, Vec<Leg>, Option<String>) {
    if let Some((tol, thinned)) = fit_tolerance(legs, max, water) {
        return (tol, thinned, None);
    }
    let tol = extent(legs).max(1.0);
    let t = simplify_legs(legs, tol, water);
    let n = super::autopilot::mission_len(&t);
    let warning = format!(
        "the autopilot mission needs at least {n} items (leg ends and the vertices that keep it on water), more than --max-waypoints {max}; written with {n}: split the plan or raise the limit if the autopilot stores more"
    );
    (tol, t, Some(warning))
}

fn extent(legs: &[Leg]) -> f64 {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in legs.iter().flat_map(|l| &l.points_proj) {
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    (b[2] - b[0]).hypot(b[3] - b[1])
}

/// Do two thinnings of the same legs keep the same vertices?
fn same_points(a: &[Leg], b: &[Leg]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x.points_proj == y.points_proj)
}

fn vertices(legs: &[Leg]) -> usize {
    legs.iter().map(|l| l.points_proj.len()).sum()
}

/// Thins `out`'s legs to `cfg.max_waypoints` mission items and, when the
/// plan was evaluated (`eval` and `out.coverage`), scores the thinned legs
/// with the same coverage settings: the cost is the drop in swath coverage.
/// If the cost exceeds `cfg.max_cost_pp` nothing smaller fits the limit (the
/// tolerance is already the smallest that does), so the result is kept and
/// a warning says so.
pub fn thin_for_autopilot(
    inputs: &Inputs,
    out: &PlanOutput,
    eval: Option<&EvaluateOptions>,
    cfg: &ThinConfig,
    progress: &mut dyn Progress,
) -> Result<Thinning, ExportError> {
    let legs = &out.plan.legs;
    let c = &out.plan.config;
    let water = Water::on(SafeWater::new(
        &inputs.depth,
        c.min_depth_m,
        c.tide_m,
        inputs.avoid.clone(),
        c.clearance_m,
    ));
    let mut warnings = Vec::new();
    let (tol, thinned, warning) = fit_mission(legs, cfg.max_waypoints, Some(&water));
    warnings.extend(warning);
    let (mut tol, mut thinned) = (tol, thinned);
    // Swath coverage is what thinning can lose: scored only where the
    // thinned legs depart from the plan's, against the plan's evaluation.
    let score_cost = |cand: &[Leg],
                      cov: &crate::coverage::Coverage,
                      e: &EvaluateOptions,
                      progress: &mut dyn Progress|
     -> Result<f64, ExportError> {
        Ok(cov.stats.coverage_pct - thinned_coverage_pct(inputs, out, cov, cand, e, progress)?)
    };
    let mut cost = match (eval, &out.coverage) {
        (Some(e), Some(cov)) if vertices(legs) > vertices(&thinned) => {
            Some(score_cost(&thinned, cov, e, progress)?)
        }
        _ => None,
    };
    // The cost is not monotone in the tolerance (a coarser line can fall
    // where the swath edges still meet): when the smallest fitting
    // tolerance costs too much, try a few coarser ones (which fit too) and
    // keep the cheapest.
    if let (Some(pp), Some(e), Some(cov)) = (cost, eval, &out.coverage) {
        if pp > cfg.max_cost_pp {
            let mut best = (pp, tol, None);
            let mut scored = vec![thinned.clone()];
            for f in [1.15, 1.35, 1.6] {
                let cand = simplify_legs(legs, tol * f, Some(&water));
                // A coarser tolerance often gives the same mission (always
                // when nothing fitted and every leg is down to its ends):
                // its cost is known, so it is not scored again.
                if scored.iter().any(|t| same_points(t, &cand)) {
                    continue;
                }
                let cpp = score_cost(&cand, cov, e, progress)?;
                scored.push(cand.clone());
                if cpp < best.0 {
                    best = (cpp, tol * f, Some(cand));
                }
                if cpp <= cfg.max_cost_pp {
                    break;
                }
            }
            if let (cpp, t, Some(cand)) = best {
                cost = Some(cpp);
                tol = t;
                thinned = cand;
            }
        }
    }
    // Kept segments are clear or the plan's own (which passed the check),
    // so this fails only on a bug; the mission is never written unchecked.
    water.check(&thinned)?;
    let dropped = vertices(legs) - vertices(&thinned);
    if let Some(pp) = cost.filter(|pp| *pp > cfg.max_cost_pp) {
        warnings.push(format!(
            "thinning the autopilot path to {} items (tolerance {:.2} m) costs {:.2} percentage points of coverage, more than {:.2} (the cheapest of the tolerances tried); raise --max-waypoints if the autopilot stores more",
            super::autopilot::mission_len(&thinned), tol, pp, cfg.max_cost_pp
        ));
    }
    Ok(Thinning {
        waypoints: super::autopilot::mission_len(&thinned),
        waypoints_dropped: dropped,
        tolerance_m: (tol * 1000.0).round() / 1000.0,
        coverage_cost_pp: cost.map(|pp| (pp * 1000.0).round() / 1000.0),
        legs: thinned,
        warnings,
    })
}

/// Swath coverage % of `thinned` (the plan's legs thinned), from the
/// plan's evaluation `cov` and the fans where the two depart
/// ([`rescore_changed`]).
pub fn thinned_coverage_pct(
    inputs: &Inputs,
    out: &PlanOutput,
    cov: &Coverage,
    thinned: &[Leg],
    e: &EvaluateOptions,
    progress: &mut dyn Progress,
) -> Result<f64, ExportError> {
    let cfg = coverage_config(&out.plan.config, e);
    let r = rescore_changed(
        &inputs.depth,
        cov,
        &out.plan.legs,
        thinned,
        &cfg,
        &mut |f| progress.update(Stage::Coverage, f),
    )
    .map_err(|e| ExportError::Score(e.to_string()))?;
    Ok(r.coverage_pct)
}

#[cfg(test)]
mod tests {
    use super::super::autopilot::mission_len;
    use super::*;
    use crate::testutil;

    /// A wiggly leg of 201 vertices.
    fn wiggly() -> Vec<Leg> {
        let mut legs = testutil::legs();
        legs[0].points_proj = (0..=200)
            .map(|i| {
                let x = i as f64;
                [680_000.0 + x, 4_160_000.0 + 0.3 * (x * 0.7).sin()]
            })
            .chain(std::iter::once([680_200.0, 4_160_050.0]))
            .collect();
        legs[1].points_proj[0] = [680_200.0, 4_160_050.0];
        legs
    }

    #[test]
    fn fits_the_limit_and_keeps_leg_ends() {
        let legs = wiggly();
        let n0 = mission_len(&legs);
        assert!(n0 > 200);
        for max in [150, 50, 12] {
            let (tol, t) = fit_tolerance(&legs, max, None).unwrap();
            assert!(mission_len(&t) <= max, "{max}");
            assert!(tol > 0.0);
            // A slightly smaller tolerance does not fit: it is the smallest.
            assert!(mission_len(&simplify_legs(&legs, tol - 2e-3, None)) > max);
            for (a, b) in legs.iter().zip(&t) {
                assert_eq!(a.points_proj.first(), b.points_proj.first());
                assert_eq!(a.points_proj.last(), b.points_proj.last());
                assert_eq!(a.aperture_deg, b.aperture_deg);
            }
        }
        assert!(
            fit_tolerance(&legs, 5, None).is_none(),
            "below the leg ends"
        );
        assert_eq!(fit_tolerance(&legs, 1000, None).unwrap().0, 0.0);
    }

    #[test]
    fn repair_keeps_segments_on_water() {
        // 100 m × 100 m of 10 m water with a pier (land) at 40 < x < 60,
        // y < 50; the leg goes round it.
        let depth = crate::testutil::model(100, 100, 1.0, |x, y| {
            if x > 40.0 && x < 60.0 && y < 50.0 {
                f32::NAN
            } else {
                10.0
            }
        });
        let p = |x: f64, y: f64| [500_000.0 + x, 4_600_000.0 + y];
        let mut pts = Vec::new();
        for i in 0..=10 {
            pts.push(p(30.0, 10.0 + 5.0 * i as f64));
        }
        for i in 1..=8 {
            pts.push(p(30.0 + 5.0 * i as f64, 60.0 + 0.2 * (i % 2) as f64));
        }
        for i in 1..=10 {
            pts.push(p(70.0, 60.0 - 5.0 * i as f64));
        }
        let mut legs = testutil::legs();
        legs.truncate(1);
        legs[0].points_proj = pts;
        let water = Water::new(&depth, 0.0, 0.0);
        assert!(legs[0]
            .points_proj
            .windows(2)
            .all(|w| water.clear(w[0], w[1])));
        let plain = simplify_legs(&legs, 100.0, None);
        assert_eq!(plain[0].points_proj.len(), 2, "plain DP cuts over the pier");
        assert!(!water.clear(plain[0].points_proj[0], plain[0].points_proj[1]));
        let wet = simplify_legs(&legs, 100.0, Some(&water));
        let q = &wet[0].points_proj;
        assert!(q.len() > 2 && q.len() < 10, "{q:?}");
        assert!(q.windows(2).all(|w| water.clear(w[0], w[1])), "{q:?}");
        assert_eq!(
            (q[0], q[q.len() - 1]),
            (legs[0].points_proj[0], *legs[0].points_proj.last().unwrap())
        );
    }
}

#[cfg(test)]
mod rescore_tests {
    use super::*;
    use crate::config::PlanConfig;
    use crate::input::scene::{scene, SceneKind};
    use crate::pipeline::{plan, score, PlanOptions};
    use crate::progress::NoProgress;

    /// The thinning cost scored where the thinned mission departs from the
    /// plan equals the cost from a second full evaluation (what thinning
    /// did before), on a planned harbour at several waypoint budgets.
    #[test]
    fn thinning_cost_matches_a_full_rescore() {
        let s = scene(SceneKind::Harbour, 1.0, None).unwrap();
        let crs = crate::input::crs::Crs::from_epsg(s.raster.epsg.unwrap()).unwrap();
        let roi =
            super::super::geojson::polygons_geojson(&geo::MultiPolygon(vec![s.roi.clone()]), &crs)
                .unwrap()
                .to_string();
        let inputs = Inputs::from_raster(s.raster.clone(), Default::default(), Some(&roi)).unwrap();
        let mut config = PlanConfig::default();
        config.sensor.resolution_m = 0.5;
        let e = EvaluateOptions {
            sounding: false,
            ..Default::default()
        };
        let opts = PlanOptions {
            config,
            evaluate: Some(e.clone()),
            ..Default::default()
        };
        let out = plan(&inputs, &opts, &mut NoProgress).unwrap();
        let cov = out.coverage.as_ref().unwrap();
        let water = Water::on(SafeWater::new(&inputs.depth, 0.0, 0.0, Vec::new(), 0.0));
        let n = super::super::autopilot::mission_len(&out.plan.legs);
        let mut costs = Vec::new();
        for max in [n * 3 / 4, n / 2, n / 4] {
            let (_, thinned, _) = fit_mission(&out.plan.legs, max, Some(&water));
            assert!(vertices(&thinned) < vertices(&out.plan.legs));
            let cfg = coverage_config(&out.plan.config, &e);
            let (full, _) = score(&inputs, &thinned, &cfg, &mut NoProgress).unwrap();
            let pct =
                thinned_coverage_pct(&inputs, &out, cov, &thinned, &e, &mut NoProgress).unwrap();
            assert!(
                (pct - full.stats.coverage_pct).abs() < 1e-9,
                "max {max}: {pct} windowed vs {} full",
                full.stats.coverage_pct
            );
            costs.push(cov.stats.coverage_pct - pct);
        }
        // Thinning harder costs coverage here: the comparison is not 0 = 0.
        assert!(costs[2] > 0.01, "{costs:?}");
    }
}
