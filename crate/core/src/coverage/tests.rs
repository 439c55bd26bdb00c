use super::grid::{grid_over, valid_cells};
use super::soundings::fan_tans;
use super::swath::{
    fans_meet, fill_band, strips, swath_fans, Fan, FanCast, StripBuilder, Strips, STRIP_FANS,
    UNION_STRIP_FANS,
};
use super::track::SplitMix64;
use super::*;
use crate::config::Planner;
use crate::geom::mask::{for_each_span_ring_by_edge, GridSpec, RowCrossings};
use crate::input::depth::ValueConvention;
use crate::input::raster::{GeoTransform, Raster};
use crate::seabed::{Cast, Seabed};
use geo::{LineString, Polygon};
use std::f64::consts::FRAC_1_SQRT_2;

/// A 1 m grid, 240 × 240 cells, depth `f(x, y)` in local coordinates
/// (the local origin is the raster centre, so local x, y ∈ [−120, 120]).
fn model(f: impl Fn(f64, f64) -> f64) -> DepthModel {
    let (w, h) = (240, 240);
    let t = GeoTransform {
        x0: 500_000.0,
        y0: 4_600_000.0,
        dx: 1.0,
        dy: 1.0,
    };
    let values = (0..w * h)
        .map(|i| {
            let (c, r) = (i % w, i / w);
            let (x, y) = ((c as f64 + 0.5) - 120.0, 120.0 - (r as f64 + 0.5));
            f(x, y) as f32
        })
        .collect();
    let raster = Raster {
        width: w,
        height: h,
        transform: t,
        epsg: Some(32631),
        values,
    };
    DepthModel::from_raster(&raster, ValueConvention::Depth).unwrap()
}

fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> MultiPolygon<f64> {
    let ring = LineString::from(vec![(x0, y0), (x1, y0), (x1, y1), (x0, y1)]);
    MultiPolygon(vec![Polygon::new(ring, vec![])])
}

fn leg(depth: &DepthModel, id: u32, aperture_deg: f64, pts_local: &[[f64; 2]]) -> Leg {
    Leg {
        leg_id: id,
        planner: Planner::Bf,
        region: None,
        aperture_deg,
        swath_m: 0.0,
        depth_min_m: 0.0,
        depth_mean_m: 0.0,
        depth_max_m: 0.0,
        length_m: 0.0,
        heading_deg: 0.0,
        speed_ms: 2.0,
        duration_s: 0.0,
        logging: true,
        kind: crate::route::path::LegKind::Survey,
        sortie: None,
        points_proj: pts_local.iter().map(|&p| depth.to_projected(p)).collect(),
    }
}

fn cfg(res: f64) -> CoverageConfig {
    CoverageConfig {
        resolution_m: res,
        sounding: false,
        ..Default::default()
    }
}

fn run(
    depth: &DepthModel,
    roi: &MultiPolygon<f64>,
    legs: &[Leg],
    cfg: &CoverageConfig,
) -> Coverage {
    let cov = evaluate(depth, roi, legs, cfg, &mut |f| {
        assert!((0.0..=1.0).contains(&f));
        true
    })
    .unwrap();
    sanity_check(&cov);
    cov
}

/// Every fan of `legs` (spaced `r/2`, the evaluation's), in track order.
fn cast_fans(depth: &DepthModel, legs: &[Leg], cfg: &CoverageConfig) -> Vec<Fan> {
    let track = Track::build(depth, legs).unwrap();
    let caster = Caster::new(depth, cfg.draft_m, cfg.tide_m, cfg.resolution_m);
    let terr = TrackError::new(&track, cfg).unwrap();
    let fc = FanCast {
        track: &track,
        legs,
        caster: &caster,
        terr: &terr,
        ds_max: cfg.resolution_m / 2.0,
    };
    let mut noop = |_: f64| true;
    let mut stage = Stage {
        progress: &mut noop,
        from: 0.0,
        span: 1.0,
        last: -1.0,
    };
    swath_fans(&fc, &mut stage, &|_, _| true).unwrap().0
}

/// Invariants of a result: passes only on valid cells, stats agree.
fn sanity_check(cov: &Coverage) {
    let n = cov.grid.cells().unwrap();
    assert_eq!(cov.passes.len(), n);
    assert_eq!(cov.valid.len(), n);
    let mut covered = 0;
    for (i, &p) in cov.passes.to_vec().iter().enumerate() {
        assert!(p == 0 || cov.valid.get(i), "passes on invalid cell {i}");
        covered += (p > 0) as u64;
        assert!(!cov.sounded.get(i) || cov.valid.get(i));
    }
    let st = cov.stats;
    assert_eq!(st.valid_cells, cov.valid.count_ones());
    assert!((st.coverage_pct - 100.0 * covered as f64 / st.valid_cells as f64).abs() < 1e-9);
    assert!(st.overlap_pct <= st.coverage_pct && st.coverage_pct <= 100.0);
}

/// Columns covered in row `row`, as local x of the first and last centre.
fn covered_x(cov: &Coverage, row: usize) -> (f64, f64, usize) {
    let w = cov.grid.width;
    let cols: Vec<usize> = (0..w)
        .filter(|&c| cov.passes.get(row * w + c) > 0)
        .collect();
    (
        cov.grid.col_x(cols[0]),
        cov.grid.col_x(*cols.last().unwrap()),
        cols.len(),
    )
}

#[test]
fn flat_straight_line_strip_width() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    for (ap, res) in [(90.0, 0.5), (120.0, 0.25), (60.0, 0.3)] {
        let cov = run(
            &d,
            &roi,
            &[leg(&d, 1, ap, &[[0.0, -90.0], [0.0, 90.0]])],
            &cfg(res),
        );
        let want = 2.0 * 20.0 * (0.5f64 * ap).to_radians().tan();
        let (_, _, n) = covered_x(&cov, cov.grid.height / 2);
        assert!(
            (n as f64 * res - want).abs() <= res,
            "aperture {ap}: {} vs {want}",
            n as f64 * res
        );
        assert_eq!(cov.stats.overlap_pct, 0.0);
    }
}

#[test]
fn draft_and_tide_change_the_range() {
    let d = model(|_, _| 22.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let c = CoverageConfig {
        draft_m: 3.0,
        tide_m: 1.0,
        ..cfg(0.25)
    };
    let cov = run(
        &d,
        &roi,
        &[leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])],
        &c,
    );
    let (_, _, n) = covered_x(&cov, cov.grid.height / 2);
    assert!((n as f64 * 0.25 - 40.0).abs() <= 0.25);
}

#[test]
fn lines_at_swath_spacing_leave_no_gap_and_no_overlap() {
    let d = model(|_, _| 20.0);
    let roi = rect(-40.0, -50.0, 40.0, 50.0);
    let legs = [
        leg(&d, 1, 90.0, &[[-20.0, -90.0], [-20.0, 90.0]]),
        leg(&d, 2, 90.0, &[[20.0, 90.0], [20.0, -90.0]]),
    ];
    let res = 0.5;
    let cov = run(&d, &roi, &legs, &cfg(res));
    let one_col = 100.0 * res / 80.0;
    assert!(cov.stats.coverage_pct >= 100.0 - one_col, "{:?}", cov.stats);
    assert!(cov.stats.overlap_pct <= one_col, "{:?}", cov.stats);
}

#[test]
fn narrow_aperture_leaves_the_predicted_gap() {
    let d = model(|_, _| 20.0);
    let roi = rect(-40.0, -50.0, 40.0, 50.0);
    let legs = [
        leg(&d, 1, 60.0, &[[-20.0, -90.0], [-20.0, 90.0]]),
        leg(&d, 2, 60.0, &[[20.0, 90.0], [20.0, -90.0]]),
    ];
    let res = 0.25;
    let cov = run(&d, &roi, &legs, &cfg(res));
    let swath = 40.0 * 30f64.to_radians().tan();
    let gap_m2 = (80.0 - 2.0 * swath) * 100.0;
    // Four strip edges, each within one cell column.
    assert!(
        (cov.stats.gap_area_m2 - gap_m2).abs() <= 4.0 * res * 100.0,
        "{} vs {gap_m2}",
        cov.stats.gap_area_m2
    );
    // The gap between the lines is where geometry puts it.
    let row = cov.grid.height / 2;
    let w = cov.grid.width;
    for c in 0..w {
        let x = cov.grid.col_x(c);
        let inside = (x + 20.0).abs() < swath / 2.0 - res || (x - 20.0).abs() < swath / 2.0 - res;
        let outside = (x + 20.0).abs() > swath / 2.0 + res && (x - 20.0).abs() > swath / 2.0 + res;
        if inside {
            assert_eq!(cov.passes.get(row * w + c), 1, "x = {x}");
        }
        if outside {
            assert_eq!(cov.passes.get(row * w + c), 0, "x = {x}");
        }
    }
}

#[test]
fn a_u_turn_within_one_leg_counts_two_passes() {
    let d = model(|_, _| 20.0);
    let roi = rect(-30.0, -50.0, 30.0, 50.0);
    // North at x = −10, a U-turn outside the ROI, south at x = +10.
    let pts = [
        [-10.0, -90.0],
        [-10.0, 80.0],
        [-5.0, 88.0],
        [5.0, 88.0],
        [10.0, 80.0],
        [10.0, -90.0],
    ];
    let cov = run(&d, &roi, &[leg(&d, 1, 90.0, &pts)], &cfg(0.5));
    // Strips [−30, 10] and [−10, 30] overlap on [−10, 10]: a third.
    assert!(
        (cov.stats.overlap_pct - 100.0 / 3.0).abs() < 1.0,
        "{:?}",
        cov.stats
    );
    assert!(cov.stats.coverage_pct > 99.0);
    assert!(cov.passes.to_vec().iter().all(|&p| p <= 2));
}

#[test]
fn a_zigzag_vertex_does_not_spin_the_fan() {
    let d = model(|_, _| 20.0);
    let roi = rect(-40.0, -50.0, 40.0, 50.0);
    // A straight line drawn with a tiny zig-zag every 10 m.
    let pts: Vec<[f64; 2]> = (0..19)
        .map(|i| [if i % 2 == 0 { 0.0 } else { 0.3 }, -90.0 + 10.0 * i as f64])
        .collect();
    let cov = run(&d, &roi, &[leg(&d, 1, 90.0, &pts)], &cfg(0.5));
    assert!(
        (cov.stats.coverage_pct - 50.0).abs() < 2.0,
        "{:?}",
        cov.stats
    );
    assert!(cov.stats.overlap_pct == 0.0);
}

#[test]
fn up_slope_edge_is_nearer_than_flat_bottom() {
    // Deeper to the east: 30 m under the line, slope 0.2.
    let d = model(|x, _| 30.0 + 0.2 * x);
    let roi = rect(-80.0, -50.0, 80.0, 50.0);
    let res = 0.25;
    let cov = run(
        &d,
        &roi,
        &[leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])],
        &cfg(res),
    );
    let (west, east, _) = covered_x(&cov, cov.grid.height / 2);
    // At 45°: up slope t = 30 − 0.2 t → 25 m; down slope t = 30 + 0.2 t → 37.5 m
    // (flat-bottom would say 30 m both sides).
    assert!((west + 25.0).abs() <= res, "west edge {west}");
    assert!((east - 37.5).abs() <= res, "east edge {east}");
}

#[test]
fn edge_beyond_the_depth_grid_falls_back_to_flat_bottom() {
    let d = model(|_, _| 20.0);
    // The line runs 10 m inside the grid's west edge (x = −120).
    let roi = rect(-119.0, -50.0, -80.0, 50.0);
    let cov = run(
        &d,
        &roi,
        &[leg(&d, 1, 90.0, &[[-110.0, -90.0], [-110.0, 90.0]])],
        &cfg(0.5),
    );
    let (west, east, _) = covered_x(&cov, cov.grid.height / 2);
    assert!(west < -118.5 && (east + 90.0).abs() <= 0.5, "{west} {east}");
}

#[test]
fn fast_sampler_matches_depth_model_sample() {
    // Nodata patches exercise the nearest-cell fallback.
    let d = model(|x, y| {
        if (x - 30.0).hypot(y + 10.0) < 9.0 || x > 100.0 {
            f64::NAN
        } else {
            20.0 + 0.1 * x - 0.05 * y
        }
    });
    let fast = Seabed::new(&d);
    let mut rng = SplitMix64(3);
    for i in 0..200_000 {
        let mut u = || (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        let (x, y) = if i % 10 == 0 {
            // Cell centres and edges exactly.
            (
                (u() * 260.0).round() / 2.0 - 130.0,
                (u() * 260.0).round() / 2.0 - 130.0,
            )
        } else {
            (u() * 260.0 - 130.0, u() * 260.0 - 130.0)
        };
        assert_eq!(fast.sample(x, y), d.sample(x, y), "({x}, {y})");
    }
}

/// The valid cells found a run at a time (one sample per half depth
/// cell) are the cells where sampling each one finds water: grids finer
/// and coarser than the depth cells, some with cell centres exactly on
/// half-cell boundaries, rows running off both sides of the model, and
/// nodata patches (the nearest-cell fallback).
#[test]
fn water_runs_match_sampling_every_cell() {
    let d = model(|x, y| {
        if (x - 30.0).hypot(y + 10.0) < 9.0 || x > 100.0 || (x + 60.0).abs() < 0.7 {
            f64::NAN
        } else {
            20.0 + 0.1 * x - 0.05 * y
        }
    });
    let fast = Seabed::new(&d);
    let mut rng = SplitMix64(5);
    let mut runs = 0;
    for (cell, x0) in [
        (0.1, -125.0),
        (0.25, -124.5),
        (0.5, -122.0),
        (0.37, -123.3),
        (1.7, -126.1),
    ] {
        let grid = GridSpec {
            x0,
            y0: 0.0,
            cell_m: cell,
            width: (250.0 / cell) as usize,
            height: 1,
        };
        for _ in 0..60 {
            let y = (rng.next_u64() % 2500) as f64 / 10.0 - 125.0;
            let a = (rng.next_u64() % 20) as usize;
            let b = grid.width - (rng.next_u64() % 20) as usize;
            let each: Vec<usize> = (a..b)
                .filter(|&c| fast.sample(grid.col_x(c), y).is_some())
                .collect();
            let mut found = Vec::new();
            fast.water_runs(
                y,
                a..b,
                |c| grid.col_x(c),
                cell,
                |c0, c1| {
                    runs += 1;
                    found.extend(c0..c1)
                },
            );
            assert_eq!(found, each, "cell {cell}, y {y}, columns {a}..{b}");
        }
    }
    assert!(runs > 300, "{runs} runs");
}

#[test]
fn sounding_spacing_matches_geometry() {
    let d = model(|_, _| 20.0);
    let c = Caster::new(&d, 0.0, 0.0, 0.25);
    let (p, u) = ([3.3, -7.1], [0.6, -0.8]);
    for mode in [BeamMode::Equiangular, BeamMode::Equidistant] {
        let (tans, nadir) = fan_tans(11, 120.0, mode);
        assert!(nadir && tans.len() == 5);
        let mut ts = Vec::new();
        let outer = c.fan_side(p, u, &tans, 20.0, |t, z| {
            assert!((z - 20.0).abs() < 1e-9);
            ts.push(t)
        });
        assert_eq!(ts.len(), 5);
        let half = 60f64.to_radians();
        for (i, t) in ts.iter().enumerate() {
            let f = (i + 1) as f64 / 5.0;
            let want = match mode {
                BeamMode::Equiangular => 20.0 * (f * half).tan(),
                BeamMode::Equidistant => 20.0 * f * half.tan(),
            };
            assert!((t - want).abs() < 1e-6, "{mode:?} beam {i}: {t} vs {want}");
        }
        assert!((outer.unwrap().0 - 20.0 * half.tan()).abs() < 1e-6);
    }
    // Equidistant spacing is uniform, equiangular widens outward.
    let (ea, _) = fan_tans(64, 120.0, BeamMode::Equiangular);
    let (ed, _) = fan_tans(64, 120.0, BeamMode::Equidistant);
    assert!(ea[31] - ea[30] > 3.0 * (ea[1] - ea[0]));
    assert!(((ed[31] - ed[30]) - (ed[1] - ed[0])).abs() < 1e-12);
}

#[test]
fn sounding_fan_on_a_slope_matches_the_ray_cast() {
    let d = model(|x, _| 30.0 + 0.2 * x);
    let c = Caster::new(&d, 0.0, 0.0, 0.25);
    let (tans, _) = fan_tans(2, 90.0, BeamMode::Equiangular);
    let west = c
        .fan_side([0.0, 0.0], [-1.0, 0.0], &tans, 30.0, |_, _| ())
        .unwrap();
    assert!((west.0 - 25.0).abs() < 1e-6);
    let Cast::Hit { t, .. } = c.cast([0.0, 0.0], [1.0, 0.0], 1.0, 30.0) else {
        panic!()
    };
    assert!((t - 37.5).abs() < 0.01);
}

#[test]
fn ping_rate_follows_two_way_travel_time() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let c = CoverageConfig {
        resolution_m: 0.5,
        beams: 101,
        ..Default::default()
    };
    let cov = run(
        &d,
        &roi,
        &[leg(&d, 1, 120.0, &[[0.0, -90.0], [0.0, 90.0]])],
        &c,
    );
    // Outer slant range 20 / cos 60° = 40 m: 2·40/1500 s at 2 m/s.
    let spacing: f64 = 2.0 * 2.0 * 40.0 / 1500.0;
    let want = (180.0 / spacing).floor() + 1.0;
    assert!(
        (cov.stats.pings as f64 - want).abs() <= 1.0,
        "{} vs {want}",
        cov.stats.pings
    );
    assert_eq!(cov.stats.soundings, cov.stats.pings * 101);
    // Beams 0.8 m apart at nadir, 1.6 m at 60°, on a 0.5 m grid: far
    // from every cell, but a sounding per ~10 cm along track.
    assert!(cov.stats.sounding_coverage_pct < cov.stats.coverage_pct);
    assert!(cov.stats.sounding_coverage_pct > 10.0);
    let dense = CoverageConfig { beams: 2000, ..c };
    let cov2 = run(
        &d,
        &roi,
        &[leg(&d, 1, 120.0, &[[0.0, -90.0], [0.0, 90.0]])],
        &dense,
    );
    assert!(
        (cov2.stats.sounding_coverage_pct - cov2.stats.coverage_pct).abs() < 1.0,
        "{:?}",
        cov2.stats
    );
    assert!(cov2.stats.soundings_per_cell > cov.stats.soundings_per_cell);
}

#[test]
fn tracking_error_is_seeded() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let legs = [
        leg(&d, 1, 90.0, &[[-20.0, -90.0], [-20.0, 90.0]]),
        leg(&d, 2, 90.0, &[[20.0, 90.0], [20.0, -90.0]]),
    ];
    let c = |seed| CoverageConfig {
        track_error_m: 1.0,
        seed,
        beams: 64,
        sounding: true,
        ..cfg(0.5)
    };
    let a = run(&d, &roi, &legs, &c(1));
    let b = run(&d, &roi, &legs, &c(1));
    let o = run(&d, &roi, &legs, &c(2));
    let none = run(
        &d,
        &roi,
        &legs,
        &CoverageConfig {
            track_error_m: 0.0,
            ..c(1)
        },
    );
    assert_eq!(a.passes, b.passes);
    assert_eq!(a.sounded, b.sounded);
    assert_eq!(a.stats, b.stats);
    assert_ne!(a.passes, o.passes);
    assert_ne!(a.passes, none.passes);
}

#[test]
fn tracking_error_has_the_asked_spread() {
    let track = Track {
        runs: Vec::new(),
        spans: Vec::new(),
        logging_length_m: 0.0,
        total_length_m: 200_000.0,
    };
    let e = TrackError::new(
        &track,
        &CoverageConfig {
            track_error_m: 1.5,
            seed: 9,
            ..Default::default()
        },
    )
    .unwrap();
    let n = e.vals.len() as f64;
    let var = e.vals.iter().map(|v| v * v).sum::<f64>() / n;
    assert!((var.sqrt() - 1.5).abs() < 0.1, "{}", var.sqrt());
    // Correlated over ~20 m: neighbours 1 m apart nearly equal.
    let lag1 = e.vals.windows(2).map(|w| w[0] * w[1]).sum::<f64>() / (n - 1.0) / var;
    assert!((lag1 - (-1.0f64 / 20.0).exp()).abs() < 0.02, "{lag1}");
}

#[test]
fn non_logging_legs_are_ignored() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let survey = leg(&d, 1, 90.0, &[[-20.0, -90.0], [-20.0, 90.0]]);
    let mut transit = leg(&d, 2, 90.0, &[[-20.0, 90.0], [30.0, -90.0]]);
    transit.logging = false;
    let c = CoverageConfig {
        sounding: true,
        beams: 32,
        ..cfg(0.5)
    };
    let a = run(&d, &roi, std::slice::from_ref(&survey), &c);
    let b = run(&d, &roi, &[survey, transit.clone()], &c);
    assert_eq!(a.passes, b.passes);
    assert_eq!(a.stats, b.stats);
    let only = run(&d, &roi, &[transit], &c);
    assert_eq!(only.stats.coverage_pct, 0.0);
    assert_eq!(only.stats.pings, 0);
}

#[test]
fn cancel_stops_with_cancelled() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let legs = [leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])];
    let c = CoverageConfig {
        resolution_m: 0.1,
        ..Default::default()
    };
    let mut calls = 0;
    let r = evaluate(&d, &roi, &legs, &c, &mut |_| {
        calls += 1;
        calls < 5
    });
    assert_eq!(r.unwrap_err(), CoverageError::Cancelled);
    let mut seen = Vec::new();
    evaluate(&d, &roi, &legs, &cfg(0.5), &mut |f| {
        seen.push(f);
        true
    })
    .unwrap();
    assert!(seen.windows(2).all(|w| w[0] <= w[1]) && seen.last() == Some(&1.0));
}

#[test]
fn bad_inputs_give_one_line_errors() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let legs = [leg(&d, 1, 90.0, &[[0.0, -90.0], [0.0, 90.0]])];
    let err = |c: CoverageConfig, roi: &MultiPolygon<f64>, legs: &[Leg]| {
        let e = evaluate(&d, roi, legs, &c, &mut |_| true).unwrap_err();
        assert!(!e.to_string().contains('\n'));
        e
    };
    for r in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            err(cfg(r), &roi, &legs),
            CoverageError::BadResolution { .. }
        ));
    }
    for b in [0, 10_001] {
        let e = err(
            CoverageConfig {
                beams: b,
                ..cfg(1.0)
            },
            &roi,
            &legs,
        );
        assert!(matches!(e, CoverageError::BadBeams { .. }) && e.to_string().contains("--beams"));
    }
    assert!(matches!(
        err(
            CoverageConfig {
                sound_speed_ms: 0.0,
                ..cfg(1.0)
            },
            &roi,
            &legs
        ),
        CoverageError::BadSetting { .. }
    ));
    assert_eq!(
        err(cfg(1.0), &MultiPolygon(vec![]), &legs),
        CoverageError::EmptyRoi
    );
    assert_eq!(
        err(cfg(1.0), &rect(500.0, 500.0, 600.0, 600.0), &legs),
        CoverageError::NoValidCells
    );
    let e = err(
        CoverageConfig {
            max_memory_bytes: Some(200_000),
            ..cfg(0.05)
        },
        &roi,
        &legs,
    );
    let msg = e.to_string();
    let CoverageError::TooLarge { estimate_bytes, .. } = e else {
        panic!("{e:?}")
    };
    assert!(estimate_bytes > 200_000);
    assert!(
        msg.contains(&format!("at least {} MB", mb(estimate_bytes))),
        "{msg}"
    );
    assert!(
        msg.contains("--resolution") && msg.contains("--max-memory") && msg.contains("MB"),
        "{msg}"
    );
    let mut bad = legs[0].clone();
    bad.aperture_deg = 180.0;
    assert!(matches!(
        err(cfg(1.0), &roi, &[bad.clone()]),
        CoverageError::BadLeg { leg_id: 1, .. }
    ));
    bad.aperture_deg = 90.0;
    bad.points_proj[1][0] = f64::NAN;
    assert!(matches!(
        err(cfg(1.0), &roi, &[bad]),
        CoverageError::BadLeg { .. }
    ));
}

#[test]
fn banding_does_not_change_the_result() {
    let d = model(|x, y| 25.0 + 0.1 * x + 3.0 * (y / 15.0).sin());
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let pts = [
        [-15.0, -90.0],
        [-15.0, 80.0],
        [-5.0, 88.0],
        [5.0, 88.0],
        [15.0, 80.0],
        [15.0, -90.0],
    ];
    let legs = [leg(&d, 1, 100.0, &pts)];
    let c = cfg(0.25);
    let grid = grid_over(&roi, 0.25).unwrap();
    let mut noop = |_: f64| true;
    let mut stage = Stage {
        progress: &mut noop,
        from: 0.0,
        span: 1.0,
        last: -1.0,
    };
    let valid = valid_cells(&d, &roi, &grid, &mut stage).unwrap();
    let fans = cast_fans(&d, &legs, &c);
    let st = strips(&fans);
    let whole = fill_passes(
        &grid,
        &valid,
        std::slice::from_ref(&st),
        grid.height,
        1,
        1.0,
        &mut stage,
    )
    .unwrap();
    assert_eq!(whole.height(), grid.height);
    assert!(whole.count_at_least(1) > 0 && whole.count_at_least(2) > 0);
    for (rows, threads) in [(1, 1), (1, 2), (3, 2), (77, 3)] {
        assert_eq!(
            whole,
            fill_passes(
                &grid,
                &valid,
                std::slice::from_ref(&st),
                rows,
                threads,
                1.0,
                &mut stage
            )
            .unwrap(),
            "{rows} rows, {threads} threads"
        );
    }
    // And through `evaluate` with a memory limit that forces bands.
    let full = run(&d, &roi, &legs, &c);
    assert_eq!(full.passes, whole);
    let tight = CoverageConfig {
        max_memory_bytes: Some(600_000),
        ..c
    };
    assert_eq!(run(&d, &roi, &legs, &tight).passes, whole);
}

/// Tiled (a few rows per band) and untiled (one band of every row)
/// evaluations agree exactly, raster and statistics, on scenes with
/// U-turns, overlap, gaps, islands and soundings.
#[test]
fn tiled_and_untiled_evaluations_agree_exactly() {
    let scenes: Vec<(DepthModel, MultiPolygon<f64>, Vec<Leg>, f64)> = vec![
        {
            let d = model(|x, y| 25.0 + 0.1 * x + 3.0 * (y / 15.0).sin());
            let pts = [
                [-15.0, -90.0],
                [-15.0, 80.0],
                [-5.0, 88.0],
                [5.0, 88.0],
                [15.0, 80.0],
                [15.0, -90.0],
            ];
            let legs = vec![leg(&d, 1, 100.0, &pts)];
            (d, rect(-60.0, -50.0, 60.0, 50.0), legs, 0.25)
        },
        {
            // An island (land in the middle) and three lines, one across.
            let d = model(|x, y| {
                if x.hypot(y) < 20.0 {
                    -2.0
                } else {
                    12.0 + 0.05 * y
                }
            });
            let legs = vec![
                leg(&d, 1, 120.0, &[[-40.0, -100.0], [-40.0, 100.0]]),
                leg(&d, 2, 120.0, &[[0.0, 100.0], [0.0, -100.0]]),
                leg(&d, 3, 90.0, &[[-100.0, 30.0], [100.0, 30.0]]),
            ];
            (d, rect(-90.0, -90.0, 90.0, 90.0), legs, 0.5)
        },
    ];
    for (k, (d, roi, legs, res)) in scenes.iter().enumerate() {
        let c = CoverageConfig {
            track_error_m: if k == 1 { 1.5 } else { 0.0 },
            sounding: true,
            beams: 64,
            ..cfg(*res)
        };
        let grid = grid_over(roi, *res).unwrap();
        let whole = Banding {
            band_rows: grid.height,
            threads: 1,
        };
        let untiled = evaluate_banded(d, roi, legs, &c, Some(whole), &mut |_| true).unwrap();
        assert!(
            untiled.stats.coverage_pct > 10.0 && untiled.stats.overlap_pct > 0.0,
            "{:?}",
            untiled.stats
        );
        assert!(untiled.stats.coverage_pct < 100.0, "{:?}", untiled.stats);
        for (band_rows, threads) in [(1, 1), (2, 2), (5, 2), (64, 2)] {
            let b = Banding { band_rows, threads };
            let tiled = evaluate_banded(d, roi, legs, &c, Some(b), &mut |_| true).unwrap();
            assert_eq!(tiled.passes, untiled.passes, "scene {k}, {b:?}");
            assert_eq!(tiled.stats, untiled.stats, "scene {k}, {b:?}");
            assert_eq!(tiled.sounded, untiled.sounded, "scene {k}, {b:?}");
        }
    }
}

/// The evaluation cut over threads gives exactly the single thread's
/// result: the sounding walk pings where the single walk does, the swath
/// parts make the same strips. A survey of lines and transits in one run,
/// one line starting on land (its first ping is dry, so it carries the
/// ping interval of the line before and the walk may not start afresh
/// there) and a line of two joined legs (the second continues the first's
/// pings and footprint). The vessel runs fast over a fine grid, so pings
/// fall metres apart and the sounded cells show where each ping is.
#[test]
fn the_evaluation_does_not_depend_on_the_threads() {
    let d = model(|x, y| {
        if x.hypot(y) < 20.0 {
            -2.0
        } else {
            15.0 + 0.05 * y + 2.0 * (x / 9.0).sin()
        }
    });
    let roi = rect(-100.0, -100.0, 100.0, 100.0);
    let mut legs = Vec::new();
    let mut at: Option<[f64; 2]> = None;
    let mut add = |legs: &mut Vec<Leg>, pts: &[[f64; 2]], aperture: f64| {
        if let Some(a) = at {
            let mut t = leg(&d, legs.len() as u32 + 1, aperture, &[a, pts[0]]);
            t.logging = false;
            t.kind = crate::route::path::LegKind::Transit;
            legs.push(t);
        }
        legs.push(leg(&d, legs.len() as u32 + 1, aperture, pts));
        at = Some(pts[pts.len() - 1]);
    };
    for k in 0..9 {
        let x = -88.0 + 22.0 * k as f64;
        let (y0, y1) = if k % 2 == 0 {
            (-95.0, 95.0)
        } else {
            (95.0, -95.0)
        };
        add(&mut legs, &[[x, y0], [x, y1]], 100.0 + 5.0 * k as f64);
    }
    // From the island's middle (dry) out to the north.
    add(&mut legs, &[[3.0, 0.0], [3.0, 95.0]], 120.0);
    // One line, two legs joined end to start at an aperture change.
    add(&mut legs, &[[-95.0, -70.0], [0.0, -70.0]], 120.0);
    legs.push(leg(
        &d,
        legs.len() as u32 + 1,
        90.0,
        &[[0.0, -70.0], [95.0, -70.0]],
    ));
    for l in &mut legs {
        l.speed_ms = 40.0;
    }
    let c = CoverageConfig {
        sounding: true,
        beams: 24,
        track_error_m: 1.0,
        ..cfg(0.25)
    };
    let grid = grid_over(&roi, 0.25).unwrap();
    let with = |threads| {
        let b = Banding {
            band_rows: grid.height,
            threads,
        };
        evaluate_banded(&d, &roi, &legs, &c, Some(b), &mut |_| true).unwrap()
    };
    let one = with(1);
    assert!(one.stats.pings > 500, "{:?}", one.stats);
    assert!(
        one.stats.sounding_coverage_pct > 2.0 && one.stats.sounding_coverage_pct < 50.0,
        "{:?}",
        one.stats
    );
    for threads in [2, 3, 5, 8] {
        let many = with(threads);
        assert_eq!(many.stats, one.stats, "{threads} threads");
        assert_eq!(many.sounded, one.sounded, "{threads} threads");
        assert_eq!(many.passes, one.passes, "{threads} threads");
        assert_eq!(many.reach_m, one.reach_m, "{threads} threads");
    }
}

/// `--max-memory` picks the band: smaller limits give smaller bands and
/// fewer threads, and only a limit below one row refuses, naming the
/// smallest one that works (which then works).
#[test]
fn max_memory_picks_the_band() {
    let unlimited = banding(1000, 5000, 10_000, None).unwrap();
    assert_eq!(unlimited.band_rows, (BAND_TARGET_CELLS / 1000).min(5000));
    let roomy = banding(1000, 5000, 10_000, Some(1 << 40)).unwrap();
    assert_eq!(roomy, unlimited);
    let one_thread_rows = 10_000 + BAND_BYTES_PER_CELL * 1000 * 7;
    let tight = banding(1000, 5000, 10_000, Some(one_thread_rows)).unwrap();
    // As many threads as get a row each, then as many rows as fit.
    let threads = fill_threads().min(7);
    assert_eq!(tight.threads, threads);
    assert_eq!(tight.band_rows, 7 / threads);
    let need = banding(1000, 5000, 10_000, Some(10_000 + 5999)).unwrap_err();
    assert_eq!(need, 10_000 + 6000);
    assert_eq!(
        banding(1000, 5000, 10_000, Some(need)).unwrap().band_rows,
        1
    );
}

/// Strips are exactly the union of their quads: filling strips and
/// filling one quad at a time give the same passes on a curved track
/// with a fold (a sharp zig-zag) in it.
#[test]
fn strips_fill_exactly_like_single_quads() {
    let mut fans = Vec::new();
    let mut s = 0.0;
    for i in 0..3000 {
        let t = i as f64 * 0.05;
        // A gentle arc, then a sharp zig-zag that folds the footprint.
        let (c, h) = if t < 100.0 {
            let a = t / 200.0;
            (
                [200.0 * a.sin(), 200.0 * (1.0 - a.cos())],
                [a.cos(), a.sin()],
            )
        } else {
            let k = ((t - 100.0) / 3.0).floor() as i64;
            let dir = if k % 2 == 0 {
                [FRAC_1_SQRT_2, FRAC_1_SQRT_2]
            } else {
                [FRAC_1_SQRT_2, -FRAC_1_SQRT_2]
            };
            (
                [
                    100.0 + (t - 100.0) * 0.7,
                    25.0 + if k % 2 == 0 {
                        (t - 100.0) % 3.0
                    } else {
                        3.0 - (t - 100.0) % 3.0
                    },
                ],
                dir,
            )
        };
        let n = [-h[1], h[0]];
        fans.push(Fan {
            port: [c[0] + 10.0 * n[0], c[1] + 10.0 * n[1]],
            stbd: [c[0] - 10.0 * n[0], c[1] - 10.0 * n[1]],
            s,
            stretch: 1,
        });
        s += 0.05;
    }
    let grid = GridSpec {
        x0: -20.0,
        y0: 80.0,
        cell_m: 0.1,
        width: 1800,
        height: 1100,
    };
    let mut valid = Bitset::try_new(grid.width * grid.height).unwrap();
    valid.set_range(0, grid.width * grid.height);
    let fill = |strips: Strips| {
        let mut out = vec![0u16; grid.width * grid.height];
        let mut last = vec![f32::NEG_INFINITY; grid.width * grid.height];
        fill_band(&grid, &valid, &[strips], 0, 0.4, &mut out, &mut last);
        out
    };
    let grouped = strips(&fans);
    assert!(
        grouped.len() < fans.len() / 3,
        "strips should group most fans: {}",
        grouped.len()
    );
    // Built as a stream (as the evaluation does, never holding the fans),
    // the strips are the same.
    let mut b = StripBuilder::default();
    for &f in &fans {
        b.push(f);
    }
    let streamed = b.finish();
    assert_eq!(streamed.len(), grouped.len());
    assert_eq!(streamed, grouped);
    // A packed ring fills as the ring padded to STRIP_FANS fans by
    // repeating its last fan did (the padding adds zero-length edges only).
    let mut scratch = RowCrossings::default();
    let mut padded_spans = Vec::new();
    let mut packed_spans = Vec::new();
    for st in grouped.iter() {
        let k = st.ring.len() / 2;
        let mut ring = [[0.0; 2]; 2 * STRIP_FANS];
        for i in 0..STRIP_FANS {
            ring[i] = st.ring[i.min(k - 1)];
            ring[2 * STRIP_FANS - 1 - i] = st.ring[2 * k - 1 - i.min(k - 1)];
        }
        for_each_span_ring_by_edge(&ring, &grid, 0..grid.height, &mut scratch, |r, a, b| {
            padded_spans.push((r, a, b))
        });
        for_each_span_ring_by_edge(st.ring, &grid, 0..grid.height, &mut scratch, |r, a, b| {
            packed_spans.push((r, a, b))
        });
    }
    assert!(padded_spans.len() > 10_000);
    assert_eq!(padded_spans, packed_spans);
    let mut singles = Strips::default();
    for w in fans.windows(2) {
        singles.push(w);
    }
    // The union's longer strips (the thinning re-score) cover exactly the
    // cells the single quads do, and group far more fans.
    let mut b = StripBuilder::new(UNION_STRIP_FANS);
    for &f in &fans {
        b.push(f);
    }
    let long = b.finish();
    assert!(long.len() * 3 < grouped.len(), "{} long strips", long.len());
    let (a, b, l) = (fill(grouped), fill(singles), fill(long));
    let covered = |v: &[u16]| v.iter().filter(|&&p| p > 0).count();
    assert!(covered(&a) > 100_000);
    for (name, v) in [("strips", &a), ("long strips", &l)] {
        let differ = v
            .iter()
            .zip(&b)
            .filter(|(x, y)| (**x > 0) != (**y > 0))
            .count();
        assert_eq!(differ, 0, "covered cells of {name} differ");
    }
    let pass_differ = a.iter().zip(&b).filter(|(x, y)| x != y).count();
    // Pass counting differs only where the track folds back within a
    // strip length (here a zig-zag of 3 m legs): the effective pass gap
    // is gap … gap + 2·strip length. Measured: 2.1 % of covered cells.
    assert!(
        pass_differ * 100 < 3 * covered(&a),
        "{pass_differ} of {} cells differ in pass count",
        covered(&a)
    );
}

/// A line that ends inside the ROI and turns into a transit: the fans near
/// its end keep the line's heading (the heading window stays within the
/// logging leg), so the transit changes nothing, and the strip is covered
/// up to the line's end.
#[test]
fn the_last_fans_of_a_line_keep_its_heading() {
    let d = model(|_, _| 20.0);
    let roi = rect(-60.0, -50.0, 60.0, 50.0);
    let survey = leg(&d, 1, 90.0, &[[-50.0, 0.0], [50.0, 0.0]]);
    let mut transit = leg(&d, 2, 90.0, &[[50.0, 0.0], [50.0, 45.0]]);
    transit.logging = false;
    let a = run(&d, &roi, std::slice::from_ref(&survey), &cfg(0.5));
    let b = run(&d, &roi, &[survey, transit], &cfg(0.5));
    let differ = a
        .passes
        .to_vec()
        .iter()
        .zip(&b.passes.to_vec())
        .filter(|(x, y)| x != y)
        .count();
    assert_eq!(
        differ, 0,
        "the transit turned the last fans: {differ} cells differ"
    );
    // The column just before the end is covered across the whole swath
    // (±20 m at 20 m depth and 90°).
    let g = &a.grid;
    let col = (0..g.width)
        .min_by(|&i, &j| {
            (g.col_x(i) - 49.6)
                .abs()
                .total_cmp(&(g.col_x(j) - 49.6).abs())
        })
        .unwrap();
    let rows: Vec<usize> = (0..g.height).filter(|&r| g.row_y(r).abs() < 19.5).collect();
    assert!(rows.iter().all(|&r| a.passes.get(r * g.width + col) > 0));
}

/// Three wiggly east–west lines over a sloping seabed; `straight[k]` drops
/// the wiggle vertices of line `k` (as thinning would).
fn wiggly_lines(depth: &DepthModel, straight: [bool; 3]) -> Vec<Leg> {
    (0..3)
        .map(|k| {
            let y = -60.0 + 60.0 * k as f64;
            let pts: Vec<[f64; 2]> = if straight[k] {
                vec![[-110.0, y], [110.0, y]]
            } else {
                (0..=22)
                    .map(|i| {
                        let x = -110.0 + 10.0 * i as f64;
                        let dy = if i == 0 || i == 22 {
                            0.0
                        } else {
                            3.0 * (0.9 * i as f64).sin()
                        };
                        [x, y + dy]
                    })
                    .collect()
            };
            leg(depth, k as u32 + 1, 120.0, &pts)
        })
        .collect()
}

#[test]
fn rescoring_a_changed_track_matches_its_full_evaluation() {
    // 8–20 m deep, sloping east and rippled, so the swath edges move with
    // the heading and the lost cells depend on the exact footprints.
    let d = model(|x, y| 14.0 + 0.03 * x + 1.5 * (0.05 * y).sin());
    let roi = rect(-115.0, -115.0, 115.0, 115.0);
    let c = cfg(0.5);
    let original = wiggly_lines(&d, [false, false, false]);
    let base = run(&d, &roi, &original, &c);
    assert_eq!(base.reach_m.len(), 3);
    assert!(base.reach_m.iter().all(|&r| r > 10.0), "{:?}", base.reach_m);
    for straight in [
        [false, true, false],
        [true, false, false],
        [true, true, true],
    ] {
        let changed = wiggly_lines(&d, straight);
        let full = run(&d, &roi, &changed, &c);
        let r = rescore_changed(&d, &base, &original, &changed, &c, &mut |_| true).unwrap();
        let cells = |pct: f64| (pct * base.stats.valid_cells as f64 / 100.0).round();
        assert_eq!(
            cells(r.coverage_pct),
            cells(full.stats.coverage_pct),
            "{straight:?}: {r:?} vs {}",
            full.stats.coverage_pct
        );
        assert!((r.coverage_pct - full.stats.coverage_pct).abs() < 1e-9);
        assert!(r.windowed && r.cells_lost > 0, "{straight:?}: {r:?}");
        if straight == [false, true, false] {
            // Only the middle line's neighbourhood is looked at.
            assert!(r.window_cells < base.passes.len() as u64, "{r:?}");
        }
    }
    // Nothing changed: nothing cast, the same coverage.
    let r = rescore_changed(&d, &base, &original, &original, &c, &mut |_| true).unwrap();
    assert_eq!((r.fans, r.cells_lost, r.cells_gained), (0, 0, 0));
    assert_eq!(r.coverage_pct, base.stats.coverage_pct);
    // With a tracking error every fan is cast and every cell compared.
    let ce = CoverageConfig {
        track_error_m: 1.5,
        seed: 7,
        ..c.clone()
    };
    let base_e = run(&d, &roi, &original, &ce);
    let changed = wiggly_lines(&d, [false, true, false]);
    let full = run(&d, &roi, &changed, &ce);
    let r = rescore_changed(&d, &base_e, &original, &changed, &ce, &mut |_| true).unwrap();
    assert!(!r.windowed);
    assert!(
        (r.coverage_pct - full.stats.coverage_pct).abs() < 1e-9,
        "{r:?} vs {}",
        full.stats.coverage_pct
    );
}

/// With a tracking error on wiggly lines the fans swing: on the outer
/// part of the swath consecutive fans cross (a bow-tie quad). No strip
/// spans such a pair, so strips of the evaluation's length and of the
/// union's cover exactly the cells the single quads do (before, a strip of
/// 8 fans over a crossing left 2 cells of 211 600 out).
#[test]
fn strips_never_span_crossing_fans() {
    let d = model(|x, y| 14.0 + 0.03 * x + 1.5 * (0.05 * y).sin());
    let roi = rect(-115.0, -115.0, 115.0, 115.0);
    let c = CoverageConfig {
        track_error_m: 1.5,
        seed: 7,
        ..cfg(0.5)
    };
    let legs = wiggly_lines(&d, [false, true, false]);
    let grid = grid_over(&roi, 0.5).unwrap();
    let fans = cast_fans(&d, &legs, &c);
    let crossing = fans
        .windows(2)
        .filter(|w| w[0].stretch == w[1].stretch && w[0].stretch != u32::MAX)
        .filter(|w| fans_meet(&w[0], &w[1]))
        .count();
    assert!(crossing > 0, "the scene should make fans cross");
    let covered = |max_fans: usize| {
        let mut b = StripBuilder::new(max_fans);
        for &f in &fans {
            b.push(f);
        }
        let st = b.finish();
        let mut cov = vec![false; grid.width * grid.height];
        let mut scratch = RowCrossings::default();
        for s in st.iter() {
            for_each_span_ring_by_edge(s.ring, &grid, 0..grid.height, &mut scratch, |r, a, b| {
                cov[r * grid.width + a..r * grid.width + b].fill(true)
            });
        }
        (cov, st.len())
    };
    let (singles, n) = covered(2);
    assert!(singles.iter().filter(|&&c| c).count() > 50_000);
    for max_fans in [STRIP_FANS, UNION_STRIP_FANS] {
        let (cov, k) = covered(max_fans);
        assert!(k * 3 < n, "{max_fans}: {k} strips of {n} quads");
        let differ = cov.iter().zip(&singles).filter(|(a, b)| a != b).count();
        assert_eq!(differ, 0, "strips of {max_fans} fans");
    }
}
