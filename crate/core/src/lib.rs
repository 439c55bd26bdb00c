//! SwathPlan core: depth-aware multibeam survey planning.
//!
//! A pipeline of typed stages (see `ARCHITECTURE.md`):
//! `Raster → DepthModel → Mesh → Regions → RegionTree+Gates → FaceTree →
//! Tour → Path → Legs → (Coverage) → Export`, chained by [`plan()`].
//!
//! ```no_run
//! use swathplan_core::{plan, Inputs, PlanOptions, NoProgress};
//! let dem = std::fs::read("dem.tif").unwrap();
//! let inputs = Inputs::load(&dem, &Default::default(), Default::default(), None).unwrap();
//! let out = plan(&inputs, &PlanOptions::default(), &mut NoProgress).unwrap();
//! println!("{} legs, {:.0} m", out.summary.legs, out.summary.path_length_m);
//! ```

// Comparisons are written `!(x > 0.0)` on purpose where NaN must fail the
// test too; the partial_cmp form the lint suggests would hide that.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod capabilities;
pub mod config;
pub mod coverage;
pub mod error;
pub mod export;
pub mod geom;
pub mod input;
pub mod load;
pub mod mesh;
pub mod pipeline;
pub mod planners;
pub mod progress;
pub mod render;
pub mod report;
pub mod route;
pub mod safety;
pub mod seabed;
#[cfg(test)]
pub mod testutil;

pub use error::Error;
pub use load::Inputs;
pub use pipeline::{plan, PlanOptions, PlanOutput};
pub use progress::{NoProgress, Progress};
