//! Path (docs/algorithm.md §3.7): the vessel track as a sequence of runs, each
//! with one region, aperture and logging state, in local coordinates.
//!
//! For the NUC planners the path follows the tour's quad waypoints and is
//! cut where it crosses a gate (at the midpoint of the link, which lies on
//! the gate edge); separate parts of the area are joined by routed transits.
//! The back-and-forth planners build their `Path` in `planners/bf.rs`.
//!
//! Owns: `Run`, `Path`, and turning a tour into a path.

use crate::mesh::regions::Regions;
use crate::mesh::tour::{waypoint, Tour};
use crate::mesh::Mesh;
use crate::route::transit::Router;

/// What the vessel does on a stretch of track. Survey and crossline legs
/// log; transits, run-ins and run-outs do not.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LegKind {
    /// A main-scheme survey line (logging).
    Survey,
    /// A transit between lines, or to and from the launch point.
    Transit,
    /// The straight approach before a survey line, on its heading (not logging).
    RunIn,
    /// The straight overrun after a survey line, on its heading (not logging).
    RunOut,
    /// A check line across the main scheme (logging).
    Crossline,
}

impl LegKind {
    /// The kind of a run from its logging state alone (survey or transit).
    pub fn plain(logging: bool) -> LegKind {
        if logging {
            LegKind::Survey
        } else {
            LegKind::Transit
        }
    }

    /// Whether the sonar logs on this kind of track.
    pub fn logs(self) -> bool {
        matches!(self, LegKind::Survey | LegKind::Crossline)
    }

    /// The name in exports (`kind` column and property).
    pub fn name(self) -> &'static str {
        match self {
            LegKind::Survey => "survey",
            LegKind::Transit => "transit",
            LegKind::RunIn => "run_in",
            LegKind::RunOut => "run_out",
            LegKind::Crossline => "crossline",
        }
    }

    /// The kind in words, for descriptions (`run-in`).
    pub fn label(self) -> &'static str {
        match self {
            LegKind::Survey => "survey",
            LegKind::Transit => "transit",
            LegKind::RunIn => "run-in",
            LegKind::RunOut => "run-out",
            LegKind::Crossline => "crossline",
        }
    }

    /// What logging does on this kind of leg, for descriptions.
    pub fn logging_note(self) -> &'static str {
        match self {
            LegKind::Survey | LegKind::Crossline => "logging",
            LegKind::Transit => "not logging",
            LegKind::RunIn => "not logging; logging starts at its end",
            LegKind::RunOut => "not logging; logging stopped at its start",
        }
    }

    /// The kind of an export name (`survey`, `transit`, `run_in`, …).
    pub fn from_name(name: &str) -> Option<LegKind> {
        [
            LegKind::Survey,
            LegKind::Transit,
            LegKind::RunIn,
            LegKind::RunOut,
            LegKind::Crossline,
        ]
        .into_iter()
        .find(|k| k.name() == name)
    }
}

/// A stretch of track with one setting.
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    /// Local coordinates, metres.
    pub points: Vec<[f64; 2]>,
    pub region: Option<u32>,
    pub aperture_deg: f64,
    /// Whether the sonar logs; always `kind.logs()`.
    pub logging: bool,
    pub kind: LegKind,
}

#[derive(Clone, Debug, Default)]
pub struct Path {
    pub runs: Vec<Run>,
    pub warnings: Vec<String>,
}

impl Run {
    /// A run the sonar does not log on (a transit, run-in or run-out), with
    /// the aperture to have set on it.
    pub fn not_logging(points: Vec<[f64; 2]>, aperture_deg: f64, kind: LegKind) -> Run {
        debug_assert!(!kind.logs());
        Run {
            points,
            region: None,
            aperture_deg,
            logging: false,
            kind,
        }
    }
}

impl Path {
    pub fn length_m(&self) -> f64 {
        self.runs.iter().map(|r| polyline_length(&r.points)).sum()
    }

    /// Appends a transit from the current end to `to` (no-op when already
    /// there), with the aperture of what follows. Where no safe water joins
    /// them the router's fallback is a straight line; the path repair that
    /// follows every planner cuts it and leaves out what it cannot reach
    /// (and says so), so nothing is reported here.
    pub fn transit_to(&mut self, router: &Router, to: [f64; 2], aperture_deg: f64) {
        let Some(from) = self.runs.last().and_then(|r| r.points.last().copied()) else {
            return;
        };
        if (from[0] - to[0]).hypot(from[1] - to[1]) < 1e-6 {
            return;
        }
        let route = router.route(from, to);
        self.runs.push(Run::not_logging(
            route.points,
            aperture_deg,
            LegKind::Transit,
        ));
    }
}

pub fn polyline_length(p: &[[f64; 2]]) -> f64 {
    p.windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// The waypoint of quad `q`, pulled towards its face's centroid onto safe
/// water when it is not (a face at the area's edge is kept when its
/// centroid is inside, so a waypoint near its outer corner can lie on the
/// shallows or outside the area; sailed there, the repair would cut the
/// track and rejoin it by a transit of a metre).
fn waypoint_on_water(mesh: &Mesh, q: u32, router: &Router) -> [f64; 2] {
    let p = waypoint(mesh, q);
    let c = mesh.centroids[(q / 3) as usize];
    if router.water(p) || !router.water(c) {
        return p;
    }
    // Bisect between the centroid (on water) and the waypoint (not).
    let (mut lo, mut hi) = (0.0, 1.0);
    for _ in 0..16 {
        let m = 0.5 * (lo + hi);
        if router.water([c[0] + m * (p[0] - c[0]), c[1] + m * (p[1] - c[1])]) {
            lo = m;
        } else {
            hi = m;
        }
    }
    // Half a metre back from the edge of safe water (the bisection ends on
    // it, and a run between two such points would follow the edge of a
    // no-go area to within a millimetre, in and out of it).
    let len = (p[0] - c[0]).hypot(p[1] - c[1]);
    let t = lo - (EDGE_MARGIN_M / len.max(1e-9)).min(0.5 * lo);
    let q = [c[0] + t * (p[0] - c[0]), c[1] + t * (p[1] - c[1])];
    if router.water(q) {
        q
    } else {
        c
    }
}

/// How far inside safe water a pulled waypoint stays, metres.
const EDGE_MARGIN_M: f64 = 0.5;

/// Path along the tour waypoints (each on safe water where its face's
/// centroid is), split at region changes, closed back to the first
/// waypoint when the last is in the same region.
pub fn from_tour(mesh: &Mesh, regions: &Regions, tour: &Tour, router: &Router) -> Path {
    let waypoint = |mesh: &Mesh, q: u32| waypoint_on_water(mesh, q, router);
    let mut path = Path::default();
    for part in &tour.parts {
        let region_of = |q: u32| regions.face_region[(q / 3) as usize];
        let first = waypoint(mesh, part[0]);
        let r0 = region_of(part[0]);
        path.transit_to(router, first, regions.regions[r0 as usize].aperture_deg);
        let mut run = Run {
            points: vec![first],
            region: Some(r0),
            aperture_deg: regions.regions[r0 as usize].aperture_deg,
            logging: true,
            kind: LegKind::Survey,
        };
        for w in part.windows(2) {
            let (ra, rb) = (region_of(w[0]), region_of(w[1]));
            let pb = waypoint(mesh, w[1]);
            if ra != rb {
                let pa = *run.points.last().expect("run is never empty");
                let mid = [(pa[0] + pb[0]) / 2.0, (pa[1] + pb[1]) / 2.0];
                run.points.push(mid);
                let next = Run {
                    points: vec![mid],
                    region: Some(rb),
                    aperture_deg: regions.regions[rb as usize].aperture_deg,
                    logging: true,
                    kind: LegKind::Survey,
                };
                path.runs.push(std::mem::replace(&mut run, next));
            }
            run.points.push(pb);
        }
        // The tour is a closed loop around the face tree (the paper's
        // skeleton) with one link left out; sail that link too when it
        // stays in the first region (a root opened on the area's edge), or
        // the strip along it between the first and the last waypoint is
        // never swept.
        if part.len() > 2 && region_of(part[part.len() - 1]) == r0 {
            run.points.push(first);
        }
        path.runs.push(run);
    }
    path
}

/// The segments of a polyline that have length (zero-length ones are
/// skipped), each as the index of its first vertex and the absolute heading
/// change from the previous such segment in degrees (`None` for the first).
pub fn heading_changes(p: &[[f64; 2]]) -> impl Iterator<Item = (usize, Option<f64>)> + '_ {
    let mut prev: Option<f64> = None;
    p.windows(2).enumerate().filter_map(move |(i, w)| {
        let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
        if dx.hypot(dy) < 1e-9 {
            return None;
        }
        let h = dx.atan2(dy).to_degrees();
        let change = prev.map(|q| {
            let d = (h - q).rem_euclid(360.0);
            d.min(360.0 - d)
        });
        prev = Some(h);
        Some((i, change))
    })
}

/// Heading changes of more than `threshold_deg` along a polyline (the
/// tests count turns at 45°); zero-length segments are skipped.
pub fn turns(p: &[[f64; 2]], threshold_deg: f64) -> usize {
    heading_changes(p)
        .filter(|&(_, c)| c.is_some_and(|d| d > threshold_deg))
        .count()
}

/// Re-inserts vertices dropped by a simplification (`keep`, ascending
/// indices into `pts` with both ends) until every kept segment passes
/// `clear` (segments of the original polyline that fail it stay as they
/// are): the farthest dropped vertex of a failing segment first.
pub fn keep_clear(
    pts: &[[f64; 2]],
    keep: Vec<usize>,
    clear: impl Fn([f64; 2], [f64; 2]) -> bool,
) -> Vec<usize> {
    let mut out = vec![keep[0]];
    for w in keep.windows(2) {
        let mut stack = vec![(w[0], w[1])];
        // Depth-first, left to right, so `out` stays ordered.
        while let Some((i, j)) = stack.pop() {
            if j > i + 1 && !clear(pts[i], pts[j]) {
                let k = farthest(pts, i, j);
                stack.push((k, j));
                stack.push((i, k));
            } else {
                out.push(j);
            }
        }
    }
    out
}

/// The vertex strictly between `i` and `j` farthest from segment i–j.
fn farthest(pts: &[[f64; 2]], i: usize, j: usize) -> usize {
    let (a, b) = (pts[i], pts[j]);
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let len2 = dx * dx + dy * dy;
    let dist = |p: [f64; 2]| {
        let t = if len2 > 0.0 {
            (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / len2).clamp(0.0, 1.0)
        } else {
            0.0
        };
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    };
    (i + 1..j)
        .max_by(|&u, &v| dist(pts[u]).total_cmp(&dist(pts[v])))
        .expect("j > i + 1")
}

/// Straightens the survey runs of a tour path. On a comb tree the tour
/// along a row wobbles between the corner quads of its faces with a period
/// of three waypoints (offsets of about 0.42, 0.21, 0.21 face legs from the
/// row edge), so a three-point moving average puts each pass on one
/// straight line at the mean offset (0.28 leg; 0.72 on the way back), where
/// the passes of neighbouring rows stay evenly spaced. An averaged vertex
/// is only taken where both its segments stay on navigable water. Then
/// Douglas–Peucker ([`geo::Simplify::simplify_idx`]) with tolerance
/// `tol_m(run)` drops the now collinear vertices, dropped vertices put back
/// where a shortcut would leave water.
pub fn straighten(path: &mut Path, router: &Router, tol_m: impl Fn(&Run) -> f64) {
    use geo::{LineString, Simplify};
    for run in path
        .runs
        .iter_mut()
        .filter(|r| r.logging && r.points.len() > 2)
    {
        let tol = tol_m(run);
        if tol.is_nan() || tol <= 0.0 {
            continue;
        }
        let p = &run.points;
        let mut avg = p.clone();
        for i in 1..p.len() - 1 {
            let c = [
                (p[i - 1][0] + p[i][0] + p[i + 1][0]) / 3.0,
                (p[i - 1][1] + p[i][1] + p[i + 1][1]) / 3.0,
            ];
            if router.clear(avg[i - 1], c) && router.clear(c, p[i + 1]) {
                avg[i] = c;
            }
        }
        run.points = avg;
        let ls: LineString<f64> = run.points.iter().map(|p| (p[0], p[1])).collect();
        let keep = keep_clear(&run.points, ls.simplify_idx(tol), |a, b| router.clear(a, b));
        run.points = keep.iter().map(|&i| run.points[i]).collect();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn farthest_vertex_and_clear_repair() {
        let pts = [[0.0, 0.0], [1.0, 2.0], [2.0, 0.5], [3.0, 0.0]];
        assert_eq!(farthest(&pts, 0, 3), 1);
        assert_eq!(farthest(&pts, 1, 3), 2);
        // Only segments not crossing x = 1.5 are clear: the repair puts
        // vertex 2 back (1 alone leaves 1–3 crossing it, so 2 is needed).
        let clear = |a: [f64; 2], b: [f64; 2]| {
            (a[0] - 1.5).signum() == (b[0] - 1.5).signum() || a[0] >= 1.0 && b[0] <= 2.0
        };
        assert_eq!(keep_clear(&pts, vec![0, 3], clear), vec![0, 1, 2, 3]);
        assert_eq!(keep_clear(&pts, vec![0, 3], |_, _| true), vec![0, 3]);
    }

    #[test]
    fn turns_count_heading_changes_over_the_threshold() {
        let square = [
            [0.0, 0.0],
            [10.0, 0.0],
            [10.0, 10.0],
            [0.0, 10.0],
            [0.0, 0.0],
        ];
        assert_eq!(turns(&square, 45.0), 3);
        let gentle = [
            [0.0, 0.0],
            [10.0, 0.0],
            [20.0, 5.0],
            [20.0, 5.0],
            [30.0, 5.0],
        ];
        assert_eq!(turns(&gentle, 45.0), 0);
        assert_eq!(turns(&gentle, 20.0), 2);
    }
}
