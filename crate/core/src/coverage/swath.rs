//! Swath coverage: edge-beam fans along the track, grouped into strips and
//! filled band by band into the passes raster.

use super::grid::AtomicBits;
use super::par::{run_jobs, Shared};
use super::passes::PassRaster;
use super::track::{Track, TrackError};
use super::{try_vec, Bitset, CoverageError, Stage};
use crate::geom::mask::{for_each_span_ring_by_edge, GridSpec, RowCrossings};
use crate::route::legs::Leg;
use crate::seabed::{Cast, Caster};

/// The two edge points of one fan of the swath model.
#[derive(Clone, Copy, Debug)]
pub(super) struct Fan {
    pub(super) port: [f64; 2],
    pub(super) stbd: [f64; 2],
    /// Global arc length, metres.
    pub(super) s: f64,
    /// Consecutive fans with the same stretch id are joined by a footprint;
    /// `u32::MAX` marks a fan without seabed at nadir.
    pub(super) stretch: u32,
}

/// A fan that stands for fans left out by [`swath_fans`]' `want`: no
/// seabed at nadir, so no footprint joins across it.
const SKIPPED: Fan = Fan {
    port: [f64::NAN; 2],
    stbd: [f64::NAN; 2],
    s: f64::NAN,
    stretch: u32::MAX,
};

#[cfg(test)]
/// Edge points of every fan, in track order, and per leg the largest
/// distance from a fan's position to its edges (the swath's reach, metres;
/// 0 for legs without fans).
///
/// `want(leg, position)` chooses the fans to cast; a run of fans left out
/// is one fan without seabed (it breaks the footprint, and costs nothing),
/// so the fans kept are exactly those of the whole track at the same
/// places.
pub(super) fn swath_fans(
    fc: &FanCast,
    stage: &mut Stage,
    want: &dyn Fn(usize, [f64; 2]) -> bool,
) -> Result<(Vec<Fan>, Vec<f64>), CoverageError> {
    let all = 0..fc.track.spans.len();
    let mut fans = Vec::new();
    let total = fc.track.logging_length_m.max(1e-9);
    let (_, reach) = fans_of_spans(
        fc,
        all,
        Some(&mut |m| stage.at(m / total)),
        want,
        &mut |f| fans.push(f),
    )?;
    Ok((fans, reach))
}

/// The strips of the fans of [`fans_of_spans`] over the whole track, in
/// track order, as parts (one list each), with the number of fans and the
/// reach. The strips are built as the fans are cast so the fans are never
/// all held (a fan is 48 bytes, a strip [`QUAD_STRIP_BYTES`] to
/// [`FULL_STRIP_BYTES`]).
/// Natively the parts are cast on up to `threads` threads (the calling
/// one reports progress); the track is cut only where a footprint breaks
/// anyway ([`footprint_parts`]), so the strips are those of one pass over
/// the whole track.
pub(super) fn swath_strips(
    fc: &FanCast,
    strips_est: usize,
    threads: usize,
    stage: &mut Stage,
) -> Result<SwathStrips, CoverageError> {
    let (track, legs) = (fc.track, fc.legs);
    let parts = if threads > 1 {
        footprint_parts(track, legs, threads * PARTS_PER_THREAD)
    } else {
        vec![(0..track.spans.len(), track.logging_length_m)]
    };
    let total = track.logging_length_m.max(1e-9);
    let shared = Shared::new(total);
    let cast = |k: usize, tick: &mut dyn FnMut(f64) -> Result<(), CoverageError>| {
        let (spans, len) = &parts[k];
        let mut b = StripBuilder::default();
        let est = (strips_est as f64 * len / total) as usize + 1;
        b.out
            .try_reserve(est)
            .map_err(|_| CoverageError::OutOfMemory {
                estimate_bytes: (est * QUAD_STRIP_BYTES) as u64,
            })?;
        let mut last = 0.0;
        let (n, reach) = fans_of_spans(
            fc,
            spans.clone(),
            Some(&mut |m| {
                let d = m - last;
                last = m;
                tick(d)
            }),
            &|_, _| true,
            &mut |f| b.push(f),
        )?;
        tick(len - last)?;
        Ok((b.finish(), n, reach))
    };
    let done = run_jobs(
        parts.len(),
        threads,
        &mut |k| cast(k, &mut |m| shared.report(m, stage)),
        &|k| cast(k, &mut |m| shared.add(m)),
    )?;
    let mut strips = Vec::with_capacity(done.len());
    let mut fans = 0u64;
    let mut reach = vec![0.0f64; legs.len()];
    for (st, n, r) in done {
        strips.push(st);
        fans += n as u64;
        for (a, b) in reach.iter_mut().zip(r) {
            *a = a.max(b);
        }
    }
    Ok(SwathStrips {
        strips,
        fans,
        reach,
    })
}

/// What [`swath_strips`] makes.
pub(super) struct SwathStrips {
    /// The strips in track order, one list per part of the track.
    pub(super) strips: Vec<Strips>,
    /// Fans cast.
    pub(super) fans: u64,
    /// Per leg, the largest distance from a fan's position to its edges.
    pub(super) reach: Vec<f64>,
}

/// Parts of the track per thread for the swath cast: enough that the
/// threads finish together although the parts differ in length.
const PARTS_PER_THREAD: usize = 4;

/// The spans cut into about `n` parts of equal logging length, only where
/// a footprint breaks anyway (a logging leg that does not continue the
/// logging leg before it), with each part's logging length. No strip
/// spans a cut, so strips built per part are those of the whole track.
fn footprint_parts(track: &Track, legs: &[Leg], n: usize) -> Vec<(std::ops::Range<usize>, f64)> {
    let total = track.logging_length_m;
    let mut parts = Vec::new();
    let (mut start, mut done, mut before) = (0, 0.0, 0.0);
    let mut prev: Option<(usize, f64)> = None;
    for (i, sp) in track.spans.iter().enumerate() {
        if !legs[sp.leg].logging {
            continue;
        }
        let goal = total * (parts.len() + 1) as f64 / n as f64;
        if i > 0 && done >= goal && !prev.is_some_and(|(run, s1)| run == sp.run && s1 == sp.s0) {
            parts.push((start..i, done - before));
            (start, before) = (i, done);
        }
        prev = Some((sp.run, sp.s1));
        done += sp.s1 - sp.s0;
    }
    parts.push((start..track.spans.len(), done - before));
    parts
}

/// The union of the footprints of the fans `want` keeps (every cell whose
/// centre a strip covers, valid or not: what the thinning cost counts), on
/// up to [`fill_threads`] threads, without progress, with the number of
/// fans cast and the reach: the spans are cut into [`footprint_parts`],
/// each part builds its strips as its fans are cast and fills them into
/// one shared bitset as they are built ([`AtomicBits`]). No strip
/// spans a cut, so the strips are those of the whole track's fans; neither
/// the fans nor the strips are held.
pub(super) fn swath_union_parallel(
    grid: &GridSpec,
    fc: &FanCast,
    want: &(dyn Fn(usize, [f64; 2]) -> bool + Sync),
) -> Result<(Bitset, u64, Vec<f64>), CoverageError> {
    let cells = grid.cells().unwrap_or(0);
    let parts = footprint_parts(fc.track, fc.legs, fill_threads());
    let swept = AtomicBits::try_new(cells)?;
    let union = |k: usize| {
        let mut b = StripBuilder::new(UNION_STRIP_FANS);
        let mut cast = 0u64;
        let mut scratch = RowCrossings::default();
        let (_, reach) = fans_of_spans(fc, parts[k].0.clone(), None, want, &mut |f| {
            cast += f.s.is_finite() as u64;
            b.push(f);
            if b.out.len() >= 256 {
                for st in b.out.iter() {
                    union_strip(grid, &st, &swept, &mut scratch);
                }
                b.out.clear();
            }
        })?;
        for st in b.finish().iter() {
            union_strip(grid, &st, &swept, &mut scratch);
        }
        Ok((cast, reach))
    };
    let parts = run_jobs(parts.len(), fill_threads(), &mut |k| union(k), &union)?;
    let mut cast = 0;
    let mut reach = vec![0.0f64; fc.legs.len()];
    for (n, r) in parts {
        cast += n;
        for (a, b) in reach.iter_mut().zip(r) {
            *a = a.max(b);
        }
    }
    let swept = swept.into_bitset();
    Ok((swept, cast, reach))
}

/// What casting the swath's fans needs: the track and its legs, the ray
/// cast, the tracking error and the fan spacing.
pub(super) struct FanCast<'a> {
    pub(super) track: &'a Track,
    pub(super) legs: &'a [Leg],
    pub(super) caster: &'a Caster<'a>,
    pub(super) terr: &'a TrackError,
    pub(super) ds_max: f64,
}

/// The fans of `spans` handed to `sink` in track order; returns how many,
/// and the reach per leg. `progress` is told the logging length of `spans`
/// done so far every 1024 fans.
fn fans_of_spans(
    fc: &FanCast,
    spans: std::ops::Range<usize>,
    mut progress: Option<&mut dyn FnMut(f64) -> Result<(), CoverageError>>,
    want: &dyn Fn(usize, [f64; 2]) -> bool,
    sink: &mut dyn FnMut(Fan),
) -> Result<(usize, Vec<f64>), CoverageError> {
    let FanCast {
        track,
        legs,
        caster,
        terr,
        ds_max,
    } = *fc;
    let mut count = 0usize;
    // Whether the last fan handed on was cast (not a SKIPPED stand-in).
    let mut last_cast = true;
    let mut reach = vec![0.0f64; legs.len()];
    let mut stretch = 0u32;
    let mut prev: Option<(usize, f64)> = None; // (run, s1) of the previous logging leg
    let mut done = 0.0;
    for sp in &track.spans[spans] {
        let leg = &legs[sp.leg];
        if !leg.logging {
            continue;
        }
        let len = sp.s1 - sp.s0;
        if !prev.is_some_and(|(run, s1)| run == sp.run && s1 == sp.s0) {
            stretch += 1;
        }
        prev = Some((sp.run, sp.s1));
        let run = &track.runs[sp.run];
        let n = (len / ds_max).ceil().max(1.0) as usize;
        let tan = (0.5 * leg.aperture_deg.to_radians()).tan();
        for i in 0..=n {
            let s = sp.s0 + len * i as f64 / n as f64;
            let sg = run.offset + s;
            let hd = run.heading(s, sp.s0, sp.s1);
            let stbd_u = [hd[1], -hd[0]];
            let port_u = [-hd[1], hd[0]];
            let e = terr.at(sg);
            let c = run.at(s);
            let p = [c[0] + e * stbd_u[0], c[1] + e * stbd_u[1]];
            if !want(sp.leg, p) {
                if last_cast {
                    sink(SKIPPED);
                    count += 1;
                    last_cast = false;
                }
                continue;
            }
            let mut fan = Fan {
                port: p,
                stbd: p,
                s: sg,
                stretch: u32::MAX,
            };
            if let Some(z0) = caster.z(p[0], p[1]).filter(|&z| z > 0.0) {
                let flat = z0 * tan;
                let edge = |u: [f64; 2]| {
                    let t = match caster.cast(p, u, tan, z0) {
                        Cast::Hit { t, .. } => t,
                        Cast::Lost { t } => t.max(flat),
                    };
                    [p[0] + u[0] * t, p[1] + u[1] * t]
                };
                fan.port = edge(port_u);
                fan.stbd = edge(stbd_u);
                fan.stretch = stretch;
                let r = &mut reach[sp.leg];
                for q in [fan.port, fan.stbd] {
                    *r = r.max((q[0] - p[0]).hypot(q[1] - p[1]));
                }
            }
            sink(fan);
            count += 1;
            last_cast = true;
            if let Some(p) = progress
                .as_deref_mut()
                .filter(|_| count.is_multiple_of(1024))
            {
                p(done + len * i as f64 / n as f64)?;
            }
        }
        done += len;
    }
    Ok((count, reach))
}

/// Fills the footprints between consecutive fans into a passes raster,
/// band by band (a tile of `band_rows` full rows). Each band is filled in
/// its own `u16` buffer with its own last-hit buffer, from the strips that
/// reach it, then run-length encoded into the result and its buffers
/// reused, so the working memory is `6 · band_rows · width` bytes per
/// thread. A cell's passes depend only on the strips over it, in track
/// order, so the raster is the same for every band size (tested). Natively
/// the bands run on up to [`fill_threads`] threads in rounds, with progress
/// and cancellation between rounds; in wasm there is one thread.
pub(super) fn fill_passes(
    grid: &GridSpec,
    valid: &Bitset,
    strips: &[Strips],
    band_rows: usize,
    threads: usize,
    gap_m: f64,
    stage: &mut Stage,
) -> Result<PassRaster, CoverageError> {
    let w = grid.width;
    let band_rows = band_rows.clamp(1, grid.height.max(1));
    let band_len = band_rows * w;
    let nbands = grid.height.div_ceil(band_rows);
    let threads = threads.min(nbands).max(1);
    let mut bufs = Vec::with_capacity(threads);
    for _ in 0..threads {
        bufs.push((
            try_vec(band_len, 0u16)?,
            try_vec(band_len, f32::NEG_INFINITY)?,
        ));
    }
    let mut out = PassRaster::new(w);
    let mut done = 0;
    let run = |bi: usize, (pass, last): &mut (Vec<u16>, Vec<f32>)| {
        let r0 = bi * band_rows;
        let rows = band_rows.min(grid.height - r0);
        let pass = &mut pass[..rows * w];
        pass.fill(0);
        fill_band(grid, valid, strips, r0, gap_m, pass, &mut last[..rows * w]);
        let mut part = PassRaster::new(w);
        for row in pass.chunks_exact(w) {
            part.push_row(row);
        }
        part
    };
    let bands: Vec<usize> = (0..nbands).collect();
    for round in bands.chunks(threads) {
        if round.len() == 1 {
            out.append(&run(round[0], &mut bufs[0]));
        } else {
            let parts: Vec<PassRaster> = std::thread::scope(|sc| {
                let handles: Vec<_> = round
                    .iter()
                    .zip(bufs.iter_mut())
                    .map(|(&bi, buf)| sc.spawn(move || run(bi, buf)))
                    .collect();
                handles
                    .into_iter()
                    .map(|h| h.join().expect("a fill thread panicked"))
                    .collect()
            });
            for p in &parts {
                out.append(p);
            }
        }
        done += round.len();
        stage.at(done as f64 / nbands as f64)?;
    }
    out.shrink_to_fit();
    Ok(out)
}

/// Worker threads for the swath fill: the machine's parallelism natively
/// (at most 8), one in wasm.
pub(super) fn fill_threads() -> usize {
    if cfg!(target_arch = "wasm32") {
        1
    } else {
        std::thread::available_parallelism()
            .map_or(1, |n| n.get())
            .min(8)
    }
}

/// Fans per strip at most (a strip of `STRIP_FANS` fans has
/// `STRIP_FANS − 1` quads and `2·STRIP_FANS` vertices).
pub(super) const STRIP_FANS: usize = 8;

/// Fans per strip at most in [`swath_union_parallel`]. The union counts
/// no passes, so its strips need not stay short for the pass gap: a
/// strip is exactly the union of its quads at any length, and a longer
/// one touches each row once for more fans (the fill's cost is per row
/// where the quads are thinner than a cell). Medes islands MDNUC 25 cm,
/// the union of the two thinning re-scores, two runs each: 1.12–1.17 /
/// 0.59–0.60 s at 8 fans, 0.78–0.80 / 0.44–0.46 s at 64, 0.82–1.01 /
/// 0.46–0.49 s at 128 (the simplicity check of a strip grows with its
/// length).
pub(super) const UNION_STRIP_FANS: usize = 64;

/// The footprint of a run of consecutive fans as one polygon:
/// `port_0 … port_k, stbd_k … stbd_0`. Filling one strip instead of its
/// quads touches each row once instead of once per quad — the fill is
/// dominated by per-row work on quads thinner than a cell.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Strip<'a> {
    pub(super) ring: &'a [[f64; 2]],
    pub(super) ymin: f64,
    pub(super) ymax: f64,
    /// Track distance of the first and last fan (as the fill compares
    /// them: `f32`).
    pub(super) s0: f32,
    pub(super) s1: f32,
}

/// Strips in track order, their rings packed one after the other. Where
/// the track turns most strips are single quads (on the Medes islands
/// MDNUC plan at 25 cm, 60 % of them; on the 50 km² saddle, 52 %): packed,
/// such a strip takes 96 bytes instead of the 288 of a ring padded to
/// [`STRIP_FANS`] fans (the padding added only zero-length edges, so the
/// fill is the same).
#[derive(Clone, Debug, Default, PartialEq)]
pub(super) struct Strips {
    pts: Vec<[f64; 2]>,
    heads: Vec<Head>,
}

#[derive(Clone, Copy, Debug, PartialEq)]
struct Head {
    /// End of the ring in `pts` (it starts where the one before ends).
    end: usize,
    ymin: f64,
    ymax: f64,
    s0: f32,
    s1: f32,
}

/// Bytes of a strip of two fans (one quad) in [`Strips`], the smallest.
pub(super) const QUAD_STRIP_BYTES: usize =
    std::mem::size_of::<Head>() + 4 * std::mem::size_of::<[f64; 2]>();
/// Bytes of a strip of [`STRIP_FANS`] fans in [`Strips`], the largest.
pub(super) const FULL_STRIP_BYTES: usize =
    std::mem::size_of::<Head>() + 2 * STRIP_FANS * std::mem::size_of::<[f64; 2]>();

impl Strips {
    /// Appends the strip over `run` (at least two fans).
    pub(super) fn push(&mut self, run: &[Fan]) {
        let a = self.pts.len();
        self.pts.extend(run.iter().map(|f| f.port));
        self.pts.extend(run.iter().rev().map(|f| f.stbd));
        let (mut ymin, mut ymax) = (f64::INFINITY, f64::NEG_INFINITY);
        for p in &self.pts[a..] {
            ymin = ymin.min(p[1]);
            ymax = ymax.max(p[1]);
        }
        self.heads.push(Head {
            end: self.pts.len(),
            ymin,
            ymax,
            s0: run[0].s as f32,
            s1: run[run.len() - 1].s as f32,
        });
    }

    pub(super) fn len(&self) -> usize {
        self.heads.len()
    }

    /// The strips in order.
    pub(super) fn iter(&self) -> impl Iterator<Item = Strip<'_>> + '_ {
        let mut start = 0;
        self.heads.iter().map(move |h| {
            let ring = &self.pts[start..h.end];
            start = h.end;
            Strip {
                ring,
                ymin: h.ymin,
                ymax: h.ymax,
                s0: h.s0,
                s1: h.s1,
            }
        })
    }

    fn clear(&mut self) {
        self.pts.clear();
        self.heads.clear();
    }

    /// Room for `n` strips of one quad each.
    fn try_reserve(&mut self, n: usize) -> Result<(), std::collections::TryReserveError> {
        self.heads.try_reserve(n)?;
        self.pts.try_reserve(4 * n)
    }

    fn shrink_to_fit(&mut self) {
        self.pts.shrink_to_fit();
        self.heads.shrink_to_fit();
    }
}

/// Groups consecutive fans into strips. A strip is only formed where it is
/// exactly the union of its quads: both edge chains strictly advance along
/// the strip's direction and stay on their own side (a monotone, simple
/// polygon), no two consecutive fans cross ([`fans_meet`]), and the fan
/// turns by less than ~10°; elsewhere (turns, folds on rough seabed) a
/// strip holds a single quad, filled even-odd.
#[cfg(test)]
pub(super) fn strips(fans: &[Fan]) -> Strips {
    let mut out = Strips::default();
    let mut i = 0;
    while i + 1 < fans.len() {
        i = strip_step(fans, i, STRIP_FANS, &mut out);
    }
    out
}

/// [`strips`] on a stream of fans: a step from fan `i` looks at fans up to
/// `i + STRIP_FANS − 1`, so it is taken once that many fans are buffered
/// (or at the end), and the fans before the next step's start are
/// dropped. The strips are those of [`strips`] on the whole sequence.
pub(super) struct StripBuilder {
    buf: Vec<Fan>,
    out: Strips,
    /// Fans per strip at most.
    max_fans: usize,
}

impl Default for StripBuilder {
    fn default() -> Self {
        StripBuilder::new(STRIP_FANS)
    }
}

impl StripBuilder {
    /// Strips of at most `max_fans` (≥ 2) fans.
    pub(super) fn new(max_fans: usize) -> Self {
        StripBuilder {
            buf: Vec::new(),
            out: Strips::default(),
            max_fans: max_fans.max(2),
        }
    }

    pub(super) fn push(&mut self, f: Fan) {
        self.buf.push(f);
        if self.buf.len() >= 4 * self.max_fans {
            self.drain(false);
        }
    }

    pub(super) fn finish(mut self) -> Strips {
        self.drain(true);
        self.out.shrink_to_fit();
        self.out
    }

    fn drain(&mut self, end: bool) {
        let fans = &self.buf[..];
        let mut i = 0;
        while i + 1 < fans.len() && (end || i + self.max_fans <= fans.len()) {
            i = strip_step(fans, i, self.max_fans, &mut self.out);
        }
        self.buf.drain(..i);
    }
}

/// One step of [`strips`] from fan `i`: pushes the strip starting there
/// (if any) and returns where the next step starts.
fn strip_step(fans: &[Fan], i: usize, max_fans: usize, out: &mut Strips) -> usize {
    let (a, b) = (&fans[i], &fans[i + 1]);
    if a.stretch != b.stretch || a.stretch == u32::MAX {
        return i + 1;
    }
    // Extend from fan i while the strip stays simple.
    let mut j = i + 1;
    while j + 1 < fans.len()
        && j + 1 - i < max_fans
        && fans[j + 1].stretch == a.stretch
        && !fans_meet(&fans[j], &fans[j + 1])
        && strip_ok(&fans[i..=j + 1])
    {
        j += 1;
    }
    if j > i + 1 && !strip_ok(&fans[i..=j]) {
        j = i + 1;
    }
    out.push(&fans[i..=j]);
    j
}

/// Is the polygon over `run` (≥ 2 fans) monotone and simple?
pub(super) fn strip_ok(run: &[Fan]) -> bool {
    if run.len() == 2 {
        return true; // a single quad: filled even-odd as always
    }
    let (f, l) = (&run[0], &run[run.len() - 1]);
    let c0 = [(f.port[0] + f.stbd[0]) / 2.0, (f.port[1] + f.stbd[1]) / 2.0];
    let c1 = [(l.port[0] + l.stbd[0]) / 2.0, (l.port[1] + l.stbd[1]) / 2.0];
    let (dx, dy) = (c1[0] - c0[0], c1[1] - c0[1]);
    let len = dx.hypot(dy);
    if len <= 0.0 {
        return false;
    }
    let h = [dx / len, dy / len];
    let along = |p: [f64; 2]| p[0] * h[0] + p[1] * h[1];
    // Port lies to the left of the direction of travel: cross > 0.
    let left = |p: [f64; 2], q: [f64; 2]| h[0] * (p[1] - q[1]) - h[1] * (p[0] - q[0]);
    let (w0, w1) = (
        [f.port[0] - f.stbd[0], f.port[1] - f.stbd[1]],
        [l.port[0] - l.stbd[0], l.port[1] - l.stbd[1]],
    );
    let cos_turn =
        (w0[0] * w1[0] + w0[1] * w1[1]) / (w0[0].hypot(w0[1]) * w1[0].hypot(w1[1])).max(1e-300);
    if cos_turn < 0.985 {
        return false;
    }
    for w in run.windows(2) {
        if along(w[1].port) <= along(w[0].port) || along(w[1].stbd) <= along(w[0].stbd) {
            return false;
        }
    }
    run.iter().all(|fan| left(fan.port, fan.stbd) > 0.0)
}

/// Do the edges of two fans (port to starboard) meet? Where the fan turns
/// faster than it advances (a tracking error or a bend swings the far
/// edge back), consecutive fans cross: their quad is a bow-tie, filled
/// even-odd as two triangles (the fan sweeps both), and a strip's
/// polygon over it would cover something else.
pub(super) fn fans_meet(a: &Fan, b: &Fan) -> bool {
    let orient = |p: [f64; 2], q: [f64; 2], r: [f64; 2]| {
        (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
    };
    let (d1, d2) = (
        orient(a.port, a.stbd, b.port),
        orient(a.port, a.stbd, b.stbd),
    );
    let (d3, d4) = (
        orient(b.port, b.stbd, a.port),
        orient(b.port, b.stbd, a.stbd),
    );
    (d1 * d2 <= 0.0) && (d3 * d4 <= 0.0)
}

/// One band of rows starting at `r0`; `out` holds exactly its rows.
pub(super) fn fill_band(
    grid: &GridSpec,
    valid: &Bitset,
    strips: &[Strips],
    r0: usize,
    gap_m: f64,
    out: &mut [u16],
    last: &mut [f32],
) {
    let w = grid.width;
    let r1 = r0 + out.len() / w;
    // Band in y, with a cell of margin (the exact test is per row).
    let y_top = grid.row_y(r0) + grid.cell_m;
    let y_bot = grid.row_y(r1 - 1) - grid.cell_m;
    // Track distance at which each cell of this band was last swept (the
    // end of the strip that swept it). A strip starting within `gap_m` of
    // that continues the same pass. With strips the effective gap lies
    // between `gap_m` and `gap_m` + 2 strip lengths (≤ 3.5·r each), which
    // changes overlap figures only where the track folds back on itself.
    // Storing the distance itself keeps the inner loop free of random
    // loads; f32 resolves centimetres up to ~100 km of track, far below the
    // pass gap.
    last.fill(f32::NEG_INFINITY);
    let gap = gap_m as f32;
    let base = r0 * w;
    let mut scratch = RowCrossings::default();
    for st in strips.iter().flat_map(Strips::iter) {
        if st.ymax < y_bot || st.ymin > y_top {
            continue;
        }
        let (s0, s1) = (st.s0, st.s1);
        for_each_span_ring_by_edge(st.ring, grid, r0..r1, &mut scratch, |row, c0, c1| {
            let off = row * w;
            for i in off + c0..off + c1 {
                if !valid.get(i) {
                    continue;
                }
                let l = &mut last[i - base];
                if s0 - *l > gap {
                    out[i - base] = out[i - base].saturating_add(1);
                }
                *l = s1;
            }
        });
    }
}

/// Sets the cells whose centre `st` covers.
fn union_strip(grid: &GridSpec, st: &Strip, swept: &AtomicBits, scratch: &mut RowCrossings) {
    let w = grid.width;
    for_each_span_ring_by_edge(st.ring, grid, 0..grid.height, scratch, |row, c0, c1| {
        swept.set_range(row * w + c0, row * w + c1)
    });
}
