//! Progress reporting and cancellation across the pipeline.
//!
//! The CLI draws bars from it, the web worker posts messages, QGIS moves its
//! progress bar. Stages call [`Progress::update`] at coarse intervals with a
//! [`Stage`]; adapters show [`Stage::as_str`] and learn the list from
//! [`Stage::ALL`] (the CLI's `capabilities`), so none hard-codes it.
//!
//! Separately from the bars, every step of a run reports its wall time
//! once it is done ([`Progress::timing`], measured with [`Stopwatch`]):
//! `--progress json` prints it as `{"timing": step, "ms": …}`. The step
//! names are in [`TIMING_STEPS`].

use serde::Serialize;
use web_time::Instant;

/// A step of the pipeline that reports progress, in the order a plan runs
/// them. A planner runs only some of them (B&F has no tour, the adaptive
/// planner no gates).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Stage {
    /// The triangle mesh over the survey area.
    Mesh,
    /// Depth regions and their apertures.
    Regions,
    /// The region tree and the gates between regions.
    Gates,
    /// The face tree and its tour (NUC planners).
    Tour,
    /// The path along the tour (NUC planners).
    Path,
    /// Back-and-forth lanes (B&F planners).
    Lanes,
    /// Swath-edge lines (adaptive planner).
    Lines,
    /// Per-leg apertures (`aperture_per: leg`).
    Apertures,
    /// Cutting the path into legs.
    Legs,
    /// The coverage evaluation.
    Coverage,
}

impl Stage {
    pub const ALL: [Stage; 10] = [
        Stage::Mesh,
        Stage::Regions,
        Stage::Gates,
        Stage::Tour,
        Stage::Path,
        Stage::Lanes,
        Stage::Lines,
        Stage::Apertures,
        Stage::Legs,
        Stage::Coverage,
    ];

    /// The stable short name adapters show and `--progress json` prints.
    pub fn as_str(self) -> &'static str {
        match self {
            Stage::Mesh => "mesh",
            Stage::Regions => "regions",
            Stage::Gates => "gates",
            Stage::Tour => "tour",
            Stage::Path => "path",
            Stage::Lanes => "lanes",
            Stage::Lines => "lines",
            Stage::Apertures => "apertures",
            Stage::Legs => "legs",
            Stage::Coverage => "coverage",
        }
    }
}

/// The steps of a run that report their wall time, in the order a
/// `plan` with every output runs them (a run reports only the steps it
/// does: `second_pass` only for S-44 Exclusive, `compliance` only with an
/// order, no exports without an output directory). `load`, `plan_png`,
/// `write` and `total` come from the adapter (the CLI), the others from
/// the core.
pub const TIMING_STEPS: [&str; 23] = [
    "load",        // reading and resampling the raster, the ROI, no-go areas
    "setup",       // mesh, regions, safe water and router (planners::Setup)
    "planning",    // the planner's path (tour, lanes or swath-edge lines)
    "repair",      // cutting the path to safe water and rejoining it
    "legs",        // per-leg apertures and the legs
    "safety",      // the dense safety check of every leg
    "second_pass", // S-44 Exclusive: the crossing pass, joined and checked
    "summary",     // path lower bound, aperture schedule
    "coverage",    // the coverage evaluation (swath and soundings)
    "compliance",  // the IHO S-44 compliance report
    "geojson",
    "shp",
    "kml",
    "lnw",
    "rtz",
    "csv",
    "roi",
    "thinning",  // autopilot thinning and its coverage cost
    "autopilot", // plan.waypoints, plan.plan
    "coverage_tif",
    "plan_png",
    "write", // writing the files
    "total", // the whole command
];

/// Receives stage progress; returning `false` from `update` cancels the run.
pub trait Progress {
    /// `fraction` in [0, 1] within `stage`.
    fn update(&mut self, stage: Stage, fraction: f64) -> bool;
    /// A human-readable note (warnings, what was detected).
    fn message(&mut self, _text: &str) {}
    /// Step `step` (one of [`TIMING_STEPS`]) took `ms` milliseconds of
    /// wall time. Ignored unless the adapter shows it.
    fn timing(&mut self, _step: &str, _ms: f64) {}
}

/// Wall time between consecutive steps: [`Stopwatch::lap`] reports the
/// time since the previous lap (or the start) as one step.
pub struct Stopwatch {
    last: Instant,
}

impl Stopwatch {
    pub fn start() -> Self {
        Stopwatch {
            last: Instant::now(),
        }
    }

    /// Reports the time since the last lap as `step` and starts the next.
    pub fn lap(&mut self, progress: &mut dyn Progress, step: &str) {
        let now = Instant::now();
        progress.timing(step, (now - self.last).as_secs_f64() * 1e3);
        self.last = now;
    }

    /// Starts the next step without reporting the time since the last lap.
    pub fn skip(&mut self) {
        self.last = Instant::now();
    }
}

/// Progress sink that ignores everything and never cancels.
pub struct NoProgress;

impl Progress for NoProgress {
    fn update(&mut self, _stage: Stage, _fraction: f64) -> bool {
        true
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stage_names_are_unique_and_match_serde() {
        let names: std::collections::HashSet<_> = Stage::ALL.iter().map(|s| s.as_str()).collect();
        assert_eq!(names.len(), Stage::ALL.len());
        for s in Stage::ALL {
            assert_eq!(serde_json::to_value(s).unwrap(), s.as_str());
        }
    }

    #[test]
    fn timing_steps_are_unique_and_laps_report_them() {
        let names: std::collections::HashSet<_> = TIMING_STEPS.iter().collect();
        assert_eq!(names.len(), TIMING_STEPS.len());
        struct Rec(Vec<(String, f64)>);
        impl Progress for Rec {
            fn update(&mut self, _: Stage, _: f64) -> bool {
                true
            }
            fn timing(&mut self, step: &str, ms: f64) {
                self.0.push((step.to_string(), ms));
            }
        }
        let mut r = Rec(Vec::new());
        let mut w = Stopwatch::start();
        w.lap(&mut r, "setup");
        w.lap(&mut r, "planning");
        assert_eq!(r.0.len(), 2);
        assert_eq!(
            (r.0[0].0.as_str(), r.0[1].0.as_str()),
            ("setup", "planning")
        );
        assert!(r.0.iter().all(|(_, ms)| *ms >= 0.0));
        // The default implementation ignores timings.
        NoProgress.timing("setup", 1.0);
    }
}
