//! Legs: the unit of export. A leg is a maximal run of the path with one
//! aperture setting and one logging state.
//!
//! Owns: the `Leg` type and cutting a path into legs with their attributes.

use crate::config::sensor::{survey_speed_ms, swath_width_m};
use crate::config::{PlanConfig, Planner};
use crate::input::depth::DepthModel;
pub use crate::route::path::LegKind;
use crate::route::path::{polyline_length, Path};
use crate::safety::{SafeWater, SafetyError, SafetyReport};
use serde::Serialize;

/// One leg of a plan. Coordinates are in the plan's projected CRS (metres).
#[derive(Clone, Debug, Serialize, PartialEq)]
pub struct Leg {
    /// 1-based sequence number along the path.
    pub leg_id: u32,
    pub planner: Planner,
    /// Depth region the leg surveys (`None` for transits between regions).
    pub region: Option<u32>,
    /// Sonar opening angle to set at the start of the leg, degrees.
    pub aperture_deg: f64,
    /// Predicted flat-bottom swath width at the leg's mean depth, metres.
    pub swath_m: f64,
    pub depth_min_m: f64,
    pub depth_mean_m: f64,
    pub depth_max_m: f64,
    pub length_m: f64,
    /// Grid azimuth from the leg's start to its end, degrees clockwise from
    /// grid north, in [0, 360).
    pub heading_deg: f64,
    pub speed_ms: f64,
    pub duration_s: f64,
    /// Whether the sonar logs on this leg (survey, crossline) or not
    /// (transit, run-in, run-out); always `kind.logs()`.
    pub logging: bool,
    /// What the leg is for.
    pub kind: LegKind,
    /// The vessel and sortie it is sailed in (a plan split into sorties,
    /// `route::sorties`); `None` otherwise.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub sortie: Option<SortieTag>,
    /// Vertices in the plan's projected CRS, metres.
    #[serde(skip)]
    pub points_proj: Vec<[f64; 2]>,
}

/// Which vessel (from 1) sails a leg, in which of its sorties (from 1).
#[derive(Clone, Copy, Debug, Serialize, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct SortieTag {
    pub vessel: u32,
    pub sortie: u32,
}

/// Settings that turn a path into legs.
#[derive(Clone, Debug, PartialEq)]
pub struct LegConfig {
    /// The survey speed where the ping rate allows it (`--speed`).
    pub survey_speed_ms: f64,
    pub transit_speed_ms: f64,
    /// Target along-track spacing of the pings, metres (the resolution).
    pub resolution_m: f64,
    /// The sonar's top ping rate, Hz.
    pub ping_rate_max_hz: f64,
    /// Sound speed in water, m/s.
    pub sound_speed_ms: f64,
    pub draft_m: f64,
    pub tide_m: f64,
    /// Split longer legs into pieces of at most this length.
    pub max_leg_m: Option<f64>,
}

impl From<&PlanConfig> for LegConfig {
    /// Transits run at the survey speed unless a transit speed is set.
    fn from(cfg: &PlanConfig) -> LegConfig {
        LegConfig {
            survey_speed_ms: cfg.speed_ms,
            transit_speed_ms: cfg.transit_speed_ms.unwrap_or(cfg.speed_ms),
            resolution_m: cfg.sensor.resolution_m,
            ping_rate_max_hz: cfg.ping_rate_max_hz,
            sound_speed_ms: cfg.sound_speed_ms,
            draft_m: cfg.draft_m,
            tide_m: cfg.tide_m,
            max_leg_m: cfg.max_leg_m,
        }
    }
}

impl LegConfig {
    /// The speed of a survey leg whose deepest point is `depth_max_m` deep
    /// with aperture `aperture_deg`: the survey speed, slowed where the ping
    /// rate at the outer beam's slant range there would space pings wider
    /// than the resolution ([`survey_speed_ms`]). A leg with no depth
    /// sample keeps the survey speed.
    pub fn survey_speed_at(&self, depth_max_m: f64, aperture_deg: f64) -> f64 {
        let range = depth_max_m - self.draft_m + self.tide_m;
        if !range.is_finite() {
            return self.survey_speed_ms;
        }
        survey_speed_ms(
            self.survey_speed_ms,
            self.resolution_m,
            range,
            aperture_deg,
            self.sound_speed_ms,
            self.ping_rate_max_hz,
        )
    }
}

/// The warning when survey legs are slowed below the survey speed to keep
/// the along-track spacing: how many, and the slowest (leg id, depth).
pub fn slowed_warning(legs: &[Leg], cfg: &LegConfig) -> Option<String> {
    let slowed: Vec<&Leg> = legs
        .iter()
        .filter(|l| l.logging && l.speed_ms < cfg.survey_speed_ms - 1e-9)
        .collect();
    let slowest = slowed
        .iter()
        .min_by(|a, b| a.speed_ms.total_cmp(&b.speed_ms))?;
    Some(format!(
        "{} survey leg{} slowed below {} m/s to keep {} m along-track spacing: slowest {:.2} m/s on leg {} ({:.0} m deep)",
        slowed.len(),
        if slowed.len() == 1 { "" } else { "s" },
        cfg.survey_speed_ms,
        cfg.resolution_m,
        slowest.speed_ms,
        slowest.leg_id,
        slowest.depth_max_m
    ))
}

/// Cuts a path into legs and computes their attributes. Runs shorter than a
/// millimetre are dropped, and the next leg then starts exactly where the
/// previous one ended, so the legs stay one continuous track; legs are
/// numbered from 1 along the path.
pub fn build(path: &Path, planner: Planner, depth: &DepthModel, cfg: &LegConfig) -> Vec<Leg> {
    let mut legs = Vec::new();
    let step = depth.dx.min(depth.dy).max(1e-3);
    let mut end: Option<[f64; 2]> = None;
    for run in &path.runs {
        if run.points.len() < 2 || polyline_length(&run.points) < 1e-3 {
            continue;
        }
        for mut piece in split_by_length(&run.points, cfg.max_leg_m) {
            // A dropped sub-millimetre run leaves at most that much between
            // this piece and the last: close it.
            if let Some(e) = end.filter(|e| (e[0] - piece[0][0]).hypot(e[1] - piece[0][1]) < 1e-3) {
                piece[0] = e;
            }
            end = piece.last().copied();
            let length_m = polyline_length(&piece);
            let (mut lo, mut hi, mut sum, mut n) = (f64::MAX, f64::MIN, 0.0, 0usize);
            for w in piece.windows(2) {
                let l = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                let k = (l / step).ceil().max(1.0) as usize;
                for i in 0..k {
                    let t = i as f64 / k as f64;
                    if let Some(d) = depth.sample(
                        w[0][0] + t * (w[1][0] - w[0][0]),
                        w[0][1] + t * (w[1][1] - w[0][1]),
                    ) {
                        lo = lo.min(d);
                        hi = hi.max(d);
                        sum += d;
                        n += 1;
                    }
                }
            }
            let (lo, mean, hi) = if n > 0 {
                (lo, sum / n as f64, hi)
            } else {
                (f64::NAN, f64::NAN, f64::NAN)
            };
            let speed = if run.logging {
                cfg.survey_speed_at(hi, run.aperture_deg)
            } else {
                cfg.transit_speed_ms
            };
            let (a, b) = (piece[0], piece[piece.len() - 1]);
            let (dx, dy) = if (b[0] - a[0]).hypot(b[1] - a[1]) > 1e-6 {
                (b[0] - a[0], b[1] - a[1])
            } else {
                (piece[1][0] - a[0], piece[1][1] - a[1])
            };
            let range = mean - cfg.draft_m + cfg.tide_m;
            legs.push(Leg {
                leg_id: legs.len() as u32 + 1,
                planner,
                region: run.region,
                aperture_deg: run.aperture_deg,
                swath_m: if range.is_finite() {
                    swath_width_m(range, run.aperture_deg)
                } else {
                    0.0
                },
                depth_min_m: lo,
                depth_mean_m: mean,
                depth_max_m: hi,
                length_m,
                heading_deg: dx.atan2(dy).to_degrees().rem_euclid(360.0),
                speed_ms: speed,
                duration_s: length_m / speed,
                logging: run.logging,
                kind: run.kind,
                sortie: None,
                points_proj: piece.iter().map(|&p| depth.to_projected(p)).collect(),
            });
        }
    }
    steady_runs(&mut legs);
    legs
}

/// Run-ins sail at the speed of the line they lead into, run-outs at the
/// speed of the line they leave: the approach is steady at survey speed.
fn steady_runs(legs: &mut [Leg]) {
    for i in 0..legs.len() {
        let line = match legs[i].kind {
            LegKind::RunIn => legs[i + 1..].iter().find(|l| l.logging),
            LegKind::RunOut => legs[..i].iter().rev().find(|l| l.logging),
            _ => continue,
        };
        if let Some(speed) = line.map(|l| l.speed_ms) {
            legs[i].speed_ms = speed;
            legs[i].duration_s = legs[i].length_m / speed;
        }
    }
}

/// The safety check of every leg the vessel sails (survey and transit),
/// dense along each leg: the first unsafe sample is the error.
pub fn check_safety(water: &SafeWater, legs: &[Leg]) -> Result<SafetyReport, SafetyError> {
    let depth = water.depth();
    let mut report = water.report();
    for l in legs {
        let what = if l.logging {
            "survey leg"
        } else {
            "transit leg"
        };
        let pts: Vec<[f64; 2]> = l
            .points_proj
            .iter()
            .map(|q| depth.to_local(q[0], q[1]))
            .collect();
        water.check_polyline(&pts, what, l.leg_id, &mut report)?;
    }
    Ok(report)
}

/// Number of times the aperture setting changes from one leg to the next.
pub fn aperture_changes(legs: &[Leg]) -> usize {
    legs.windows(2)
        .filter(|w| (w[0].aperture_deg - w[1].aperture_deg).abs() > 1e-9)
        .count()
}

pub(crate) fn split_by_length(points: &[[f64; 2]], max_m: Option<f64>) -> Vec<Vec<[f64; 2]>> {
    let Some(max) = max_m.filter(|m| m.is_finite() && *m > 0.0) else {
        return vec![points.to_vec()];
    };
    let mut out = Vec::new();
    let mut cur = vec![points[0]];
    let mut acc = 0.0;
    for w in points.windows(2) {
        let mut a = w[0];
        let b = w[1];
        let mut seg = (b[0] - a[0]).hypot(b[1] - a[1]);
        while acc + seg > max {
            let t = (max - acc) / seg;
            let cut = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            cur.push(cut);
            out.push(std::mem::replace(&mut cur, vec![cut]));
            seg -= max - acc;
            acc = 0.0;
            a = cut;
        }
        acc += seg;
        cur.push(b);
    }
    if cur.len() > 1 && polyline_length(&cur) > 1e-3 {
        out.push(cur);
    } else if let Some(last) = out.last_mut() {
        last.extend(cur.into_iter().skip(1));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn splits_long_runs_exactly() {
        let p = vec![[0.0, 0.0], [250.0, 0.0]];
        let parts = split_by_length(&p, Some(100.0));
        assert_eq!(parts.len(), 3);
        assert!(parts.iter().all(|q| polyline_length(q) <= 100.0 + 1e-9));
        assert!((parts.iter().map(|q| polyline_length(q)).sum::<f64>() - 250.0).abs() < 1e-9);
        assert_eq!(split_by_length(&p, None).len(), 1);
    }
}
