//! Sounding coverage: the real beams of every ping, each walked to the
//! seabed and marked in its cell.

use super::grid::atomic_words;
use super::par::{run_jobs, Shared};
use super::track::{LegSpan, Track, TrackError};
use super::{BeamMode, Bitset, CoverageConfig, CoverageError, Stage};
use crate::config::sensor::two_way_travel_time_s;
use crate::geom::mask::GridSpec;
use crate::route::legs::Leg;
use crate::seabed::Caster;
use std::sync::atomic::{AtomicU64, Ordering};

/// Positive beam tangents of one side of a symmetric fan, ascending, and
/// whether there is a nadir beam (odd beam count).
pub(super) fn fan_tans(beams: usize, aperture_deg: f64, mode: BeamMode) -> (Vec<f64>, bool) {
    let half = 0.5 * aperture_deg.to_radians();
    if beams == 1 {
        return (Vec::new(), true);
    }
    let m = (beams - 1) as f64;
    let tans = (0..beams)
        .map(|i| {
            let f = 2.0 * i as f64 / m - 1.0; // −1 ..= 1
            match mode {
                BeamMode::Equiangular => (f * half).tan(),
                BeamMode::Equidistant => f * half.tan(),
            }
        })
        .filter(|&t| t > 1e-12)
        .collect();
    (tans, beams % 2 == 1)
}

/// Logging length of one work chunk of the sounding walk, as a share of
/// the whole: about this many chunks per thread, so the threads finish
/// together and progress moves in small steps.
const CHUNKS_PER_THREAD: usize = 16;

/// The valid and the sounded cells of the sounding walk, in blocks of
/// 8 × 8 cells, one word each, the valid and the sounded word of a block
/// side by side. The soundings of a ping run across the track: in a
/// row-major bitset every sounding of a line that does not run north–south
/// falls in a row (a cache line) of its own, in blocks a few cache lines
/// hold a whole stretch of the fan whatever the heading. Shared by the
/// walking threads: a sounded bit is only ever set, so the order of the
/// sets does not matter, and setting a bit already set (most of them:
/// cells get several soundings) costs a plain load.
struct BlockBits {
    words: Vec<AtomicU64>,
    /// Blocks per block row.
    bw: usize,
    width: usize,
    height: usize,
}

impl BlockBits {
    fn new(valid: &Bitset, width: usize, height: usize) -> Result<Self, CoverageError> {
        let (bw, bh) = (width.div_ceil(8), height.div_ceil(8));
        let words = atomic_words(2 * bw * bh)?;
        for row in 0..height {
            let (by, shift) = (row >> 3, (row & 7) << 3);
            for bx in 0..bw {
                let c = bx * 8;
                let keep = if width - c >= 8 {
                    0xff
                } else {
                    (1u8 << (width - c)) - 1
                };
                let byte = valid.byte_at(row * width + c) & keep;
                if byte != 0 {
                    words[2 * (by * bw + bx)].fetch_or((byte as u64) << shift, Ordering::Relaxed);
                }
            }
        }
        Ok(BlockBits {
            words,
            bw,
            width,
            height,
        })
    }

    /// Whether cell (`c`, `r`) is valid; marks it sounded when it is.
    #[inline]
    fn sound(&self, c: usize, r: usize) -> bool {
        let k = 2 * ((r >> 3) * self.bw + (c >> 3));
        let m = 1u64 << (((r & 7) << 3) | (c & 7));
        if self.words[k].load(Ordering::Relaxed) & m == 0 {
            return false;
        }
        let w = &self.words[k + 1];
        if w.load(Ordering::Relaxed) & m == 0 {
            w.fetch_or(m, Ordering::Relaxed);
        }
        true
    }

    /// The sounded cells, row-major like the grid's other bitsets.
    fn sounded(&self) -> Result<Bitset, CoverageError> {
        let mut out = Bitset::try_new(self.width * self.height)?;
        for row in 0..self.height {
            let (by, shift) = (row >> 3, (row & 7) << 3);
            for bx in 0..self.bw {
                let w = self.words[2 * (by * self.bw + bx) + 1].load(Ordering::Relaxed);
                let byte = (w >> shift) as u8;
                if byte != 0 {
                    out.or_byte_at(row * self.width + bx * 8, byte);
                }
            }
        }
        Ok(out)
    }
}

/// Where soundings land.
struct Sink<'a> {
    grid: &'a GridSpec,
    /// 1 / cell size.
    inv: f64,
    cells: &'a BlockBits,
}

impl Sink<'_> {
    /// Marks the cell of a sounding; whether it is a valid cell.
    #[inline]
    fn add(&self, x: f64, y: f64) -> bool {
        // Truncation is floor for the non-negative values let through.
        let c = (x - self.grid.x0) * self.inv + 0.5;
        let r = (self.grid.y0 - y) * self.inv + 0.5;
        c >= 0.0
            && r >= 0.0
            && c < self.grid.width as f64
            && r < self.grid.height as f64
            && self.cells.sound(c as usize, r as usize)
    }
}

/// What one stretch of the walk made.
#[derive(Default)]
struct Counts {
    pings: u64,
    /// Soundings.
    all: u64,
    /// Soundings in valid cells.
    in_valid: u64,
}

/// Sounding coverage: the cells with at least one sounding, the soundings
/// (all, and in valid cells) and the pings.
pub(super) struct Soundings {
    pub(super) sounded: Bitset,
    pub(super) all: u64,
    pub(super) in_valid: u64,
    pub(super) pings: u64,
}

/// The sounding model over the logging legs: everything one walk needs.
struct Walk<'a> {
    track: &'a Track,
    legs: &'a [Leg],
    caster: &'a Caster<'a>,
    terr: &'a TrackError,
    cfg: &'a CoverageConfig,
}

impl Walk<'_> {
    /// Transducer position and the starboard unit vector of the ping at
    /// run-local `s` of span `sp`.
    #[inline]
    fn ping_at(&self, sp: &LegSpan, s: f64) -> ([f64; 2], [f64; 2]) {
        let run = &self.track.runs[sp.run];
        let hd = run.heading(s, sp.s0, sp.s1);
        let stbd_u = [hd[1], -hd[0]];
        let e = self.terr.at(run.offset + s);
        let cen = run.at(s);
        ([cen[0] + e * stbd_u[0], cen[1] + e * stbd_u[1]], stbd_u)
    }

    /// Whether the walk may start afresh at span `i`: the leg logs, it does
    /// not continue the logging leg before it (so its first ping is at its
    /// start) and that first ping is over water (so it sets the ping
    /// interval before anything uses the one carried from earlier pings).
    /// The walk from such a span is the same whatever came before it.
    fn fresh_start(&self, i: usize) -> bool {
        let sp = &self.track.spans[i];
        if !self.legs[sp.leg].logging {
            return false;
        }
        if i > 0 {
            let prev = &self.track.spans[i - 1];
            if self.legs[prev.leg].logging && prev.run == sp.run {
                return false;
            }
        }
        let (p, _) = self.ping_at(sp, sp.s0);
        self.caster.z(p[0], p[1]).is_some_and(|z| z > 0.0)
    }

    /// Pings spans `from..to`, starting with no carried position and the
    /// ping interval of the mean depth; `tick(metres)` is told the logging
    /// length done since its last call every 256 pings and after each leg,
    /// and stops the walk when it returns false. The counts are kept in
    /// locals, not in the sink, so they stay in registers.
    fn walk(
        &self,
        spans: std::ops::Range<usize>,
        sink: &Sink,
        tick: &mut dyn FnMut(f64) -> bool,
    ) -> Option<Counts> {
        let c = self.cfg.sound_speed_ms;
        let (mut pings, mut all, mut in_valid) = (0u64, 0u64, 0u64);
        let mut carry: Option<(usize, f64)> = None; // (run, next s) across joined legs
        let mut interval = two_way_travel_time_s(self.caster.depth.stats.mean_m.max(1.0), c);
        for sp in &self.track.spans[spans] {
            let leg = &self.legs[sp.leg];
            if !leg.logging {
                carry = None;
                continue;
            }
            let (tans, nadir) = fan_tans(self.cfg.beams, leg.aperture_deg, self.cfg.beam_mode);
            let tan_out = tans.last().copied().unwrap_or(0.0);
            let speed = leg.speed_ms.max(0.1);
            let mut s = match carry {
                Some((r, s)) if r == sp.run && s >= sp.s0 => s,
                _ => sp.s0,
            };
            let mut ticked = sp.s0;
            while s <= sp.s1 {
                let (p, stbd_u) = self.ping_at(sp, s);
                let port_u = [-stbd_u[0], -stbd_u[1]];
                pings += 1;
                if let Some(z0) = self.caster.z(p[0], p[1]).filter(|&z| z > 0.0) {
                    if nadir {
                        all += 1;
                        in_valid += sink.add(p[0], p[1]) as u64;
                    }
                    let flat = z0 * (1.0 + tan_out * tan_out).sqrt();
                    let mut r_out = 0.0f64;
                    for u in [port_u, stbd_u] {
                        let outer = self.caster.fan_side(p, u, &tans, z0, |t, _| {
                            all += 1;
                            in_valid += sink.add(p[0] + u[0] * t, p[1] + u[1] * t) as u64;
                        });
                        r_out = r_out.max(outer.map_or(flat, |(t, z)| t.hypot(z)));
                    }
                    if tans.is_empty() {
                        r_out = z0;
                    }
                    interval = two_way_travel_time_s(r_out, c);
                }
                s += (speed * interval).max(1e-6);
                if pings.is_multiple_of(256) {
                    let at = s.min(sp.s1);
                    if !tick(at - ticked) {
                        return None;
                    }
                    ticked = at;
                }
            }
            if !tick(sp.s1 - ticked) {
                return None;
            }
            carry = Some((sp.run, s));
        }
        Some(Counts {
            pings,
            all,
            in_valid,
        })
    }

    /// The spans cut into about `n` chunks of equal logging length, each
    /// starting at a [`Walk::fresh_start`] span (the first at span 0), with
    /// their logging lengths, longest first (so the threads end together).
    fn chunks(&self, n: usize) -> Vec<(std::ops::Range<usize>, f64)> {
        let spans = &self.track.spans;
        let total = self.track.logging_length_m;
        let mut chunks = Vec::new();
        let (mut start, mut done, mut before) = (0, 0.0, 0.0);
        for (i, sp) in spans.iter().enumerate() {
            let goal = total * (chunks.len() + 1) as f64 / n as f64;
            if i > 0 && done >= goal && self.fresh_start(i) {
                chunks.push((start..i, done - before));
                (start, before) = (i, done);
            }
            if self.legs[sp.leg].logging {
                done += sp.s1 - sp.s0;
            }
        }
        chunks.push((start..spans.len(), done - before));
        chunks.sort_by(|a, b| b.1.total_cmp(&a.1));
        chunks
    }
}

/// Runs the sounding model over every logging leg on up to `threads`
/// threads. The walk is cut only where it starts afresh
/// ([`Walk::fresh_start`]), so every ping is where the single walk puts
/// it, and the sounded cells and the counts do not depend on `threads`.
#[allow(clippy::too_many_arguments)]
pub(super) fn sound(
    track: &Track,
    legs: &[Leg],
    caster: &Caster,
    terr: &TrackError,
    cfg: &CoverageConfig,
    grid: &GridSpec,
    valid: &Bitset,
    threads: usize,
    stage: &mut Stage,
) -> Result<Soundings, CoverageError> {
    let cells = BlockBits::new(valid, grid.width, grid.height)?;
    let walk = Walk {
        track,
        legs,
        caster,
        terr,
        cfg,
    };
    // One thread walks the whole track in one go.
    let chunks = if threads > 1 {
        walk.chunks(threads * CHUNKS_PER_THREAD)
    } else {
        vec![(0..track.spans.len(), track.logging_length_m)]
    };
    let sink = Sink {
        grid,
        inv: 1.0 / grid.cell_m,
        cells: &cells,
    };
    let shared = Shared::new(track.logging_length_m);
    let chunk = |k: usize, tick: &mut dyn FnMut(f64) -> bool| {
        walk.walk(chunks[k].0.clone(), &sink, tick)
            .ok_or(CoverageError::Cancelled)
    };
    let parts = run_jobs(
        chunks.len(),
        threads,
        &mut |k| chunk(k, &mut |m| shared.report(m, stage).is_ok()),
        &|k| chunk(k, &mut |m| shared.add(m).is_ok()),
    )?;
    let mut out = Soundings {
        sounded: cells.sounded()?,
        all: 0,
        in_valid: 0,
        pings: 0,
    };
    for n in parts {
        out.pings += n.pings;
        out.all += n.all;
        out.in_valid += n.in_valid;
    }
    Ok(out)
}
