//! Thinning the path for autopilots, which store a limited number of
//! mission items (ArduPilot Rover: 700 on many boards with the default
//! storage): Douglas–Peucker on each leg in the projected CRS, with the
//! smallest tolerance whose mission fits, and the coverage cost of the
//! thinned path measured with the real coverage model.
//!
//! How far a line may stray from its planned track before the swath edges
//! stop meeting grows with its swath, so the plan's thinning
//! ([`thin_for_autopilot`]) gives each vertex of a logging leg a tolerance
//! that narrows with the swath the sonar paints there ([`SwathScale`]:
//! `t · (w / w_widest)^p`, `w = 2·z·tan(θ/2)` at the local range `z` with
//! the leg's aperture `θ`), and searches the smallest `t` that fits: a
//! line in 2 m of water keeps its bends while one in 40 m is straightened.
//! It tries the square root of the swath first and one tolerance for all
//! (`p = 0`, the classic thinning) when that costs more coverage than
//! allowed, and keeps the cheaper ([`SWATH_EXPONENTS`]). Transits and
//! run-ins do not log, so they are reduced to the fewest vertices that
//! keep them on safe water. [`geo::Simplify`] has one tolerance for a
//! whole line, hence the own Douglas–Peucker with a tolerance per vertex
//! ([`simplify_idx_scaled`]); lines without a depth model (the `export`
//! command on edited lines) use [`geo::Simplify`] with one tolerance in
//! metres ([`fit_mission`]).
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
    /// Douglas–Peucker tolerance at the widest swath, metres (0 = survey
    /// lines not thinned); the largest a survey vertex got.
    pub tolerance_m: f64,
    /// How the tolerance narrows with the swath ([`SwathScale`]): 0.5 its
    /// square root, 0 one tolerance everywhere.
    pub swath_exponent: f64,
    /// Swath coverage of the unthinned minus the thinned path, percentage
    /// points; `None` when not thinned or not evaluated.
    pub coverage_cost_pp: Option<f64>,
    pub warnings: Vec<String>,
}

/// Simplifies every leg with tolerance `tol_m` (metres). With `water`, a
/// simplified segment that leaves it gets dropped vertices back.
pub fn simplify_legs(legs: &[Leg], tol_m: f64, water: Option<&Water>) -> Vec<Leg> {
    if tol_m <= 0.0 {
        return legs.to_vec();
    }
    thin_legs(legs, water, |_, l| {
        let ls: LineString<f64> = l.points_proj.iter().map(|p| (p[0], p[1])).collect();
        ls.simplify_idx(tol_m)
    })
}

/// Every leg of more than two vertices reduced to the vertices `select`
/// keeps (given the leg's index), plus, with `water`, the dropped vertices
/// a kept segment needs to stay on it.
fn thin_legs(
    legs: &[Leg],
    water: Option<&Water>,
    select: impl Fn(usize, &Leg) -> Vec<usize>,
) -> Vec<Leg> {
    legs.iter()
        .enumerate()
        .map(|(i, l)| {
            if l.points_proj.len() <= 2 {
                return l.clone();
            }
            let mut keep = select(i, l);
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

/// The smallest tolerance in `(0, hi]` (to 1 mm, by bisection) whose
/// thinning `thin` has at most `max` mission items, with those legs;
/// `None` when `hi` itself does not fit.
fn smallest_fitting(
    mut hi: f64,
    max: usize,
    thin: impl Fn(f64) -> Vec<Leg>,
) -> Option<(f64, Vec<Leg>)> {
    use super::autopilot::mission_len;
    let thinned_hi = thin(hi);
    if mission_len(&thinned_hi) > max {
        return None;
    }
    let (mut lo, mut best) = (0.0, thinned_hi);
    while hi - lo > 1e-3 {
        let mid = 0.5 * (lo + hi);
        let t = thin(mid);
        if mission_len(&t) <= max {
            hi = mid;
            best = t;
        } else {
            lo = mid;
        }
    }
    Some((hi, best))
}

/// Douglas–Peucker with a tolerance per vertex: the indices kept of `pts`
/// (first and last always), where a dropped vertex `i` lies within
/// `tol[i]` of the kept segment that replaces it. Where the farthest
/// vertex of a stretch (measured in multiples of its own tolerance) is out
/// of tolerance it is kept and both halves are simplified again, as in the
/// classic algorithm, which this is when every tolerance is the same.
pub fn simplify_idx_scaled(pts: &[[f64; 2]], tol: &[f64]) -> Vec<usize> {
    let n = pts.len();
    if n <= 2 {
        return (0..n).collect();
    }
    let mut keep = vec![false; n];
    keep[0] = true;
    keep[n - 1] = true;
    let mut stack = vec![(0usize, n - 1)];
    while let Some((a, b)) = stack.pop() {
        let mut worst = (1.0, None);
        for i in a + 1..b {
            let r = seg_dist(pts[i], pts[a], pts[b]) / tol[i];
            if r > worst.0 {
                worst = (r, Some(i));
            }
        }
        if let (_, Some(i)) = worst {
            keep[i] = true;
            stack.push((a, i));
            stack.push((i, b));
        }
    }
    (0..n).filter(|&i| keep[i]).collect()
}

/// Distance from `p` to the segment `a`–`b`.
fn seg_dist(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
}

/// How the thinning tolerance follows the swath: vertex `i` of a logging
/// leg may move `t · (wᵢ / w_widest)^p` from the thinned line, `wᵢ` the
/// flat-bottom swath of the leg's aperture at the range below the
/// transducer there (the leg's mean-depth swath where the vertex has no
/// depth; at least one resolution) and `t` the tolerance at the widest
/// swath, metres. `p = 0` is the classic single tolerance. Vertices of
/// legs that do not log have no tolerance limit (they keep what the water
/// needs).
#[derive(Clone, Debug)]
pub struct SwathScale {
    /// `(wᵢ / w_widest)^p` per vertex per leg; infinite off logging legs.
    weights: Vec<Vec<f64>>,
    /// Narrowest weight of a logging vertex.
    min_weight: f64,
    pub exponent: f64,
}

impl SwathScale {
    pub fn new(
        legs: &[Leg],
        depth: &DepthModel,
        config: &crate::config::PlanConfig,
        exponent: f64,
    ) -> Self {
        use crate::config::sensor::swath_width_m;
        let floor = config.sensor.resolution_m.max(1e-3);
        let widths: Vec<Vec<f64>> = legs
            .iter()
            .map(|l| {
                l.points_proj
                    .iter()
                    .map(|p| {
                        if !l.logging {
                            return f64::INFINITY;
                        }
                        let q = depth.to_local(p[0], p[1]);
                        depth
                            .sample(q[0], q[1])
                            .map(|d| {
                                swath_width_m(d - config.draft_m + config.tide_m, l.aperture_deg)
                            })
                            .filter(|w| w.is_finite() && *w > 0.0)
                            .unwrap_or(l.swath_m)
                            .max(floor)
                    })
                    .collect()
            })
            .collect();
        let widest = widths
            .iter()
            .flatten()
            .copied()
            .filter(|w| w.is_finite())
            .fold(floor, f64::max);
        let weights: Vec<Vec<f64>> = widths
            .iter()
            .map(|ws| {
                ws.iter()
                    .map(|&w| {
                        if w.is_finite() {
                            (w / widest).powf(exponent)
                        } else {
                            w
                        }
                    })
                    .collect()
            })
            .collect();
        let min_weight = weights.iter().flatten().copied().fold(1.0, f64::min);
        SwathScale {
            weights,
            min_weight,
            exponent,
        }
    }

    /// A tolerance that reduces every logging leg to its ends.
    fn reach(&self, legs: &[Leg]) -> f64 {
        extent(legs).max(1.0) / self.min_weight
    }
}

/// Simplifies every leg with tolerance `t` at the widest swath, scaled per
/// vertex by `scale` ([`simplify_idx_scaled`]); with `water`, a simplified
/// segment that leaves it gets dropped vertices back.
pub fn simplify_legs_scaled(
    legs: &[Leg],
    scale: &SwathScale,
    t: f64,
    water: Option<&Water>,
) -> Vec<Leg> {
    if t <= 0.0 {
        return legs.to_vec();
    }
    thin_legs(legs, water, |i, l| {
        let tol: Vec<f64> = scale.weights[i].iter().map(|w| t * w).collect();
        simplify_idx_scaled(&l.points_proj, &tol)
    })
}

/// The smallest tolerance `t` at the widest swath (to 1 mm, by bisection)
/// whose mission has at most `max` items, with the thinned legs; the legs
/// as they are when they fit. Transits and run-ins are straightened first
/// (they cost no coverage), survey lines only as far as the limit needs.
/// `None` when even every logging leg reduced to its ends (plus the
/// vertices kept to stay on water) does not fit.
pub fn fit_scaled(
    legs: &[Leg],
    scale: &SwathScale,
    max: usize,
    water: Option<&Water>,
) -> Option<(f64, Vec<Leg>)> {
    use super::autopilot::mission_len;
    if mission_len(legs) <= max {
        return Some((0.0, legs.to_vec()));
    }
    let legs: Vec<Leg> = simplify_legs_scaled(legs, scale, 1.0, water)
        .into_iter()
        .zip(legs)
        .map(|(t, l)| if l.logging { l.clone() } else { t })
        .collect();
    if mission_len(&legs) <= max {
        return Some((0.0, legs));
    }
    smallest_fitting(scale.reach(&legs), max, |t| {
        simplify_legs_scaled(&legs, scale, t, water)
    })
}

/// Exponents `p` of [`SwathScale`] the plan's thinning tries, in order:
/// the square root of the swath first (on the Medes islands at 25 cm it
/// costs 0.80 points where one tolerance costs 1.30 and the plain swath
/// share 0.89), then the classic single tolerance (cheaper where the limit
/// leaves a few vertices per kilometre: 12.9 points against 15.0 at 10 cm).
pub const SWATH_EXPONENTS: [f64; 2] = [0.5, 0.0];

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
    smallest_fitting(extent(legs).max(1.0), max, |t| {
        simplify_legs(legs, t, water)
    })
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
    // Swath coverage is what thinning can lose: scored only where the
    // thinned legs depart from the plan's, against the plan's evaluation.
    let score = |cand: &[Leg], progress: &mut dyn Progress| -> Result<Option<f64>, ExportError> {
        let survey_thinned = legs
            .iter()
            .zip(cand)
            .any(|(a, b)| a.logging && a.points_proj.len() > b.points_proj.len());
        match (eval, &out.coverage) {
            (Some(e), Some(cov)) if survey_thinned => Ok(Some(
                cov.stats.coverage_pct - thinned_coverage_pct(inputs, out, cov, cand, e, progress)?,
            )),
            // Only transits thinned: they do not log, so nothing is lost.
            (Some(_), Some(_)) if vertices(legs) > vertices(cand) => Ok(Some(0.0)),
            _ => Ok(None),
        }
    };
    // The smallest fitting tolerance of each exponent in turn, until one
    // costs at most the allowance; the cheapest is kept (the first when
    // the plan is not evaluated).
    let mut best: Option<(Option<f64>, f64, f64, Vec<Leg>)> = None;
    for p in SWATH_EXPONENTS {
        let scale = SwathScale::new(legs, &inputs.depth, c, p);
        let (t, cand) = match fit_scaled(legs, &scale, cfg.max_waypoints, Some(&water)) {
            Some(fit) => fit,
            None => {
                // Nothing fits: the smallest mission thinning can make,
                // with a warning giving its size; the budget is never met
                // by leaving the water.
                let t = scale.reach(legs);
                let cand = simplify_legs_scaled(legs, &scale, t, Some(&water));
                let n = super::autopilot::mission_len(&cand);
                warnings.push(format!(
                    "the autopilot mission needs at least {n} items (leg ends and the vertices that keep it on water), more than --max-waypoints {}; written with {n}: split the plan or raise the limit if the autopilot stores more",
                    cfg.max_waypoints
                ));
                best = Some((score(&cand, progress)?, t, p, cand));
                break;
            }
        };
        if t == 0.0 || best.as_ref().is_some_and(|b| same_points(&b.3, &cand)) {
            best = best.or(Some((score(&cand, progress)?, t, p, cand)));
            break;
        }
        let pp = score(&cand, progress)?;
        if best.as_ref().is_none_or(|b| pp < b.0) {
            best = Some((pp, t, p, cand));
        }
        if pp.is_none_or(|pp| pp <= cfg.max_cost_pp) {
            break;
        }
    }
    let (cost, tol, exponent, thinned) = best.expect("at least one exponent is tried");
    // Kept segments are clear or the plan's own (which passed the check),
    // so this fails only on a bug; the mission is never written unchecked.
    water.check(&thinned)?;
    let dropped = vertices(legs) - vertices(&thinned);
    if let Some(pp) = cost.filter(|pp| *pp > cfg.max_cost_pp) {
        warnings.push(format!(
            "thinning the autopilot path to {} items (tolerance {:.2} m at the widest swath) costs {:.2} percentage points of coverage, more than {:.2} (the cheapest of the tolerances tried); raise --max-waypoints if the autopilot stores more",
            super::autopilot::mission_len(&thinned), tol, pp, cfg.max_cost_pp
        ));
    }
    Ok(Thinning {
        waypoints: super::autopilot::mission_len(&thinned),
        waypoints_dropped: dropped,
        tolerance_m: (tol * 1000.0).round() / 1000.0,
        swath_exponent: exponent,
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
    fn scaled_douglas_peucker_is_the_classic_one_at_one_tolerance() {
        let legs = wiggly();
        let pts = &legs[0].points_proj;
        let ls: LineString<f64> = pts.iter().map(|p| (p[0], p[1])).collect();
        for tol in [0.05, 0.2, 0.35, 1.0, 80.0] {
            let same = simplify_idx_scaled(pts, &vec![tol; pts.len()]);
            assert_eq!(same, ls.simplify_idx(tol), "tolerance {tol}");
        }
    }

    #[test]
    fn scaled_tolerance_keeps_bends_where_the_swath_is_narrow() {
        // Two identical 1 m bumps, one where the swath is 2 m wide and one
        // where it is 40 m: at a quarter of the swath only the first stays.
        let pts: Vec<[f64; 2]> = [0.0, 10.0, 20.0, 30.0, 40.0]
            .iter()
            .map(|&x| [x, if x == 10.0 || x == 30.0 { 1.0 } else { 0.0 }])
            .collect();
        let tol: Vec<f64> = [2.0, 2.0, 2.0, 40.0, 40.0]
            .iter()
            .map(|w| 0.25 * w)
            .collect();
        assert_eq!(simplify_idx_scaled(&pts, &tol), vec![0, 1, 2, 4]);
        // Every dropped vertex lies within its own tolerance of the result.
        let keep = simplify_idx_scaled(&pts, &tol);
        for w in keep.windows(2) {
            for i in w[0] + 1..w[1] {
                assert!(seg_dist(pts[i], pts[w[0]], pts[w[1]]) <= tol[i]);
            }
        }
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

    /// The harbour scene planned (MDNUC, 0.5 m) and swath-evaluated.
    fn harbour() -> (Inputs, PlanOutput, EvaluateOptions) {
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
        (inputs, out, e)
    }

    /// The thinning cost scored where the thinned mission departs from the
    /// plan equals the cost from a second full evaluation (what thinning
    /// did before), on a planned harbour at several waypoint budgets.
    #[test]
    fn thinning_cost_matches_a_full_rescore() {
        let (inputs, out, e) = harbour();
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

    /// The plan's thinning (a tolerance per vertex, a share of the swath
    /// there): the mission fits the limit, keeps every leg's ends and the
    /// transits that need no thinning, stays on safe water, and reports the
    /// cost a second full evaluation of the thinned legs gives.
    #[test]
    fn plan_thinning_fits_and_reports_the_full_rescore_cost() {
        let (inputs, out, e) = harbour();
        let cov = out.coverage.as_ref().unwrap();
        let n = super::super::autopilot::mission_len(&out.plan.legs);
        let unthinned = ThinConfig {
            max_waypoints: n,
            ..Default::default()
        };
        let t = thin_for_autopilot(&inputs, &out, Some(&e), &unthinned, &mut NoProgress).unwrap();
        assert!(
            same_points(&t.legs, &out.plan.legs),
            "a fitting plan is left as it is"
        );
        assert_eq!((t.waypoints_dropped, t.tolerance_m), (0, 0.0));
        for max in [n / 2, n / 4] {
            let cfg = ThinConfig {
                max_waypoints: max,
                ..Default::default()
            };
            let t = thin_for_autopilot(&inputs, &out, Some(&e), &cfg, &mut NoProgress).unwrap();
            assert!(t.waypoints <= max, "{} > {max}", t.waypoints);
            assert!(t.tolerance_m > 0.0 && SWATH_EXPONENTS.contains(&t.swath_exponent));
            for (a, b) in out.plan.legs.iter().zip(&t.legs) {
                assert_eq!(a.points_proj.first(), b.points_proj.first());
                assert_eq!(a.points_proj.last(), b.points_proj.last());
            }
            let ccfg = coverage_config(&out.plan.config, &e);
            let (full, _) = score(&inputs, &t.legs, &ccfg, &mut NoProgress).unwrap();
            let cost = cov.stats.coverage_pct - full.stats.coverage_pct;
            assert!(
                (t.coverage_cost_pp.unwrap() - cost).abs() < 1.5e-3,
                "max {max}: reported {:?}, full re-score {cost}",
                t.coverage_cost_pp
            );
        }
    }
}
