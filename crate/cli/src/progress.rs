//! Progress on stderr: indicatif bars, JSON Lines (for QGIS and scripts), or
//! nothing.

use crate::args::ProgressArg;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;
use std::time::Instant;
use swathplan_core::progress::Stage;
use swathplan_core::Progress;

pub struct Reporter {
    kind: Kind,
    /// When the command started, for the `total` timing.
    started: Instant,
}

enum Kind {
    Bar { bar: ProgressBar, stage: String },
    Json,
    Quiet,
}

impl Reporter {
    pub fn new(kind: ProgressArg, quiet: bool) -> Reporter {
        Reporter {
            kind: Kind::new(kind, quiet),
            started: Instant::now(),
        }
    }

    pub fn note(&mut self, text: &str) {
        match &mut self.kind {
            Kind::Quiet => {}
            Kind::Json => {
                json_line(serde_json::json!({ "message": text }));
            }
            Kind::Bar { bar, .. } => bar.suspend(|| eprintln!("{text}")),
        }
    }

    /// The whole command's wall time so far, as the `total` timing.
    pub fn total(&mut self) {
        let ms = self.started.elapsed().as_secs_f64() * 1e3;
        self.timing("total", ms);
    }

    pub fn finish(&mut self) {
        if let Kind::Bar { bar, .. } = &mut self.kind {
            bar.finish_and_clear();
        }
    }
}

impl Kind {
    fn new(kind: ProgressArg, quiet: bool) -> Kind {
        match (kind, quiet) {
            (_, true) | (ProgressArg::None, _) => Kind::Quiet,
            (ProgressArg::Json, _) => Kind::Json,
            (ProgressArg::Bar, _) => {
                let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
                bar.set_style(
                    ProgressStyle::with_template(
                        "{spinner} {msg:10} [{bar:30}] {percent:>3}% {elapsed}",
                    )
                    .expect("static template")
                    .progress_chars("=> "),
                );
                Kind::Bar {
                    bar,
                    stage: String::new(),
                }
            }
        }
    }
}

/// One JSON Lines record on stderr (what `--progress json` readers parse).
fn json_line(v: serde_json::Value) {
    let _ = writeln!(std::io::stderr(), "{v}");
}

impl Progress for Reporter {
    fn update(&mut self, stage: Stage, fraction: f64) -> bool {
        let stage = stage.as_str();
        match &mut self.kind {
            Kind::Quiet => {}
            Kind::Json => {
                json_line(
                    serde_json::json!({ "stage": stage, "fraction": (fraction * 1000.0).round() / 1000.0 }),
                );
            }
            Kind::Bar { bar, stage: cur } => {
                if cur != stage {
                    *cur = stage.to_string();
                    bar.set_message(stage.to_string());
                }
                bar.set_position((fraction.clamp(0.0, 1.0) * 1000.0) as u64);
            }
        }
        true
    }

    fn message(&mut self, text: &str) {
        self.note(text);
    }

    /// `--progress json` only: `{"timing": step, "ms": …}` (a record
    /// without `stage`, so progress readers that look for `stage` or
    /// `message` skip it).
    fn timing(&mut self, step: &str, ms: f64) {
        if let Kind::Json = self.kind {
            json_line(serde_json::json!({ "timing": step, "ms": (ms * 10.0).round() / 10.0 }));
        }
    }
}
