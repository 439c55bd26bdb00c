//! SwathPlan core: depth-aware multibeam survey planning.
//!
//! A pipeline of typed stages (see `ARCHITECTURE.md`):
//! `Raster → DepthModel → Mesh → Regions → RegionTree+Gates → FaceTree →
//! Tour → Path → Legs → (Coverage) → Export`, chained by `plan()`.

pub mod bf;
pub mod depth;
pub mod facetree;
pub mod gates;
pub mod legs;
pub mod mesh;
pub mod path;
pub mod plan;
pub mod progress;
pub mod raster;
pub mod regions;
pub mod render;
pub mod sensor;
pub mod summary;
pub mod tour;
pub mod transit;
