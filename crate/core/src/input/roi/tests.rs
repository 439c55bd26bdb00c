use super::*;
use crate::input::depth::ValueConvention;
use crate::input::raster::{GeoTransform, Raster};

fn utm31() -> Crs {
    Crs::from_epsg(32631).unwrap()
}

/// The pyproj-checked point (3.2237, 42.0435) → (518513.68, 4654630.20);
/// we build a lon/lat square around the inverse of a UTM square.
fn lonlat_of(crs: &Crs, pts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut v = pts.to_vec();
    crate::input::crs::to_wgs84(crs, &mut v).unwrap();
    v
}

fn ring_json(r: &[[f64; 2]]) -> String {
    let mut s: Vec<String> = r
        .iter()
        .map(|p| format!("[{:.12},{:.12}]", p[0], p[1]))
        .collect();
    s.push(s[0].clone());
    format!("[{}]", s.join(","))
}

#[test]
fn wgs84_polygon_with_hole_reprojects_with_right_area() {
    let utm = utm31();
    // A 2 km × 1 km rectangle with a 500 m × 200 m hole, defined in UTM.
    let (e0, n0) = (515000.0, 4650000.0);
    let outer = [
        [e0, n0],
        [e0 + 2000.0, n0],
        [e0 + 2000.0, n0 + 1000.0],
        [e0, n0 + 1000.0],
    ];
    let hole = [
        [e0 + 500.0, n0 + 300.0],
        [e0 + 500.0, n0 + 500.0],
        [e0 + 1000.0, n0 + 500.0],
        [e0 + 1000.0, n0 + 300.0],
    ];
    let text = format!(
        r#"{{"type":"Feature","properties":{{}},"geometry":{{"type":"Polygon","coordinates":[{},{}]}}}}"#,
        ring_json(&lonlat_of(&utm, &outer)),
        ring_json(&lonlat_of(&utm, &hole))
    );
    let roi = parse_roi(&text, &utm).unwrap();
    let expected = 2000.0 * 1000.0 - 500.0 * 200.0;
    assert!(
        (roi.area_m2() / expected - 1.0).abs() < 1e-3,
        "{}",
        roi.area_m2()
    );
    assert_eq!(roi.area.0.len(), 1);
    assert_eq!(roi.area.0[0].interiors().len(), 1);
    assert!(roi.warnings.is_empty(), "{:?}", roi.warnings);
    let b = roi.bounds().unwrap();
    assert!(
        (b[0] - e0).abs() < 0.01 && (b[3] - n0 - 1000.0).abs() < 0.01,
        "{b:?}"
    );
    let local = roi.translated(-e0, -n0);
    assert!((local.unsigned_area() - roi.area_m2()).abs() < 1e-3);
}

#[test]
fn long_lonlat_edges_are_densified() {
    // A 1° × 1° lon/lat square: its parallels are curves in UTM.
    let text = r#"{"type":"Polygon","coordinates":[[[2,41],[4,41],[4,42],[2,42],[2,41]]]}"#;
    let roi = parse_roi(text, &utm31()).unwrap();
    assert!(roi.area.0[0].exterior().0.len() > 20);
    // Cross-check the area with the geodesic area on the ellipsoid,
    // scaled by the UTM scale (k≈0.9996 on the central meridian, grows
    // away from it): within 0.2 % of the geodesic area.
    let geodesic = {
        use geo::GeodesicArea;
        let p = Polygon::new(
            LineString::from(vec![(2.0, 41.0), (4.0, 41.0), (4.0, 42.0), (2.0, 42.0)]),
            vec![],
        );
        p.geodesic_area_unsigned()
    };
    let ratio = roi.area_m2() / geodesic;
    assert!((0.998..1.0).contains(&ratio), "{ratio}");
}

#[test]
fn legacy_crs_member_is_honoured() {
    let text = r#"{"type":"FeatureCollection","crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32631"}},
        "features":[{"type":"Feature","properties":{"name":"a"},"geometry":{"type":"Polygon","coordinates":[[[518345,4654455],[518695,4654455],[518695,4654805],[518345,4654805],[518345,4654455]]]}}]}"#;
    let roi = parse_roi(text, &utm31()).unwrap();
    assert!((roi.area_m2() - 350.0 * 350.0).abs() < 1e-6);
    // The same numbers without the crs member are not lon/lat.
    let no_crs = text.replace(
        r#""crs":{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32631"}},"#,
        "",
    );
    let e = parse_roi(&no_crs, &utm31()).unwrap_err();
    assert!(matches!(e, RoiError::LooksProjected { .. }), "{e}");
    // 2008 EPSG form, in another CRS (ETRS89 / UTM 30N → WGS 84 / UTM 31N).
    let etrs = r#"{"type":"Polygon","crs":{"type":"EPSG","properties":{"code":25830}},"coordinates":[[[770000,4650000],[771000,4650000],[771000,4651000],[770000,4651000]]]}"#;
    let roi = parse_roi(etrs, &utm31()).unwrap();
    assert!(
        (roi.area_m2() / 1e6 - 1.0).abs() < 2e-3,
        "{}",
        roi.area_m2()
    ); // scale factors differ
       // An unknown code names the fix.
    let bad = text.replace("32631", "99999");
    let msg = parse_roi(&bad, &utm31()).unwrap_err().to_string();
    assert!(msg.contains("unknown EPSG code 99999"), "{msg}");
    let bad = text.replace(r#""type":"name""#, r#""type":"link""#);
    assert!(matches!(
        parse_roi(&bad, &utm31()),
        Err(RoiError::BadCrsMember(_))
    ));
}

#[test]
fn wkt_in_target_crs() {
    let roi = parse_roi(
        "POLYGON ((0 0, 100 0, 100 100, 0 100, 0 0), (10 10, 20 10, 20 20, 10 20, 10 10))",
        &utm31(),
    )
    .unwrap();
    assert!((roi.area_m2() - 9900.0).abs() < 1e-9);
    // Unclosed ring, lower case, EWKT SRID.
    let roi = parse_roi(
        "multipolygon(((0 0, 10 0, 10 10, 0 10)),((20 0, 30 0, 30 10, 20 10)))",
        &utm31(),
    )
    .unwrap();
    assert!((roi.area_m2() - 200.0).abs() < 1e-9);
    assert_eq!(roi.area.0.len(), 2);
    let roi = parse_roi(
        "SRID=4326;POLYGON((3.22 42.04, 3.23 42.04, 3.23 42.05, 3.22 42.05))",
        &utm31(),
    )
    .unwrap();
    assert!(roi.bounds().unwrap()[0] > 518000.0);
    let e = parse_roi("POLYGON((0 0, 1 0", &utm31()).unwrap_err();
    assert!(matches!(e, RoiError::WktSyntax(_)), "{e}");
    let e = parse_roi("LINESTRING(0 0, 1 1)", &utm31()).unwrap_err();
    assert!(matches!(e, RoiError::UnknownFormat), "{e}");
}

#[test]
fn multipolygon_and_several_features_are_unioned() {
    let utm = utm31();
    let sq =
        |e: f64, n: f64, s: f64| lonlat_of(&utm, &[[e, n], [e + s, n], [e + s, n + s], [e, n + s]]);
    let (e0, n0) = (510000.0, 4650000.0);
    // A MultiPolygon of two disjoint squares, plus a feature overlapping
    // the first by half, plus a LineString feature (ignored).
    let text = format!(
        r#"{{"type":"FeatureCollection","features":[
        {{"type":"Feature","properties":{{}},"geometry":{{"type":"MultiPolygon","coordinates":[[{}],[{}]]}}}},
        {{"type":"Feature","properties":{{}},"geometry":{{"type":"Polygon","coordinates":[{}]}}}},
        {{"type":"Feature","properties":{{"name":"track"}},"geometry":{{"type":"LineString","coordinates":[[3,42],[3.1,42.1]]}}}},
        {{"type":"Feature","properties":{{}},"geometry":null}}]}}"#,
        ring_json(&sq(e0, n0, 100.0)),
        ring_json(&sq(e0 + 1000.0, n0, 100.0)),
        ring_json(&sq(e0 + 50.0, n0, 100.0)),
    );
    let roi = parse_roi(&text, &utm).unwrap();
    assert!(
        (roi.area_m2() / 25000.0 - 1.0).abs() < 1e-3,
        "{}",
        roi.area_m2()
    );
    assert_eq!(roi.area.0.len(), 2);
    assert_eq!(roi.warnings.len(), 2, "{:?}", roi.warnings);
    assert!(
        roi.warnings[0].contains("feature 3 ('track')") && roi.warnings[0].contains("LineString")
    );
    assert!(roi.area.is_valid());
    // GeometryCollection of polygons as a bare geometry.
    let gc = format!(
        r#"{{"type":"GeometryCollection","geometries":[{{"type":"Polygon","coordinates":[{}]}},{{"type":"Point","coordinates":[3,42]}}]}}"#,
        ring_json(&sq(e0, n0, 100.0))
    );
    let roi = parse_roi(&gc, &utm).unwrap();
    assert!((roi.area_m2() / 10000.0 - 1.0).abs() < 1e-3);
    assert_eq!(roi.warnings.len(), 1);
}

#[test]
fn error_cases_have_one_line_messages() {
    let utm = utm31();
    type Case = (&'static str, fn(&RoiError) -> bool);
    let cases: Vec<Case> = vec![
        (r#"{"type":"Point","coordinates":[3,42]}"#, |e| {
            matches!(e, RoiError::NoPolygon("GeoJSON"))
        }),
        (r#"{"type":"FeatureCollection","features":[]}"#, |e| {
            matches!(e, RoiError::NoPolygon(_))
        }),
        (
            "{\"type\":\"Polygon\",\n \"coordinates\": [[[3,42],[3.1,42]]]] }",
            |e| matches!(e, RoiError::GeoJsonSyntax { line: 2, .. }),
        ),
        (r#"{"type":"Polygon","coordinates":"oops"}"#, |e| {
            matches!(
                e,
                RoiError::GeoJsonSyntax { .. } | RoiError::GeoJsonStructure(_)
            )
        }),
        (
            r#"{"type":"Polygon","coordinates":[[[3],[3.1,42],[3.1,42.1]]]}"#,
            |e| matches!(e, RoiError::ShortPosition { .. }),
        ),
        ("hello world", |e| matches!(e, RoiError::UnknownFormat)),
        ("ééééé;POLYGON((0 0, 1 0, 1 1))", |e| {
            matches!(e, RoiError::UnknownFormat)
        }),
        ("SRID=abc;POLYGON((0 0, 1 0, 1 1))", |e| {
            matches!(e, RoiError::Crs(_))
        }),
        ("", |e| matches!(e, RoiError::UnknownFormat)),
        (
            r#"{"type":"Polygon","coordinates":[[[3,42],[3.1,42],[3.2,42],[3,42]]]}"#,
            |e| matches!(e, RoiError::ZeroArea(_)),
        ),
        ("POLYGON((0 0, 1 1, 2 2, 0 0))", |e| {
            matches!(e, RoiError::ZeroArea(_))
        }),
        ("POLYGON((0 0, NaN 0, 1 1, 0 0))", |e| {
            matches!(e, RoiError::NonFinite { .. } | RoiError::WktSyntax(_))
        }),
        ("POLYGON((0 0, inf 0, 1 1, 0 0))", |e| {
            matches!(e, RoiError::NonFinite { .. } | RoiError::WktSyntax(_))
        }),
        (
            r#"{"type":"Polygon","coordinates":[[[3,42],[3.1,42],[3.1,1e999],[3,42]]]}"#,
            |e| matches!(e, RoiError::GeoJsonSyntax { .. }),
        ),
    ];
    for (text, ok) in cases {
        let e = parse_roi(text, &utm).unwrap_err();
        assert!(ok(&e), "{text}: {e:?}");
        let msg = e.to_string();
        assert!(!msg.contains('\n') && msg.contains(';'), "{msg}");
    }
    let e = parse_roi("POLYGON((0 0, 1 0, 1 1))", &Crs::wgs84()).unwrap_err();
    assert!(matches!(e, RoiError::GeographicTarget(4326)));
}

#[test]
fn bowtie_is_repaired_with_a_warning() {
    let roi = parse_roi("POLYGON((0 0, 100 100, 100 0, 0 100, 0 0))", &utm31()).unwrap();
    assert!((roi.area_m2() - 5000.0).abs() < 1e-6, "{}", roi.area_m2());
    assert_eq!(roi.area.0.len(), 2);
    assert!(roi.area.is_valid());
    assert_eq!(roi.warnings.len(), 1);
    assert!(
        roi.warnings[0].contains("repaired") && roi.warnings[0].contains("self-intersection"),
        "{:?}",
        roi.warnings
    );
    // A hole sticking out of the exterior is clipped.
    let roi = parse_roi(
        "POLYGON((0 0, 10 0, 10 10, 0 10, 0 0),(5 2, 15 2, 15 4, 5 4, 5 2))",
        &utm31(),
    )
    .unwrap();
    assert!((roi.area_m2() - 90.0).abs() < 1e-9, "{}", roi.area_m2());
    assert_eq!(roi.warnings.len(), 1);
}

#[test]
fn real_data_cove_roi_agrees_across_crs() {
    // SWATHPLAN_DATA, else the first ancestor of the crate holding
    // shared/data (../../../shared/data for /work/<name>/crate/core,
    // one level more for a worktree under /work/wt/<name>).
    let manifest = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let dir = std::env::var_os("SWATHPLAN_DATA")
        .map(std::path::PathBuf::from)
        .or_else(|| {
            manifest
                .ancestors()
                .map(|a| a.join("shared/data"))
                .find(|d| d.is_dir())
        });
    let folder = dir
        .unwrap_or_else(|| manifest.join("../../../shared/data"))
        .join("medes_islands_10m");
    let (Ok(wgs), Ok(utm_text)) = (
        std::fs::read_to_string(folder.join("roi_cove_wgs84.geojson")),
        std::fs::read_to_string(folder.join("roi_cove_utm31n.geojson")),
    ) else {
        println!("skipped: no data at {}", folder.display());
        return;
    };
    let utm = utm31();
    let a = parse_roi(&wgs, &utm).unwrap();
    let b = parse_roi(&utm_text, &utm).unwrap();
    let (aa, ab) = (a.area_m2(), b.area_m2());
    println!("cove: {aa:.1} m² from WGS 84, {ab:.1} m² from UTM 31N");
    assert!((aa / ab - 1.0).abs() < 1e-3, "{aa} vs {ab}");
    assert!(a.warnings.is_empty() && b.warnings.is_empty());
}

// ----- footprint -----

/// Footprint of a mask string ('#' = water), 10 m × 5 m cells.
fn fp(rows: &[&str]) -> (MultiPolygon<f64>, usize) {
    let h = rows.len();
    let w = rows[0].len();
    let mask: Vec<bool> = rows
        .iter()
        .flat_map(|r| r.bytes().map(|b| b == b'#'))
        .collect();
    let n = mask.iter().filter(|&&m| m).count();
    (trace_mask(&mask, w, h, -100.0, 50.0, 10.0, 5.0), n)
}

fn check_footprint(mp: &MultiPolygon<f64>, cells: usize) {
    assert!(
        (mp.unsigned_area() - cells as f64 * 50.0).abs() < 1e-6,
        "{} vs {}",
        mp.unsigned_area(),
        cells * 50
    );
    assert!(mp.is_valid(), "{:?}", mp.validation_errors());
    for p in &mp.0 {
        for r in std::iter::once(p.exterior()).chain(p.interiors()) {
            let v = &r.0[..r.0.len() - 1];
            for k in 0..v.len() {
                let (a, b, c) = (v[k], v[(k + 1) % v.len()], v[(k + 2) % v.len()]);
                let collinear = (a.x == b.x && b.x == c.x) || (a.y == b.y && b.y == c.y);
                assert!(!collinear, "collinear vertex at {b:?}");
            }
        }
    }
}

#[test]
fn footprint_island_hole_and_two_water_bodies() {
    let (mp, n) = fp(&[
        "##########....",
        "##########....",
        "###....###..##",
        "###....###..##",
        "##########..##",
        "##########....",
    ]);
    check_footprint(&mp, n);
    assert_eq!(mp.0.len(), 2);
    let holes: usize = mp.0.iter().map(|p| p.interiors().len()).sum();
    assert_eq!(holes, 1);
    let big = mp.0.iter().find(|p| p.interiors().len() == 1).unwrap();
    assert_eq!(big.exterior().0.len(), 5); // a rectangle, no collinear points
    assert_eq!(big.interiors()[0].0.len(), 5);
    // Exterior corner in local coordinates.
    let r = big.bounding_rect().unwrap();
    assert_eq!((r.min().x, r.max().y), (-100.0, 50.0));
    assert_eq!((r.max().x, r.min().y), (0.0, 20.0));
}

#[test]
fn footprint_diagonal_contacts_and_pinched_rings() {
    // Diagonal-only contact: two polygons. A ring through a saddle twice:
    // the hole touches the exterior at a point.
    let cases: &[&[&str]] = &[
        &["#.", ".#"],
        &[".#", "#."],
        &["####", "#..#", "#.##", "####"],
        &["#####", "#...#", "#.#.#", "#...#", "#####"],
        &["#####", "#.#.#", "##.##", "#.#.#", "#####"],
        &["..#..", ".#.#.", "#...#", ".#.#.", "..#.."],
        &["###.", "#.##", "###."],
        &["#"],
        &["."],
    ];
    for rows in cases {
        let (mp, n) = fp(rows);
        check_footprint(&mp, n);
    }
    let (mp, _) = fp(&["#.", ".#"]);
    assert_eq!(mp.0.len(), 2);
    let (mp, _) = fp(&["#####", "#...#", "#.#.#", "#...#", "#####"]);
    assert_eq!(mp.0.len(), 2); // ring and the island's water cell
    assert_eq!(mp.0.iter().map(|p| p.interiors().len()).sum::<usize>(), 1);
}

#[test]
fn footprint_random_masks_match_cell_count() {
    // Fixed-seed xorshift; masks of varying density.
    let mut s = 0x9E3779B97F4A7C15u64;
    let mut rnd = move || {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        s
    };
    for case in 0..300 {
        let w = 1 + (rnd() % 17) as usize;
        let h = 1 + (rnd() % 13) as usize;
        let p = rnd() % 100;
        let mask: Vec<bool> = (0..w * h).map(|_| rnd() % 100 < p).collect();
        let n = mask.iter().filter(|&&m| m).count();
        let mp = trace_mask(&mask, w, h, 0.0, 0.0, 10.0, 5.0);
        assert!(
            (mp.unsigned_area() - n as f64 * 50.0).abs() < 1e-6,
            "case {case}"
        );
        // Every polygon's hole count equals the no-data 8-components it
        // encloses; checking validity covers nesting and touching.
        assert!(
            mp.is_valid(),
            "case {case} {w}x{h}: {:?}",
            mp.validation_errors()
        );
    }
}

#[test]
fn footprint_of_a_depth_model_uses_local_coordinates() {
    let (w, h) = (6, 4);
    let mut values = vec![10.0f32; w * h];
    values[0] = f32::NAN;
    values[w + 2] = -5.0; // land
    let raster = Raster {
        width: w,
        height: h,
        transform: GeoTransform {
            x0: 500000.0,
            y0: 4650000.0,
            dx: 10.0,
            dy: 10.0,
        },
        epsg: Some(32631),
        values,
    };
    let dm = DepthModel::from_raster(&raster, ValueConvention::Depth).unwrap();
    let mp = footprint(&dm);
    assert!((mp.unsigned_area() - (w * h - 2) as f64 * 100.0).abs() < 1e-9);
    let r = mp.bounding_rect().unwrap();
    let b = dm.bounds();
    assert_eq!([r.min().x, r.min().y, r.max().x, r.max().y], b);
    assert_eq!(mp.0.len(), 1);
    assert_eq!(mp.0[0].interiors().len(), 1);
}

#[test]
fn footprint_2000_square_is_fast() {
    let (w, h) = (2000usize, 2000usize);
    // Water with round islands and a ragged coast.
    let mask: Vec<bool> = (0..w * h)
        .map(|k| {
            let (c, r) = ((k % w) as f64, (k / w) as f64);
            let island = ((c % 97.0) - 48.0).hypot((r % 89.0) - 44.0) < 20.0;
            let coast = c > 1500.0 + 100.0 * (r / 50.0).sin();
            !(island || coast)
        })
        .collect();
    let n = mask.iter().filter(|&&m| m).count();
    let t = std::time::Instant::now();
    let mp = trace_mask(&mask, w, h, 0.0, 0.0, 1.0, 1.0);
    let el = t.elapsed();
    println!("footprint 2000×2000: {:?}, {} polygons", el, mp.0.len());
    assert!((mp.unsigned_area() - n as f64).abs() < 1e-3);
    if !cfg!(debug_assertions) {
        assert!(el.as_secs_f64() < 1.0, "{el:?}");
    }
}

/// A hole vertex at 2·10²¹⁵ m (fuzz/regressions/roi-huge-hole-coordinate.wkt)
/// is refused before the polygon repair, which panics on it inside
/// i_overlay ("CoordinatesOutOfRange").
#[test]
fn fuzz_regression_huge_coordinate_is_an_error() {
    let text = include_str!("../../../../../fuzz/regressions/roi-huge-hole-coordinate.wkt");
    let e = parse_roi(text, &utm31()).unwrap_err();
    assert!(matches!(e, RoiError::OutOfRange { .. }), "{e}");
    assert!(e.to_string().contains("fix that vertex"), "{e}");
    let e = parse_roi("POLYGON((0 0, 1e12 0, 1e12 1e12, 0 1e12, 0 0))", &utm31()).unwrap_err();
    assert!(matches!(e, RoiError::OutOfRange { .. }), "{e}");
}

/// A 1.6·10¹⁰ m northing in another projected CRS
/// (fuzz/regressions/roi-huge-northing-stalls-repair.geojson) is refused
/// before the polygon repair, which stalls on it for over 45 s.
#[test]
fn fuzz_regression_huge_northing_is_an_error() {
    let text =
        include_str!("../../../../../fuzz/regressions/roi-huge-northing-stalls-repair.geojson");
    let e = parse_roi(text, &utm31()).unwrap_err();
    assert!(matches!(e, RoiError::OutOfRange { .. }), "{e}");
}

/// A hole that straddles the outer ring's edge, with a `-0` coordinate
/// (fuzz/regressions/roi-hole-across-edge-panics.wkt), panicked in the CI
/// fuzz run.
#[test]
fn fuzz_regression_hole_across_edge_does_not_panic() {
    let text = include_str!("../../../../../fuzz/regressions/roi-hole-across-edge-panics.wkt");
    let crs = Crs::from_epsg(25830).unwrap();
    if let Ok(roi) = parse_roi(text, &crs) {
        use geo::Area;
        assert!(roi.area.unsigned_area().is_finite());
    }
}

/// A seven-vertex spike ring in EPSG:2213, with northings up to 4.8·10⁷ m
/// (fuzz/regressions/roi-spike-shatters-into-thousands.geojson), repaired
/// into 7 328 polygons and took 50 s to validate; it is now refused with
/// the number of pieces.
#[test]
fn fuzz_regression_shattering_repair_is_refused() {
    let text =
        include_str!("../../../../../fuzz/regressions/roi-spike-shatters-into-thousands.geojson");
    let t = std::time::Instant::now();
    let e = parse_roi(text, &Crs::from_epsg(25830).unwrap()).unwrap_err();
    assert!(matches!(e, RoiError::Shattered { .. }), "{e}");
    assert!(e.to_string().contains("Fix geometries"), "{e}");
    eprintln!("refused in {:?}", t.elapsed());
}
