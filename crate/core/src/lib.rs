//! SwathPlan core: depth-aware multibeam survey planning.
//!
//! A pipeline of typed stages (see `ARCHITECTURE.md`):
//! `Raster → DepthModel → Mesh → Regions → RegionTree+Gates → FaceTree →
//! Tour → Path → Legs → (Coverage) → Export`, chained by [`plan()`].

pub mod raster;
pub mod depth;
pub mod legs;
pub mod coverage;
pub mod mask;
