use super::*;
use crate::route::legs::Leg;
use crate::testutil::model;
use geo::{polygon, MultiPolygon};

/// 100 m × 100 m at 1 m: 10 m of water with an island (land) of radius 10 m
/// centred at (30, 50) and a shoal (2 m) around (70, 50).
fn sea() -> DepthModel {
    model(100, 100, 1.0, |x, y| {
        if (x - 30.0).hypot(y - 50.0) < 10.0 {
            f32::NAN
        } else if (x - 70.0).hypot(y - 50.0) < 8.0 {
            2.0
        } else {
            10.0
        }
    })
}

/// Local point at (x, y) metres from the grid's south-west corner (the
/// frame the `model` closure sees).
fn at(d: &DepthModel, x: f64, y: f64) -> [f64; 2] {
    d.to_local(500_000.0 + x, 4_600_000.0 + y)
}

fn shift(d: &DepthModel, p: geo::Polygon<f64>) -> MultiPolygon<f64> {
    use geo::MapCoords;
    let o = at(d, 0.0, 0.0);
    MultiPolygon(vec![
        p.map_coords(|c| geo::coord! { x: c.x + o[0], y: c.y + o[1] })
    ])
}

fn leg(id: u32, logging: bool, pts: &[[f64; 2]], d: &DepthModel) -> Leg {
    Leg {
        leg_id: id,
        planner: Default::default(),
        region: None,
        aperture_deg: 90.0,
        swath_m: 10.0,
        depth_min_m: 0.0,
        depth_mean_m: 0.0,
        depth_max_m: 0.0,
        length_m: 1.0,
        heading_deg: 0.0,
        speed_ms: 1.0,
        duration_s: 1.0,
        logging,
        kind: crate::route::path::LegKind::plain(logging),
        sortie: None,
        points_proj: pts.iter().map(|&p| d.to_projected(p)).collect(),
    }
}

#[test]
fn classifies_land_shallows_nogo_and_clearance() {
    let d = sea();
    let nogo = NoGo {
        name: "cable".into(),
        area: shift(
            &d,
            polygon![(x: 45.0, y: 0.0), (x: 47.0, y: 0.0), (x: 47.0, y: 100.0), (x: 45.0, y: 100.0)],
        ),
    };
    let w = SafeWater::new(&d, 3.0, 0.0, vec![nogo], 4.0);
    assert_eq!(w.hazard(at(&d, 30.0, 50.0)), Some(Hazard::Land));
    assert!(matches!(
        w.hazard(at(&d, 70.0, 50.0)),
        Some(Hazard::Shallow { .. })
    ));
    assert_eq!(
        w.hazard(at(&d, 46.0, 10.0)),
        Some(Hazard::NoGo {
            name: "cable".into()
        })
    );
    // 2 m off the island's edge: inside the 4 m clearance.
    assert!(matches!(
        w.hazard(at(&d, 30.0, 62.0)),
        Some(Hazard::Clearance { .. })
    ));
    assert_eq!(w.hazard(at(&d, 10.0, 90.0)), None);
    // Beyond the grid is no data.
    assert_eq!(w.hazard(at(&d, -5.0, 50.0)), Some(Hazard::Land));
    // The tide lifts the shoal above the minimum depth.
    let w = SafeWater::new(&d, 3.0, 1.5, vec![], 0.0);
    assert_eq!(w.hazard(at(&d, 70.0, 50.0)), None);
}

#[test]
fn distance_to_hazard_is_within_a_cell_of_the_truth() {
    let d = sea();
    let w = SafeWater::new(&d, 3.0, 0.0, vec![], 0.0);
    // Island edge at radius 10 from (30, 50): true distance r − 10.
    for r in [12.0, 15.0, 20.0] {
        for a in [0.3f64, 1.1, 2.0, 4.0] {
            let p = [30.0 + r * a.cos(), 50.0 + r * a.sin()];
            let got = w.distance_to_hazard(at(&d, p[0], p[1]));
            let near_shoal = (p[0] - 70.0).hypot(p[1] - 50.0) - 8.0;
            let truth = (r - 10.0)
                .min(near_shoal)
                .min(p[0])
                .min(p[1])
                .min(100.0 - p[1]);
            assert!((got - truth).abs() <= 1.0, "at {p:?}: {got} vs {truth}");
        }
    }
}

#[test]
fn check_finds_a_leg_that_crosses_land_between_vertices() {
    let d = sea();
    let w = SafeWater::new(&d, 3.0, 0.0, vec![], 0.0);
    // Both ends on water, the middle over the island.
    let legs = [
        leg(1, true, &[at(&d, 5.0, 90.0), at(&d, 5.0, 50.0)], &d),
        leg(2, false, &[at(&d, 5.0, 50.0), at(&d, 55.0, 50.0)], &d),
    ];
    let e = crate::route::legs::check_safety(&w, &legs).unwrap_err();
    assert_eq!(e.leg_id, 2);
    assert_eq!(e.what, "transit leg");
    assert_eq!(e.hazard, Hazard::Land);
    let p = [e.x - 500_000.0, e.y - 4_600_000.0];
    assert!(
        (p[0] - 20.0).abs() <= 0.6 && (p[1] - 50.0).abs() < 1e-9,
        "{p:?}"
    );
    assert!(e.to_string().contains("transit leg 2 passes over land"));
}

#[test]
fn check_reports_what_it_saw_on_a_safe_plan() {
    let d = sea();
    let w = SafeWater::new(&d, 3.0, 0.5, vec![], 0.0);
    let legs = [leg(
        1,
        true,
        &[at(&d, 5.0, 90.0), at(&d, 95.0, 90.0), at(&d, 95.0, 80.0)],
        &d,
    )];
    let r = crate::route::legs::check_safety(&w, &legs).unwrap();
    assert!(r.max_sample_spacing_m <= 0.5 + 1e-12);
    assert_eq!(r.samples, 181 + 20);
    assert!((r.min_depth_m - 10.5).abs() < 1e-9);
    assert!(
        r.closest_approach_m > 3.0 && r.closest_approach_m < 6.0,
        "{}",
        r.closest_approach_m
    );
}

#[test]
fn no_go_areas_block_segments_that_only_cut_a_corner() {
    let d = sea();
    let nogo = NoGo {
        name: "farm".into(),
        area: shift(
            &d,
            polygon![(x: 50.0, y: 80.0), (x: 50.3, y: 80.0), (x: 50.3, y: 80.3), (x: 50.0, y: 80.3)],
        ),
    };
    let w = SafeWater::new(&d, 0.0, 0.0, vec![nogo], 0.0);
    assert!(!w.clear(at(&d, 40.0, 80.1), at(&d, 60.0, 80.1)));
    assert!(w.clear(at(&d, 40.0, 81.0), at(&d, 60.0, 81.0)));
}

/// The planner keeps 5 mm off a no-go area: a line laid on its edge (a
/// sweep hugging it) fell inside after the round trip through projected
/// coordinates and the check refused the plan (plan_invariants,
/// adaptive_transit_outside_a_no_go_area_regression). The check itself
/// stays exact.
#[test]
fn the_planner_keeps_off_a_no_go_edge_the_check_does_not() {
    let d = sea();
    let nogo = NoGo {
        name: "farm".into(),
        area: shift(
            &d,
            polygon![(x: 10.0, y: 80.0), (x: 20.0, y: 80.0), (x: 20.0, y: 85.0), (x: 10.0, y: 85.0)],
        ),
    };
    let w = SafeWater::new(&d, 0.0, 0.0, vec![nogo], 0.0);
    let near = at(&d, 15.0, 80.0 - 0.001);
    assert!(!w.water(near), "1 mm off the edge is not safe to plan on");
    assert!(w.water(at(&d, 15.0, 80.0 - 0.01)));
    assert!(!w.clear(at(&d, 5.0, 79.999), at(&d, 25.0, 79.999)));
    assert!(w.clear(at(&d, 5.0, 79.99), at(&d, 25.0, 79.99)));
    // The check accepts a leg 1 mm off it.
    let l = leg(1, true, &[at(&d, 5.0, 79.999), at(&d, 25.0, 79.999)], &d);
    assert!(crate::route::legs::check_safety(&w, &[l]).is_ok());
}

/// Regression (every_planner_stays_on_safe_water): a B&F transit through
/// the corner of a land cell, between two samples half a cell apart.
#[test]
fn land_cell_corner_between_samples_is_caught() {
    // One land cell, (20, 20)–(21, 21), in 10 m of water.
    let d = model(40, 40, 1.0, |x, y| {
        if (20.0..21.0).contains(&x) && (20.0..21.0).contains(&y) {
            f32::NAN
        } else {
            10.0
        }
    });
    let w = SafeWater::new(&d, 0.0, 0.0, vec![], 0.0);
    // The diagonal clips the cell's corner by 0.1 m: no sample lands on it.
    let (a, b) = (at(&d, 10.1, 30.0), at(&d, 30.1, 10.0));
    assert!(samples(a, b, w.step_m()).all(|p| w.water(p)));
    assert!(!w.clear(a, b));
    let (p, hazard) = w.seabed_crossed(a, b).unwrap();
    assert_eq!(hazard, Hazard::Land);
    assert!(w.hazard(p).is_some(), "{p:?}");
}

/// Regression (every_planner_stays_on_safe_water): the bilinear seabed dips
/// below the minimum depth between two samples (a transit of mdnuc+).
#[test]
fn bilinear_dip_between_samples_is_caught() {
    // A ridge of one column of cells at x ∈ [20, 21), 1 m deep, in 10 m of
    // water; minimum 1.2 m. Across the ridge the bilinear depth is below
    // 1.2 m only within about 0.02 m of the cell centre x = 20.5.
    let d = model(40, 40, 1.0, |x, _| {
        if (20.0..21.0).contains(&x) {
            1.0
        } else {
            10.0
        }
    });
    let w = SafeWater::new(&d, 0.0, 0.0, vec![], 0.0);
    let (a, b) = (at(&d, 10.0, 20.5), at(&d, 30.0, 20.5));
    assert!(w.clear(a, b));
    let w = SafeWater::new(&d, 1.2, 0.0, vec![], 0.0);
    // Samples every 0.5 m from x = 10.23 fall at 20.23 and 20.73, outside
    // the dip.
    let (a, b) = (at(&d, 10.23, 20.5), at(&d, 30.23, 20.5));
    let (p, hazard) = w.seabed_crossed(a, b).unwrap();
    assert!(
        matches!(hazard, Hazard::Shallow { depth_m } if depth_m < 1.2),
        "{hazard:?}"
    );
    assert!(w.hazard(p).is_some(), "{p:?}");
}

/// A diagonal between two cell centres runs exactly through the corner
/// they share with a cell of no data. The planning side treats that corner
/// as land, so the router goes around it and its route passes the check
/// after the round trip through projected coordinates (the warped harbour
/// in the QGIS suite failed the check that way: the exact corner counted
/// as water before the round trip and as land after it).
#[test]
fn a_diagonal_through_a_corner_of_no_data_is_not_clear() {
    let c = 0.498015671928242;
    let d = model(10, 10, c, |x, y| {
        if (x / c).floor() == 3.0 && (y / c).floor() == 3.0 {
            f32::NAN
        } else {
            10.0
        }
    });
    let water = SafeWater::new(&d, 0.0, 0.0, Vec::new(), 0.0);
    let (a, b) = (at(&d, 2.5 * c, 3.5 * c), at(&d, 3.5 * c, 2.5 * c));
    assert!(
        !water.clear(a, b),
        "the segment touches the no-data cell's corner"
    );
    let router = crate::route::transit::Router::on(water);
    let route = router.route(a, b);
    assert!(!route.unsafe_fallback);
    assert!(route.points.len() > 2, "{:?}", route.points);
    let l = leg(1, false, &route.points, &d);
    let water = router.safe_water();
    let pts: Vec<[f64; 2]> = l
        .points_proj
        .iter()
        .map(|q| d.to_local(q[0], q[1]))
        .collect();
    let mut report = water.report();
    water
        .check_polyline(&pts, "transit leg", 1, &mut report)
        .unwrap();
    // As an independent reader of the exported file sees it: every vertex
    // up to a millimetre off (1e-8° of WGS 84) still stays on water.
    for j in [[1e-3, 1e-3], [-1e-3, 1e-3], [1e-3, -1e-3], [-1e-3, -1e-3]] {
        let moved: Vec<[f64; 2]> = pts.iter().map(|q| [q[0] + j[0], q[1] + j[1]]).collect();
        for w in moved.windows(2) {
            assert!(water.seabed_crossed(w[0], w[1]).is_none(), "moved by {j:?}");
        }
    }
}

/// Fuzz input `fuzz/regressions/safety-segment-through-a-checkerboard-corner.bin`:
/// a segment through the corner where two no-data cells touch diagonally
/// (water in the other two) was passed by the check, which took the exact
/// corner's nearest cell (water, by rounding half away from zero), while a
/// resampling of the same segment put a point 1e-16 m to the side, over
/// no data. At a line of the sampling rule the check takes the worst side.
#[test]
fn a_segment_through_a_checkerboard_corner_is_refused() {
    // 2 × 2 cells of 1 m: water in the north-west and south-east cells.
    let d = model(2, 2, 1.0, |x, y| {
        if (x < 1.0) == (y > 1.0) {
            10.0
        } else {
            f32::NAN
        }
    });
    let water = SafeWater::new(&d, 0.0, 0.0, Vec::new(), 0.0);
    let mut report = water.report();
    // From the north-west cell to the south-east one, through the corner.
    let pts = [at(&d, 0.3, 1.7), at(&d, 1.7, 0.3)];
    assert!(water
        .check_polyline(&pts, "transit leg", 1, &mut report)
        .is_err());
    // Inside one water cell it passes.
    let pts = [at(&d, 0.3, 1.7), at(&d, 0.7, 1.3)];
    assert!(water
        .check_polyline(&pts, "transit leg", 1, &mut report)
        .is_ok());
}

/// A segment through a point where a line of cell centres meets a line of
/// cell edges is split there twice, a rounding error apart; the sliver
/// between the two splits may hold samples of two patches (here one ruled
/// by its nearest cell, 3 cm deep, and its neighbour, 1 m deep), and the
/// parabola through them dipped below zero: "survey leg passes over water
/// −0.03 m deep" on a plan that never goes under 3 cm (found by
/// `two_islands_on_a_flat_seabed_regression`, whose segment's shape is
/// used here). No depth of this model is below 3 cm, so no segment may be
/// refused for shallows.
#[test]
fn a_segment_through_a_lattice_corner_sees_no_phantom_dip() {
    let n = 14;
    // By (col, row): nodata at (7, 7), 3 cm round it, 1 m elsewhere.
    let d = model(n, n, 1.0, |x, y| {
        let (c, r) = (x.floor() as i64, n as i64 - 1 - y.floor() as i64);
        if (c, r) == (7, 7) {
            f32::NAN
        } else if (c - 7).abs() <= 1 && (r - 7).abs() <= 1 && r <= 7 {
            0.03
        } else {
            1.0
        }
    });
    let w = SafeWater::new(&d, 0.0, 0.0, vec![], 0.0);
    let local = |gx: f64, gy: f64| {
        let c0 = d.cell_centre(0, 0);
        [c0[0] + gx * d.dx, c0[1] - gy * d.dy]
    };
    let mut refused = Vec::new();
    let mut tried = 0;
    // Corners round the nodata cell where a centre line (integer grid x)
    // meets an edge line (half-integer grid y); the segment of the failing
    // plan, shifted there, and scaled by a hair so the rounding varies.
    for (cx, cy) in [(6.0, 6.5), (7.0, 6.5), (8.0, 6.5), (6.0, 7.5), (8.0, 7.5)] {
        for k in 0..400 {
            let s = 1.0 + k as f64 * 1.37e-4;
            let a = local(cx + 0.358_578_643_761_58 * s, cy + 0.507_106_781_005_86 * s);
            let b = local(cx - 0.607_106_781_157_2 * s, cy - 0.858_578_643_761_58 * s);
            for (a, b) in [(a, b), (b, a)] {
                for check in [false, true] {
                    tried += 1;
                    if let Some((p, Hazard::Shallow { depth_m })) =
                        w.seabed_crossed_within(a, b, check)
                    {
                        refused.push((cx, cy, k, check, p, depth_m));
                    }
                }
            }
        }
    }
    assert!(
        refused.is_empty(),
        "{} of {tried} refused, first {:?}",
        refused.len(),
        refused.first()
    );
}
