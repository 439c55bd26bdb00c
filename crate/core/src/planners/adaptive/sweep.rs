//! One sweep over a target: lines placed station by station against the
//! frontier of what is already swept, clipped to navigable water, cut into
//! aperture chunks.

use super::{
    sub, unit, Ctx, Frame, Segment, Swath, Target, APERTURE_STEP_DEG, CHUNK_FOOTPRINTS, MAX_LINES,
    MAX_SLOPE_DEG, PIECE_JUMP_FOOTPRINTS,
};

/// One sweep over `target`: survey segments and their predicted swaths.
pub(super) fn sweep(
    ctx: &Ctx,
    target: &Target,
    heading_deg: f64,
    infill: bool,
) -> (Vec<Segment>, Vec<Swath>) {
    let f = Frame::new(heading_deg);
    let g = &target.grid;
    let c = g.cell_m;
    let du = (ctx.w / 8.0).max(c);
    // Target cells in (u, v), binned by station.
    let mut cells: Vec<[f64; 2]> = Vec::new();
    for r in 0..g.height {
        for col in 0..g.width {
            if target.need[r * g.width + col] {
                cells.push(f.uv(g.centre(col, r)));
            }
        }
    }
    if cells.is_empty() {
        return (Vec::new(), Vec::new());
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
    let mut e: Vec<f64> = bins
        .iter()
        .map(|b| b.first().map_or(f64::MAX, |v| v - c))
        .collect();
    let any_in = |k: usize, lo: f64, hi: f64| {
        let b = &bins[k];
        let i = b.partition_point(|&v| v < lo);
        i < b.len() && b[i] <= hi
    };
    let ovl = ctx.cfg.overlap;
    let up = f.dir([0.0, 1.0]);
    let down = f.dir([0.0, -1.0]);
    let mut segs = Vec::new();
    let mut swaths = Vec::new();
    let hugged: Vec<std::cell::Cell<bool>> = vec![std::cell::Cell::new(false); ns];
    for _ in 0..MAX_LINES {
        let open: Vec<bool> = (0..ns)
            .map(|k| !bins[k].is_empty() && e[k] < vmax[k])
            .collect();
        if !open.iter().any(|&o| o) {
            break;
        }
        // Offsets that put the lower predicted edge `overlap` below e.
        let req: Vec<f64> = (0..ns)
            .map(|k| {
                if !open[k] {
                    return f64::INFINITY;
                }
                let mut v = e[k] + 0.5 * ctx.w * (1.0 - 2.0 * ovl);
                let mut lowest = f64::INFINITY;
                for it in 0..6 {
                    let p = f.xy([us[k], v]);
                    let (hl, hu) = match ctx.caster.range(p).filter(|_| ctx.router.water(p)) {
                        Some(z) => {
                            let ap = ctx.aperture(z);
                            (
                                ctx.half(p, down, ap).unwrap_or(0.0),
                                ctx.half(p, up, ap).unwrap_or(0.0),
                            )
                        }
                        None => (0.5 * ctx.w, 0.5 * ctx.w),
                    };
                    let vn = (e[k] - ovl * (hl + hu) + hl).max(e[k] + c);
                    lowest = lowest.min(vn);
                    if (vn - v).abs() < 0.05 * c {
                        lowest = vn.min(lowest);
                        break;
                    }
                    v = if it < 2 { vn } else { 0.5 * (v + vn) };
                }
                // Off water (shore, grid edge, no-go shallows): the highest
                // water below it (down to half a footprint under the
                // frontier, once per station; then only above it), so the
                // line runs along the shore instead of over the land. With
                // none, the line crosses the land unsailed and the frontier
                // moves on over it.
                let on_water = |v: f64| {
                    let p = f.xy([us[k], v]);
                    ctx.caster.range(p).is_some() && ctx.router.water(p)
                };
                if !on_water(lowest) {
                    // Below the frontier only once per station: a second
                    // time the shore is already swept.
                    let floor = if hugged[k].get() {
                        e[k] + c
                    } else {
                        e[k] - 0.5 * ctx.w
                    };
                    let n = 16;
                    for i in 1..=n {
                        let v = lowest - (lowest - floor) * i as f64 / n as f64;
                        if on_water(v) {
                            // Refine towards the shore.
                            let (mut lo, mut hi) =
                                (v, lowest - (lowest - floor) * (i - 1) as f64 / n as f64);
                            for _ in 0..12 {
                                let m = 0.5 * (lo + hi);
                                if on_water(m) {
                                    lo = m;
                                } else {
                                    hi = m;
                                }
                            }
                            if lo <= e[k] + c {
                                hugged[k].set(true);
                            }
                            return lo;
                        }
                    }
                }
                lowest
            })
            .collect();
        // The line breaks where the offsets jump by more than half a
        // footprint (behind an island, across a wall): each piece follows
        // its own stretch instead of one low station dragging the rest.
        let mut piece = vec![0usize; ns];
        for k in 1..ns {
            let jump = req[k].is_finite()
                && req[k - 1].is_finite()
                && (req[k] - req[k - 1]).abs() > PIECE_JUMP_FOOTPRINTS * ctx.w;
            piece[k] = piece[k - 1] + usize::from(jump);
        }
        let mut vline = Vec::with_capacity(ns);
        let mut a = 0;
        while a < ns {
            let b = (a..ns).find(|&j| piece[j] != piece[a]).unwrap_or(ns);
            vline.extend(smooth_below(
                &req[a..b],
                du * MAX_SLOPE_DEG.to_radians().tan(),
            ));
            a = b;
        }
        if vline.iter().any(|v| !v.is_finite()) {
            // A piece with no open station: park it on the frontier (it is
            // neither needed nor sailed).
            if vline.iter().all(|v| !v.is_finite()) {
                break;
            }
            let mut last = None;
            for k in 0..ns {
                if vline[k].is_finite() {
                    last = Some(vline[k]);
                } else if let Some(v) = last {
                    vline[k] = v;
                }
            }
            for k in (0..ns).rev() {
                if vline[k].is_finite() {
                    last = Some(vline[k]);
                } else if let Some(v) = last {
                    vline[k] = v;
                }
            }
        }
        let pts: Vec<[f64; 2]> = (0..ns).map(|k| f.xy([us[k], vline[k]])).collect();
        // Stations' local normals (left of the line = +v side).
        let normals: Vec<[f64; 2]> = (0..ns)
            .map(|k| {
                let d = unit(sub(pts[(k + 1).min(ns - 1)], pts[k.saturating_sub(1)]));
                [-d[1], d[0]]
            })
            .collect();
        let water: Vec<Option<f64>> = pts
            .iter()
            .map(|&p| ctx.caster.range(p).filter(|_| ctx.router.water(p)))
            .collect();
        // Raw edges with the per-station aperture, to find what is needed.
        let edges_at = |p: [f64; 2], n: [f64; 2], ap: f64| -> ([f64; 2], [f64; 2]) {
            let lo = ctx.half(p, [-n[0], -n[1]], ap).unwrap_or(0.0);
            let hi = ctx.half(p, n, ap).unwrap_or(0.0);
            (
                [p[0] - n[0] * lo, p[1] - n[1] * lo],
                [p[0] + n[0] * hi, p[1] + n[1] * hi],
            )
        };
        let edges = |k: usize, ap: f64| edges_at(pts[k], normals[k], ap);
        // The last point on water from station `from` towards `to`.
        let shore = |from: usize, to: usize| -> Option<[f64; 2]> {
            let (a, b) = (pts[from], pts[to]);
            let (mut lo, mut hi) = (0.0, 1.0);
            for _ in 0..20 {
                let m = 0.5 * (lo + hi);
                let q = [a[0] + m * (b[0] - a[0]), a[1] + m * (b[1] - a[1])];
                if ctx.caster.range(q).is_some() && ctx.router.water(q) {
                    lo = m;
                } else {
                    hi = m;
                }
            }
            (lo > 1e-3).then(|| [a[0] + lo * (b[0] - a[0]), a[1] + lo * (b[1] - a[1])])
        };
        let ideal: Vec<f64> = water
            .iter()
            .map(|z| z.map_or(0.0, |z| ctx.aperture(z)))
            .collect();
        let mut needed = vec![false; ns];
        let mut raw_hi = vec![f64::MIN; ns];
        for k in 0..ns {
            if water[k].is_some() {
                let (lo, hi) = edges(k, ideal[k]);
                let (lv, hv) = (f.uv(lo)[1], f.uv(hi)[1]);
                raw_hi[k] = hv;
                needed[k] = any_in(k, lv.max(e[k]) - 0.5 * c, hv + 0.5 * c);
            } else {
                raw_hi[k] = vline[k];
                needed[k] = any_in(k, e[k], f64::INFINITY);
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
        let mut new_e = e.clone();
        for k in 0..ns {
            // Nothing unswept in this station's swath: the frontier moves to
            // its upper edge whether or not the line is sailed here.
            if !needed[k] {
                new_e[k] = new_e[k].max(raw_hi[k]);
            }
        }
        let mut k = 0;
        while k < ns {
            if !sailed[k] {
                k += 1;
                continue;
            }
            let a = k;
            // A run also ends where the step between stations crosses land.
            while k < ns
                && sailed[k]
                && (k == a || (piece[k] == piece[k - 1] && ctx.router.clear(pts[k - 1], pts[k])))
            {
                k += 1;
            }
            let run = a..k;
            if run.len() < 2 {
                continue;
            }
            let chunk_len = CHUNK_FOOTPRINTS * ctx.w;
            let per_chunk = ((chunk_len / du).round() as usize).max(1);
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
                let ap = ideal[i..j].iter().copied().fold(0.0, f64::max);
                // Up to a multiple of APERTURE_STEP_DEG, within the limits.
                let ap = ((ap / APERTURE_STEP_DEG).ceil() * APERTURE_STEP_DEG).clamp(
                    ctx.cfg.sensor.aperture_min_deg,
                    ctx.cfg.sensor.aperture_max_deg,
                );
                let merge = chunks.last().is_some_and(|l| (l.1 - ap).abs() < 1e-9);
                if merge {
                    let last = chunks.last_mut().expect("chunk");
                    let m = last.1.max(ap);
                    last.1 = m;
                    last.0.extend_from_slice(&pts[i..j]);
                } else {
                    let mut p = chunks
                        .last()
                        .map(|l| vec![*l.0.last().expect("pt")])
                        .unwrap_or_default();
                    p.extend_from_slice(&pts[i..j]);
                    chunks.push((p, ap));
                }
                i = j;
            }
            // Re-read each station's aperture from its chunk (merging may
            // have widened earlier stations' chunks).
            let mut idx = run.start;
            let mut st_ap = vec![0.0; run.len()];
            for (ci, ch) in chunks.iter().enumerate() {
                let n = ch.0.len() - usize::from(ci > 0);
                for s in st_ap.iter_mut().skip(idx - run.start).take(n) {
                    *s = ch.1;
                }
                idx += n;
            }
            let mut sw: Swath = Vec::with_capacity(run.len() + 2);
            for (s, kk) in run.clone().enumerate() {
                sw.push(edges(kk, st_ap[s]));
            }
            // Where the run stops at the shore (or the grid's edge), sail
            // on to the last point on water.
            if run.start > 0 && water[run.start - 1].is_none() {
                if let Some(q) = shore(run.start, run.start - 1) {
                    chunks[0].0.insert(0, q);
                    sw.insert(0, edges_at(q, normals[run.start], chunks[0].1));
                }
            }
            if run.end < ns && water[run.end].is_none() {
                if let Some(q) = shore(run.end - 1, run.end) {
                    let last = chunks.last_mut().expect("chunk");
                    last.0.push(q);
                    sw.push(edges_at(q, normals[run.end - 1], last.1));
                }
            }
            let hi_uv: Vec<[f64; 2]> = sw.iter().map(|e| f.uv(e.1)).collect();
            // Frontier from the true upper edge, lower envelope where the
            // edge polyline folds.
            let mut raised = vec![f64::INFINITY; ns];
            for wv in hi_uv.windows(2) {
                let (p0, p1) = (wv[0], wv[1]);
                let (ua, ub) = (p0[0].min(p1[0]), p0[0].max(p1[0]));
                let ka = ((ua - umin) / du - 1e-9).ceil().max(0.0) as usize;
                let kb = (((ub - umin) / du + 1e-9).floor().max(0.0) as usize).min(ns - 1);
                for (kk, r) in raised.iter_mut().enumerate().take(kb + 1).skip(ka) {
                    let t = if ub > ua {
                        (us[kk] - p0[0]) / (p1[0] - p0[0])
                    } else {
                        0.0
                    };
                    *r = r.min(p0[1] + t.clamp(0.0, 1.0) * (p1[1] - p0[1]));
                }
            }
            for kk in run.clone() {
                let r = if raised[kk].is_finite() {
                    raised[kk]
                } else {
                    raw_hi[kk]
                };
                new_e[kk] = new_e[kk].max(r);
            }
            segs.push(Segment { chunks, infill });
            swaths.push(sw);
        }
        // Over land or no-go water the line claims nothing beyond itself.
        // Next to a sailed run (whose end reaches the shore), it takes the
        // neighbour's frontier.
        for k in 0..ns {
            if needed[k] && water[k].is_none() {
                let mut r = vline[k];
                if k > 0 && sailed[k - 1] {
                    r = r.max(new_e[k - 1]);
                }
                if k + 1 < ns && sailed[k + 1] {
                    r = r.max(new_e[k + 1]);
                }
                new_e[k] = new_e[k].max(r);
            }
        }
        let advanced = (0..ns).any(|k| open[k] && new_e[k] > e[k] + 0.5 * c);
        e = new_e;
        if !advanced {
            break;
        }
    }
    (segs, swaths)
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
