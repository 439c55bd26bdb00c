//! Progress reporting and cancellation across the pipeline.
//!
//! The CLI draws bars from it, the web worker posts messages, QGIS moves its
//! progress bar. Stages call [`Progress::update`] at coarse intervals with a
//! [`Stage`]; adapters show [`Stage::as_str`] and learn the list from
//! [`Stage::ALL`] (the CLI's `capabilities`), so none hard-codes it.

use serde::Serialize;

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

/// Receives stage progress; returning `false` from `update` cancels the run.
pub trait Progress {
    /// `fraction` in [0, 1] within `stage`.
    fn update(&mut self, stage: Stage, fraction: f64) -> bool;
    /// A human-readable note (warnings, what was detected).
    fn message(&mut self, _text: &str) {}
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
}
