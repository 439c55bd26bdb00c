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

pub mod adaptive;
pub mod aperture;
pub mod bf;
pub mod coverage;
pub mod crs;
pub mod depth;
pub mod error;
pub mod export;
pub mod facetree;
pub mod gates;
pub mod inputs;
pub mod legs;
pub mod lines;
pub mod mask;
pub mod mesh;
pub mod path;
pub mod pipeline;
pub mod plan;
pub mod progress;
pub mod raster;
pub mod refine;
pub mod regions;
pub mod render;
pub mod roi;
pub mod s44;
pub mod scene;
pub mod sensor;
pub mod summary;
pub mod tour;
pub mod transit;

pub use error::Error;
pub use inputs::Inputs;
pub use pipeline::{plan, PlanOptions, PlanOutput};
pub use progress::{NoProgress, Progress};
