//! The safety check (`safety::SafeWater`) on small random seabeds, no-go
//! rectangles and polylines: it must not panic, a polyline the planning
//! side accepts (`clear`, `water`) must pass `check_polyline` (the planning
//! side is the stricter: within 5 mm of a cell edge or centre line it takes
//! the worst of both sides), and a polyline the check passes must be on
//! charted water at least the minimum depth deep and outside the no-go
//! area at every point of an independent resampling (every eighth of a
//! cell, bilinear on `DepthModel::sample`).
#![no_main]
use geo::{Contains, LineString, MultiPolygon, Point, Polygon};
use libfuzzer_sys::fuzz_target;
use swathplan_core::input::depth::{DepthModel, ValueConvention};
use swathplan_core::input::raster::{GeoTransform, Raster};
use swathplan_core::safety::{NoGo, SafeWater};

fuzz_target!(|data: &[u8]| {
    if data.len() < 8 {
        return;
    }
    let (w, h) = (2 + usize::from(data[0] % 14), 2 + usize::from(data[1] % 14));
    let min_depth = f64::from(data[2] % 8);
    let clearance = f64::from(data[3] % 4) * 0.5;
    let rest = &data[8..];
    if rest.len() < w * h {
        return;
    }
    // 0 = no data; otherwise depth 0.5–31.5 m.
    let values: Vec<f32> = rest[..w * h]
        .iter()
        .map(|&b| if b < 32 { f32::NAN } else { f32::from(b % 64) * 0.5 + 0.5 })
        .collect();
    let raster = Raster {
        width: w,
        height: h,
        transform: GeoTransform { x0: 500_000.0, y0: 4_600_000.0 + h as f64, dx: 1.0, dy: 1.0 },
        epsg: Some(32631),
        values,
    };
    let Ok(depth) = DepthModel::from_raster(&raster, ValueConvention::Depth) else {
        return;
    };
    let o = depth.to_local(500_000.0, 4_600_000.0);
    let coord = |b: u8, n: usize| f64::from(b) / 255.0 * (n as f64 + 2.0) - 1.0;
    let (x0, y0) = (o[0] + coord(data[4], w), o[1] + coord(data[5], h));
    let (nw, nh) = (1.0 + f64::from(data[6] % 8), 1.0 + f64::from(data[7] % 8));
    let area = MultiPolygon(vec![Polygon::new(
        LineString::from(vec![(x0, y0), (x0 + nw, y0), (x0 + nw, y0 + nh), (x0, y0 + nh), (x0, y0)]),
        vec![],
    )]);
    let nogo = NoGo { name: "fuzz".into(), area: area.clone() };
    let water = SafeWater::new(&depth, min_depth, 0.0, vec![nogo], clearance);
    let pts: Vec<[f64; 2]> = rest[w * h..]
        .chunks_exact(2)
        .take(16)
        .map(|c| [o[0] + coord(c[0], w), o[1] + coord(c[1], h)])
        .collect();
    if pts.is_empty() {
        return;
    }
    let mut report = water.report();
    let checked = water.check_polyline(&pts, "mission segment", 1, &mut report);
    let all_clear = pts.windows(2).all(|s| water.clear(s[0], s[1]))
        && (pts.len() > 1 || water.water(pts[0]));
    assert!(!all_clear || checked.is_ok(), "clear but refused by the check: {pts:?}");
    if checked.is_err() {
        return;
    }
    let step = 0.125;
    for s in pts.windows(2) {
        let len = (s[1][0] - s[0][0]).hypot(s[1][1] - s[0][1]);
        let k = (len / step).ceil().max(1.0) as usize;
        for i in 0..=k {
            let t = i as f64 / k as f64;
            let p = [s[0][0] + t * (s[1][0] - s[0][0]), s[0][1] + t * (s[1][1] - s[0][1])];
            // A nanometre of slack: the check passes water exactly at the
            // minimum depth, which the resampling's bilinear weights can
            // round to 1e-15 m below it (fuzz/regressions/
            // safety-exactly-minimum-depth-rounds-below.bin).
            let z = depth.sample(p[0], p[1]);
            assert!(z.is_some_and(|z| z >= min_depth - 1e-9), "{p:?}: depth {z:?} < {min_depth}");
            assert!(!area.contains(&Point::new(p[0], p[1])), "{p:?} inside the no-go area");
        }
    }
});
