//! Progress reporting and cancellation across the pipeline.
//!
//! The CLI draws bars from it, the web worker posts messages, QGIS moves its
//! progress bar. Stages call [`Progress::update`] at coarse intervals.

/// Receives stage progress; returning `false` from `update` cancels the run.
pub trait Progress {
    /// `stage` is a stable short name (`mesh`, `regions`, `tour`, …),
    /// `fraction` in [0, 1] within that stage.
    fn update(&mut self, stage: &str, fraction: f64) -> bool;
    /// A human-readable note (warnings, what was detected).
    fn message(&mut self, _text: &str) {}
}

/// Progress sink that ignores everything and never cancels.
pub struct NoProgress;

impl Progress for NoProgress {
    fn update(&mut self, _stage: &str, _fraction: f64) -> bool {
        true
    }
}
