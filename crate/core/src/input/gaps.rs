//! Gap rasters: the cells of a logged or simulated coverage raster that
//! still need a pass (the input of `swathplan infill`).

use crate::geom::mask::GridSpec;
use crate::input::depth::DepthModel;
use crate::input::raster::Raster;

/// The gaps of a logged or simulated coverage raster, in local metres.
#[derive(Clone, Debug, PartialEq)]
pub struct GapRaster {
    pub grid: GridSpec,
    /// True for cells inside the raster's survey area with fewer passes
    /// than wanted.
    pub gap: Vec<bool>,
    /// Cells with a pass count (not nodata).
    pub valid_cells: u64,
}

impl GapRaster {
    /// Reads a coverage raster as written by `export::coverage_geotiff`
    /// (passes per cell; 0 = not swept; nodata outside the survey area): a
    /// cell is a gap when it has fewer than `passes` passes. `depth` gives
    /// the local origin; the rasters must share a CRS.
    pub fn from_coverage(
        raster: &Raster,
        depth: &DepthModel,
        passes: u16,
    ) -> Result<GapRaster, String> {
        if let (Some(a), Some(b)) = (raster.epsg, depth.epsg) {
            if a != b {
                return Err(format!(
                    "the coverage raster is in EPSG:{a} but the depth raster in EPSG:{b}; give a coverage raster written for this depth raster (e.g. by 'swathplan plan' on it)"
                ));
            }
        }
        let t = raster.transform;
        if (t.dx - t.dy).abs() > 1e-9 * t.dx.abs().max(1.0) {
            return Err(format!(
                "the coverage raster has non-square cells ({} × {}); give a coverage.tif written by swathplan",
                t.dx, t.dy
            ));
        }
        let (cx, cy) = t.centre(0, 0);
        let grid = GridSpec {
            x0: cx - depth.origin[0],
            y0: cy - depth.origin[1],
            cell_m: t.dx,
            width: raster.width,
            height: raster.height,
        };
        let mut valid_cells = 0;
        let gap = raster
            .values
            .iter()
            .map(|&v| {
                if v.is_finite() && v >= 0.0 {
                    valid_cells += 1;
                    (v as f64) < passes as f64
                } else {
                    false
                }
            })
            .collect::<Vec<_>>();
        if valid_cells == 0 {
            return Err("the coverage raster has no cells with a pass count (all nodata); give the coverage.tif of a plan or a logged survey".into());
        }
        Ok(GapRaster {
            grid,
            gap,
            valid_cells,
        })
    }

    pub fn gap_cells(&self) -> u64 {
        self.gap.iter().filter(|&&g| g).count() as u64
    }

    /// Is the local point in a gap? (`None` outside the raster.)
    pub fn is_gap(&self, p: [f64; 2]) -> Option<bool> {
        self.grid
            .cell_of(p[0], p[1])
            .map(|(c, r)| self.gap[r * self.grid.width + c])
    }
}
