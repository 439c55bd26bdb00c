//! The plan picture (`plan.png`): depth, ROI, regions, gates, the path
//! coloured by aperture and the coverage gaps, titled with the coverage
//! figure, so a hydrographer can judge a plan from it alone.

use crate::coverage::PassRaster;
use crate::load::Inputs;
use crate::pipeline::PlanOutput;
use crate::render::{render_plan_png, CoverageLayer, PassRows, RenderError, RenderOptions};

impl PassRows for PassRaster {
    fn cells(&self) -> usize {
        self.len()
    }
    fn cell(&self, i: usize) -> u16 {
        self.get(i)
    }
    fn row_into(&self, r: usize, out: &mut [u16]) {
        self.row(r, out)
    }
}

/// Title and subtitle for a plan.
pub fn captions(out: &PlanOutput) -> (String, String) {
    let s = &out.summary;
    let name = match s.planner.as_str() {
        "mdnuc" => "MDNUC",
        "nuc" => "NUC",
        "bf" => "B&F",
        "mdbf" => "MDB&F",
        other => other,
    };
    let title = match &s.coverage {
        Some(c) => format!(
            "{name} - coverage {:.2} % (soundings {:.2} %)",
            c.coverage_pct, c.sounding_coverage_pct
        ),
        None => format!("{name} - not evaluated"),
    };
    let subtitle = format!(
        "{} beams @ {} m, W = {:.1} m, {} regions, {} aperture changes, path {:.2} km, {:.0} min",
        s.beams,
        s.resolution_m,
        s.footprint_width_m,
        s.regions.len(),
        s.aperture_changes,
        s.path_length_m / 1000.0,
        s.survey_time_s / 60.0
    );
    (title, subtitle)
}

/// Renders the plan picture as PNG bytes.
pub fn plan_png(
    out: &PlanOutput,
    inputs: &Inputs,
    width_px: u32,
    show_mesh: bool,
) -> Result<Vec<u8>, RenderError> {
    let (title, subtitle) = captions(out);
    let opts = RenderOptions {
        width_px,
        show_mesh,
        title,
        subtitle,
        no_go: inputs.avoid.iter().map(|n| n.area.clone()).collect(),
        ..RenderOptions::default()
    };
    let valid;
    let layer = match &out.coverage {
        Some(c) => {
            valid = |i: usize| c.valid.get(i);
            Some(CoverageLayer {
                x0: c.grid.x0,
                y0: c.grid.y0,
                cell_m: c.grid.cell_m,
                width: c.grid.width,
                height: c.grid.height,
                passes: &c.passes,
                valid: &valid,
            })
        }
        None => None,
    };
    render_plan_png(
        &inputs.depth,
        &inputs.roi_local,
        &out.plan,
        layer.as_ref(),
        &opts,
    )
}
