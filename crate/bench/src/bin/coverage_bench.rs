//! Coverage benchmark: a synthetic ~1.8 km² survey area with a smooth
//! 17–33 m seabed and a lawnmower of 120° lines, evaluated at several
//! resolutions and area sizes.
//!
//! `cargo run --release -p swathplan-bench --bin coverage_bench [-- --quick]`
//!
//! Reports the best wall time of three runs and peak resident memory
//! (VmHWM, reset through /proc/self/clear_refs before each run; "run MB" is
//! the rise over the resident set at the start of the run) per case, the sounding rate, and
//! how time grows with area and resolution. Single-threaded.

use geo::{LineString, MultiPolygon, Polygon};
use std::time::Instant;
use swathplan_core::config::Planner;
use swathplan_core::coverage::{evaluate, Coverage, CoverageConfig};
use swathplan_core::input::depth::{DepthModel, ValueConvention};
use swathplan_core::input::raster::{GeoTransform, Raster};
use swathplan_core::route::legs::Leg;

const SIDE_M: f64 = 1342.0; // 1342² m² ≈ 1.8 km²
const APERTURE_DEG: f64 = 120.0;

fn depth_model() -> DepthModel {
    // 1 m depth cells over the area plus a 60 m margin.
    let n = (SIDE_M + 120.0) as usize;
    let t = GeoTransform {
        x0: 400_000.0,
        y0: 4_500_000.0,
        dx: 1.0,
        dy: 1.0,
    };
    let mut values = Vec::with_capacity(n * n);
    for r in 0..n {
        for c in 0..n {
            let (x, y) = (c as f64, r as f64);
            values.push(
                (25.0 + 6.0 * (x / 190.0).sin() * (y / 230.0).cos() + 0.0015 * (x - 700.0)) as f32,
            );
        }
    }
    let raster = Raster {
        width: n,
        height: n,
        transform: t,
        epsg: Some(32631),
        values,
    };
    DepthModel::from_raster(&raster, ValueConvention::Depth).expect("synthetic depth")
}

/// Square ROI of side `side` centred on the model, local coordinates.
fn roi(side: f64) -> MultiPolygon<f64> {
    let h = side / 2.0;
    let ring = LineString::from(vec![(-h, -h), (h, -h), (h, h), (-h, h)]);
    MultiPolygon(vec![Polygon::new(ring, vec![])])
}

/// North–south lines `spacing` apart over the full area, joined by
/// non-logging turns.
fn lawnmower(depth: &DepthModel, spacing: f64) -> Vec<Leg> {
    let h = SIDE_M / 2.0;
    let mut legs = Vec::new();
    let mut x = -h + spacing / 2.0;
    let mut north = true;
    let mut prev_end: Option<[f64; 2]> = None;
    let mk = |id: u32, pts: Vec<[f64; 2]>, logging: bool| Leg {
        leg_id: id,
        planner: Planner::Bf,
        region: None,
        aperture_deg: APERTURE_DEG,
        swath_m: spacing,
        depth_min_m: 0.0,
        depth_mean_m: 0.0,
        depth_max_m: 0.0,
        length_m: 0.0,
        heading_deg: 0.0,
        speed_ms: 2.5,
        duration_s: 0.0,
        logging,
        kind: swathplan_core::route::legs::LegKind::plain(logging),
        sortie: None,
        points_proj: pts.into_iter().map(|p| depth.to_projected(p)).collect(),
    };
    while x < h {
        let (a, b) = if north {
            ([x, -h - 20.0], [x, h + 20.0])
        } else {
            ([x, h + 20.0], [x, -h - 20.0])
        };
        if let Some(e) = prev_end {
            legs.push(mk(legs.len() as u32 + 1, vec![e, a], false));
        }
        legs.push(mk(legs.len() as u32 + 1, vec![a, b], true));
        prev_end = Some(b);
        north = !north;
        x += spacing;
    }
    legs
}

fn status_kb(key: &str) -> u64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    s.lines()
        .find(|l| l.starts_with(key))
        .and_then(|l| l.split_whitespace().nth(1))
        .and_then(|v| v.parse().ok())
        .unwrap_or(0)
}

struct Case {
    secs: f64,
    peak_mb: f64,
    base_mb: f64,
    cov: Coverage,
}

/// Best wall time of `REPEATS` runs (the machine is shared); peak memory of
/// the last.
fn run(depth: &DepthModel, roi: &MultiPolygon<f64>, legs: &[Leg], cfg: &CoverageConfig) -> Case {
    let mut best = run_once(depth, roi, legs, cfg);
    let repeats = if best.cov.grid.width * best.cov.grid.height > 100_000_000 {
        1
    } else {
        REPEATS
    };
    for _ in 1..repeats {
        let secs = best.secs;
        drop(best);
        best = run_once(depth, roi, legs, cfg);
        best.secs = best.secs.min(secs);
    }
    best
}

const REPEATS: usize = 3;

fn run_once(
    depth: &DepthModel,
    roi: &MultiPolygon<f64>,
    legs: &[Leg],
    cfg: &CoverageConfig,
) -> Case {
    // Reset the peak RSS to the current RSS (Linux ≥ 4.0).
    let _ = std::fs::write("/proc/self/clear_refs", "5");
    let base_mb = status_kb("VmRSS:") as f64 / 1024.0;
    let t = Instant::now();
    let cov = evaluate(depth, roi, legs, cfg, &mut |_| true).expect("coverage");
    let secs = t.elapsed().as_secs_f64();
    let peak_mb = status_kb("VmHWM:") as f64 / 1024.0;
    Case {
        secs,
        peak_mb,
        base_mb,
        cov,
    }
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let t = Instant::now();
    let depth = depth_model();
    println!(
        "depth model {}×{} at 1 m, {:.1}–{:.1} m, built in {:.2} s",
        depth.width,
        depth.height,
        depth.stats.min_m,
        depth.stats.max_m,
        t.elapsed().as_secs_f64()
    );
    // Line spacing: the flat swath at the shallowest depth, so no gaps.
    let spacing = 2.0 * depth.stats.min_m * (APERTURE_DEG / 2.0f64).to_radians().tan();
    let legs = lawnmower(&depth, spacing);
    let logging = legs.iter().filter(|l| l.logging).count();
    println!(
        "lawnmower: {logging} lines {spacing:.1} m apart, {} legs\n",
        legs.len()
    );

    let full = roi(SIDE_M);
    let swath = |res: f64| CoverageConfig {
        resolution_m: res,
        sounding: false,
        ..Default::default()
    };
    println!(
        "{:<34} {:>11} {:>8} {:>9} {:>9} {:>8} {:>8}",
        "case", "cells", "time s", "peak MB", "run MB", "cov %", "ovl %"
    );
    let show = |name: &str, c: &Case| {
        let g = c.cov.grid;
        println!(
            "{:<34} {:>11} {:>8.3} {:>9.1} {:>9.1} {:>8.2} {:>8.2}",
            name,
            g.width * g.height,
            c.secs,
            c.peak_mb,
            c.peak_mb - c.base_mb,
            c.cov.stats.coverage_pct,
            c.cov.stats.overlap_pct
        );
    };

    // Resolution scaling, full area, swath only.
    let mut by_res = Vec::new();
    let resolutions: &[f64] = if quick {
        &[1.0, 0.5, 0.25]
    } else {
        &[1.0, 0.5, 0.25, 0.1]
    };
    for &res in resolutions {
        let c = run(&depth, &full, &legs, &swath(res));
        show(&format!("swath {res} m, 1.8 km²"), &c);
        by_res.push((res, c.secs, c.cov.grid.width * c.cov.grid.height));
    }
    // Area scaling at 25 cm.
    let mut by_area = Vec::new();
    for frac in [0.25, 0.5, 1.0] {
        let side = SIDE_M * f64::sqrt(frac);
        let c = run(&depth, &roi(side), &legs, &swath(0.25));
        show(&format!("swath 0.25 m, {:.2} km²", side * side / 1e6), &c);
        by_area.push((side * side, c.secs));
    }

    // Sounding coverage: time of (swath + sounding) − swath at the same
    // resolution gives the sounding part.
    println!();
    for beams in [256usize, 512] {
        let base_secs = run(&depth, &full, &legs, &swath(0.25)).secs;
        let cfg = CoverageConfig {
            resolution_m: 0.25,
            beams,
            sounding: true,
            ..Default::default()
        };
        let c = run(&depth, &full, &legs, &cfg);
        show(&format!("swath+sounding 0.25 m, {beams} beams"), &c);
        let st = c.cov.stats;
        let dt = (c.secs - base_secs).max(1e-9);
        println!(
            "  {} pings, {} soundings in {:.3} s → {:.1} M soundings/s; sounding coverage {:.2} %, {:.2} soundings/cell",
            st.pings,
            st.soundings,
            dt,
            st.soundings as f64 / dt / 1e6,
            st.sounding_coverage_pct,
            st.soundings_per_cell
        );
    }

    println!("\nscaling (time ratio vs cell ratio):");
    for w in by_res.windows(2) {
        let ((r0, t0, n0), (r1, t1, n1)) = (w[0], w[1]);
        println!(
            "  {r0} m → {r1} m: cells ×{:.2}, time ×{:.2}",
            n1 as f64 / n0 as f64,
            t1 / t0
        );
    }
    for w in by_area.windows(2) {
        let ((a0, t0), (a1, t1)) = (w[0], w[1]);
        println!(
            "  area {:.2} → {:.2} km²: ×{:.2}, time ×{:.2}",
            a0 / 1e6,
            a1 / 1e6,
            a1 / a0,
            t1 / t0
        );
    }
}
