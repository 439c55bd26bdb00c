//! Progress on stderr: indicatif bars, JSON Lines (for QGIS and scripts), or
//! nothing.

use crate::args::ProgressArg;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use std::io::Write;
use swathplan_core::progress::Stage;
use swathplan_core::Progress;

pub enum Reporter {
    Bar { bar: ProgressBar, stage: String },
    Json,
    Quiet,
}

impl Reporter {
    pub fn new(kind: ProgressArg, quiet: bool) -> Reporter {
        match (kind, quiet) {
            (_, true) | (ProgressArg::None, _) => Reporter::Quiet,
            (ProgressArg::Json, _) => Reporter::Json,
            (ProgressArg::Bar, _) => {
                let bar = ProgressBar::with_draw_target(Some(1000), ProgressDrawTarget::stderr());
                bar.set_style(
                    ProgressStyle::with_template(
                        "{spinner} {msg:10} [{bar:30}] {percent:>3}% {elapsed}",
                    )
                    .expect("static template")
                    .progress_chars("=> "),
                );
                Reporter::Bar {
                    bar,
                    stage: String::new(),
                }
            }
        }
    }

    pub fn note(&mut self, text: &str) {
        match self {
            Reporter::Quiet => {}
            Reporter::Json => {
                json_line(serde_json::json!({ "message": text }));
            }
            Reporter::Bar { bar, .. } => bar.suspend(|| eprintln!("{text}")),
        }
    }

    pub fn finish(&mut self) {
        if let Reporter::Bar { bar, .. } = self {
            bar.finish_and_clear();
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
        match self {
            Reporter::Quiet => {}
            Reporter::Json => {
                json_line(
                    serde_json::json!({ "stage": stage, "fraction": (fraction * 1000.0).round() / 1000.0 }),
                );
            }
            Reporter::Bar { bar, stage: cur } => {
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
}
