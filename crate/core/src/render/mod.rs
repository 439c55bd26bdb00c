//! Render: a PNG picture of a plan that a hydrographer can judge it from.
//!
//! Owns: the page layout (title bar, north-up map at equal x/y scale, legend
//! panel), the map layers (hillshaded bathymetry, regions, mesh, coverage,
//! ROI, gates, path) and tiling pictures side by side. The rasteriser is in
//! [`canvas`], text in [`text`] (DejaVu Sans through `ab_glyph`), colours in
//! [`colour`]; all pure Rust, so it runs in the browser too. Output is
//! 8-bit RGB PNG.
//!
//! Raster layers (depth, regions, coverage) are evaluated once per output
//! pixel — never per input cell — so the cost follows the picture size, not
//! the grid size; vector layers are drawn segment by segment.
//!
//! ```no_run
//! # fn demo(depth: &swathplan_core::input::depth::DepthModel,
//! #         roi: &geo::MultiPolygon<f64>, plan: &swathplan_core::planners::Plan) {
//! use swathplan_core::render::{render_plan_png, RenderOptions};
//! let png = render_plan_png(depth, roi, plan, None, &RenderOptions {
//!     title: "MDNUC".into(),
//!     ..RenderOptions::default()
//! }).unwrap();
//! std::fs::write("plan.png", png).unwrap();
//! # }
//! ```

mod canvas;
mod colour;
mod text;

use crate::input::depth::DepthModel;
use crate::mesh::NONE;
use crate::planners::Plan;
use crate::route::legs::LegKind;
use canvas::{coverage_mask, over, Canvas, Rgba};
use colour::*;
use geo::{BoundingRect, MultiPolygon};
use std::io::Cursor;
use text::{draw_text, text_height, text_width};
use thiserror::Error;

/// A coverage raster (docs/algorithm.md §5) to overlay: pass counts on a north-up
/// grid in local coordinates.
pub struct CoverageLayer<'a> {
    /// Local x of the centre of column 0.
    pub x0: f64,
    /// Local y of the centre of row 0 (the northern row).
    pub y0: f64,
    /// Cell size, metres.
    pub cell_m: f64,
    pub width: usize,
    pub height: usize,
    /// Passes per cell, row-major; 0 = not covered.
    pub passes: &'a dyn PassRows,
    /// Whether cell index `row·width + col` is inside the ROI on water (only
    /// such cells can be gaps).
    pub valid: &'a dyn Fn(usize) -> bool,
}

/// A passes raster read by cell or by row: a plain `u16` array, or the
/// coverage evaluation's run-length raster (which never expands whole).
pub trait PassRows {
    /// Cells, `width · height`.
    fn cells(&self) -> usize;
    /// Passes of cell `i` (row-major).
    fn cell(&self, i: usize) -> u16;
    /// Row `r` into `out` (`width` values).
    fn row_into(&self, r: usize, out: &mut [u16]);
}

impl PassRows for [u16] {
    fn cells(&self) -> usize {
        self.len()
    }
    fn cell(&self, i: usize) -> u16 {
        self[i]
    }
    fn row_into(&self, r: usize, out: &mut [u16]) {
        let w = out.len();
        out.copy_from_slice(&self[r * w..(r + 1) * w]);
    }
}

impl PassRows for Vec<u16> {
    fn cells(&self) -> usize {
        self.len()
    }
    fn cell(&self, i: usize) -> u16 {
        self[i]
    }
    fn row_into(&self, r: usize, out: &mut [u16]) {
        self.as_slice().row_into(r, out)
    }
}

/// What to draw and how big.
#[derive(Clone, Debug, PartialEq)]
pub struct RenderOptions {
    /// Picture width in pixels (200–8000); the height follows the ROI's
    /// aspect ratio, map height capped at twice the width. Default 1400.
    pub width_px: u32,
    /// Thin grey mesh face edges. Default off.
    pub show_mesh: bool,
    /// Faces filled translucently by region, region borders. Default on.
    pub show_regions: bool,
    /// Gate edges in bright green. Default on.
    pub show_gates: bool,
    /// Legs coloured by aperture, transits dashed, start/end marks. Default on.
    pub show_path: bool,
    /// First line of the title bar, e.g. "MDNUC — coverage 97.8 %".
    pub title: String,
    /// Second line, e.g. "256 beams @ 0.25 m, W = 64 m, 3 regions". Empty:
    /// no second line.
    pub subtitle: String,
    /// Vertical exaggeration of the hillshade. Default 3.
    pub hillshade_exaggeration: f64,
    /// No-go areas to draw (local coordinates, as the ROI), red and
    /// hatched. Default none.
    pub no_go: Vec<MultiPolygon<f64>>,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width_px: 1400,
            show_mesh: false,
            show_regions: true,
            show_gates: true,
            show_path: true,
            title: "SwathPlan".into(),
            subtitle: String::new(),
            hillshade_exaggeration: 3.0,
            no_go: Vec::new(),
        }
    }
}

#[derive(Debug, Error, PartialEq)]
pub enum RenderError {
    #[error("picture width {0} px is out of range; use 200 to 8000")]
    Width(u32),
    #[error("the region of interest is empty or not finite; nothing to draw")]
    EmptyRoi,
    #[error("coverage layer has {got} pass counts for a {width}×{height} grid")]
    CoverageSize {
        got: usize,
        width: usize,
        height: usize,
    },
    #[error("coverage cell size {0} m is not a positive number")]
    CoverageCell(f64),
    #[error("PNG encoding failed: {0}")]
    Encode(String),
    #[error("picture {index} is not a readable PNG: {detail}")]
    Decode { index: usize, detail: String },
    #[error("no pictures to put side by side")]
    NoImages,
    #[error("column count must be at least 1")]
    Columns,
}

/// Renders `plan` over `depth` inside `roi_local` (local coordinates, as
/// given to [`crate::planners::plan_area`]) to a PNG.
///
/// Layers, bottom up: bathymetry (light cyan → navy over the ROI's depth
/// range, hillshade from the north-west multiplied in, land/nodata in
/// sand), regions, fading outside the ROI, coverage (gaps opaque magenta,
/// overlap faint orange), mesh edges, ROI outline with holes, the path
/// (survey legs coloured by aperture on viridis, transits dashed), gates,
/// start ▲ and end ■, scale bar and north arrow. A title bar above and a
/// legend on the right.
///
/// Coverage cells finer than a pixel are reduced so that a gap cell always
/// shows: any gap among the cells under a pixel paints the pixel.
pub fn render_plan_png(
    depth: &DepthModel,
    roi_local: &MultiPolygon<f64>,
    plan: &Plan,
    coverage: Option<&CoverageLayer>,
    opts: &RenderOptions,
) -> Result<Vec<u8>, RenderError> {
    let (c, _) = render_canvas(depth, roi_local, plan, coverage, opts)?;
    encode(&c)
}

/// Tiles PNG pictures `columns` per row, left to right then top to bottom,
/// with 8 px white gaps; cells are as large as the largest picture in their
/// row and column, pictures sit top-left in their cell.
pub fn side_by_side_png(images: &[Vec<u8>], columns: usize) -> Result<Vec<u8>, RenderError> {
    if images.is_empty() {
        return Err(RenderError::NoImages);
    }
    if columns == 0 {
        return Err(RenderError::Columns);
    }
    let decoded: Vec<Canvas> = images
        .iter()
        .enumerate()
        .map(|(index, b)| decode(b).map_err(|detail| RenderError::Decode { index, detail }))
        .collect::<Result<_, _>>()?;
    const GAP_PX: usize = 8;
    let rows = decoded.len().div_ceil(columns);
    let mut col_w = vec![0usize; columns.min(decoded.len())];
    let mut row_h = vec![0usize; rows];
    for (k, im) in decoded.iter().enumerate() {
        col_w[k % columns] = col_w[k % columns].max(im.w);
        row_h[k / columns] = row_h[k / columns].max(im.h);
    }
    let w = col_w.iter().sum::<usize>() + GAP_PX * (col_w.len() - 1);
    let h = row_h.iter().sum::<usize>() + GAP_PX * (rows - 1);
    let mut out = Canvas::new(w, h, WHITE);
    for (k, im) in decoded.iter().enumerate() {
        let (c, r) = (k % columns, k / columns);
        let x = col_w[..c].iter().sum::<usize>() + GAP_PX * c;
        let y = row_h[..r].iter().sum::<usize>() + GAP_PX * r;
        out.blit(im, x, y);
    }
    encode(&out)
}

fn encode(c: &Canvas) -> Result<Vec<u8>, RenderError> {
    let mut buf = Vec::new();
    let err = |e: png::EncodingError| RenderError::Encode(e.to_string());
    {
        let mut enc = png::Encoder::new(&mut buf, c.w as u32, c.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.set_compression(png::Compression::Fast);
        let mut wr = enc.write_header().map_err(err)?;
        let rgb: Vec<u8> = c.px.iter().flat_map(|p| [p[0], p[1], p[2]]).collect();
        wr.write_image_data(&rgb).map_err(err)?;
        wr.finish().map_err(err)?;
    }
    Ok(buf)
}

/// Decodes any PNG to an RGBA canvas.
fn decode(bytes: &[u8]) -> Result<Canvas, String> {
    let mut d = png::Decoder::new(Cursor::new(bytes));
    d.set_transformations(png::Transformations::EXPAND | png::Transformations::STRIP_16);
    let mut r = d.read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0u8; r.output_buffer_size().ok_or("image too large")?];
    let info = r.next_frame(&mut buf).map_err(|e| e.to_string())?;
    let (w, h) = (info.width as usize, info.height as usize);
    let mut c = Canvas::new(w, h, WHITE);
    for y in 0..h {
        let line = &buf[y * info.line_size..(y + 1) * info.line_size];
        for x in 0..w {
            let p = match info.color_type {
                png::ColorType::Rgba => [
                    line[4 * x],
                    line[4 * x + 1],
                    line[4 * x + 2],
                    line[4 * x + 3],
                ],
                png::ColorType::Rgb => [line[3 * x], line[3 * x + 1], line[3 * x + 2], 255],
                png::ColorType::GrayscaleAlpha => {
                    let g = line[2 * x];
                    [g, g, g, line[2 * x + 1]]
                }
                png::ColorType::Grayscale => [line[x], line[x], line[x], 255],
                png::ColorType::Indexed => return Err("palette image was not expanded".into()),
            };
            c.set(x, y, over(WHITE, p, 1.0));
        }
    }
    Ok(c)
}

/// Where everything goes on the page.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    pub width: usize,
    pub height: usize,
    pub title_h: usize,
    /// Map window: left, top, width, height (pixels).
    pub map: [usize; 4],
    pub legend_x: usize,
    pub legend_w: usize,
    /// Pixels per metre.
    pub scale: f64,
    /// Local x of the map's left edge, local y of its top edge.
    pub left_m: f64,
    pub top_m: f64,
    /// Text scale for body text (titles one more).
    pub ts: usize,
    pub pad: usize,
}

impl Layout {
    /// Local point → map-window pixel coordinates.
    #[inline]
    fn px(&self, p: [f64; 2]) -> [f64; 2] {
        [
            (p[0] - self.left_m) * self.scale,
            (self.top_m - p[1]) * self.scale,
        ]
    }
    /// Centre of map-window pixel (i, j) → local point.
    #[inline]
    fn local(&self, i: usize, j: usize) -> [f64; 2] {
        [
            self.left_m + (i as f64 + 0.5) / self.scale,
            self.top_m - (j as f64 + 0.5) / self.scale,
        ]
    }
}

/// Everything the legend needs to know.
struct LegendInfo<'a> {
    plan: &'a Plan,
    opts: &'a RenderOptions,
    depth_range: (f64, f64),
    aperture_range: Option<(f64, f64)>,
    /// Every survey leg has the same aperture (the range is padded).
    single_aperture: bool,
    coverage: bool,
    has_transit: bool,
    /// The path has run-ins or run-outs.
    has_runs: bool,
    has_crosslines: bool,
    has_gates: bool,
    has_cells: bool,
    has_land: bool,
    /// A plan split into sorties: (vessel, its sorties), each vessel in
    /// its colour.
    sorties: Vec<(u32, u32)>,
}

/// The colour of a sortie's survey legs: the vessel's palette colour,
/// sorties alternating in three shades.
fn sortie_colour(t: crate::route::legs::SortieTag) -> Rgba {
    shade(
        region(t.vessel - 1),
        [1.0, 0.7, 1.25][(t.sortie as usize - 1) % 3],
    )
}

/// Draws the plan picture: checks the options, gathers the legend facts,
/// paints the raster layers per map pixel (depth tint, hillshade, land,
/// coverage), then the vector layers (mesh and regions, ROI, path, gates,
/// scale bar, north arrow) and assembles the page (frame, title, legend).
///
/// About 270 lines on purpose: the sections (marked `// ---`) run in
/// painting order, each over the previous one, on one layout and one map
/// canvas; the heavier drawing steps are already their own functions
/// (`draw_gates`, `legend`, `title_bar`, …).
pub(crate) fn render_canvas(
    depth: &DepthModel,
    roi: &MultiPolygon<f64>,
    plan: &Plan,
    coverage: Option<&CoverageLayer>,
    opts: &RenderOptions,
) -> Result<(Canvas, Layout), RenderError> {
    if !(200..=8000).contains(&opts.width_px) {
        return Err(RenderError::Width(opts.width_px));
    }
    if let Some(cv) = coverage {
        if cv.passes.cells() != cv.width * cv.height {
            return Err(RenderError::CoverageSize {
                got: cv.passes.cells(),
                width: cv.width,
                height: cv.height,
            });
        }
        if !(cv.cell_m.is_finite() && cv.cell_m > 0.0) {
            return Err(RenderError::CoverageCell(cv.cell_m));
        }
    }
    let bb = roi.bounding_rect().ok_or(RenderError::EmptyRoi)?;
    let (bw, bh) = (bb.width(), bb.height());
    if !(bw.is_finite() && bh.is_finite() && bw > 0.0 && bh > 0.0) {
        return Err(RenderError::EmptyRoi);
    }

    // Legend facts.
    let survey: Vec<f64> = plan
        .legs
        .iter()
        .filter(|l| l.logging)
        .map(|l| l.aperture_deg)
        .collect();
    let single_aperture = survey.iter().copied().fold(f64::MIN, f64::max)
        - survey.iter().copied().fold(f64::MAX, f64::min)
        < 0.5;
    let aperture_range = (!survey.is_empty()).then(|| {
        let lo = survey.iter().copied().fold(f64::MAX, f64::min);
        let hi = survey.iter().copied().fold(f64::MIN, f64::max);
        if hi - lo < 0.5 {
            (lo - 5.0, hi + 5.0)
        } else {
            (lo, hi)
        }
    });
    let has_transit = opts.show_path
        && plan
            .legs
            .iter()
            .any(|l| !l.logging && l.kind == LegKind::Transit);
    let has_runs = opts.show_path
        && plan
            .legs
            .iter()
            .any(|l| matches!(l.kind, LegKind::RunIn | LegKind::RunOut));
    let has_gates = opts.show_gates && !plan.gates.is_empty();
    let has_cells = opts.show_regions && plan.cells.cells.len() > 1;

    let lay = layout(opts, bb.min().x, bb.max().y, bw, bh);
    let [mx, my, mw, mh] = lay.map;

    // --- raster layers, per map pixel ----------------------------------
    let rings: Vec<Vec<[f64; 2]>> = roi
        .0
        .iter()
        .flat_map(|p| std::iter::once(p.exterior()).chain(p.interiors()))
        .map(|r| r.0.iter().map(|c| lay.px([c.x, c.y])).collect())
        .collect();
    let inside = coverage_mask(&rings, 0, 0, mw, mh);
    let mut d = vec![f32::NAN; mw * mh];
    for j in 0..mh {
        for i in 0..mw {
            let p = lay.local(i, j);
            if let Some(v) = depth.sample(p[0], p[1]) {
                d[j * mw + i] = v as f32;
            }
        }
    }
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    let mut has_land = false;
    for (k, &v) in d.iter().enumerate() {
        if !v.is_finite() {
            has_land = true;
        } else if inside[k] > 0.5 {
            lo = lo.min(v as f64);
            hi = hi.max(v as f64);
        }
    }
    if lo > hi {
        (lo, hi) = (depth.stats.min_m, depth.stats.max_m);
    }
    if hi - lo < 1e-6 {
        hi = lo + 1.0;
    }
    let mut map = Canvas::new(mw, mh, WHITE);
    let pix_m = 1.0 / lay.scale;
    let zf = opts.hillshade_exaggeration.max(0.0) as f32;
    // Sun from the north-west, 45° up: (−x, +y, up) direction.
    let (alt, az) = (45f32.to_radians(), 315f32.to_radians());
    let sun = [alt.cos() * az.sin(), alt.cos() * az.cos(), alt.sin()];
    for j in 0..mh {
        for i in 0..mw {
            let k = j * mw + i;
            let v = d[k];
            let mut c = if v.is_finite() {
                let at = |ii: usize, jj: usize| {
                    let w = d[jj * mw + ii];
                    if w.is_finite() {
                        w
                    } else {
                        v
                    }
                };
                let (il, ir) = (i.saturating_sub(1), (i + 1).min(mw - 1));
                let (jn, js) = (j.saturating_sub(1), (j + 1).min(mh - 1));
                // Elevation = −depth; gradients in metres per metre.
                let gx = -(at(ir, j) - at(il, j)) / (((ir - il).max(1)) as f32 * pix_m as f32);
                let gy = -(at(i, jn) - at(i, js)) / (((js - jn).max(1)) as f32 * pix_m as f32);
                let n = [-zf * gx, -zf * gy, 1.0];
                let nl = (n[0] * n[0] + n[1] * n[1] + 1.0).sqrt();
                let lit = ((n[0] * sun[0] + n[1] * sun[1] + n[2] * sun[2]) / nl).max(0.0);
                let f = 1.0 + 0.85 * (lit / sun[2] - 1.0);
                shade(bathy((v as f64 - lo) / (hi - lo)), f.clamp(0.45, 1.25))
            } else {
                LAND
            };
            if opts.show_regions && v.is_finite() {
                if let Some(f) = plan.mesh.locate(lay.local(i, j)) {
                    let r = plan.face_region[f as usize];
                    c = over(c, with_alpha(region(r), 85), inside[k]);
                }
            }
            // Land stays recognisable outside the ROI (islands are holes).
            let f = if v.is_finite() { 0.6 } else { 0.3 };
            c = fade(c, f * (1.0 - inside[k]));
            if let Some(cv) = coverage {
                let p = lay.local(i, j);
                let col = ((p[0] - cv.x0) / cv.cell_m).round();
                let row = ((cv.y0 - p[1]) / cv.cell_m).round();
                if col >= 0.0
                    && row >= 0.0
                    && (col as usize) < cv.width
                    && (row as usize) < cv.height
                {
                    let idx = row as usize * cv.width + col as usize;
                    let n = cv.passes.cell(idx);
                    if n == 0 && (cv.valid)(idx) {
                        c = GAP;
                    } else if n >= 2 && inside[k] > 0.5 {
                        c = over(c, with_alpha(OVERLAP, if n == 2 { 40 } else { 65 }), 1.0);
                    }
                }
            }
            map.set(i, j, c);
        }
    }
    if let Some(cv) = coverage {
        // Cells finer than a pixel: a gap cell the centre sample missed
        // still paints its pixel. Only zero cells are looked at.
        if cv.cell_m * lay.scale < 1.0 {
            let mut line = vec![0u16; cv.width];
            for row in 0..cv.height {
                let y = cv.y0 - row as f64 * cv.cell_m;
                let py = (lay.top_m - y) * lay.scale;
                if py < 0.0 || py >= mh as f64 {
                    continue;
                }
                cv.passes.row_into(row, &mut line);
                for (col, &n) in line.iter().enumerate() {
                    if n == 0 && (cv.valid)(row * cv.width + col) {
                        let x = cv.x0 + col as f64 * cv.cell_m;
                        let px = (x - lay.left_m) * lay.scale;
                        if px >= 0.0 && px < mw as f64 {
                            map.set(px as usize, py as usize, GAP);
                        }
                    }
                }
            }
        }
    }

    // No-go areas: a red wash, hatched at 45°, outlined.
    let no_go_rings: Vec<Vec<[f64; 2]>> = opts
        .no_go
        .iter()
        .flat_map(|m| &m.0)
        .flat_map(|p| std::iter::once(p.exterior()).chain(p.interiors()))
        .map(|r| r.0.iter().map(|c| lay.px([c.x, c.y])).collect())
        .collect();
    if !no_go_rings.is_empty() {
        let hatch = (6.0 * lay.ts as f64).max(4.0) as usize;
        let ng = coverage_mask(&no_go_rings, 0, 0, mw, mh);
        for j in 0..mh {
            for i in 0..mw {
                let f = ng[j * mw + i];
                if f > 0.0 {
                    let a = if (i + j) % hatch < 2 { 150 } else { 70 };
                    let c = over(map.get(i, j), with_alpha(NOGO, a), f);
                    map.set(i, j, c);
                }
            }
        }
    }

    // --- vector layers ---------------------------------------------------
    let mesh = &plan.mesh;
    if opts.show_mesh || opts.show_regions {
        for f in 0..mesh.len() {
            for k in 0..3 {
                let g = mesh.neighbours[f][k];
                if g != NONE && (g as usize) < f {
                    continue;
                }
                let border = opts.show_regions
                    && g != NONE
                    && plan.face_region[f] != plan.face_region[g as usize];
                if !(opts.show_mesh || border) {
                    continue;
                }
                let (a, b) = mesh.edge(f as u32, k);
                if border {
                    map.line(lay.px(a), lay.px(b), 1.5, [20, 20, 20, 170]);
                } else {
                    map.line(lay.px(a), lay.px(b), 1.0, MESH);
                }
            }
        }
    }
    for ring in &rings {
        map.polyline(ring, 2.0, INK);
    }
    for ring in &no_go_rings {
        map.polyline(ring, 1.5, NOGO);
    }
    let ts = lay.ts as f64;
    if has_cells {
        draw_cells(&mut map, plan, &lay);
    }
    if opts.show_path {
        let legs: Vec<Vec<[f64; 2]>> = plan
            .legs
            .iter()
            .map(|l| {
                l.points_proj
                    .iter()
                    .map(|p| lay.px(depth.to_local(p[0], p[1])))
                    .collect()
            })
            .collect();
        for (l, pts) in plan.legs.iter().zip(&legs) {
            if l.logging {
                map.polyline(pts, 4.5, [255, 255, 255, 190]);
            }
        }
        for (l, pts) in plan.legs.iter().zip(&legs) {
            if l.kind == LegKind::Crossline {
                map.polyline(pts, 2.5, CROSSLINE);
            } else if let (true, Some(t)) = (l.logging, l.sortie) {
                map.polyline(pts, 2.5, sortie_colour(t));
            } else if l.logging {
                let (a0, a1) = aperture_range.unwrap_or((0.0, 1.0));
                map.polyline(pts, 2.0, aperture_colour(l.aperture_deg, a0, a1));
            } else if matches!(l.kind, LegKind::RunIn | LegKind::RunOut) {
                map.polyline(pts, 2.5, RUN_IN);
            } else {
                map.dashed_polyline(pts, 2.0, 7.0, 5.0, TRANSIT);
            }
        }
        if has_gates {
            draw_gates(&mut map, plan, &lay);
        }
        let first = legs.iter().find(|p| !p.is_empty()).map(|p| p[0]);
        let last = legs
            .iter()
            .rev()
            .find(|p| !p.is_empty())
            .map(|p| p[p.len() - 1]);
        if let Some(p) = last {
            square(&mut map, p, 5.0 * ts);
        }
        if let Some(p) = first {
            triangle(&mut map, p, 6.5 * ts);
        }
    } else if has_gates {
        draw_gates(&mut map, plan, &lay);
    }
    scale_bar(&mut map, &lay);
    north_arrow(&mut map, &lay);

    // --- page ----------------------------------------------------------------
    let info = LegendInfo {
        plan,
        opts,
        depth_range: (lo, hi),
        aperture_range,
        single_aperture,
        coverage: coverage.is_some(),
        has_transit,
        has_runs,
        has_crosslines: opts.show_path && plan.legs.iter().any(|l| l.kind == LegKind::Crossline),
        sorties: {
            let mut v: Vec<(u32, u32)> = Vec::new();
            for t in plan.legs.iter().filter_map(|l| l.sortie) {
                match v.iter_mut().find(|(w, _)| *w == t.vessel) {
                    Some(e) => e.1 = e.1.max(t.sortie),
                    None => v.push((t.vessel, t.sortie)),
                }
            }
            v
        },
        has_gates,
        has_cells,
        has_land,
    };
    let mut lay = lay;
    lay.height = my + mh.max(legend(None, &lay, &info)) + lay.pad;
    let mut page = Canvas::new(lay.width, lay.height, WHITE);
    page.blit(&map, mx, my);
    let frame = [150, 150, 150, 255];
    page.stroke_rect(
        mx as i64 - 1,
        my as i64 - 1,
        mw as i64 + 2,
        mh as i64 + 2,
        1,
        frame,
    );
    title_bar(&mut page, &lay, opts);
    legend(Some(&mut page), &lay, &info);
    Ok((page, lay))
}

/// Survey leg colour: viridis without its darkest 30 %, which would vanish
/// on deep water.
fn aperture_colour(deg: f64, lo: f64, hi: f64) -> Rgba {
    viridis(0.3 + 0.7 * (deg - lo) / (hi - lo))
}

/// The area decomposition: cell boundaries dotted black on a white halo,
/// each cell labelled `C<id>` on the cell.
fn draw_cells(map: &mut Canvas, plan: &Plan, lay: &Layout) {
    for d in &plan.cells.dividers {
        map.line(lay.px(d[0]), lay.px(d[1]), 4.0, [255, 255, 255, 200]);
    }
    for d in &plan.cells.dividers {
        map.dashed_polyline(&[lay.px(d[0]), lay.px(d[1])], 1.5, 3.0, 3.0, INK);
    }
    for (i, c) in plan.cells.cells.iter().enumerate() {
        let label = format!("C{}", i + 1);
        let p = lay.px(c.label_at);
        let (w, h) = (text_width(&label, lay.ts), text_height(lay.ts));
        draw_text(
            map,
            p[0] as i64 - w as i64 / 2,
            p[1] as i64 - h as i64 / 2,
            &label,
            lay.ts,
            INK,
            Some(WHITE),
        );
    }
}

fn draw_gates(map: &mut Canvas, plan: &Plan, lay: &Layout) {
    for g in &plan.gates {
        map.line(lay.px(g.edge_local[0]), lay.px(g.edge_local[1]), 7.0, INK);
    }
    for g in &plan.gates {
        map.line(lay.px(g.edge_local[0]), lay.px(g.edge_local[1]), 4.0, GATE);
    }
}

/// Start mark: a dark triangle with a white rim.
fn triangle(c: &mut Canvas, p: [f64; 2], r: f64) {
    let tri = |r: f64| {
        vec![
            [p[0], p[1] - r],
            [p[0] + r * 0.866, p[1] + r * 0.5],
            [p[0] - r * 0.866, p[1] + r * 0.5],
        ]
    };
    c.fill_polygon(&[tri(r + 3.0)], WHITE);
    c.fill_polygon(&[tri(r)], INK);
}

/// End mark: a dark square with a white rim.
fn square(c: &mut Canvas, p: [f64; 2], r: f64) {
    let sq = |r: f64| {
        vec![
            [p[0] - r, p[1] - r],
            [p[0] + r, p[1] - r],
            [p[0] + r, p[1] + r],
            [p[0] - r, p[1] + r],
        ]
    };
    c.fill_polygon(&[sq(r + 2.0)], WHITE);
    c.fill_polygon(&[sq(r)], INK);
}

/// The largest 1, 2 or 5 × 10ⁿ not above `x`.
fn nice_floor(x: f64) -> f64 {
    let e = 10f64.powf(x.log10().floor());
    [5.0, 2.0, 1.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&v| v <= x)
        .unwrap_or(e)
}

/// The smallest 1, 2 or 5 × 10ⁿ not below `x`.
fn nice_ceil(x: f64) -> f64 {
    let e = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * e)
        .find(|&v| v >= x * (1.0 - 1e-12))
        .unwrap_or(10.0 * e)
}

/// Round tick values inside [lo, hi], at most `n` + 1 of them.
fn ticks(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    if hi.is_nan() || lo.is_nan() || hi <= lo {
        return vec![lo];
    }
    let step = nice_ceil((hi - lo) / n.max(1) as f64);
    let mut out = Vec::new();
    let mut v = (lo / step).ceil() * step;
    while v <= hi + step * 1e-9 {
        out.push(v);
        v += step;
    }
    out
}

fn fmt_tick(v: f64, lo: f64, hi: f64) -> String {
    if (hi - lo) / 4.0 >= 1.0 {
        format!("{v:.0}")
    } else {
        format!("{v:.1}")
    }
}

fn layout(opts: &RenderOptions, left: f64, top: f64, bw: f64, bh: f64) -> Layout {
    let width = opts.width_px as usize;
    let ts = if width >= 1000 { 2 } else { 1 };
    let pad = 6 * ts + 2;
    let mut title_h = pad + text_height(ts + 1) + pad;
    if !opts.subtitle.is_empty() {
        title_h += text_height(ts) + pad / 2;
    }
    let legend_w = ((width as f64 * 0.26) as usize).clamp(190, 480);
    let avail_w = width - legend_w - 3 * pad;
    let margin = 0.04 * bw.max(bh);
    let (bw, bh) = (bw + 2.0 * margin, bh + 2.0 * margin);
    let max_h = (2 * width).saturating_sub(title_h + 2 * pad).max(100);
    let scale = (avail_w as f64 / bw).min(max_h as f64 / bh);
    let mw = ((bw * scale).round() as usize).clamp(1, avail_w);
    let mh = ((bh * scale).round() as usize).clamp(1, max_h);
    Layout {
        width,
        height: 0,
        title_h,
        map: [pad, title_h + pad, mw, mh],
        legend_x: width - legend_w - pad,
        legend_w,
        scale,
        // Centre the ROI in the map window.
        left_m: left - margin - (mw as f64 / scale - bw) / 2.0,
        top_m: top + margin + (mh as f64 / scale - bh) / 2.0,
        ts,
        pad,
    }
}

fn title_bar(c: &mut Canvas, lay: &Layout, opts: &RenderOptions) {
    c.fill_rect(0, 0, lay.width as i64, lay.title_h as i64, TITLE_BG);
    let avail = lay.width - 2 * lay.pad;
    let fit = |s: &str, want: usize| {
        (1..=want)
            .rev()
            .find(|&k| text_width(s, k) <= avail)
            .unwrap_or(1)
    };
    let ts = fit(&opts.title, lay.ts + 1);
    draw_text(
        c,
        lay.pad as i64,
        lay.pad as i64,
        &opts.title,
        ts,
        WHITE,
        None,
    );
    if !opts.subtitle.is_empty() {
        let ss = fit(&opts.subtitle, lay.ts);
        let y = lay.pad + text_height(lay.ts + 1) + lay.pad / 2;
        draw_text(
            c,
            lay.pad as i64,
            y as i64,
            &opts.subtitle,
            ss,
            [205, 215, 225, 255],
            None,
        );
    }
}

fn scale_bar(c: &mut Canvas, lay: &Layout) {
    let ts = lay.ts;
    let map_w_m = lay.map[2] as f64 / lay.scale;
    let len_m = nice_floor(map_w_m / 5.0);
    let len_px = len_m * lay.scale;
    let label = if len_m >= 1000.0 {
        format!("{} km", len_m / 1000.0)
    } else {
        format!("{len_m} m")
    };
    let bar_h = 3 * ts as i64 + 2;
    let (x0, y0) = (
        lay.pad as i64 + 4,
        lay.map[3] as i64 - lay.pad as i64 - bar_h - 4,
    );
    let lx = len_px.round() as i64;
    let box_w = lx.max(text_width(&label, ts) as i64) + 12;
    let box_h = bar_h + text_height(ts) as i64 + 14;
    c.fill_rect(
        x0 - 6,
        y0 - text_height(ts) as i64 - 10,
        box_w,
        box_h,
        [255, 255, 255, 200],
    );
    c.fill_rect(x0, y0, lx, bar_h, INK);
    c.fill_rect(x0 + lx / 2, y0 + 1, lx - lx / 2 - 1, bar_h - 2, WHITE);
    draw_text(
        c,
        x0,
        y0 - text_height(ts) as i64 - 4,
        &label,
        ts,
        INK,
        None,
    );
}

fn north_arrow(c: &mut Canvas, lay: &Layout) {
    let ts = lay.ts as f64;
    let (cx, top) = (
        lay.map[2] as f64 - lay.pad as f64 - 10.0 * ts,
        lay.pad as f64 + 2.0,
    );
    let h = 16.0 * ts;
    let label_h = text_height(lay.ts) as f64 + 3.0;
    let tip = [cx, top + label_h];
    let left = [cx - 6.0 * ts, top + label_h + h];
    let right = [cx + 6.0 * ts, top + label_h + h];
    let notch = [cx, top + label_h + h * 0.72];
    c.fill_polygon(&[vec![tip, right, notch, left]], [255, 255, 255, 220]);
    c.fill_polygon(&[vec![tip, notch, left]], INK);
    c.polyline(&[tip, right, notch, left, tip], 1.2, INK);
    let w = text_width("N", lay.ts) as i64;
    draw_text(
        c,
        cx as i64 - w / 2,
        top as i64,
        "N",
        lay.ts,
        INK,
        Some([255, 255, 255, 230]),
    );
}

/// A symbol in a legend row.
enum Symbol {
    Fill(Rgba),
    Line(Rgba),
    Dashed,
    /// A cell boundary.
    Dotted,
    Gate,
    Start,
    End,
}

/// Legend drawing cursor; with no canvas it only measures.
struct Pen<'c> {
    c: Option<&'c mut Canvas>,
    x: i64,
    y: i64,
    w: i64,
    ts: usize,
}

impl Pen<'_> {
    fn text(&mut self, dx: i64, s: &str, colour: Rgba) {
        let avail = (self.w - dx).max(8) as usize;
        let k = (1..=self.ts)
            .rev()
            .find(|&k| text_width(s, k) <= avail)
            .unwrap_or(1);
        if let Some(c) = self.c.as_deref_mut() {
            draw_text(c, self.x + dx, self.y, s, k, colour, None);
        }
    }
    fn heading(&mut self, s: &str) {
        self.y += 4;
        self.text(0, s, INK);
        self.y += text_height(self.ts) as i64 + 6;
    }
    fn bar(&mut self, f: &dyn Fn(f64) -> Rgba, lo: f64, hi: f64) {
        let bh = 7 * self.ts as i64;
        let bw = self.w - 8 * self.ts as i64;
        let x0 = self.x + 4 * self.ts as i64;
        let th = text_height(self.ts) as i64;
        if let Some(c) = self.c.as_deref_mut() {
            for i in 0..bw {
                let t = (i as f64 + 0.5) / bw as f64;
                c.fill_rect(x0 + i, self.y, 1, bh, f(t));
            }
            c.stroke_rect(x0 - 1, self.y - 1, bw + 2, bh + 2, 1, INK);
            // Fewer ticks until the labels have room.
            let label_w = text_width(&fmt_tick(hi, lo, hi), self.ts) as f64 + 8.0;
            let n = (1..=5)
                .rev()
                .find(|&n| {
                    let t = ticks(lo, hi, n);
                    t.len() < 2 || (t[1] - t[0]) / (hi - lo) * bw as f64 >= label_w
                })
                .unwrap_or(1);
            for v in ticks(lo, hi, n) {
                let xt = x0 + ((v - lo) / (hi - lo) * bw as f64).round() as i64;
                c.fill_rect(xt, self.y + bh, 1, 4, INK);
                let s = fmt_tick(v, lo, hi);
                let tw = text_width(&s, self.ts) as i64;
                let xl = (xt - tw / 2).clamp(self.x, self.x + self.w - tw);
                draw_text(c, xl, self.y + bh + 6, &s, self.ts, INK, None);
            }
        }
        self.y += bh + 6 + th + 8;
    }
    fn row(&mut self, sym: Symbol, label: &str) {
        let ts = self.ts as i64;
        let th = text_height(self.ts) as i64;
        let sw = 12 * ts;
        let (x, y) = (self.x, self.y);
        let mid = (y + th / 2) as f64;
        if let Some(c) = self.c.as_deref_mut() {
            let (a, b) = ([x as f64 + 1.0, mid], [(x + sw) as f64 - 1.0, mid]);
            match sym {
                Symbol::Fill(col) => {
                    c.fill_rect(x, y, sw, th, col);
                    c.stroke_rect(x, y, sw, th, 1, [90, 90, 90, 255]);
                }
                Symbol::Line(col) => c.line(a, b, 2.5, col),
                Symbol::Dashed => c.dashed_polyline(&[a, b], 2.0, 7.0, 5.0, TRANSIT),
                Symbol::Dotted => c.dashed_polyline(&[a, b], 1.5, 3.0, 3.0, INK),
                Symbol::Gate => {
                    c.line(a, b, 7.0, INK);
                    c.line(a, b, 4.0, GATE);
                }
                Symbol::Start => triangle(c, [(x + sw / 2) as f64, mid], 5.0 * ts as f64),
                Symbol::End => square(c, [(x + sw / 2) as f64, mid], 4.0 * ts as f64),
            }
        }
        self.text(sw + 6 * ts, label, INK);
        self.y += th + 4 * ts + 2;
    }
}

/// Draws (or, with no canvas, measures) the legend panel; returns its height.
fn legend(c: Option<&mut Canvas>, lay: &Layout, info: &LegendInfo) -> usize {
    let inner = 4 * lay.ts as i64 + 4;
    let (x0, y0) = (lay.legend_x as i64, lay.map[1] as i64);
    let draw = c.is_some();
    let mut pen = Pen {
        c,
        x: x0 + inner,
        y: y0 + inner,
        w: lay.legend_w as i64 - 2 * inner,
        ts: lay.ts,
    };
    if let Some((lo, hi)) = info.aperture_range.filter(|_| info.opts.show_path) {
        pen.heading("Aperture (deg)");
        if info.single_aperture {
            // One setting: a bar would invent a range.
            let ap = (lo + hi) / 2.0;
            pen.row(
                Symbol::Line(aperture_colour(ap, lo, hi)),
                &format!("all legs {ap:.1}°"),
            );
        } else {
            pen.bar(&|t| aperture_colour(lo + t * (hi - lo), lo, hi), lo, hi);
        }
    }
    let (dlo, dhi) = info.depth_range;
    pen.heading("Depth (m)");
    pen.bar(&bathy, dlo, dhi);
    if info.opts.show_regions && !info.plan.regions.is_empty() {
        pen.heading("Regions");
        const MAX_ROWS: usize = 12;
        let mut clamped = false;
        for r in info.plan.regions.iter().take(MAX_ROWS) {
            clamped |= r.clamped;
            let swatch = over(bathy(0.5), with_alpha(region(r.id), 110), 1.0);
            let mark = if r.clamped { "!" } else { "" };
            pen.row(
                Symbol::Fill(swatch),
                &format!(
                    "R{} {:.1} m {:.1}°{mark}",
                    r.id, r.depth_mean_m, r.aperture_deg
                ),
            );
        }
        if info.plan.regions.len() > MAX_ROWS {
            pen.text(
                0,
                &format!("… {} more", info.plan.regions.len() - MAX_ROWS),
                INK,
            );
            pen.y += text_height(lay.ts) as i64 + 6;
        }
        if clamped {
            pen.text(0, "! at aperture limit,", [160, 30, 30, 255]);
            pen.y += text_height(lay.ts) as i64 + 2;
            // mdnuc+ sizes the faces of such regions for their real swath.
            let note = if info.plan.config.planner == crate::config::Planner::MdnucPlus {
                "  swath < W: finer faces"
            } else {
                "  swath < W: gaps"
            };
            pen.text(0, note, [160, 30, 30, 255]);
            pen.y += text_height(lay.ts) as i64 + 6;
        }
    }
    if info.has_cells {
        pen.heading("Cells (line heading)");
        const MAX_ROWS: usize = 12;
        let cells = &info.plan.cells.cells;
        for (i, c) in cells.iter().enumerate().take(MAX_ROWS) {
            pen.text(
                0,
                &format!(
                    "C{} {:.0}°, {} lines",
                    i + 1,
                    c.heading_deg.rem_euclid(180.0),
                    c.lines
                ),
                INK,
            );
            pen.y += text_height(lay.ts) as i64 + 4;
        }
        if cells.len() > MAX_ROWS {
            pen.text(0, &format!("… {} more", cells.len() - MAX_ROWS), INK);
            pen.y += text_height(lay.ts) as i64 + 4;
        }
        pen.y += 2;
    }
    pen.heading("Symbols");
    if info.opts.show_path {
        if info.aperture_range.is_some() && info.sorties.is_empty() {
            pen.row(Symbol::Line(viridis(0.6)), "survey leg");
        }
        for &(v, n) in info.sorties.iter().take(10) {
            pen.row(
                Symbol::Line(region(v - 1)),
                &format!(
                    "vessel {v}: {n} sortie{} (shades)",
                    if n == 1 { "" } else { "s" }
                ),
            );
        }
        if info.has_crosslines {
            pen.row(Symbol::Line(CROSSLINE), "crossline");
        }
        if info.has_transit {
            pen.row(Symbol::Dashed, "transit");
        }
        if info.has_runs {
            pen.row(Symbol::Line(RUN_IN), "run-in / run-out");
        }
        pen.row(Symbol::Start, "start");
        pen.row(Symbol::End, "end");
    }
    if info.has_gates {
        pen.row(Symbol::Gate, "gate");
    }
    if info.has_cells {
        pen.row(Symbol::Dotted, "cell boundary");
    }
    pen.row(Symbol::Line(INK), "survey area (ROI)");
    if !info.opts.no_go.is_empty() {
        pen.row(
            Symbol::Fill(over(WHITE, with_alpha(NOGO, 110), 1.0)),
            "no-go area",
        );
    }
    if info.has_land {
        pen.row(Symbol::Fill(LAND), "land / no data");
    }
    if info.coverage {
        pen.row(Symbol::Fill(GAP), "coverage gap");
        pen.row(
            Symbol::Fill(over(WHITE, with_alpha(OVERLAP, 95), 1.0)),
            "overlap, 2+ passes",
        );
    }
    let h = (pen.y - y0 + inner) as usize;
    if draw {
        if let Some(c) = pen.c {
            c.stroke_rect(
                x0,
                y0,
                lay.legend_w as i64,
                h as i64,
                1,
                [150, 150, 150, 255],
            );
        }
    }
    h
}

#[cfg(test)]
mod tests;
