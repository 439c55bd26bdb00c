//! The readers of every input, each a leaf over bytes or text: rasters
//! (GeoTIFF, ESRI ASCII), CRS definitions and transforms, the depth model,
//! the ROI, coverage rasters for infill (`gaps`) and the synthetic scenes.
//! [`crate::load`] assembles them into the `Inputs` a plan starts from.

pub mod avoid;
pub mod crs;
pub mod depth;
pub mod gaps;
pub mod raster;
pub mod roi;
pub mod scene;
