//! Plane geometry on the local grid: masks and scanline rasterisation.

pub mod dubins;
pub mod mask;
