use super::*;
use crate::config::sensor::SensorConfig;
use crate::config::Banding;
use crate::config::PlanConfig;
use crate::config::Planner;
use crate::input::depth::ValueConvention;
use crate::input::raster::{GeoTransform, Raster};
use crate::planners::plan_area;
use crate::progress::NoProgress;
use geo::{Contains, LineString, Point, Polygon};

/// Two depth bands: a shelf in the west (~6–9 m) dropping to a basin in
/// the east (~20–26 m), gentle swell on both, and an optional island
/// (no data) in the basin. `n`×`n` cells of `cell` metres.
fn two_band(n: usize, cell: f64, island: bool) -> DepthModel {
    let side = n as f64 * cell;
    let mut values = Vec::with_capacity(n * n);
    for r in 0..n {
        for c in 0..n {
            let (x, y) = ((c as f64 + 0.5) * cell, side - (r as f64 + 0.5) * cell);
            let t = ((x - 0.45 * side) / (0.06 * side)).tanh() * 0.5 + 0.5;
            let swell = 1.5 * (x / side * 9.0).sin() * (y / side * 7.0).cos();
            let mut d = 7.0 + 16.0 * t + swell + 2.0 * (y / side);
            let (ix, iy) = (x - 0.72 * side, y - 0.62 * side);
            if island && ix.hypot(iy * 1.4) < 0.07 * side {
                d = f64::NAN;
            }
            values.push(d as f32);
        }
    }
    let r = Raster {
        width: n,
        height: n,
        transform: GeoTransform {
            x0: 430_000.0,
            y0: 4_650_000.0,
            dx: cell,
            dy: cell,
        },
        epsg: Some(32631),
        values,
    };
    DepthModel::from_raster(&r, ValueConvention::Depth).unwrap()
}

/// An irregular ROI inside the grid, with a hole round the island.
fn roi(d: &DepthModel, island: bool) -> MultiPolygon<f64> {
    let b = d.bounds();
    let (w, h) = (b[2] - b[0], b[3] - b[1]);
    let at = |u: f64, v: f64| (b[0] + u * w, b[1] + v * h);
    let outer = LineString::from(vec![
        at(0.05, 0.08),
        at(0.60, 0.04),
        at(0.95, 0.12),
        at(0.93, 0.90),
        at(0.55, 0.96),
        at(0.08, 0.88),
        at(0.04, 0.45),
        at(0.05, 0.08),
    ]);
    let holes = if island {
        let (cx, cy) = at(0.72, 0.62);
        let ring: Vec<(f64, f64)> = (0..=24)
            .map(|k| {
                let t = k as f64 / 24.0 * std::f64::consts::TAU;
                (cx + 0.085 * w * t.cos(), cy + 0.085 / 1.4 * h * t.sin())
            })
            .collect();
        vec![LineString::from(ring)]
    } else {
        vec![]
    };
    MultiPolygon(vec![Polygon::new(outer, holes)])
}

fn plan_of(
    d: &DepthModel,
    area: &MultiPolygon<f64>,
    planner: Planner,
    sensor: SensorConfig,
) -> Plan {
    let cfg = PlanConfig {
        planner,
        banding: Banding::Breaks(vec![15.0]),
        sensor,
        ..PlanConfig::default()
    };
    plan_area(d, area, &cfg, &mut NoProgress).unwrap()
}

fn small() -> (DepthModel, MultiPolygon<f64>) {
    let d = two_band(160, 1.0, false);
    let a = roi(&d, false);
    (d, a)
}

fn small_sensor() -> SensorConfig {
    SensorConfig {
        beams: 64,
        resolution_m: 0.25,
        ..SensorConfig::default()
    }
}

fn count(c: &Canvas, rect: Option<[usize; 4]>, colour: Rgba) -> usize {
    let [x0, y0, w, h] = rect.unwrap_or([0, 0, c.w, c.h]);
    (y0..y0 + h)
        .flat_map(|y| (x0..x0 + w).map(move |x| (x, y)))
        .filter(|&(x, y)| c.get(x, y) == colour)
        .count()
}

/// Pass counts over the ROI's bounding box at 1 m, all 1, with an
/// optional 12 × 12 m hole of zeros in the middle.
fn flat_coverage(area: &MultiPolygon<f64>, gap: bool) -> (Vec<u16>, [f64; 2], usize, usize) {
    let bb = area.bounding_rect().unwrap();
    let (w, h) = (bb.width().ceil() as usize, bb.height().ceil() as usize);
    let mut passes = vec![1u16; w * h];
    if gap {
        for r in h / 2 - 6..h / 2 + 6 {
            for c in w / 2 - 6..w / 2 + 6 {
                passes[r * w + c] = 0;
            }
        }
    }
    (passes, [bb.min().x + 0.5, bb.max().y - 0.5], w, h)
}

#[test]
fn output_is_a_png_of_the_requested_width() {
    let (d, a) = small();
    let p = plan_of(&d, &a, Planner::Mdnuc, small_sensor());
    for width in [400u32, 1400] {
        let png = render_plan_png(
            &d,
            &a,
            &p,
            None,
            &RenderOptions {
                width_px: width,
                subtitle: "test".into(),
                ..RenderOptions::default()
            },
        )
        .unwrap();
        let im = decode(&png).unwrap();
        assert_eq!(im.w, width as usize);
        assert!(im.h > 100 && im.h <= 2 * width as usize + 200);
    }
    assert_eq!(
        render_plan_png(
            &d,
            &a,
            &p,
            None,
            &RenderOptions {
                width_px: 10,
                ..Default::default()
            }
        )
        .unwrap_err(),
        RenderError::Width(10)
    );
}

#[test]
fn gap_colour_appears_iff_there_is_a_gap() {
    let (d, a) = small();
    let p = plan_of(&d, &a, Planner::Mdnuc, small_sensor());
    for gap in [false, true] {
        let (passes, o, w, h) = flat_coverage(&a, gap);
        let valid = |_: usize| true;
        let layer = CoverageLayer {
            x0: o[0],
            y0: o[1],
            cell_m: 1.0,
            width: w,
            height: h,
            passes: &passes,
            valid: &valid,
        };
        let (c, lay) = render_canvas(&d, &a, &p, Some(&layer), &RenderOptions::default()).unwrap();
        let n = count(&c, Some(lay.map), GAP);
        if gap {
            // 12 m square at ~7 px/m: thousands of pixels, minus the path.
            assert!(n > 1000, "only {n} gap pixels");
        } else {
            assert_eq!(n, 0);
        }
    }
}

#[test]
fn fine_coverage_cells_still_show_a_single_gap_cell() {
    let (d, a) = small();
    let p = plan_of(&d, &a, Planner::Mdnuc, small_sensor());
    // 0.05 m cells at ~0.5 px per m are far finer than a pixel.
    let bb = a.bounding_rect().unwrap();
    let cell = 0.05;
    let (w, h) = ((bb.width() / cell) as usize, (bb.height() / cell) as usize);
    let mut passes = vec![1u16; w * h];
    passes[(h / 2 + 7) * w + w / 3 + 3] = 0;
    let valid = |_: usize| true;
    let layer = CoverageLayer {
        x0: bb.min().x + cell / 2.0,
        y0: bb.max().y - cell / 2.0,
        cell_m: cell,
        width: w,
        height: h,
        passes: &passes,
        valid: &valid,
    };
    let opts = RenderOptions {
        width_px: 300,
        show_path: false,
        ..Default::default()
    };
    let (c, lay) = render_canvas(&d, &a, &p, Some(&layer), &opts).unwrap();
    assert!(lay.scale < 1.0 / cell);
    assert_eq!(count(&c, Some(lay.map), GAP), 1);
}

#[test]
fn gate_colour_appears_iff_there_are_gates() {
    let (d, a) = small();
    let md = plan_of(&d, &a, Planner::Mdnuc, small_sensor());
    assert!(!md.gates.is_empty(), "two bands give a gate");
    let nuc = plan_of(&d, &a, Planner::Nuc, small_sensor());
    assert!(nuc.gates.is_empty());
    let opts = RenderOptions::default();
    let (c, _) = render_canvas(&d, &a, &md, None, &opts).unwrap();
    assert!(count(&c, None, GATE) > 20);
    let (c, _) = render_canvas(&d, &a, &nuc, None, &opts).unwrap();
    assert_eq!(count(&c, None, GATE), 0);
    let off = RenderOptions {
        show_gates: false,
        ..RenderOptions::default()
    };
    let (c, _) = render_canvas(&d, &a, &md, None, &off).unwrap();
    assert_eq!(count(&c, None, GATE), 0);
}

#[test]
fn text_puts_dark_pixels_where_the_glyph_is() {
    for scale in 1..=3usize {
        let mut c = Canvas::new(60, 60, WHITE);
        draw_text(&mut c, 5, 6, "H", scale, INK, Some(WHITE));
        // Halfway down the line box a row crosses the H's two stems
        // (dark) and the gap between them (light).
        let dark = |x: usize, y: usize| c.get(x, y)[0] < 128;
        let (w, y) = (text_width("H", scale), 6 + text_height(scale) / 2);
        let row: Vec<bool> = (4..6 + w).map(|x| dark(x, y)).collect();
        let stems = row.windows(2).filter(|p| p[0] && !p[1]).count();
        assert_eq!(stems, 2, "scale {scale}: two stems in {row:?}");
        assert!(!dark(5 + w / 2, 7), "scale {scale}: no ink above the H");
    }
    // The halo is there on a dark background.
    let mut c = Canvas::new(40, 40, INK);
    draw_text(&mut c, 5, 6, "H", 2, INK, Some(WHITE));
    assert!(count(&c, None, WHITE) > 20);
}

#[test]
fn side_by_side_tiles_with_gaps() {
    let (d, a) = small();
    let p = plan_of(&d, &a, Planner::Mdnuc, small_sensor());
    let opts = RenderOptions {
        width_px: 300,
        ..Default::default()
    };
    let one = render_plan_png(&d, &a, &p, None, &opts).unwrap();
    let h = decode(&one).unwrap().h;
    let tiled = side_by_side_png(&[one.clone(), one.clone(), one], 2).unwrap();
    let t = decode(&tiled).unwrap();
    assert_eq!((t.w, t.h), (2 * 300 + 8, 2 * h + 8));
    assert_eq!(side_by_side_png(&[], 2).unwrap_err(), RenderError::NoImages);
    assert!(matches!(
        side_by_side_png(&[vec![1, 2, 3]], 1),
        Err(RenderError::Decode { index: 0, .. })
    ));
}

#[test]
fn ticks_are_round() {
    assert_eq!(ticks(3.2, 25.9, 5), vec![5.0, 10.0, 15.0, 20.0, 25.0]);
    assert_eq!(ticks(3.2, 25.9, 3), vec![10.0, 20.0]);
    assert_eq!(nice_ceil(4.54), 5.0);
    assert_eq!(nice_floor(160.0), 100.0);
    assert_eq!(nice_floor(0.3), 0.2);
}

/// Approximate swath coverage for the demo picture: each survey segment
/// stamps cells within the flat-bottom half-swath at the cell's depth;
/// consecutive segments of one leg count as one pass.
fn demo_coverage(
    d: &DepthModel,
    p: &Plan,
    area: &MultiPolygon<f64>,
    cell: f64,
) -> (Vec<u16>, Vec<bool>, [f64; 2], usize, usize) {
    let bb = area.bounding_rect().unwrap();
    let (w, h) = ((bb.width() / cell) as usize, (bb.height() / cell) as usize);
    let o = [bb.min().x + cell / 2.0, bb.max().y - cell / 2.0];
    let mut valid = vec![false; w * h];
    for r in 0..h {
        for c in 0..w {
            let q = [o[0] + c as f64 * cell, o[1] - r as f64 * cell];
            valid[r * w + c] =
                area.contains(&Point::new(q[0], q[1])) && d.sample(q[0], q[1]).is_some();
        }
    }
    let mut passes = vec![0u16; w * h];
    let mut last = vec![u32::MAX; w * h];
    let mut seg = 0u32;
    for (li, l) in p.legs.iter().enumerate().filter(|(_, l)| l.logging) {
        let half_tan = (l.aperture_deg.to_radians() / 2.0).tan();
        let pts: Vec<[f64; 2]> = l
            .points_proj
            .iter()
            .map(|q| d.to_local(q[0], q[1]))
            .collect();
        for s in pts.windows(2) {
            seg += 1;
            let reach = 40.0 * half_tan + cell;
            let (x0, x1) = (s[0][0].min(s[1][0]) - reach, s[0][0].max(s[1][0]) + reach);
            let (y0, y1) = (s[0][1].min(s[1][1]) - reach, s[0][1].max(s[1][1]) + reach);
            let c0 = (((x0 - o[0]) / cell).floor().max(0.0) as usize).min(w);
            let c1 = (((x1 - o[0]) / cell).ceil().max(0.0) as usize).min(w);
            let r0 = (((o[1] - y1) / cell).floor().max(0.0) as usize).min(h);
            let r1 = (((o[1] - y0) / cell).ceil().max(0.0) as usize).min(h);
            let (dx, dy) = (s[1][0] - s[0][0], s[1][1] - s[0][1]);
            let l2 = (dx * dx + dy * dy).max(1e-12);
            for r in r0..r1 {
                for c in c0..c1 {
                    let k = r * w + c;
                    if !valid[k] {
                        continue;
                    }
                    let q = [o[0] + c as f64 * cell, o[1] - r as f64 * cell];
                    let t = (((q[0] - s[0][0]) * dx + (q[1] - s[0][1]) * dy) / l2).clamp(0.0, 1.0);
                    let dist = (q[0] - s[0][0] - t * dx).hypot(q[1] - s[0][1] - t * dy);
                    let depth = d.sample(q[0], q[1]).unwrap_or(0.0);
                    if dist <= depth * half_tan {
                        let id = (li as u32) << 20 | seg;
                        if last[k] == u32::MAX
                            || (last[k] >> 20) != li as u32
                            || seg > (last[k] & 0xfffff) + 3
                        {
                            passes[k] = passes[k].saturating_add(1);
                        }
                        last[k] = id;
                    }
                }
            }
        }
    }
    (passes, valid, o, w, h)
}

/// Renders an MDNUC plan of the two-band scene with coverage to
/// /tmp/render_check.png for a person to look at.
#[test]
#[ignore]
fn render_check() {
    let d = two_band(450, 2.0, true);
    let a = roi(&d, true);
    let sensor = SensorConfig::default(); // 256 beams @ 0.25 m, W = 64 m
    let p = plan_of(&d, &a, Planner::Mdnuc, sensor.clone());
    let (passes, valid, o, w, h) = demo_coverage(&d, &p, &a, 1.0);
    let nvalid = valid.iter().filter(|&&v| v).count();
    let gaps = passes
        .iter()
        .zip(&valid)
        .filter(|(&n, &v)| v && n == 0)
        .count();
    let pct = 100.0 * (1.0 - gaps as f64 / nvalid as f64);
    let is_valid = |k: usize| valid[k];
    let layer = CoverageLayer {
        x0: o[0],
        y0: o[1],
        cell_m: 1.0,
        width: w,
        height: h,
        passes: &passes,
        valid: &is_valid,
    };
    let opts = RenderOptions {
        title: format!("MDNUC — coverage {pct:.1} %"),
        subtitle: format!(
            "{} beams @ {} m, W = {:.0} m, {} regions, {} aperture changes, path {:.1} km",
            sensor.beams,
            sensor.resolution_m,
            p.footprint_width_m,
            p.regions.len(),
            p.aperture_changes,
            p.path_length_m / 1000.0
        ),
        show_mesh: true,
        ..RenderOptions::default()
    };
    let t = std::time::Instant::now();
    let png = render_plan_png(&d, &a, &p, Some(&layer), &opts).unwrap();
    eprintln!("rendered in {:?}, {} bytes", t.elapsed(), png.len());
    std::fs::write("/tmp/render_check.png", &png).unwrap();
    let nuc = plan_of(&d, &a, Planner::Nuc, sensor);
    let o2 = RenderOptions {
        title: "NUC".into(),
        subtitle: String::new(),
        width_px: 700,
        ..opts.clone()
    };
    let o1 = RenderOptions {
        title: "MDNUC".into(),
        subtitle: String::new(),
        width_px: 700,
        ..opts
    };
    let pair = side_by_side_png(
        &[
            render_plan_png(&d, &a, &p, None, &o1).unwrap(),
            render_plan_png(&d, &a, &nuc, None, &o2).unwrap(),
        ],
        2,
    )
    .unwrap();
    std::fs::write("/tmp/render_pair.png", pair).unwrap();
}

/// `cargo test --release -p swathplan-core render_perf -- --ignored`:
/// 2000 × 2000 cells, 10⁵ path vertices, 1400 px.
#[test]
#[ignore]
fn render_perf() {
    let d = two_band(2000, 0.5, true);
    let a = roi(&d, true);
    let mut p = plan_of(&d, &a, Planner::Mdnuc, SensorConfig::default());
    let b = d.bounds();
    let mut pts = Vec::with_capacity(100_000);
    for k in 0..100_000 {
        let t = k as f64 / 100_000.0;
        let x = b[0] + 100.0 + (b[2] - b[0] - 200.0) * t;
        let y = (b[1] + b[3]) / 2.0 + 300.0 * (t * 400.0).sin();
        pts.push(d.to_projected([x, y]));
    }
    p.legs.truncate(1);
    p.legs[0].points_proj = pts;
    let bb = a.bounding_rect().unwrap();
    let cell = 0.25;
    let (w, h) = ((bb.width() / cell) as usize, (bb.height() / cell) as usize);
    let mut passes = vec![1u16; w * h];
    for v in passes.iter_mut().step_by(977) {
        *v = 0;
    }
    let valid = |_: usize| true;
    let layer = CoverageLayer {
        x0: bb.min().x,
        y0: bb.max().y,
        cell_m: cell,
        width: w,
        height: h,
        passes: &passes,
        valid: &valid,
    };
    let t = std::time::Instant::now();
    let png = render_plan_png(&d, &a, &p, None, &RenderOptions::default()).unwrap();
    let plain = t.elapsed();
    let t = std::time::Instant::now();
    let png2 = render_plan_png(
        &d,
        &a,
        &p,
        Some(&layer),
        &RenderOptions {
            show_mesh: true,
            ..Default::default()
        },
    )
    .unwrap();
    let with_cov = t.elapsed();
    eprintln!(
        "plain {plain:?} ({} B); mesh + {}×{} coverage {with_cov:?} ({} B)",
        png.len(),
        w,
        h,
        png2.len()
    );
    assert!(plain.as_secs_f64() < 1.0);
}

#[test]
fn no_go_areas_are_drawn_red_inside_and_nowhere_else() {
    let (d, a) = small();
    let p = plan_of(&d, &a, Planner::Mdnuc, small_sensor());
    let bb = a.bounding_rect().unwrap();
    let c = bb.center();
    let sq = geo::Rect::new(
        geo::coord! { x: c.x - 6.0, y: c.y - 6.0 },
        geo::coord! { x: c.x + 6.0, y: c.y + 6.0 },
    )
    .to_polygon();
    let base = RenderOptions {
        show_path: false,
        show_regions: false,
        show_gates: false,
        ..RenderOptions::default()
    };
    let with = RenderOptions {
        no_go: vec![MultiPolygon(vec![sq])],
        ..base.clone()
    };
    let (plain, lay) = render_canvas(&d, &a, &p, None, &base).unwrap();
    let (drawn, _) = render_canvas(&d, &a, &p, None, &with).unwrap();
    let at = |cv: &Canvas, q: [f64; 2]| {
        let [x, y] = lay.px(q);
        cv.get(lay.map[0] + x as usize, lay.map[1] + y as usize)
    };
    let red = |c: Rgba| c[0] as i32 - c[2] as i32;
    let inside = [c.x + 2.3, c.y - 1.7];
    assert!(
        red(at(&drawn, inside)) > red(at(&plain, inside)) + 40,
        "{:?} vs {:?}",
        at(&drawn, inside),
        at(&plain, inside)
    );
    let outside = [c.x + 15.0, c.y + 15.0];
    assert_eq!(at(&drawn, outside), at(&plain, outside));
}
