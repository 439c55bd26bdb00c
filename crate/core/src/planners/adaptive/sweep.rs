//! One sweep over a target: lines placed station by station against the
//! frontier of what is already swept, clipped to navigable water, cut into
//! aperture chunks.
//!
//! A sweep repeats four steps until the frontier stops moving:
//! [`Stations::offset`] (where each station wants the next line),
//! [`Stations::line_offsets`] (the line through them, in pieces),
//! [`Stations::lay`] (its points, water and the stations that need it) and
//! [`Stations::segment`] per sailed run (aperture chunks, predicted swath,
//! the raised frontier).

use super::{
    sub, unit, Ctx, Frame, Segment, Swath, Target, APERTURE_STEP_DEG, CHUNK_FOOTPRINTS, MAX_LINES,
    MAX_SLOPE_DEG, PIECE_JUMP_FOOTPRINTS,
};
use std::ops::Range;

/// The left normal of the chord from `pts[a]` to `pts[b]`.
fn normal(pts: &[[f64; 2]], a: usize, b: usize) -> [f64; 2] {
    let d = unit(sub(pts[b], pts[a]));
    [-d[1], d[0]]
}

/// One sweep over `target`: survey segments and their predicted swaths.
pub(super) fn sweep(
    ctx: &Ctx,
    target: &Target,
    heading_deg: f64,
    infill: bool,
) -> (Vec<Segment>, Vec<Swath>) {
    let Some((st, mut e)) = Stations::new(ctx, target, heading_deg) else {
        return (Vec::new(), Vec::new());
    };
    let ns = st.us.len();
    let c = st.c;
    let mut segs = Vec::new();
    let mut swaths = Vec::new();
    // Whether a station's line already went below the frontier to hug the
    // shore (once per station).
    let mut hugged = vec![false; ns];
    for _ in 0..MAX_LINES {
        // No target between a station's frontier and its next target cell
        // (an island, a hole, no-go water): everything up to that cell is
        // swept, so the frontier skips the gap instead of holding the
        // next lines against the shore.
        for (ek, bin) in e.iter_mut().zip(&st.bins) {
            let i = bin.partition_point(|&v| v <= *ek);
            if let Some(&v) = bin.get(i) {
                *ek = ek.max(v - 0.5 * c);
            }
        }
        let open: Vec<bool> = (0..ns)
            .map(|k| !st.bins[k].is_empty() && e[k] < st.vmax[k])
            .collect();
        if !open.iter().any(|&o| o) {
            break;
        }
        let req: Vec<f64> = (0..ns)
            .map(|k| {
                if open[k] {
                    st.offset(k, e[k], &mut hugged[k])
                } else {
                    f64::INFINITY
                }
            })
            .collect();
        let Some((piece, vline)) = st.line_offsets(&req) else {
            break;
        };
        let line = st.lay(vline, piece, &e);
        let mut new_e = e.clone();
        for ((ne, &needed), &hi) in new_e.iter_mut().zip(&line.needed).zip(&line.raw_hi) {
            // Nothing unswept in this station's swath: the frontier moves to
            // its upper edge whether or not the line is sailed here.
            if !needed {
                *ne = (*ne).max(hi);
            }
        }
        let mut in_run = vec![false; ns];
        for run in st.sailed_runs(&line) {
            in_run[run.clone()].fill(true);
            let (seg, sw) = st.segment(&line, run, infill, &mut new_e);
            segs.push(seg);
            swaths.push(sw);
        }
        // A station on water that needs the line but is in no sailed run
        // (water between land stations, or a step to its neighbours that
        // crosses land) can never be sailed by this sweep: left where it
        // is, it would ask for the same line again and again, and the
        // slope limit would hold every other station's line below its
        // frontier. Its frontier moves to the swath it would have had; the
        // target there stays unswept for the infill sweeps.
        for k in 0..ns {
            if line.needed[k] && line.water[k].is_some() && !in_run[k] {
                new_e[k] = new_e[k].max(line.raw_hi[k]);
            }
        }
        st.land_frontier(&line, &mut new_e);
        let advanced = (0..ns).any(|k| open[k] && new_e[k] > e[k] + 0.5 * c);
        e = new_e;
        if !advanced {
            break;
        }
    }
    (segs, swaths)
}

/// The stations of one sweep: positions every `du` along the sweep frame's
/// `u` axis, with the target cells binned by nearest station.
struct Stations<'a> {
    ctx: &'a Ctx<'a>,
    f: Frame,
    /// Target cell size, metres.
    c: f64,
    umin: f64,
    du: f64,
    us: Vec<f64>,
    /// `v` of the target cells at each station, ascending.
    bins: Vec<Vec<f64>>,
    /// Highest target cell per station (`f64::MIN` for none).
    vmax: Vec<f64>,
}

/// A line laid at its offsets, station by station.
struct Line {
    /// Piece index per station (a line breaks where the offsets jump).
    piece: Vec<usize>,
    vline: Vec<f64>,
    pts: Vec<[f64; 2]>,
    /// Nadir range where the station is on navigable water.
    water: Vec<Option<f64>>,
    /// The aperture each station needs by itself.
    ideal: Vec<f64>,
    /// The station's swath meets unswept target.
    needed: Vec<bool>,
    /// `v` of the swath's upper edge (the line itself off water).
    raw_hi: Vec<f64>,
    /// Needed stations on water, with one station of run-in/run-out.
    sailed: Vec<bool>,
}

impl<'a> Stations<'a> {
    /// The stations over `target` in the frame of `heading_deg`, and the
    /// first frontier (just below each station's lowest cell); `None` for
    /// an empty target.
    fn new(ctx: &'a Ctx<'a>, target: &Target, heading_deg: f64) -> Option<(Self, Vec<f64>)> {
        let f = Frame::new(heading_deg);
        let g = &target.grid;
        let c = g.cell_m;
        let du = (ctx.w / 8.0).max(c);
        // Target cells in (u, v), binned by station.
        let mut cells: Vec<[f64; 2]> = Vec::new();
        for (r, col) in target.cells() {
            cells.push(f.uv(g.centre(col, r)));
        }
        if cells.is_empty() {
            return None;
        }
        // Stations from just before the first cell to just after the last.
        let umin = cells.iter().map(|q| q[0]).fold(f64::MAX, f64::min) - c;
        let umax = cells.iter().map(|q| q[0]).fold(f64::MIN, f64::max) + c;
        let ns = (((umax - umin) / du).ceil() as usize + 1).max(2);
        let du = (umax - umin) / (ns - 1) as f64;
        let us: Vec<f64> = (0..ns).map(|k| umin + k as f64 * du).collect();
        let mut bins: Vec<Vec<f64>> = vec![Vec::new(); ns];
        for q in &cells {
            let k = (((q[0] - umin) / du).round() as usize).min(ns - 1);
            bins[k].push(q[1]);
        }
        for b in &mut bins {
            b.sort_by(f64::total_cmp);
        }
        let vmax: Vec<f64> = bins
            .iter()
            .map(|b| b.last().copied().unwrap_or(f64::MIN))
            .collect();
        // Frontier: everything below is swept. Start below the lowest cell.
        let e: Vec<f64> = bins
            .iter()
            .map(|b| b.first().map_or(f64::MAX, |v| v - c))
            .collect();
        let st = Stations {
            ctx,
            f,
            c,
            umin,
            du,
            us,
            bins,
            vmax,
        };
        Some((st, e))
    }

    /// Does station `k` hold a target cell with `lo ≤ v ≤ hi`?
    fn any_in(&self, k: usize, lo: f64, hi: f64) -> bool {
        let b = &self.bins[k];
        let i = b.partition_point(|&v| v < lo);
        i < b.len() && b[i] <= hi
    }

    /// Nadir range at `p` when it is on navigable water.
    fn water(&self, p: [f64; 2]) -> Option<f64> {
        self.ctx
            .caster
            .range(p)
            .filter(|_| self.ctx.router.water(p))
    }

    /// The offset at station `k` that puts the next line's lower predicted
    /// edge `overlap` below the frontier `e`; off water, the highest water
    /// below it (see [`Stations::hug_shore`]).
    fn offset(&self, k: usize, e: f64, hugged: &mut bool) -> f64 {
        let (ctx, f, c) = (self.ctx, self.f, self.c);
        let ovl = ctx.cfg.overlap;
        let up = f.dir([0.0, 1.0]);
        let down = f.dir([0.0, -1.0]);
        let mut v = e + 0.5 * ctx.w * (1.0 - 2.0 * ovl);
        let mut lowest = f64::INFINITY;
        for it in 0..6 {
            let p = f.xy([self.us[k], v]);
            let (hl, hu) = match self.water(p) {
                Some(z) => {
                    let ap = ctx.aperture(z);
                    (
                        ctx.half(p, down, ap).unwrap_or(0.0),
                        ctx.half(p, up, ap).unwrap_or(0.0),
                    )
                }
                None => (0.5 * ctx.w, 0.5 * ctx.w),
            };
            let vn = (e - ovl * (hl + hu) + hl).max(e + c);
            lowest = lowest.min(vn);
            if (vn - v).abs() < 0.05 * c {
                lowest = vn.min(lowest);
                break;
            }
            v = if it < 2 { vn } else { 0.5 * (v + vn) };
        }
        if self.water(f.xy([self.us[k], lowest])).is_none() {
            // Below the frontier only once per station: a second time the
            // shore is already swept.
            let floor = if *hugged { e + c } else { e - 0.5 * ctx.w };
            if let Some(v) = self.hug_shore(k, lowest, floor) {
                if v <= e + c {
                    *hugged = true;
                }
                return v;
            }
        }
        lowest
    }

    /// Off water (shore, grid edge, no-go shallows) at `lowest`: the highest
    /// water between it and `floor`, so the line runs along the shore
    /// instead of over the land. With none, the line crosses the land
    /// unsailed and the frontier moves on over it.
    fn hug_shore(&self, k: usize, lowest: f64, floor: f64) -> Option<f64> {
        let on_water = |v: f64| self.water(self.f.xy([self.us[k], v])).is_some();
        let n = 16;
        for i in 1..=n {
            let v = lowest - (lowest - floor) * i as f64 / n as f64;
            if on_water(v) {
                // Refine towards the shore.
                let (mut lo, mut hi) = (v, lowest - (lowest - floor) * (i - 1) as f64 / n as f64);
                for _ in 0..12 {
                    let m = 0.5 * (lo + hi);
                    if on_water(m) {
                        lo = m;
                    } else {
                        hi = m;
                    }
                }
                return Some(lo);
            }
        }
        None
    }

    /// The line through the stations' offsets `req`: broken into pieces
    /// where the offsets jump by more than [`PIECE_JUMP_FOOTPRINTS`] (behind
    /// an island, across a wall), each piece following its own stretch
    /// instead of one low station dragging the rest, slope-limited and
    /// smoothed below the offsets. `None` when no station is open.
    fn line_offsets(&self, req: &[f64]) -> Option<(Vec<usize>, Vec<f64>)> {
        let ns = req.len();
        let mut piece = vec![0usize; ns];
        for k in 1..ns {
            let jump = req[k].is_finite()
                && req[k - 1].is_finite()
                && (req[k] - req[k - 1]).abs() > PIECE_JUMP_FOOTPRINTS * self.ctx.w;
            piece[k] = piece[k - 1] + usize::from(jump);
        }
        let mut vline = Vec::with_capacity(ns);
        let mut a = 0;
        while a < ns {
            let b = (a..ns).find(|&j| piece[j] != piece[a]).unwrap_or(ns);
            vline.extend(smooth_below(
                &req[a..b],
                self.du * MAX_SLOPE_DEG.to_radians().tan(),
            ));
            a = b;
        }
        if vline.iter().any(|v| !v.is_finite()) {
            // A piece with no open station: park it on the frontier (it is
            // neither needed nor sailed).
            if vline.iter().all(|v| !v.is_finite()) {
                return None;
            }
            let mut last = None;
            for x in vline.iter_mut() {
                if x.is_finite() {
                    last = Some(*x);
                } else if let Some(v) = last {
                    *x = v;
                }
            }
            for x in vline.iter_mut().rev() {
                if x.is_finite() {
                    last = Some(*x);
                } else if let Some(v) = last {
                    *x = v;
                }
            }
        }
        Some((piece, vline))
    }

    /// The line at offsets `vline`: its points, water, apertures, and which
    /// stations it is needed and sailed at against the frontier `e`.
    fn lay(&self, vline: Vec<f64>, piece: Vec<usize>, e: &[f64]) -> Line {
        let (ns, f, c) = (self.us.len(), self.f, self.c);
        let pts: Vec<[f64; 2]> = (0..ns).map(|k| f.xy([self.us[k], vline[k]])).collect();
        // Normals from the neighbours on the same piece: across a break the
        // neighbour lies on another stretch and would turn the swath along
        // the line.
        let normals: Vec<[f64; 2]> = (0..ns)
            .map(|k| {
                let a = if k > 0 && piece[k - 1] == piece[k] {
                    k - 1
                } else {
                    k
                };
                let b = if k + 1 < ns && piece[k + 1] == piece[k] {
                    k + 1
                } else {
                    k
                };
                if a == b {
                    // A piece of one station: square to the sweep.
                    f.dir([0.0, 1.0])
                } else {
                    normal(&pts, a, b)
                }
            })
            .collect();
        let water: Vec<Option<f64>> = pts.iter().map(|&p| self.water(p)).collect();
        let ideal: Vec<f64> = water
            .iter()
            .map(|z| z.map_or(0.0, |z| self.ctx.aperture(z)))
            .collect();
        let mut needed = vec![false; ns];
        let mut raw_hi = vec![f64::MIN; ns];
        for k in 0..ns {
            if water[k].is_some() {
                let (lo, hi) = self.edges_at(pts[k], normals[k], ideal[k]);
                let (lv, hv) = (f.uv(lo)[1], f.uv(hi)[1]);
                raw_hi[k] = hv;
                needed[k] = self.any_in(k, lv.max(e[k]) - 0.5 * c, hv + 0.5 * c);
            } else {
                raw_hi[k] = vline[k];
                needed[k] = self.any_in(k, e[k], f64::INFINITY);
            }
        }
        // Runs of needed stations, one station of run-in/run-out each side.
        let mut sailed: Vec<bool> = (0..ns).map(|k| needed[k] && water[k].is_some()).collect();
        for k in 0..ns {
            if needed[k] && water[k].is_some() {
                for j in [k.wrapping_sub(1), k + 1] {
                    if j < ns && water[j].is_some() {
                        sailed[j] = true;
                    }
                }
            }
        }
        Line {
            piece,
            vline,
            pts,
            water,
            ideal,
            needed,
            raw_hi,
            sailed,
        }
    }

    /// Predicted swath edges (lower, upper) at `p` across normal `n`.
    fn edges_at(&self, p: [f64; 2], n: [f64; 2], ap: f64) -> ([f64; 2], [f64; 2]) {
        let lo = self.ctx.half(p, [-n[0], -n[1]], ap).unwrap_or(0.0);
        let hi = self.ctx.half(p, n, ap).unwrap_or(0.0);
        (
            [p[0] - n[0] * lo, p[1] - n[1] * lo],
            [p[0] + n[0] * hi, p[1] + n[1] * hi],
        )
    }

    /// The last point on water from station `from` towards `to`, before
    /// the first land on the way (the step can graze a shore and leave it
    /// again), and only if the way there is clear.
    fn shore(&self, line: &Line, from: usize, to: usize) -> Option<[f64; 2]> {
        let (a, b) = (line.pts[from], line.pts[to]);
        let at = |t: f64| [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
        let n = (((b[0] - a[0]).hypot(b[1] - a[1]) / (0.25 * self.c)).ceil() as usize).max(1);
        let (mut lo, mut hi) = (0.0, 1.0);
        for i in 1..=n {
            let t = i as f64 / n as f64;
            if self.water(at(t)).is_none() {
                hi = t;
                break;
            }
            lo = t;
        }
        for _ in 0..20 {
            let m = 0.5 * (lo + hi);
            if self.water(at(m)).is_some() {
                lo = m;
            } else {
                hi = m;
            }
        }
        let q = at(lo);
        (lo > 1e-3 && self.ctx.router.clear(a, q)).then_some(q)
    }

    /// Runs of at least two sailed stations; a run also ends where the
    /// line breaks or the step between stations crosses land.
    fn sailed_runs(&self, line: &Line) -> Vec<Range<usize>> {
        let ns = self.us.len();
        let (sailed, piece, pts) = (&line.sailed, &line.piece, &line.pts);
        let mut runs = Vec::new();
        let mut k = 0;
        while k < ns {
            if !sailed[k] {
                k += 1;
                continue;
            }
            let a = k;
            while k < ns
                && sailed[k]
                && (k == a
                    || (piece[k] == piece[k - 1] && self.ctx.router.clear(pts[k - 1], pts[k])))
            {
                k += 1;
            }
            if k - a >= 2 {
                runs.push(a..k);
            }
        }
        runs
    }

    /// The survey segment of one sailed run with its predicted swath; the
    /// frontier `new_e` is raised to the swath's upper edge.
    fn segment(
        &self,
        line: &Line,
        run: Range<usize>,
        infill: bool,
        new_e: &mut [f64],
    ) -> (Segment, Swath) {
        let ns = self.us.len();
        let mut chunks = self.chunks(line, run.clone());
        let st_ap = station_apertures(&chunks, run.clone());
        // The swath's normals come from the run's own stations, as the
        // coverage evaluator takes a fan's heading from its logging leg
        // only: at a run's ends the line's neighbour is not sailed (land, a
        // break, nothing needed) and may turn away.
        let normals: Vec<[f64; 2]> = run
            .clone()
            .map(|kk| {
                let a = kk.saturating_sub(1).max(run.start);
                let b = (kk + 1).min(run.end - 1);
                normal(&line.pts, a, b)
            })
            .collect();
        let mut sw: Swath = Vec::with_capacity(run.len() + 2);
        for (s, kk) in run.clone().enumerate() {
            sw.push(self.edges_at(line.pts[kk], normals[s], st_ap[s]));
        }
        // Where the run stops at the shore (or the grid's edge), sail on to
        // the last point on water.
        if run.start > 0 && line.water[run.start - 1].is_none() {
            if let Some(q) = self.shore(line, run.start, run.start - 1) {
                chunks[0].0.insert(0, q);
                sw.insert(0, self.edges_at(q, normals[0], chunks[0].1));
            }
        }
        if run.end < ns && line.water[run.end].is_none() {
            if let Some(q) = self.shore(line, run.end - 1, run.end) {
                let last = chunks.last_mut().expect("chunk");
                last.0.push(q);
                sw.push(self.edges_at(q, normals[normals.len() - 1], last.1));
            }
        }
        let raised = self.upper_edge(&sw);
        for kk in run {
            let r = if raised[kk].is_finite() {
                raised[kk]
            } else {
                line.raw_hi[kk]
            };
            new_e[kk] = new_e[kk].max(r);
        }
        (
            Segment {
                chunks,
                infill,
                group: 0,
            },
            sw,
        )
    }

    /// A run cut into chunks of at least [`CHUNK_FOOTPRINTS`] footprints,
    /// each with the widest aperture its stations need, rounded up to
    /// [`APERTURE_STEP_DEG`] within the sonar's limits; equal neighbours
    /// merge.
    fn chunks(&self, line: &Line, run: Range<usize>) -> Vec<(Vec<[f64; 2]>, f64)> {
        let sensor = &self.ctx.cfg.sensor;
        let chunk_len = CHUNK_FOOTPRINTS * self.ctx.w;
        let per_chunk = ((chunk_len / self.du).round() as usize).max(1);
        let mut chunks: Vec<(Vec<[f64; 2]>, f64)> = Vec::new();
        let mut i = run.start;
        while i < run.end {
            let j = (i + per_chunk).min(run.end);
            // A last piece shorter than half a chunk joins this one.
            let j = if run.end - j < per_chunk / 2 {
                run.end
            } else {
                j
            };
            let ap = line.ideal[i..j].iter().copied().fold(0.0, f64::max);
            let ap = sensor
                .aperture
                .clamp((ap / APERTURE_STEP_DEG).ceil() * APERTURE_STEP_DEG);
            let merge = chunks.last().is_some_and(|l| (l.1 - ap).abs() < 1e-9);
            if merge {
                let last = chunks.last_mut().expect("chunk");
                let m = last.1.max(ap);
                last.1 = m;
                last.0.extend_from_slice(&line.pts[i..j]);
            } else {
                let mut p = chunks
                    .last()
                    .map(|l| vec![*l.0.last().expect("pt")])
                    .unwrap_or_default();
                p.extend_from_slice(&line.pts[i..j]);
                chunks.push((p, ap));
            }
            i = j;
        }
        chunks
    }

    /// The frontier from a swath's true upper edge, per station: the lower
    /// envelope where the edge polyline folds (∞ where it does not reach).
    fn upper_edge(&self, sw: &Swath) -> Vec<f64> {
        let (ns, umin, du) = (self.us.len(), self.umin, self.du);
        let hi_uv: Vec<[f64; 2]> = sw.iter().map(|e| self.f.uv(e.1)).collect();
        let mut raised = vec![f64::INFINITY; ns];
        for wv in hi_uv.windows(2) {
            let (p0, p1) = (wv[0], wv[1]);
            let (ua, ub) = (p0[0].min(p1[0]), p0[0].max(p1[0]));
            let ka = ((ua - umin) / du - 1e-9).ceil().max(0.0) as usize;
            let kb = (((ub - umin) / du + 1e-9).floor().max(0.0) as usize).min(ns - 1);
            for (kk, r) in raised.iter_mut().enumerate().take(kb + 1).skip(ka) {
                let t = if ub > ua {
                    (self.us[kk] - p0[0]) / (p1[0] - p0[0])
                } else {
                    0.0
                };
                *r = r.min(p0[1] + t.clamp(0.0, 1.0) * (p1[1] - p0[1]));
            }
        }
        raised
    }

    /// Over land or no-go water the line claims nothing beyond itself.
    /// Next to a sailed run (whose end reaches the shore), it takes the
    /// neighbour's frontier.
    fn land_frontier(&self, line: &Line, new_e: &mut [f64]) {
        let ns = self.us.len();
        for k in 0..ns {
            if line.needed[k] && line.water[k].is_none() {
                let mut r = line.vline[k];
                if k > 0 && line.sailed[k - 1] {
                    r = r.max(new_e[k - 1]);
                }
                if k + 1 < ns && line.sailed[k + 1] {
                    r = r.max(new_e[k + 1]);
                }
                new_e[k] = new_e[k].max(r);
            }
        }
    }
}

/// Each station's aperture, re-read from its chunk (merging may have
/// widened earlier stations' chunks).
fn station_apertures(chunks: &[(Vec<[f64; 2]>, f64)], run: Range<usize>) -> Vec<f64> {
    let mut idx = run.start;
    let mut st_ap = vec![0.0; run.len()];
    for (ci, ch) in chunks.iter().enumerate() {
        let n = ch.0.len() - usize::from(ci > 0);
        for s in st_ap.iter_mut().skip(idx - run.start).take(n) {
            *s = ch.1;
        }
        idx += n;
    }
    st_ap
}

/// The highest curve below `req` (∞ = free) whose slope per station is at
/// most `max_step`, then smoothed over ±2 stations and lowered by the
/// smoothed local violation so it still never rises above `req`.
pub(super) fn smooth_below(req: &[f64], max_step: f64) -> Vec<f64> {
    let n = req.len();
    let mut v = req.to_vec();
    for k in 1..n {
        v[k] = v[k].min(v[k - 1] + max_step);
    }
    for k in (0..n.saturating_sub(1)).rev() {
        v[k] = v[k].min(v[k + 1] + max_step);
    }
    if v.iter().any(|x| !x.is_finite()) || n < 5 {
        return v;
    }
    let avg = |x: &[f64]| -> Vec<f64> {
        (0..n)
            .map(|k| {
                let (a, b) = (k.saturating_sub(2), (k + 3).min(n));
                x[a..b].iter().sum::<f64>() / (b - a) as f64
            })
            .collect()
    };
    let s = avg(&v);
    let viol: Vec<f64> = (0..n).map(|k| (s[k] - req[k]).max(0.0)).collect();
    let dil: Vec<f64> = (0..n)
        .map(|k| {
            let (a, b) = (k.saturating_sub(2), (k + 3).min(n));
            viol[a..b].iter().copied().fold(0.0, f64::max)
        })
        .collect();
    let corr = avg(&dil);
    (0..n).map(|k| (s[k] - corr[k]).min(req[k])).collect()
}
