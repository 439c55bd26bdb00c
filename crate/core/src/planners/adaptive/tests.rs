//! Tests of the adaptive planner.

use super::sweep::smooth_below;
use super::*;
use crate::config::sensor::SensorConfig;
use crate::geom::dubins::smallest_turn_radius as turn_radius_of;
use crate::geom::mask::GridSpec;
use crate::input::gaps::GapRaster;
use crate::route::path::Run;
use crate::testutil::{full_area, model};
use geo::polygon;

fn cfg(r: f64) -> AdaptiveConfig {
    AdaptiveConfig {
        sensor: SensorConfig {
            resolution_m: r,
            ..SensorConfig::default()
        },
        overlap: 0.1,
        turn_radius_m: 10.0,
        draft_m: 0.0,
        tide_m: 0.0,
        min_depth_m: 0.0,
        heading_deg: Some(90.0),
        start_local: None,
    }
}

fn inset(d: &DepthModel, m: f64) -> MultiPolygon<f64> {
    let b = d.bounds();
    MultiPolygon(vec![
        polygon![(x: b[0] + m, y: b[1] + m), (x: b[2] - m, y: b[1] + m), (x: b[2] - m, y: b[3] - m), (x: b[0] + m, y: b[3] - m)],
    ])
}

#[test]
fn lines_keep_the_overlap_on_a_flat_bottom() {
    // Flat 20 m, an area of 400 m × 300 m inside 500 m × 400 m of water
    // (room to turn). W = 64 m at 25 cm; θ = 2·atan(64/40).
    let d = model(500, 400, 1.0, |_, _| 20.0);
    let area = inset(&d, 50.0);
    let router = Router::new(&d, 0.0, 0.0);
    let p = plan(&d, &area, &cfg(0.25), &router, None);
    let ys: Vec<f64> = p
        .path
        .runs
        .iter()
        .filter(|r| r.logging && (r.points[0][1] - r.points[r.points.len() - 1][1]).abs() < 1.0)
        .map(|r| r.points[r.points.len() / 2][1])
        .collect();
    let mut ys2 = ys.clone();
    ys2.sort_by(f64::total_cmp);
    ys2.dedup_by(|a, b| (*a - *b).abs() < 1.0);
    // Each line is placed for the ideal 116° (swath 64 m, 10 % = 6.4 m
    // overlap) but flown at 120° (rounded up to 5°), whose upper edge is
    // 20·tan 60° = 34.64 m out: spacing 34.64 + 32 − 6.4 = 60.24 m (the
    // last line may run closer, along the far boundary).
    let expect = 20.0 * 60f64.to_radians().tan() + 32.0 - 6.4;
    let n = ys2.len();
    for (i, w) in ys2.windows(2).enumerate() {
        let s = w[1] - w[0];
        assert!(s < expect + 1.5, "spacing {s}");
        assert!(i + 2 == n || (s - expect).abs() < 1.5, "spacing {s}");
    }
    // The first line's lower edge overlaps the boundary by 10 % of the
    // swath: 32 − 6.4 m above it, less a planning cell.
    let b = d.bounds();
    let b = [b[0] + 50.0, b[1] + 50.0];
    assert!(
        (ys2[0] - b[1] - 25.6).abs() < 4.0,
        "first line at {}",
        ys2[0] - b[1]
    );
    assert!(
        p.predicted_coverage_pct > 99.5,
        "{}",
        p.predicted_coverage_pct
    );
    assert_eq!(p.routed_joins, 0);
}

#[test]
fn shallow_water_closes_the_lines_up() {
    // 5 m deep: θ clamps at 150°, swath 2·5·tan 75° = 37.3 m < W = 64 m.
    let d = model(300, 300, 1.0, |_, _| 5.0);
    let router = Router::new(&d, 0.0, 0.0);
    let p = plan(&d, &full_area(&d), &cfg(0.25), &router, None);
    let mut ys: Vec<f64> = p
        .path
        .runs
        .iter()
        .filter(|r| r.logging)
        .map(|r| r.points[r.points.len() / 2][1])
        .collect();
    ys.sort_by(f64::total_cmp);
    ys.dedup_by(|a, b| (*a - *b).abs() < 1.0);
    let s = 2.0 * 5.0 * 75f64.to_radians().tan();
    let n = ys.len();
    for (i, w) in ys.windows(2).enumerate() {
        let g = w[1] - w[0];
        assert!(g < 0.9 * s + 1.5, "spacing {g}");
        assert!(i + 2 == n || (g - 0.9 * s).abs() < 1.5, "spacing {g}");
    }
    assert!(p
        .path
        .runs
        .iter()
        .filter(|r| r.logging)
        .all(|r| r.aperture_deg == 150.0));
}

#[test]
fn lines_are_clipped_at_an_island_and_joins_stay_on_water() {
    let d = model(400, 300, 1.0, |x, y| {
        if (x - 200.0).abs() < 40.0 && (y - 150.0).abs() < 40.0 {
            f32::NAN
        } else {
            15.0
        }
    });
    let router = Router::new(&d, 0.0, 0.0);
    let p = plan(&d, &full_area(&d), &cfg(0.25), &router, None);
    for run in &p.path.runs {
        for w in run.points.windows(2) {
            assert!(
                router.clear(w[0], w[1]),
                "run (logging {}) crosses the island: {w:?}",
                run.logging
            );
        }
    }
    assert!(
        p.predicted_coverage_pct > 99.0,
        "{}",
        p.predicted_coverage_pct
    );
    // Joins are Dubins turns that keep the radius, except the routed
    // ones the plan counts.
    let joins: Vec<&Run> = p.path.runs.iter().filter(|r| !r.logging).collect();
    let keep = joins
        .iter()
        .filter(|r| turn_radius_of(&r.points) > 10.0 - 1e-6)
        .count();
    assert!(
        keep + p.routed_joins >= joins.len(),
        "{keep} + {} < {}",
        p.routed_joins,
        joins.len()
    );
    assert!(keep > 0);
}

#[test]
fn smoothing_never_rises_above_the_requirement() {
    let req: Vec<f64> = (0..60)
        .map(|k| {
            if (20..25).contains(&k) {
                5.0
            } else {
                30.0 + (k as f64 * 0.7).sin() * 4.0
            }
        })
        .collect();
    let v = smooth_below(&req, 1.0);
    for k in 0..60 {
        assert!(v[k] <= req[k] + 1e-9);
    }
    for w in v.windows(2) {
        assert!((w[1] - w[0]).abs() <= 1.5, "{w:?}");
    }
}

#[test]
fn infill_target_is_the_gaps_only() {
    let d = model(200, 200, 1.0, |_, _| 20.0);
    let area = full_area(&d);
    let mut t = Target::over_area(&d, &area, 2.0);
    let all = t.count();
    let g = &t.grid;
    let gaps = GapRaster {
        grid: GridSpec {
            cell_m: 1.0,
            width: 10,
            height: 10,
            ..*g
        },
        gap: vec![true; 100],
        valid_cells: 100,
    };
    t.restrict_to(&gaps);
    assert!(
        t.count() > 0 && t.count() < all / 50,
        "{} of {all}",
        t.count()
    );
}

/// Issue 13: a sloping shore around an island in the middle, no fixed
/// heading. The decomposition's cells follow the isobaths around the
/// island; the plan covers the water behind it and stays on water.
#[test]
fn an_island_on_a_slope_is_covered_all_round() {
    let d = model(600, 600, 1.0, |x, y| {
        let r = (x - 300.0).hypot(y - 300.0);
        if r < 80.0 {
            f32::NAN
        } else {
            (2.0 + (r - 80.0) * 0.12) as f32
        }
    });
    let router = Router::new(&d, 0.0, 0.0);
    let c = AdaptiveConfig {
        heading_deg: None,
        ..cfg(0.25)
    };
    let p = plan(&d, &full_area(&d), &c, &router, None);
    assert!(
        p.predicted_coverage_pct > 99.5,
        "{}",
        p.predicted_coverage_pct
    );
    assert!(!p.cells.cells.is_empty());
    for run in &p.path.runs {
        for w in run.points.windows(2) {
            assert!(
                router.clear(w[0], w[1]),
                "run (logging {}) crosses the island: {w:?}",
                run.logging
            );
        }
    }
    assert_eq!(p.unreachable.0, 0);
}

#[test]
fn a_bend_is_planned_as_cells_with_their_own_headings() {
    // Two reaches (as in cells::tests): the west slopes north–south, the
    // east east–west. The decomposition's design (whichever design the
    // cost then picks) reports a cell per reach with its own heading, the
    // line between them, and a label point on each.
    let d = model(600, 400, 1.0, |x, y| {
        (if x < 300.0 {
            10.0 + (200.0 - (y - 200.0).abs()) * 0.1
        } else {
            10.0 + (150.0 - (x - 450.0).abs()) * 0.1
        }) as f32
    });
    let router = Router::new(&d, 0.0, 0.0);
    let c = AdaptiveConfig {
        heading_deg: None,
        ..cfg(0.1)
    };
    let w = c.sensor.footprint_width_m();
    let ctx = Ctx {
        cfg: &c,
        caster: EdgeCaster::new(&d, 0.0, 0.0, c.sensor.resolution_m),
        router: &router,
        w,
    };
    let target = Target::over_area(&d, &full_area(&d), w / TARGET_CELLS_PER_W);
    let cells = cells::decompose(&d, &target, w);
    let parts = cell_parts(&cells);
    let design = survey(&ctx, &target, &parts);
    let cells = &design.cells.cells;
    assert!(cells.len() >= 2, "{cells:?}");
    assert!(!design.cells.dividers.is_empty());
    let axis = |h: f64| h.rem_euclid(180.0);
    assert!(
        cells
            .iter()
            .any(|c| (axis(c.heading_deg) - 90.0).abs() < 20.0)
            && cells.iter().any(|c| {
                let a = axis(c.heading_deg);
                a.min(180.0 - a) < 20.0
            }),
        "one reach along x, one along y: {cells:?}"
    );
    let area: f64 = cells.iter().map(|c| c.area_m2).sum();
    assert!(
        (area - 600.0 * 400.0).abs() < 0.02 * 600.0 * 400.0,
        "{area}"
    );
    let b = d.bounds();
    for c in cells {
        assert!(c.lines > 0, "{c:?}");
        let [x, y] = c.label_at;
        assert!(
            (b[0]..=b[2]).contains(&x) && (b[1]..=b[3]).contains(&y),
            "{c:?}"
        );
    }
}

#[test]
fn the_sweep_goes_on_past_an_island_at_every_heading() {
    // Flat 10 m seabed, one small island: with the lines at a fixed
    // heading the frontier at the island's stations must skip the island
    // (no target there), or the lines stay pinned against its shore and
    // the sweep stops behind it (75 % at 150° before the frontier skipped
    // gaps).
    let d = model(300, 300, 1.0, |x, y| {
        if (x - 90.0).hypot(y - 90.0) < 12.0 {
            f32::NAN
        } else {
            10.0
        }
    });
    let router = Router::new(&d, 0.0, 0.0);
    let area = inset(&d, 20.0);
    for h in [0.0, 60.0, 150.0] {
        let c = AdaptiveConfig {
            heading_deg: Some(h),
            sensor: SensorConfig {
                resolution_m: 0.25,
                beams: 64,
                ..SensorConfig::default()
            },
            ..cfg(0.25)
        };
        let p = plan(&d, &area, &c, &router, None);
        assert!(
            p.predicted_coverage_pct > 99.5,
            "heading {h}: {:.2} %",
            p.predicted_coverage_pct
        );
    }
}

/// Share of `target` inside the predicted swaths of one main sweep (no
/// infill) at `heading`, %.
fn main_sweep_pct(
    d: &DepthModel,
    area: &MultiPolygon<f64>,
    c: &AdaptiveConfig,
    heading: f64,
) -> f64 {
    let router = Router::new(d, 0.0, 0.0);
    let w = c.sensor.footprint_width_m();
    let ctx = Ctx {
        cfg: c,
        caster: EdgeCaster::new(d, 0.0, 0.0, c.sensor.resolution_m),
        router: &router,
        w,
    };
    let target = Target::over_area(d, area, w / TARGET_CELLS_PER_W);
    let (_, swaths) = super::sweep::sweep(&ctx, &target, heading, false);
    let mut covered = vec![false; target.need().len()];
    for s in &swaths {
        infill::rasterise(&target.grid, s, &mut covered);
    }
    infill::coverage_pct(&target, &covered)
}

#[test]
fn a_station_in_a_notch_does_not_stop_the_sweep() {
    // Flat 10 m seabed; across the middle a land bar with narrow water
    // slots, each narrower than the station spacing. A station that falls
    // in a slot is on water and needs the line but is in no sailed run
    // (both neighbours are on land): it must not hold the frontier, or the
    // slope-limited line is pulled down to it every time and the sweep
    // stops at the bar (before the fix the main sweep covered 56.8 %, now
    // 99.4 %).
    let d = model(600, 600, 0.5, |x, y| {
        let slot = (0..12).any(|i| (x - (80.25 + 13.7 * i as f64)).abs() < 0.8);
        if (150.0..175.0).contains(&y) && (60.0..240.0).contains(&x) && !slot {
            f32::NAN
        } else {
            10.0
        }
    });
    let area = inset(&d, 20.0);
    let c = AdaptiveConfig {
        sensor: SensorConfig {
            resolution_m: 0.25,
            beams: 64,
            ..SensorConfig::default()
        },
        ..cfg(0.25)
    };
    let pct = main_sweep_pct(&d, &area, &c, 90.0);
    assert!(pct > 97.0, "main sweep alone: {pct:.2} %");
}
