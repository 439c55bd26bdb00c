//! The track: logging and transit legs in local coordinates joined into
//! continuous runs with arc length, and the seeded cross-track tracking
//! error along them.

use super::{
    try_vec, CoverageConfig, CoverageError, HEADING_HALF_WINDOW_M, TRACK_ERROR_CORRELATION_M,
};
use crate::input::depth::DepthModel;
use crate::route::legs::Leg;

/// One leg's share of a continuous run of the track.
pub(super) struct LegSpan {
    pub(super) leg: usize,
    pub(super) run: usize,
    /// Run-local arc length of the leg's start and end, metres.
    pub(super) s0: f64,
    pub(super) s1: f64,
}

/// A continuous polyline made of consecutive legs.
pub(super) struct Run {
    pub(super) pts: Vec<[f64; 2]>,
    /// Cumulative arc length at each point.
    pub(super) cum: Vec<f64>,
    /// Global arc length (for the tracking error) of the run's start.
    pub(super) offset: f64,
}

pub(super) struct Track {
    pub(super) runs: Vec<Run>,
    pub(super) spans: Vec<LegSpan>,
    pub(super) logging_length_m: f64,
    pub(super) total_length_m: f64,
}

impl Track {
    pub(super) fn build(depth: &DepthModel, legs: &[Leg]) -> Result<Track, CoverageError> {
        let mut runs: Vec<Run> = Vec::new();
        let mut spans = Vec::new();
        let (mut logging_length_m, mut global) = (0.0, 0.0);
        for (i, leg) in legs.iter().enumerate() {
            if leg.logging && !(leg.aperture_deg > 0.0 && leg.aperture_deg < 180.0) {
                return Err(CoverageError::BadLeg {
                    leg_id: leg.leg_id,
                    reason: format!("aperture {}° is not between 0° and 180°", leg.aperture_deg),
                });
            }
            let pts: Vec<[f64; 2]> = leg
                .points_proj
                .iter()
                .map(|p| depth.to_local(p[0], p[1]))
                .collect();
            if pts.iter().any(|p| !(p[0].is_finite() && p[1].is_finite())) {
                return Err(CoverageError::BadLeg {
                    leg_id: leg.leg_id,
                    reason: "a vertex is not finite".into(),
                });
            }
            if pts.len() < 2 {
                continue;
            }
            // Join the previous run when this leg starts where it ended.
            let joins = runs.last().is_some_and(|r| {
                let e = r.pts[r.pts.len() - 1];
                (e[0] - pts[0][0]).hypot(e[1] - pts[0][1]) < 1e-6
            });
            if !joins {
                if let Some(r) = runs.last() {
                    let e = r.pts[r.pts.len() - 1];
                    global += (e[0] - pts[0][0]).hypot(e[1] - pts[0][1]);
                }
                runs.push(Run {
                    pts: vec![pts[0]],
                    cum: vec![0.0],
                    offset: global,
                });
            }
            let run = runs.len() - 1;
            let r = &mut runs[run];
            let s0 = r.cum[r.cum.len() - 1];
            for p in &pts[1..] {
                let q = r.pts[r.pts.len() - 1];
                let d = (p[0] - q[0]).hypot(p[1] - q[1]);
                if d > 0.0 {
                    let s = r.cum[r.cum.len() - 1] + d;
                    r.pts.push(*p);
                    r.cum.push(s);
                }
            }
            let s1 = r.cum[r.cum.len() - 1];
            global += s1 - s0;
            if leg.logging {
                logging_length_m += s1 - s0;
            }
            spans.push(LegSpan {
                leg: i,
                run,
                s0,
                s1,
            });
        }
        Ok(Track {
            runs,
            spans,
            logging_length_m,
            total_length_m: global,
        })
    }

    pub(super) fn memory_bytes(&self) -> u64 {
        self.runs
            .iter()
            .map(|r| r.pts.len() as u64 * 24)
            .sum::<u64>()
            + self.spans.len() as u64 * 32
    }
}

impl Run {
    /// Position at run-local arc length `s` (clamped to the run).
    pub(super) fn at(&self, s: f64) -> [f64; 2] {
        let n = self.cum.len();
        let i = self.cum.partition_point(|&c| c <= s).clamp(1, n - 1);
        let (a, b) = (self.pts[i - 1], self.pts[i]);
        let l = self.cum[i] - self.cum[i - 1];
        let f = if l > 0.0 {
            ((s - self.cum[i - 1]) / l).clamp(0.0, 1.0)
        } else {
            0.0
        };
        [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])]
    }

    /// Unit heading at `s`: the chord over ±`HEADING_HALF_WINDOW_M`, kept
    /// within `[lo, hi]` (the logging leg the fan belongs to), so the last
    /// fan of a line is not turned towards the transit or turn after it.
    pub(super) fn heading(&self, s: f64, lo: f64, hi: f64) -> [f64; 2] {
        let len = self.cum[self.cum.len() - 1];
        let (lo, hi) = (lo.max(0.0), hi.min(len));
        let a = self.at((s - HEADING_HALF_WINDOW_M).max(lo));
        let b = self.at((s + HEADING_HALF_WINDOW_M).min(hi));
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let n = dx.hypot(dy);
        if n > 1e-9 {
            [dx / n, dy / n]
        } else {
            // A window folded onto itself (a full reversal): local segment.
            let i = self
                .cum
                .partition_point(|&c| c <= s)
                .clamp(1, self.cum.len() - 1);
            let (p, q) = (self.pts[i - 1], self.pts[i]);
            let n = (q[0] - p[0]).hypot(q[1] - p[1]).max(1e-300);
            [(q[0] - p[0]) / n, (q[1] - p[1]) / n]
        }
    }
}

// ---------------------------------------------------------------------------
// Tracking error.

/// splitmix64 (Steele, Lea & Flood 2014): tiny, fast, fully determined here.
pub(crate) struct SplitMix64(pub u64);

impl SplitMix64 {
    pub(crate) fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in (0, 1].
    pub(super) fn next_open01(&mut self) -> f64 {
        ((self.next_u64() >> 11) + 1) as f64 / (1u64 << 53) as f64
    }

    /// Standard normal (Box–Muller, one of the pair).
    pub(super) fn normal(&mut self) -> f64 {
        let (u, v) = (self.next_open01(), self.next_open01());
        (-2.0 * u.ln()).sqrt() * (std::f64::consts::TAU * v).cos()
    }
}

/// Cross-track offset as a function of global arc length.
pub(super) struct TrackError {
    pub(super) step: f64,
    pub(super) vals: Vec<f64>,
}

impl TrackError {
    const STEP_M: f64 = 1.0;

    pub(super) fn memory_bytes(track: &Track, cfg: &CoverageConfig) -> u64 {
        if cfg.track_error_m > 0.0 {
            8 * (track.total_length_m / Self::STEP_M + 2.0) as u64
        } else {
            0
        }
    }

    pub(super) fn new(track: &Track, cfg: &CoverageConfig) -> Result<TrackError, CoverageError> {
        let sigma = cfg.track_error_m;
        if sigma <= 0.0 {
            return Ok(TrackError {
                step: Self::STEP_M,
                vals: Vec::new(),
            });
        }
        let n = (track.total_length_m / Self::STEP_M).ceil() as usize + 2;
        let mut vals = try_vec(n, 0.0)?;
        let mut rng = SplitMix64(cfg.seed);
        let rho = (-Self::STEP_M / TRACK_ERROR_CORRELATION_M).exp();
        let innov = sigma * (1.0 - rho * rho).sqrt();
        let mut e = sigma * rng.normal();
        for v in &mut vals {
            *v = e;
            e = rho * e + innov * rng.normal();
        }
        Ok(TrackError {
            step: Self::STEP_M,
            vals,
        })
    }

    #[inline]
    pub(super) fn at(&self, s: f64) -> f64 {
        if self.vals.is_empty() {
            return 0.0;
        }
        let f = (s / self.step).max(0.0);
        let i = (f as usize).min(self.vals.len() - 2);
        let w = (f - i as f64).clamp(0.0, 1.0);
        self.vals[i] * (1.0 - w) + self.vals[i + 1] * w
    }
}
