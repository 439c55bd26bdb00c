//! Safe water: where the vessel may sail, and the check that a plan stays
//! there (docs/algorithm.md §9).
//!
//! A point is safe when the bilinear depth there exists (charted water:
//! not land, not nodata), the water is at least `min_depth_m` deep after
//! tide, the point lies outside every no-go area, and — with a clearance —
//! it is at least `clearance_m` from the nearest cell that fails those
//! tests. [`SafeWater::check_polyline`] tests every segment of a leg: the
//! seabed exactly ([`SafeWater::seabed_crossed`]: split at every cell, the
//! bilinear minimum of each piece), no-go areas exactly, and the clearance
//! at samples at most half a DEM cell apart; it fails on the first unsafe
//! place, naming the leg, the place and the reason, and runs on every plan,
//! like `tour::check`.
//!
//! The clearance distance comes from an exact Euclidean distance transform
//! of the unsafe cells ([`edt`]), bilinear between cell centres, less half
//! a cell (the boundary lies between an unsafe and a safe centre): it is
//! accurate to about half a DEM cell, which is the resolution of the chart
//! the plan is made from.

pub mod edt;

pub use crate::input::avoid::NoGo;

/// Depth and clearance the check gives beyond the repair's and the
/// router's tests, metres: the legs are stored in projected coordinates,
/// and the round trip moves a point by far less than this.
pub const CHECK_SLACK_M: f64 = 1e-6;
/// How near (metres) to a line of the sampling rule a point counts as on
/// it for the safety check, which then takes the worst of both sides: a
/// point computed on such a line (a corner where two no-data cells touch
/// diagonally, the grid's outer edge) may land either side by round-off,
/// so the line itself must never pass where one side is land.
pub const CHECK_EDGE_M: f64 = 1e-9;

/// How near (metres) to a line of the sampling rule — a cell edge, where
/// the nearest cell changes, or a line through cell centres, where the
/// bilinear patch changes — a point counts as on it for the repair and
/// the router: such a point takes the worst depth of both sides. The depth
/// can jump across such a line (next to no data the rule falls back to the
/// nearest cell), so a path that grazes one — an A* step between two cell
/// centres runs exactly through the corner they share, a line can run along
/// a row of centres — would otherwise be safe or not by a rounding error:
/// the round trip through projected coordinates, or the 1e-8° (about
/// 1 mm) of the exported WGS 84 files, which an independent check reads.
/// 5 mm is more than both and far below a DEM cell.
const PLAN_EDGE_M: f64 = 0.005;

/// Pieces of a segment shorter than this (in cells) are tested at their
/// samples only, not by the parabola through them (see
/// `seabed_crossed_within`): the bilinear seabed's dip between two points
/// 10⁻⁶ cells apart is below 10⁻¹¹ of its depth range.
const SLIVER_CELLS: f64 = 1e-6;
use crate::input::depth::DepthModel;
use geo::{BoundingRect, Contains, Distance, Euclidean, Intersects, Line, Point, Rect};
use serde::Serialize;
use thiserror::Error;

/// Why a point is not safe.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case", tag = "kind")]
pub enum Hazard {
    /// Land or no data in the DEM.
    Land,
    /// Charted water shallower than the minimum depth.
    Shallow { depth_m: f64 },
    /// Inside a no-go area.
    NoGo { name: String },
    /// Closer to land, shallows or a no-go area than the clearance.
    Clearance { distance_m: f64 },
}

impl std::fmt::Display for Hazard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Hazard::Land => write!(f, "over land or outside the charted data"),
            Hazard::Shallow { depth_m } => write!(f, "over {depth_m:.2} m of water"),
            Hazard::NoGo { name } => write!(f, "inside the no-go area '{name}'"),
            Hazard::Clearance { distance_m } => {
                write!(
                    f,
                    "only {distance_m:.1} m from land, shallows or a no-go area"
                )
            }
        }
    }
}

/// A plan that would send the vessel where it must not go.
#[derive(Debug, Error, PartialEq)]
#[error("{what} {leg_id} passes {hazard} at ({x:.1}, {y:.1}) (projected m); the plan is not safe to sail")]
pub struct SafetyError {
    /// `"survey leg"`, `"transit leg"` or `"mission segment"`.
    pub what: &'static str,
    pub leg_id: u32,
    pub hazard: Hazard,
    /// Projected coordinates of the first unsafe sample.
    pub x: f64,
    pub y: f64,
}

/// What the check saw along the whole path (`summary.json` → `safety`).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SafetyReport {
    /// Samples checked (survey, turns and transits).
    pub samples: u64,
    /// Shallowest water (after tide) under any sample, metres.
    pub min_depth_m: f64,
    /// The minimum depth the plan was checked against, metres.
    pub required_depth_m: f64,
    /// Closest approach of any sample to land, nodata, shallows or a no-go
    /// area, metres (to within about half a DEM cell).
    pub closest_approach_m: f64,
    /// The clearance the plan was checked against, metres.
    pub clearance_m: f64,
    /// Largest distance between consecutive samples, metres.
    pub max_sample_spacing_m: f64,
}

/// The navigable-water model shared by the planners' routing and the check.
pub struct SafeWater<'a> {
    depth: &'a DepthModel,
    min_depth_m: f64,
    tide_m: f64,
    clearance_m: f64,
    nogo: Vec<(Rect<f64>, NoGo)>,
    /// Distance from each cell centre to the nearest unsafe cell centre,
    /// metres (`f64::MAX` when no cell is unsafe); computed on first use.
    dist: std::sync::OnceLock<Vec<f64>>,
}

impl<'a> SafeWater<'a> {
    pub fn new(
        depth: &'a DepthModel,
        min_depth_m: f64,
        tide_m: f64,
        nogo: Vec<NoGo>,
        clearance_m: f64,
    ) -> Self {
        let nogo: Vec<(Rect<f64>, NoGo)> = nogo
            .into_iter()
            .filter_map(|n| n.area.bounding_rect().map(|r| (r, n)))
            .collect();
        SafeWater {
            depth,
            min_depth_m,
            tide_m,
            clearance_m,
            nogo,
            dist: std::sync::OnceLock::new(),
        }
    }

    /// The distance field over the DEM cells (see [`Self::distance_to_hazard`]).
    fn dist(&self) -> &[f64] {
        self.dist.get_or_init(|| {
            let depth = self.depth;
            let (w, h) = (depth.width, depth.height);
            // Pad by one unsafe cell on every side: beyond the grid is no data.
            let (pw, ph) = (w + 2, h + 2);
            let mut src = vec![true; pw * ph];
            for r in 0..h {
                for c in 0..w {
                    let d = depth.cell(c, r);
                    let p = depth.cell_centre(c, r);
                    src[(r + 1) * pw + c + 1] = !(d.is_finite()
                        && d as f64 + self.tide_m >= self.min_depth_m)
                        || self.in_nogo(p, 0.0).is_some();
                }
            }
            let padded = edt::distance(&src, pw, ph, depth.dx, depth.dy);
            let mut dist = vec![0.0; w * h];
            for r in 0..h {
                dist[r * w..(r + 1) * w]
                    .copy_from_slice(&padded[(r + 1) * pw + 1..(r + 1) * pw + 1 + w]);
            }
            dist
        })
    }

    /// The no-go area `p` lies in, or within `margin` metres of.
    fn in_nogo(&self, p: [f64; 2], margin: f64) -> Option<&NoGo> {
        let pt = Point::new(p[0], p[1]);
        self.nogo
            .iter()
            .find(|(b, n)| {
                in_rect_within(b, p, margin)
                    && (n.area.contains(&pt)
                        || (margin > 0.0 && Euclidean.distance(&pt, &n.area) <= margin))
            })
            .map(|(_, n)| n)
    }

    pub fn depth(&self) -> &'a DepthModel {
        self.depth
    }

    pub fn min_depth_m(&self) -> f64 {
        self.min_depth_m
    }

    pub fn tide_m(&self) -> f64 {
        self.tide_m
    }

    pub fn nogo(&self) -> impl Iterator<Item = &NoGo> {
        self.nogo.iter().map(|(_, n)| n)
    }

    pub fn clearance_m(&self) -> f64 {
        self.clearance_m
    }

    /// Distance from `p` to the nearest unsafe area, metres: bilinear
    /// between cell centres, less half a cell.
    pub fn distance_to_hazard(&self, p: [f64; 2]) -> f64 {
        let d = self.depth;
        let (gx, gy) = d.grid_coords(p[0], p[1]);
        let (w, h) = (d.width, d.height);
        if !(gx > -0.5 && gy > -0.5 && gx < w as f64 - 0.5 && gy < h as f64 - 0.5) {
            return 0.0;
        }
        let c0 = (gx.floor().max(0.0) as usize).min(w.saturating_sub(2));
        let r0 = (gy.floor().max(0.0) as usize).min(h.saturating_sub(2));
        let (c1, r1) = ((c0 + 1).min(w - 1), (r0 + 1).min(h - 1));
        let fx = (gx - c0 as f64).clamp(0.0, 1.0);
        let fy = (gy - r0 as f64).clamp(0.0, 1.0);
        let dist = self.dist();
        let at = |c: usize, r: usize| dist[r * w + c].min(1e12);
        let top = at(c0, r0) * (1.0 - fx) + at(c1, r0) * fx;
        let bot = at(c0, r1) * (1.0 - fx) + at(c1, r1) * fx;
        (top * (1.0 - fy) + bot * fy - 0.5 * d.dx.max(d.dy)).max(0.0)
    }

    /// Why `p` is not safe, or `None` when it is.
    pub fn hazard(&self, p: [f64; 2]) -> Option<Hazard> {
        self.hazard_within(p, false)
    }

    /// [`Self::hazard`] for the planning side (`check` false: strict at
    /// the lines of the sampling rule) or for the check (`check`: exact
    /// sampling, [`CHECK_SLACK_M`] of depth and clearance given), so a point
    /// the repair accepted is not refused after its round trip through
    /// projected coordinates.
    fn hazard_within(&self, p: [f64; 2], check: bool) -> Option<Hazard> {
        let slack = if check { CHECK_SLACK_M } else { 0.0 };
        let Some(depth) = self.depth_at(p, !check) else {
            return Some(Hazard::Land);
        };
        if depth < self.min_depth_m - slack {
            return Some(Hazard::Shallow { depth_m: depth });
        }
        // The planning side keeps PLAN_EDGE_M off a no-go area: a point
        // computed on its edge (a line hugging it) may fall inside after
        // the round trip through projected coordinates.
        let margin = if check { 0.0 } else { PLAN_EDGE_M };
        if let Some(n) = self.in_nogo(p, margin) {
            return Some(Hazard::NoGo {
                name: n.name.clone(),
            });
        }
        if self.clearance_m > 0.0 {
            let d = self.distance_to_hazard(p);
            if d < self.clearance_m - slack {
                return Some(Hazard::Clearance { distance_m: d });
            }
        }
        None
    }

    /// Is `p` safe?
    #[inline]
    pub fn water(&self, p: [f64; 2]) -> bool {
        self.hazard(p).is_none()
    }

    /// Sample spacing of the check: half the smaller DEM cell side.
    pub fn step_m(&self) -> f64 {
        0.5 * self.depth.dx.min(self.depth.dy)
    }

    /// Does the straight segment stay on safe water (sampled at
    /// [`step_m`](Self::step_m))?
    pub fn clear(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        samples(a, b, self.step_m()).all(|p| self.water(p))
            && self.nogo_near(a, b, PLAN_EDGE_M).is_none()
            && self.seabed_crossed(a, b).is_none()
    }

    /// The first point of the segment over land, no data or water
    /// shallower than the minimum depth, tested exactly rather than at
    /// samples: the segment is split where it crosses a line through the
    /// cell centres or a cell edge, so each piece lies in one bilinear patch
    /// and one cell square. The depth there (the rule of
    /// `DepthModel::sample`) is either the patch's bilinear value, quadratic
    /// along the piece, whose minimum is found from three values, or the
    /// nearest cell's, constant; so a corner of land or a dip below the
    /// minimum depth between two samples is not missed.
    pub fn seabed_crossed(&self, a: [f64; 2], b: [f64; 2]) -> Option<([f64; 2], Hazard)> {
        self.seabed_crossed_within(a, b, false)
    }

    /// The bilinear depth at `p` after tide; `strict`, the worst of both
    /// sides when `p` lies within [`PLAN_EDGE_M`] of a line where the
    /// sampling rule changes (`None` if either side has no data).
    fn depth_at(&self, p: [f64; 2], strict: bool) -> Option<f64> {
        let d = self.depth;
        let (gx, gy) = d.grid_coords(p[0], p[1]);
        let at = |gx: f64, gy: f64| {
            crate::input::raster::sample_bilinear(&d.depth, d.width, d.height, gx, gy)
                .map(|z| z + self.tide_m)
        };
        // Within PLAN_EDGE_M (the planning side) or CHECK_EDGE_M (the check)
        // of a line at a multiple of half a cell: the worst of both sides.
        let edge = if strict { PLAN_EDGE_M } else { CHECK_EDGE_M };
        let (ex, ey) = (edge / d.dx, edge / d.dy);
        let near = |g: f64, e: f64| (2.0 * g - (2.0 * g).round()).abs() < 2.0 * e;
        let (nx, ny) = (near(gx, ex), near(gy, ey));
        if !(nx || ny) {
            return at(gx, gy);
        }
        let (xl, yl) = ([-2.0 * ex, 2.0 * ex], [-2.0 * ey, 2.0 * ey]);
        let xs: &[f64] = if nx { &xl } else { &[0.0] };
        let ys: &[f64] = if ny { &yl } else { &[0.0] };
        let mut worst = f64::INFINITY;
        for ox in xs {
            for oy in ys {
                worst = worst.min(at(gx + ox, gy + oy)?);
            }
        }
        Some(worst)
    }

    fn seabed_crossed_within(
        &self,
        a: [f64; 2],
        b: [f64; 2],
        check: bool,
    ) -> Option<([f64; 2], Hazard)> {
        let min_depth = self.min_depth_m - if check { CHECK_SLACK_M } else { 0.0 };
        let d = self.depth;
        let (ga, gb) = (d.grid_coords(a[0], a[1]), d.grid_coords(b[0], b[1]));
        let glen = (gb.0 - ga.0).hypot(gb.1 - ga.1);
        let mut ts = vec![0.0, 1.0];
        for (p0, p1) in [(ga.0, gb.0), (ga.1, gb.1)] {
            let (lo, hi) = (2.0 * p0.min(p1), 2.0 * p0.max(p1));
            if hi > lo && hi - lo < 1e7 {
                let mut k = lo.floor() + 1.0;
                while k < hi {
                    ts.push((0.5 * k - p0) / (p1 - p0));
                    k += 1.0;
                }
            }
        }
        ts.sort_by(f64::total_cmp);
        let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        // Inside a piece the depth is its own patch's; at the piece ends
        // (on a line of the sampling rule) and the segment's ends the
        // planning side takes the worst of both sides.
        let depth = |p: [f64; 2]| d.sample(p[0], p[1]).map(|z| z + self.tide_m);
        let bad = |p: [f64; 2]| match self.depth_at(p, !check) {
            None => Some((p, Hazard::Land)),
            Some(z) if z < min_depth => Some((p, Hazard::Shallow { depth_m: z })),
            Some(_) => None,
        };
        if let Some(h) = bad(a) {
            return Some(h);
        }
        for w in ts.windows(2) {
            let (t0, t1) = (w[0], w[1]);
            if t1 <= t0 {
                continue;
            }
            if let Some(h) = bad(at(t0)) {
                return Some(h);
            }
            // The piece's own patch: its ends are taken just inside it (at
            // a patch edge the depth may jump to the neighbour's rule).
            let e = 1e-9 * (t1 - t0);
            let (t0, t1) = (t0 + e, t1 - e);
            let tm = 0.5 * (t0 + t1);
            let (Some(f0), Some(fm), Some(f1)) = (depth(at(t0)), depth(at(tm)), depth(at(t1)))
            else {
                return [t0, tm, t1].into_iter().find_map(|t| bad(at(t)));
            };
            // The parabola through the three values; its vertex, if a
            // minimum inside the piece.
            let h = 0.5 * (t1 - t0);
            let qa = (f0 - 2.0 * fm + f1) / (2.0 * h * h);
            let qb = (f1 - f0) / (2.0 * h);
            let mut lows = vec![(t0, f0), (tm, fm), (t1, f1)];
            // A sliver between two splits a rounding error apart (the
            // segment passes where a centre line meets an edge line) may
            // hold samples of two patches, and a parabola through them
            // dips where the seabed does not; over SLIVER_CELLS the
            // bilinear cannot dip measurably below its ends, which are
            // tested.
            if qa > 0.0 && (t1 - t0) * glen > SLIVER_CELLS {
                let tv = tm - qb / (2.0 * qa);
                if tv > t0 && tv < t1 {
                    lows.push((tv, fm - qb * qb / (4.0 * qa)));
                }
            }
            if let Some(&(t, z)) = lows.iter().find(|(_, z)| *z < min_depth) {
                return Some((at(t), Hazard::Shallow { depth_m: z }));
            }
        }
        bad(b)
    }

    /// The first no-go area the segment touches, tested exactly (a no-go
    /// area narrower than the sample spacing is not missed).
    pub fn nogo_crossed(&self, a: [f64; 2], b: [f64; 2]) -> Option<&NoGo> {
        self.nogo_near(a, b, 0.0)
    }

    /// The first no-go area the segment passes within `margin` metres of
    /// (the planning side's [`Self::nogo_crossed`]).
    fn nogo_near(&self, a: [f64; 2], b: [f64; 2], margin: f64) -> Option<&NoGo> {
        let line = Line::new(
            geo::coord! { x: a[0], y: a[1] },
            geo::coord! { x: b[0], y: b[1] },
        );
        let lb = line.bounding_rect();
        self.nogo
            .iter()
            .find(|(r, n)| {
                r.min().x - margin <= lb.max().x
                    && lb.min().x <= r.max().x + margin
                    && r.min().y - margin <= lb.max().y
                    && lb.min().y <= r.max().y + margin
                    && (n.area.intersects(&line)
                        || (margin > 0.0 && Euclidean.distance(&line, &n.area) <= margin))
            })
            .map(|(_, n)| n)
    }

    /// An empty report to add polylines to with [`Self::check_polyline`].
    pub fn report(&self) -> SafetyReport {
        SafetyReport {
            samples: 0,
            min_depth_m: f64::INFINITY,
            required_depth_m: self.min_depth_m,
            closest_approach_m: f64::INFINITY,
            clearance_m: self.clearance_m,
            max_sample_spacing_m: 0.0,
        }
    }

    /// Checks one polyline (local coordinates), adding to `report`.
    pub fn check_polyline(
        &self,
        pts: &[[f64; 2]],
        what: &'static str,
        id: u32,
        report: &mut SafetyReport,
    ) -> Result<(), SafetyError> {
        let step = self.step_m();
        let single = pts.len() == 1;
        for (k, w) in pts.windows(2).enumerate() {
            let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            let n = (len / step).ceil().max(1.0);
            report.max_sample_spacing_m = report.max_sample_spacing_m.max(len / n);
            // Each segment's samples include its start; the last segment
            // also its end.
            let last = k + 2 == pts.len();
            for p in samples(w[0], w[1], step).take(if last { usize::MAX } else { n as usize }) {
                self.check_point(p, what, id, report)?;
            }
            if let Some((p, hazard)) = self.seabed_crossed_within(w[0], w[1], true) {
                return Err(self.error(what, id, hazard, p));
            }
            if let Some(n) = self.nogo_crossed(w[0], w[1]) {
                let hazard = Hazard::NoGo {
                    name: n.name.clone(),
                };
                return Err(self.error(what, id, hazard, w[0]));
            }
        }
        if single {
            self.check_point(pts[0], what, id, report)?;
        }
        Ok(())
    }

    /// The check's error at local point `p`, placed in projected metres.
    fn error(&self, what: &'static str, leg_id: u32, hazard: Hazard, p: [f64; 2]) -> SafetyError {
        let q = self.depth.to_projected(p);
        SafetyError {
            what,
            leg_id,
            hazard,
            x: q[0],
            y: q[1],
        }
    }

    fn check_point(
        &self,
        p: [f64; 2],
        what: &'static str,
        id: u32,
        report: &mut SafetyReport,
    ) -> Result<(), SafetyError> {
        report.samples += 1;
        if let Some(hazard) = self.hazard_within(p, true) {
            return Err(self.error(what, id, hazard, p));
        }
        if let Some(z) = self.depth.sample(p[0], p[1]) {
            report.min_depth_m = report.min_depth_m.min(z + self.tide_m);
        }
        report.closest_approach_m = report.closest_approach_m.min(self.distance_to_hazard(p));
        Ok(())
    }
}

fn in_rect_within(r: &Rect<f64>, p: [f64; 2], margin: f64) -> bool {
    p[0] >= r.min().x - margin
        && p[0] <= r.max().x + margin
        && p[1] >= r.min().y - margin
        && p[1] <= r.max().y + margin
}

/// Points from `a` to `b` inclusive, at most `step` apart.
fn samples(a: [f64; 2], b: [f64; 2], step: f64) -> impl Iterator<Item = [f64; 2]> {
    let len = (b[0] - a[0]).hypot(b[1] - a[1]);
    let n = (len / step).ceil().max(1.0) as usize;
    (0..=n).map(move |i| {
        let t = i as f64 / n as f64;
        [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
    })
}

#[cfg(test)]
mod tests;
