//! The seabed as the beams see it: a fast bilinear sampler of the depth
//! model and the ray cast of one beam against it.
//!
//! Shared by the coverage evaluator (`coverage`), the S-44 outer-beam check
//! (`report::s44`) and the planner that places lines from the predicted
//! swath edge (`planners::adaptive`), so all three see the same edge; this
//! module depends on none of them. The method is `docs/algorithm.md` §5
//! (*geometry of a beam*).

use crate::input::depth::DepthModel;

/// A sounding fan side jumps ahead only when the slope bound allows at
/// least this many profile steps at once.
const SKIP_STEPS: f64 = 8.0;

/// [`DepthModel::sample`] with the same semantics (checked against it in
/// the coverage tests), specialised for the hot loops: reciprocal cell sizes, and
/// truncation instead of `floor`/`round`, which on the baseline x86-64
/// target are library calls.
pub(crate) struct Seabed<'a> {
    depth: &'a [f32],
    w: usize,
    h: usize,
    fx0: f64,
    fy0: f64,
    dx: f64,
    inv_dx: f64,
    inv_dy: f64,
}

impl<'a> Seabed<'a> {
    pub(crate) fn new(m: &'a DepthModel) -> Self {
        Seabed {
            depth: &m.depth,
            w: m.width,
            h: m.height,
            fx0: m.first_centre[0],
            fy0: m.first_centre[1],
            dx: m.dx,
            inv_dx: 1.0 / m.dx,
            inv_dy: 1.0 / m.dy,
        }
    }

    #[inline(always)]
    pub(crate) fn sample(&self, x: f64, y: f64) -> Option<f64> {
        let gx = (x - self.fx0) * self.inv_dx;
        let gy = (self.fy0 - y) * self.inv_dy;
        if !(gx > -0.5 && gy > -0.5 && gx < self.w as f64 - 0.5 && gy < self.h as f64 - 0.5) {
            return None;
        }
        // gx > −0.5: truncation is floor for gx ≥ 0, and floor(gx).max(0)
        // is 0 below.
        let c0 = if gx > 0.0 {
            (gx as usize).min(self.w - 2)
        } else {
            0
        };
        let r0 = if gy > 0.0 {
            (gy as usize).min(self.h - 2)
        } else {
            0
        };
        let fx = (gx - c0 as f64).clamp(0.0, 1.0);
        let fy = (gy - r0 as f64).clamp(0.0, 1.0);
        let i = r0 * self.w + c0;
        let (a, b, c, d) = (
            self.depth[i],
            self.depth[i + 1],
            self.depth[i + self.w],
            self.depth[i + self.w + 1],
        );
        if a.is_finite() && b.is_finite() && c.is_finite() && d.is_finite() {
            let top = a as f64 * (1.0 - fx) + b as f64 * fx;
            let bot = c as f64 * (1.0 - fx) + d as f64 * fx;
            return Some(top * (1.0 - fy) + bot * fy);
        }
        self.nearest(gx, gy)
    }

    /// What [`Seabed::sample`]'s answer (`Some` or `None`) at `x` depends
    /// on along a row: the half depth cell `floor(2·gx)` (its bilinear
    /// column is `floor(gx)`, its nearest column `round(gx)`, both functions
    /// of it) and whether `x` is inside the sampling domain.
    #[inline]
    fn half_cell(&self, x: f64) -> (i64, bool) {
        let gx = (x - self.fx0) * self.inv_dx;
        let inside = gx > -0.5 && gx < self.w as f64 - 0.5;
        let t = 2.0 * gx;
        // floor without the library call: truncation, one less below zero.
        let h = t as i64;
        (h - ((h as f64) > t) as i64, inside)
    }

    /// Calls `f(c0, c1)` for the runs of columns `cols` of a row at `y`
    /// (column `c` centred at `col_x(c)`, `step` apart, increasing) where
    /// [`Seabed::sample`] is `Some`: the same columns as sampling each one,
    /// with one sample per half depth cell ([`Seabed::half_cell`]).
    pub(crate) fn water_runs(
        &self,
        y: f64,
        cols: std::ops::Range<usize>,
        col_x: impl Fn(usize) -> f64,
        step: f64,
        mut f: impl FnMut(usize, usize),
    ) {
        let (mut c, b) = (cols.start, cols.end);
        while c < b {
            let x = col_x(c);
            let key = self.half_cell(x);
            // The first column of the next half cell: estimated, then
            // moved until the keys say it is.
            let xn = self.fx0 + (key.0 + 1) as f64 * 0.5 * self.dx;
            let ahead = ((xn - x) / step).max(0.0);
            let mut e = (c + 1 + ahead.min((b - c) as f64) as usize).min(b);
            while e > c + 1 && self.half_cell(col_x(e - 1)) != key {
                e -= 1;
            }
            while e < b && self.half_cell(col_x(e)) == key {
                e += 1;
            }
            if self.sample(x, y).is_some() {
                f(c, e);
            }
            c = e;
        }
    }

    #[cold]
    fn nearest(&self, gx: f64, gy: f64) -> Option<f64> {
        let nc = (gx.round().max(0.0) as usize).min(self.w - 1);
        let nr = (gy.round().max(0.0) as usize).min(self.h - 1);
        let v = self.depth[nr * self.w + nc];
        v.is_finite().then_some(v as f64)
    }
}

pub(crate) struct Caster<'a> {
    pub(crate) depth: &'a DepthModel,
    seabed: Seabed<'a>,
    /// Transducer depth below the datum: draft − tide.
    zt: f64,
    /// Floor of the march step: half a depth cell.
    h: f64,
    /// Step of the sounding profile walk: 8 survey cells, but between half
    /// and one depth cell. The profile is interpolated linearly between
    /// steps; bilinear depth is linear along grid-parallel lines and nearly
    /// so within a cell otherwise, and the cap at 8·r keeps coarse grids
    /// (10 m cells under a 0.1 m survey) at the half-cell walk.
    walk: f64,
    /// Bound on |dz/dt| along any horizontal direction.
    slope: f64,
    /// Bisection tolerance, metres.
    tol: f64,
}

/// Where a beam ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Cast {
    /// Meets the seabed at horizontal distance `t`, range below the
    /// transducer `z`.
    Hit { t: f64, z: f64 },
    /// Left the grid or entered nodata after `t` metres in water.
    Lost { t: f64 },
}

impl<'a> Caster<'a> {
    /// A caster for a transducer `draft_m` below the waterline with the
    /// water `tide_m` above the datum; `res` (the survey cell size) sets the
    /// profile walk step and the bisection tolerance.
    pub(crate) fn new(depth: &'a DepthModel, draft_m: f64, tide_m: f64, res: f64) -> Self {
        let (mut gx, mut gy) = (0.0f64, 0.0f64);
        for r in 0..depth.height {
            for c in 0..depth.width {
                let v = depth.cell(c, r);
                if c + 1 < depth.width {
                    let d = (depth.cell(c + 1, r) - v).abs();
                    if d.is_finite() {
                        gx = gx.max(d as f64);
                    }
                }
                if r + 1 < depth.height {
                    let d = (depth.cell(c, r + 1) - v).abs();
                    if d.is_finite() {
                        gy = gy.max(d as f64);
                    }
                }
            }
        }
        let h = 0.5 * depth.dx.min(depth.dy);
        Caster {
            depth,
            seabed: Seabed::new(depth),
            zt: draft_m - tide_m,
            h,
            walk: (8.0 * res).clamp(h, 2.0 * h),
            slope: gx / depth.dx + gy / depth.dy,
            tol: 0.01 * res.min(h),
        }
    }

    /// Range below the transducer at a local point, `None` off water.
    #[inline]
    pub(crate) fn z(&self, x: f64, y: f64) -> Option<f64> {
        self.seabed.sample(x, y).map(|d| d - self.zt)
    }

    /// Marches one beam (`tan φ > 0`) from `p` along unit `u`, starting over
    /// water `z0 > 0` below the transducer, and refines the first seabed
    /// crossing by bisection.
    pub(crate) fn cast(&self, p: [f64; 2], u: [f64; 2], tan: f64, z0: f64) -> Cast {
        let (mut t, mut z) = (0.0, z0);
        let rate = 1.0 + tan * self.slope;
        for _ in 0..1_000_000 {
            let g = t - z * tan;
            let tn = t + (-g / rate).max(self.h);
            let Some(zn) = self.z(p[0] + u[0] * tn, p[1] + u[1] * tn) else {
                return Cast::Lost { t };
            };
            if tn - zn * tan >= 0.0 {
                let (mut lo, mut hi, mut zhi) = (t, tn, zn);
                for _ in 0..60 {
                    if hi - lo <= self.tol {
                        break;
                    }
                    let m = 0.5 * (lo + hi);
                    match self.z(p[0] + u[0] * m, p[1] + u[1] * m) {
                        Some(zm) if m - zm * tan < 0.0 => lo = m,
                        Some(zm) => (hi, zhi) = (m, zm),
                        // Nodata between: the beam ends at its edge.
                        None => hi = m,
                    }
                }
                return Cast::Hit { t: hi, z: zhi };
            }
            (t, z) = (tn, zn);
        }
        Cast::Lost { t }
    }

    /// Walks the seabed profile from `p` along `u` once and assigns every
    /// beam of `tans` (ascending, all > 0) to its first crossing, calling
    /// `hit(t, z)` in order. The profile is taken as linear between samples
    /// `h` apart; a stretch where the slope bound proves that the next beam
    /// cannot reach the seabed within [`SKIP_STEPS`]·h is jumped. Fixed
    /// steps keep the sample addresses independent of the sampled depths,
    /// so the memory loads overlap instead of queueing behind each other.
    /// Returns the outermost beam when it reached the seabed.
    #[inline]
    pub(crate) fn fan_side(
        &self,
        p: [f64; 2],
        u: [f64; 2],
        tans: &[f64],
        z0: f64,
        mut hit: impl FnMut(f64, f64),
    ) -> Option<(f64, f64)> {
        let (mut t, mut z) = (0.0, z0);
        let mut k = 0;
        let mut last = None;
        let far = SKIP_STEPS * self.walk;
        let mut guard = 0u32;
        while k < tans.len() && guard < 10_000_000 {
            guard += 1;
            let tan = tans[k];
            let skip = (z * tan - t) / (1.0 + tan * self.slope);
            let tn = t + if skip > far { skip } else { self.walk };
            let zn = self.z(p[0] + u[0] * tn, p[1] + u[1] * tn)?;
            while k < tans.len() {
                let tk = tans[k];
                let (ga, gb) = (t - z * tk, tn - zn * tk);
                if gb < 0.0 {
                    break;
                }
                let lam = if ga < gb { -ga / (gb - ga) } else { 1.0 };
                let (th, zh) = (t + lam * (tn - t), z + lam * (zn - z));
                hit(th, zh);
                last = Some((th, zh));
                k += 1;
            }
            (t, z) = (tn, zn);
        }
        (k == tans.len()).then_some(last).flatten()
    }
}

/// The swath-edge prediction of the coverage evaluator, one beam at a time,
/// for the planners that place lines from the predicted seabed edge
/// (`planners::adaptive`) and for the S-44 outer-beam check
/// (`report::s44`): the same ray cast on the same bilinear seabed, with the
/// same flat-bottom fallback when the beam leaves the grid.
pub struct EdgeCaster<'a> {
    caster: Caster<'a>,
}

impl<'a> EdgeCaster<'a> {
    /// `resolution_m` sets the bisection tolerance (1 % of it).
    pub fn new(depth: &'a DepthModel, draft_m: f64, tide_m: f64, resolution_m: f64) -> Self {
        EdgeCaster {
            caster: Caster::new(depth, draft_m, tide_m, resolution_m),
        }
    }

    /// Range below the transducer at a local point, `None` off water or
    /// where the seabed is above the transducer.
    pub fn range(&self, p: [f64; 2]) -> Option<f64> {
        self.caster.z(p[0], p[1]).filter(|&z| z > 0.0)
    }

    /// Where the beam at `half_aperture_deg` from nadir, fired from `p`
    /// along the unit horizontal `u`, meets the seabed: horizontal distance
    /// and range below the transducer there. `None` when `p` is not over
    /// water.
    pub fn edge(&self, p: [f64; 2], u: [f64; 2], half_aperture_deg: f64) -> Option<(f64, f64)> {
        let z0 = self.range(p)?;
        let tan = half_aperture_deg.to_radians().tan();
        Some(match self.caster.cast(p, u, tan, z0) {
            Cast::Hit { t, z } => (t, z),
            Cast::Lost { t } => (t.max(z0 * tan), z0),
        })
    }
}
