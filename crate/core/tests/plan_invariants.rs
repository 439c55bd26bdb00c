//! Property tests of the planning stages' invariants (docs/algorithm.md §3) on
//! generated depth fields and ROIs: the tour is checked inside `plan_area`
//! (`check_invariants`), the rest here.

use geo::{LineString, MultiPolygon, Polygon};
use proptest::prelude::*;
use swathplan_core::config::sensor::SensorConfig;
use swathplan_core::config::AperturePer;
use swathplan_core::config::Banding;
use swathplan_core::config::PlanConfig;
use swathplan_core::config::Planner;
use swathplan_core::config::TreeKind;
use swathplan_core::input::depth::{DepthModel, ValueConvention};
use swathplan_core::input::raster::{GeoTransform, Raster};
use swathplan_core::planners::{plan_area, Plan};
use swathplan_core::progress::NoProgress;
use swathplan_core::safety::CHECK_SLACK_M;

/// An `n`×`n` grid of 1 m cells in EPSG:32631 with depth `f(x, y)` at the
/// cell centres (metres from the south-west corner; NaN: no data).
fn grid(n: usize, f: impl Fn(f64, f64) -> f32) -> DepthModel {
    let mut values = Vec::with_capacity(n * n);
    for r in 0..n {
        for c in 0..n {
            values.push(f(c as f64 + 0.5, (n - r) as f64 - 0.5));
        }
    }
    let r = Raster {
        width: n,
        height: n,
        transform: GeoTransform {
            x0: 430_000.0,
            y0: 4_650_000.0,
            dx: 1.0,
            dy: 1.0,
        },
        epsg: Some(32631),
        values,
    };
    DepthModel::from_raster(&r, ValueConvention::Depth).unwrap()
}

/// `base` plus the Gaussian bumps `(x, y, amplitude, radius)` at `(x, y)`.
fn bumped(base: f64, bumps: &[(f64, f64, f64, f64)], x: f64, y: f64) -> f64 {
    let mut d = base;
    for &(bx, by, amp, rad) in bumps {
        d += amp * (-((x - bx).powi(2) + (y - by).powi(2)) / (rad * rad)).exp();
    }
    d
}

/// Depth = base + sum of Gaussian bumps, on a `n`×`n` grid of 1 m cells.
fn field(n: usize, base: f64, bumps: &[(f64, f64, f64, f64)]) -> DepthModel {
    grid(n, |x, y| bumped(base, bumps, x, y).max(0.5) as f32)
}

/// A star-shaped polygon around the grid centre, optionally with a hole.
fn star(d: &DepthModel, radii: &[f64], hole: Option<f64>) -> MultiPolygon<f64> {
    let b = d.bounds();
    let (cx, cy) = ((b[0] + b[2]) / 2.0, (b[1] + b[3]) / 2.0);
    let half = (b[2] - b[0]) / 2.0;
    let ring = |rs: &[f64], scale: f64| -> LineString<f64> {
        let n = rs.len();
        let mut pts: Vec<(f64, f64)> = (0..n)
            .map(|i| {
                let t = i as f64 / n as f64 * std::f64::consts::TAU;
                (
                    cx + rs[i] * scale * half * t.cos(),
                    cy + rs[i] * scale * half * t.sin(),
                )
            })
            .collect();
        pts.push(pts[0]);
        LineString::from(pts)
    };
    let holes = hole.map(|h| vec![ring(&[1.0; 12], h)]).unwrap_or_default();
    MultiPolygon(vec![Polygon::new(ring(radii, 0.95), holes)])
}

fn cfg(planner: Planner, banding: Banding) -> PlanConfig {
    PlanConfig {
        planner,
        banding,
        sensor: SensorConfig {
            beams: 64,
            resolution_m: 0.1,
            ..SensorConfig::default()
        },
        check_invariants: true,
        ..PlanConfig::default()
    }
}

fn check_legs(p: &Plan) {
    let (lo, hi) = p.config.sensor.aperture.limits();
    assert!(!p.legs.is_empty());
    for (i, l) in p.legs.iter().enumerate() {
        assert_eq!(l.leg_id as usize, i + 1);
        assert!(
            l.aperture_deg >= lo - 1e-9 && l.aperture_deg <= hi + 1e-9,
            "aperture {} outside limits",
            l.aperture_deg
        );
        assert!(l.length_m > 0.0 && l.points_proj.len() >= 2);
    }
    // Legs are contiguous: each starts where the previous ended.
    for w in p.legs.windows(2) {
        let (a, b) = (w[0].points_proj.last().unwrap(), w[1].points_proj[0]);
        assert!(
            (a[0] - b[0]).hypot(a[1] - b[1]) < 1e-6,
            "gap between legs {} and {}",
            w[0].leg_id,
            w[1].leg_id
        );
    }
    let total: f64 = p.legs.iter().map(|l| l.length_m).sum();
    assert!((total - p.path_length_m).abs() < 1e-6);
}

/// MDNUC: per part, each non-root region is entered exactly once from its
/// parent and left once back to it, so region crossings = 2·(R−1).
fn check_regions_entered_once(p: &Plan) {
    // Consecutive survey legs; a transit (between separate parts) breaks
    // the chain.
    let mut crossings = std::collections::HashMap::new();
    for w in p.legs.windows(2) {
        if !(w[0].logging && w[1].logging) {
            continue;
        }
        let (a, b) = (w[0].region.unwrap(), w[1].region.unwrap());
        if a != b {
            *crossings.entry((a, b)).or_insert(0) += 1;
        }
    }
    let tree: std::collections::HashSet<(u32, u32)> = p
        .gates
        .iter()
        .map(|g| (g.from_region, g.to_region))
        .collect();
    for g in &p.gates {
        assert_eq!(
            crossings.get(&(g.from_region, g.to_region)),
            Some(&1),
            "region {} not entered exactly once",
            g.to_region
        );
        assert_eq!(
            crossings.get(&(g.to_region, g.from_region)),
            Some(&1),
            "region {} not left exactly once",
            g.to_region
        );
    }
    for k in crossings.keys() {
        assert!(
            tree.contains(k) || tree.contains(&(k.1, k.0)),
            "crossing {k:?} is not through a gate"
        );
    }
    assert_eq!(p.gates.len(), p.regions.len() - p.parts);
    let distinct = p.gates.iter().all(|g| {
        let ap = |r: u32| p.regions[r as usize].aperture_deg;
        (ap(g.from_region) - ap(g.to_region)).abs() > 1e-9
    });
    if distinct && p.parts == 1 {
        assert_eq!(p.aperture_changes, 2 * (p.regions.len() - 1));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    #[test]
    fn mdnuc_invariants(
        bumps in prop::collection::vec((0.0..160.0f64, 0.0..160.0f64, -6.0..14.0f64, 8.0..40.0f64), 1..5),
        radii in prop::collection::vec(0.55..1.0f64, 5..11),
        hole in prop::option::of(0.1..0.3f64),
        bands in 2usize..5,
        heading in prop::option::of(0.0..180.0f64),
    ) {
        let d = field(160, 8.0, &bumps);
        let area = star(&d, &radii, hole);
        let mut c = cfg(Planner::Mdnuc, Banding::Equal(bands));
        c.heading_deg = heading;
        match plan_area(&d, &area, &c, &mut NoProgress) {
            Ok(p) => {
                check_legs(&p);
                check_regions_entered_once(&p);
            }
            // A flat field cannot be cut into bands: that is a clean error.
            Err(e) => prop_assert!(e.to_string().contains("band") || e.to_string().contains("break"), "{e}"),
        }
    }

    #[test]
    fn baselines_keep_leg_invariants(
        bumps in prop::collection::vec((0.0..160.0f64, 0.0..160.0f64, -6.0..14.0f64, 8.0..40.0f64), 1..4),
        radii in prop::collection::vec(0.55..1.0f64, 5..9),
        hole in prop::option::of(0.1..0.3f64),
    ) {
        let d = field(160, 8.0, &bumps);
        let area = star(&d, &radii, hole);
        for planner in [Planner::Nuc, Planner::Bf, Planner::Mdbf] {
            let p = plan_area(&d, &area, &cfg(planner, Banding::Quantile(2)), &mut NoProgress).unwrap();
            check_legs(&p);
            if planner != Planner::Mdbf {
                // One aperture everywhere.
                let a0 = p.legs[0].aperture_deg;
                prop_assert!(p.legs.iter().all(|l| (l.aperture_deg - a0).abs() < 1e-9));
            }
        }
    }
}

/// Settings where shallow water is depth-limited: W = 12.8 m needs more
/// than 150° above 1.7 m, and the fields below reach 0.5 m.
fn shallow_cfg(planner: Planner, tree: TreeKind) -> PlanConfig {
    PlanConfig {
        tree,
        sensor: SensorConfig {
            beams: 128,
            resolution_m: 0.1,
            ..SensorConfig::default()
        },
        ..cfg(planner, Banding::Quantile(3))
    }
}

/// Every face of a region is at most the region's face size (the
/// refinement reached its target; closure only makes faces smaller).
fn check_face_sizes(p: &Plan) {
    for (f, v) in p.mesh.faces.iter().enumerate() {
        let q = v.map(|i| p.mesh.vertices[i as usize]);
        let shortest = (0..3)
            .map(|k| {
                let (a, b) = (q[k], q[(k + 1) % 3]);
                (a[0] - b[0]).hypot(a[1] - b[1])
            })
            .fold(f64::MAX, f64::min);
        let r = &p.regions[p.face_region[f] as usize];
        assert!(
            shortest <= r.face_side_m * (1.0 + 1e-9),
            "face {f}: leg {shortest} > region {} size {}",
            r.id,
            r.face_side_m
        );
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 16, .. ProptestConfig::default() })]

    /// mdnuc+ and the comb tree on random shallow seabeds: the mesh and
    /// tour invariants (checked inside `plan_area`), regions entered once
    /// through their gates, legs contiguous within the aperture limits.
    #[test]
    fn mdnuc_plus_and_comb_invariants(
        bumps in prop::collection::vec((0.0..160.0f64, 0.0..160.0f64, -2.5..14.0f64, 8.0..40.0f64), 1..5),
        radii in prop::collection::vec(0.55..1.0f64, 5..11),
        hole in prop::option::of(0.1..0.3f64),
        heading in prop::option::of(0.0..180.0f64),
        quantile in 0.0..0.5f64,
    ) {
        let d = field(160, 3.0, &bumps);
        let area = star(&d, &radii, hole);
        for (planner, tree) in [
            (Planner::MdnucPlus, TreeKind::Bfs),
            (Planner::MdnucPlus, TreeKind::Comb),
            (Planner::Mdnuc, TreeKind::Comb),
        ] {
            let mut c = shallow_cfg(planner, tree);
            c.heading_deg = heading;
            c.depth_quantile = quantile;
            let p = plan_area(&d, &area, &c, &mut NoProgress).unwrap();
            check_legs(&p);
            check_regions_entered_once(&p);
            if planner == Planner::MdnucPlus {
                check_face_sizes(&p);
            }
        }
    }

    /// Per-leg apertures on every planner: legs stay valid and, within a
    /// stretch of survey legs between transits, every run of one aperture
    /// between two changes is at least `min_leg_m` long.
    #[test]
    fn per_leg_apertures_keep_leg_invariants(
        bumps in prop::collection::vec((0.0..160.0f64, 0.0..160.0f64, -6.0..14.0f64, 8.0..40.0f64), 1..4),
        radii in prop::collection::vec(0.55..1.0f64, 5..9),
        min_leg in 5.0..40.0f64,
    ) {
        let d = field(160, 8.0, &bumps);
        let area = star(&d, &radii, None);
        for planner in [Planner::Mdnuc, Planner::Nuc, Planner::Bf, Planner::Mdbf, Planner::MdnucPlus] {
            let mut c = cfg(planner, Banding::Quantile(2));
            c.aperture_per = AperturePer::Leg;
            c.min_leg_m = min_leg;
            let p = plan_area(&d, &area, &c, &mut NoProgress).unwrap();
            check_legs(&p);
            for chain in p.legs.split(|l| !l.logging) {
                let mut stretches = vec![0.0];
                for w in chain.windows(2) {
                    *stretches.last_mut().unwrap() += w[0].length_m;
                    if w[0].aperture_deg != w[1].aperture_deg {
                        stretches.push(0.0);
                    }
                }
                if let Some(l) = chain.last() {
                    *stretches.last_mut().unwrap() += l.length_m;
                }
                if stretches.len() > 1 {
                    for s in &stretches {
                        prop_assert!(*s >= min_leg - 1e-6, "{planner:?}: stretch {s} < {min_leg}");
                    }
                }
            }
        }
    }
}

/// On a plain rectangle the comb's straightened tour is one pass each way
/// per row of faces: far fewer heading changes over 45° than the
/// breadth-first tour, at a similar length, with the invariants checked.
#[test]
fn comb_tour_has_fewer_turns_than_bfs() {
    let d = field(160, 10.0, &[]);
    let b = d.bounds();
    let area = MultiPolygon(vec![Polygon::new(
        LineString::from(vec![
            (b[0] + 2.0, b[1] + 40.0),
            (b[2] - 2.0, b[1] + 40.0),
            (b[2] - 2.0, b[3] - 40.0),
            (b[0] + 2.0, b[3] - 40.0),
            (b[0] + 2.0, b[1] + 40.0),
        ]),
        vec![],
    )]);
    let plan = |tree: TreeKind| {
        let mut c = cfg(Planner::Nuc, Banding::Single);
        c.tree = tree;
        plan_area(&d, &area, &c, &mut NoProgress).unwrap()
    };
    let turns = |p: &Plan| {
        let pts: Vec<[f64; 2]> = p.legs.iter().flat_map(|l| l.points_proj.clone()).collect();
        swathplan_core::route::path::turns(&pts, 45.0)
    };
    let (bfs, comb) = (plan(TreeKind::Bfs), plan(TreeKind::Comb));
    check_legs(&comb);
    assert!(
        2 * turns(&comb) < turns(&bfs),
        "comb {} vs bfs {} turns",
        turns(&comb),
        turns(&bfs)
    );
    assert!(comb.path_length_m < 1.1 * bfs.path_length_m);
}

#[test]
fn separate_water_bodies_are_joined_by_transits() {
    // A ridge of land (depth 0.5 → excluded via min depth) splits the area.
    let d = field(160, 10.0, &[]);
    let b = d.bounds();
    let poly = |x0: f64, x1: f64| {
        Polygon::new(
            LineString::from(vec![
                (x0, b[1] + 5.0),
                (x1, b[1] + 5.0),
                (x1, b[3] - 5.0),
                (x0, b[3] - 5.0),
                (x0, b[1] + 5.0),
            ]),
            vec![],
        )
    };
    let area = MultiPolygon(vec![
        poly(b[0] + 5.0, b[0] + 70.0),
        poly(b[0] + 90.0, b[2] - 5.0),
    ]);
    let p = plan_area(
        &d,
        &area,
        &cfg(Planner::Mdnuc, Banding::Single),
        &mut NoProgress,
    )
    .unwrap();
    assert_eq!(p.parts, 2);
    let transits = p.legs.iter().filter(|l| !l.logging).count();
    assert_eq!(transits, 1);
    check_legs(&p);
}

/// Adaptive lines: logging legs stay on navigable water (no land, nodata or
/// no-go shallows under the track, within the safety check's
/// [`CHECK_SLACK_M`] of depth: a line clipped at the minimum-depth isobath
/// ends on it, give or take the round trip through projected coordinates)
/// and near the ROI (at most a swath
/// outside it, the run-out a swath needs to reach the boundary).
fn check_adaptive(p: &Plan, d: &DepthModel, area: &MultiPolygon<f64>) {
    use geo::BoundingRect;
    check_legs(p);
    let r = area.bounding_rect().unwrap();
    let w = p.footprint_width_m;
    for l in p.legs.iter().filter(|l| l.logging) {
        for q in &l.points_proj {
            let q = d.to_local(q[0], q[1]);
            let depth = d.sample(q[0], q[1]);
            assert!(
                depth.is_some_and(|z| z + p.config.tide_m >= p.config.min_depth_m - CHECK_SLACK_M),
                "survey leg {} on land or no-go water at {q:?}: depth {depth:?} + tide {} < {}",
                l.leg_id,
                p.config.tide_m,
                p.config.min_depth_m
            );
            assert!(
                q[0] > r.min().x - w
                    && q[0] < r.max().x + w
                    && q[1] > r.min().y - w
                    && q[1] < r.max().y + w,
                "survey leg {} far outside the ROI at {q:?}",
                l.leg_id
            );
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, .. ProptestConfig::default() })]

    #[test]
    fn adaptive_legs_stay_on_water_near_the_roi(
        bumps in prop::collection::vec((0.0..160.0f64, 0.0..160.0f64, -6.0..14.0f64, 8.0..40.0f64), 1..5),
        radii in prop::collection::vec(0.55..1.0f64, 5..11),
        hole in prop::option::of(0.1..0.3f64),
        min_depth in 0.0..6.0f64,
        heading in prop::option::of(0.0..360.0f64),
    ) {
        let d = field(160, 8.0, &bumps);
        let area = star(&d, &radii, hole);
        let mut c = cfg(Planner::Adaptive, Banding::Single);
        c.min_depth_m = min_depth;
        c.heading_deg = heading;
        let p = plan_area(&d, &area, &c, &mut NoProgress).unwrap();
        check_adaptive(&p, &d, &area);
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 6, .. ProptestConfig::default() })]

    /// On simple seabeds (gentle bumps, a convex-ish ROI, no holes) the
    /// evaluator's swath coverage reaches the 99.5 % target.
    #[test]
    fn adaptive_covers_simple_seabeds(
        base in 8.0..25.0f64,
        bumps in prop::collection::vec((0.0..160.0f64, 0.0..160.0f64, -3.0..5.0f64, 20.0..50.0f64), 0..3),
        radii in prop::collection::vec(0.85..1.0f64, 6..9),
    ) {
        use swathplan_core::coverage::{evaluate, CoverageConfig};
        let d = field(160, base, &bumps);
        let area = star(&d, &radii, None);
        let p = plan_area(&d, &area, &cfg(Planner::Adaptive, Banding::Single), &mut NoProgress).unwrap();
        check_adaptive(&p, &d, &area);
        let ccfg = CoverageConfig { resolution_m: 0.1, beams: 64, sounding: false, ..CoverageConfig::default() };
        let cov = evaluate(&d, &area, &p.legs, &ccfg, &mut |_| true).unwrap();
        prop_assert!(cov.stats.coverage_pct >= 99.5, "swath coverage {:.3} %", cov.stats.coverage_pct);
    }
}

/// A random seabed on which the adaptive planner's legs were not contiguous
/// (a gap between two legs) — found by `adaptive_legs_stay_on_water_near_the_roi`
/// searched around its earlier shrunk case.
#[test]
fn adaptive_legs_are_contiguous_regression() {
    let bumps = [
        (
            105.83 + 0.003792552181795448,
            30.13 + 0.002588196187744018,
            13.49 + 0.0016735199587049644,
            33.55,
        ),
        (0.0, 0.0, 13.04, 8.0),
        (32.81, 105.45, -5.86, 36.68),
    ];
    let d = field(160, 8.0, &bumps);
    let radii = [
        0.78 + 0.0005798814491199266,
        0.93 - 0.002055218994110625,
        0.55,
        0.96,
        0.66,
    ];
    let area = star(&d, &radii, None);
    let mut c = cfg(Planner::Adaptive, Banding::Single);
    c.min_depth_m = 5.388339028804226;
    c.heading_deg = Some(0.0);
    let p = plan_area(&d, &area, &c, &mut NoProgress).unwrap();
    check_adaptive(&p, &d, &area);
}

/// A survey leg that ends on the minimum-depth isobath, 7e-12 m shallower
/// after the round trip through projected coordinates — found (unseeded) by
/// `adaptive_legs_stay_on_water_near_the_roi`, whose check had no slack where
/// the core's safety check allows `CHECK_SLACK_M`.
#[test]
fn adaptive_leg_on_shallow_water_regression() {
    let bumps = [
        (
            130.2305952779186,
            159.57896182340426,
            -2.7204843505893823,
            16.80061366448287,
        ),
        (
            19.78760163065169,
            14.300410411180108,
            -5.224856993872982,
            38.31526637516032,
        ),
    ];
    let d = field(160, 8.0, &bumps);
    let radii = [
        0.55,
        0.9145034439938523,
        0.55,
        0.55,
        0.8614150446512581,
        0.8829065545359683,
        0.55,
    ];
    let area = star(&d, &radii, None);
    let mut c = cfg(Planner::Adaptive, Banding::Single);
    c.min_depth_m = 5.431209030252333;
    c.heading_deg = Some(75.11036374299272);
    let p = plan_area(&d, &area, &c, &mut NoProgress).unwrap();
    check_adaptive(&p, &d, &area);
}

/// A seabed with islands (no data where the bumps rise above 1 m depth) on
/// an `n`×`n` grid of 1 m cells.
fn islands(n: usize, base: f64, bumps: &[(f64, f64, f64, f64)]) -> DepthModel {
    grid(n, |x, y| match bumped(base, bumps, x, y) {
        d if d < 1.0 => f32::NAN,
        d => d as f32,
    })
}

/// The safety invariant of issue 14, checked independently of the core's
/// `SafeWater`: every leg resampled every quarter cell, bilinear on
/// `DepthModel::sample`, is on charted water at least the minimum depth
/// deep after tide and outside every no-go polygon.
fn check_sailed_water(p: &Plan, d: &DepthModel, nogo: &[MultiPolygon<f64>]) {
    use geo::Contains;
    let step = 0.25 * d.dx.min(d.dy);
    for l in &p.legs {
        let pts: Vec<[f64; 2]> = l
            .points_proj
            .iter()
            .map(|q| d.to_local(q[0], q[1]))
            .collect();
        for w in pts.windows(2) {
            let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
            let k = (len / step).ceil().max(1.0) as usize;
            for i in 0..=k {
                let t = i as f64 / k as f64;
                let q = [
                    w[0][0] + t * (w[1][0] - w[0][0]),
                    w[0][1] + t * (w[1][1] - w[0][1]),
                ];
                let z = d.sample(q[0], q[1]);
                assert!(
                    // 1 µm: the check's slack for the projected round trip.
                    z.is_some_and(|z| z + p.config.tide_m >= p.config.min_depth_m - 1e-6),
                    "{} leg {} ({}) at {q:?}: depth {z:?}, minimum {}",
                    p.config.planner.as_str(),
                    l.leg_id,
                    if l.logging { "survey" } else { "transit" },
                    p.config.min_depth_m
                );
                let pt = geo::Point::new(q[0], q[1]);
                assert!(
                    !nogo.iter().any(|a| a.contains(&pt)),
                    "{} leg {} inside a no-go area at {q:?}",
                    p.config.planner.as_str(),
                    l.leg_id
                );
            }
        }
        // As exported: WGS 84 files carry 1e-8° (about 1 mm), so an
        // independent reader sees every vertex up to a millimetre off. The
        // sailed water must not depend on that (a path along a row of cell
        // centres next to no data did): no data nowhere, and the depth
        // within a centimetre of the minimum.
        for j in [[1e-3, 1e-3], [-1e-3, 1e-3], [1e-3, -1e-3], [-1e-3, -1e-3]] {
            let moved: Vec<[f64; 2]> = pts.iter().map(|q| [q[0] + j[0], q[1] + j[1]]).collect();
            for w in moved.windows(2) {
                let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                let k = (len / step).ceil().max(1.0) as usize;
                for i in 0..=k {
                    let t = i as f64 / k as f64;
                    let q = [
                        w[0][0] + t * (w[1][0] - w[0][0]),
                        w[0][1] + t * (w[1][1] - w[0][1]),
                    ];
                    let z = d.sample(q[0], q[1]);
                    assert!(
                        z.is_some_and(|z| z + p.config.tide_m >= p.config.min_depth_m - 0.01),
                        "{} leg {} moved by {j:?} at {q:?}: depth {z:?}, minimum {}",
                        p.config.planner.as_str(),
                        l.leg_id,
                        p.config.min_depth_m
                    );
                }
            }
        }
    }
}

/// Plans one random case with every planner and checks the sailed water.
/// `avoid`: rectangles (x0, y0, w, h) in cells.
fn every_planner_on_safe_water(
    bumps: &[(f64, f64, f64, f64)],
    radii: &[f64],
    hole: Option<f64>,
    min_depth: f64,
    clearance: f64,
    avoid: &[(f64, f64, f64, f64)],
) {
    use geo::BooleanOps;
    use swathplan_core::planners::{plan_area_with, PlanError};
    use swathplan_core::safety::NoGo;
    let d = islands(64, 7.0, bumps);
    let mut area = star(&d, radii, hole);
    let b = d.bounds();
    let nogo: Vec<MultiPolygon<f64>> = avoid
        .iter()
        .map(|&(x, y, w, h)| {
            let (x, y) = (b[0] + x, b[1] + y);
            MultiPolygon(vec![Polygon::new(
                LineString::from(vec![(x, y), (x + w, y), (x + w, y + h), (x, y + h), (x, y)]),
                vec![],
            )])
        })
        .collect();
    for a in &nogo {
        area = area.difference(a);
    }
    let zones: Vec<NoGo> = nogo
        .iter()
        .enumerate()
        .map(|(i, a)| NoGo {
            name: format!("avoid {i}"),
            area: a.clone(),
        })
        .collect();
    for planner in Planner::ALL {
        let mut c = cfg(planner, Banding::Equal(2));
        c.min_depth_m = min_depth;
        c.clearance_m = clearance;
        c.check_invariants = false;
        match plan_area_with(&d, &area, &c, None, &zones, &mut NoProgress) {
            Ok(p) => check_sailed_water(&p, &d, &nogo),
            Err(e @ (PlanError::Unsafe(_) | PlanError::Invariant { .. })) => {
                panic!("{}: {e}", planner.as_str())
            }
            // Nothing left to plan (all shallow, no line fits): not a plan.
            Err(_) => {}
        }
    }
}

/// Regression (every_planner_stays_on_safe_water, case 659 of seed 14): an
/// adaptive transit whose cut end lay just at the clearance was refused
/// after the round trip through projected coordinates.
#[test]
fn clearance_at_a_cut_end_survives_the_projected_round_trip() {
    every_planner_on_safe_water(
        &[(
            24.85121032287595,
            55.809391706586055,
            -2.503603657045266,
            10.03905585796086,
        )],
        &[
            0.9253783456218238,
            0.6231279138032946,
            0.6431705077726017,
            0.6674214822087338,
            0.7818862658994359,
            0.59972522054617,
            0.8584926034579896,
        ],
        None,
        0.0,
        2.723487894070025,
        &[(
            9.39662029787683,
            29.5853751316877,
            17.825124252723413,
            7.222748722517401,
        )],
    );
}

/// Regression (every_planner_stays_on_safe_water, case 845 of seed 14): an
/// adaptive transit across the edge of a bilinear patch next to an island,
/// where the depth jumps from the nearest cell's to the patch's, dipped
/// below the minimum depth just inside the patch.
#[test]
fn depth_jump_at_a_patch_edge_is_checked_from_inside_the_patch() {
    every_planner_on_safe_water(
        &[
            (
                0.0,
                37.30708747902675,
                -6.473309787846421,
                9.621548971899209,
            ),
            (
                31.439326256689977,
                35.54882487541225,
                -10.257505482342598,
                3.738260726731705,
            ),
            (
                0.0,
                57.67501937302216,
                -7.742686901107923,
                10.23490785455759,
            ),
        ],
        &[
            0.55,
            0.55,
            0.55,
            0.7110387403403073,
            0.8018929197695964,
            0.55,
            0.55,
        ],
        None,
        2.68684764503012,
        0.0,
        &[],
    );
}

proptest! {
    // Seeded: the same cases every run (and in CI); 2000 cases run in about
    // a minute of `cargo test` on two cores.
    #![proptest_config(ProptestConfig {
        cases: 2000,
        rng_seed: proptest::test_runner::RngSeed::Fixed(14),
        failure_persistence: None,
        .. ProptestConfig::default()
    })]

    #[test]
    fn every_planner_stays_on_safe_water(
        bumps in prop::collection::vec((0.0..64.0f64, 0.0..64.0f64, -12.0..8.0f64, 3.0..14.0f64), 1..6),
        radii in prop::collection::vec(0.55..1.0f64, 5..11),
        hole in prop::option::of(0.1..0.3f64),
        min_depth in 0.0..5.0f64,
        clearance in prop::option::of(0.0..3.0f64),
        avoid in prop::collection::vec((0.0..60.0f64, 0.0..60.0f64, 1.0..20.0f64, 0.5..12.0f64), 0..3),
    ) {
        every_planner_on_safe_water(&bumps, &radii, hole, min_depth, clearance.unwrap_or(0.0), &avoid);
    }
}

/// Regression (every_planner_stays_on_safe_water, seed 14, shrunk): after
/// the adaptive sweep cast its predicted swaths square to each run, an
/// adaptive transit crossed the no-go area 'avoid 0' and the plan was
/// refused by the safety check.
#[test]
fn adaptive_transit_outside_a_no_go_area_regression() {
    every_planner_on_safe_water(
        &[
            (
                29.739452581734206,
                25.03231210522903,
                2.4034292401424437,
                10.102107570060301,
            ),
            (
                36.155191416848176,
                46.678401305102525,
                -9.4391834809039,
                7.0631270828303006,
            ),
            (
                10.897758601393692,
                40.545232476629494,
                -4.483632579836023,
                6.4468949282677945,
            ),
        ],
        &[
            0.7099041160378987,
            0.8584064433886731,
            0.8257151272832134,
            0.6469586699293636,
            0.6864562195667911,
            0.6064890273421182,
            0.5822254204893178,
        ],
        Some(0.19843960416775133),
        4.358983920137114,
        0.0,
        &[
            (
                0.0,
                26.136638084963927,
                19.13210634407083,
                3.6544119302203715,
            ),
            (
                23.195966195597546,
                13.836405064461275,
                14.549552910371778,
                7.099121042550514,
            ),
        ],
    );
}

/// Two basins that no water joins (nodata between them, as on the Puget
/// Sound grid, where 80 % of the raster is unsurveyed): the tour's transit
/// from one to the other has no safe route, the repair cuts it and leaves
/// the basin it cannot reach out, and the plan says so. It must not also
/// say the transit is "a straight line over land … check it before
/// sailing": no such line is in the plan (the safety check passed), and a
/// crew would look for one.
#[test]
fn no_stale_warning_of_a_transit_over_land() {
    let d = grid(160, |x, _| {
        if (70.0..90.0).contains(&x) {
            f32::NAN
        } else {
            12.0
        }
    });
    let b = d.bounds();
    let area = MultiPolygon(vec![Polygon::new(
        LineString::from(vec![
            (b[0] + 5.0, b[1] + 5.0),
            (b[2] - 5.0, b[1] + 5.0),
            (b[2] - 5.0, b[3] - 5.0),
            (b[0] + 5.0, b[3] - 5.0),
            (b[0] + 5.0, b[1] + 5.0),
        ]),
        vec![],
    )]);
    for planner in [Planner::Mdnuc, Planner::Bf, Planner::Adaptive] {
        let p = plan_area(&d, &area, &cfg(planner, Banding::Single), &mut NoProgress).unwrap();
        assert!(
            p.warnings.iter().any(|w| w.contains("left out")),
            "{planner:?}: the unreachable basin is not reported: {:?}",
            p.warnings
        );
        assert!(
            !p.warnings
                .iter()
                .any(|w| w.contains("straight line over land")),
            "{planner:?}: {:?}",
            p.warnings
        );
    }
}
