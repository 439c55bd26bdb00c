//! End-to-end tests of the export formats: the real `swathplan` binary
//! plans the built-in harbour, then independent judges read what it wrote —
//! GDAL's `ogrinfo` for the shapefile, KML and GeoJSON, and parsers written
//! here (not the exporters' code) for the HYPACK line file and the autopilot
//! missions, checked against `legs.csv` and `plan.geojson`; the RTZ route
//! parsed with `roxmltree` and checked against the structure of the RTZ 1.0
//! schema (IEC 61174 Ed. 4, written out in `check_rtz_1_0`; with
//! `SWATHPLAN_RTZ_XSD=path/to/the.xsd` also by `xmllint --schema`). Golden files in
//! tests/golden pin `legs.csv`, the LNW and the RTZ (`SWATHPLAN_BLESS=1`
//! rewrites them).

use serde_json::Value;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use swathplan_core::input::crs::{to_wgs84, Crs};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swathplan"))
        .args(args)
        .output()
        .expect("swathplan runs")
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "swathplan failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// Plans the demo harbour at 0.25 m into `dir/plan` with extra arguments.
fn plan(dir: &Path, extra: &[&str]) -> PathBuf {
    let d = dir.join("demo");
    ok(&run(&["demo", "--out", d.to_str().unwrap(), "--quiet"]));
    let out = dir.join("plan");
    let dem = d.join("harbour_depth.tif");
    let roi = d.join("harbour_roi.geojson");
    let mut args = vec![
        "plan",
        "--dem",
        dem.to_str().unwrap(),
        "--roi",
        roi.to_str().unwrap(),
        "--resolution",
        "0.25",
        "--out",
        out.to_str().unwrap(),
        "--quiet",
    ];
    args.extend_from_slice(extra);
    ok(&run(&args));
    out
}

fn read(p: &Path) -> String {
    std::fs::read_to_string(p).unwrap_or_else(|e| panic!("{}: {e}", p.display()))
}

fn json(p: &Path) -> Value {
    serde_json::from_str(&read(p)).unwrap()
}

/// legs.csv as one map per row.
fn csv(p: &Path) -> Vec<HashMap<String, String>> {
    let text = read(p);
    let mut lines = text.lines();
    let head: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let v: Vec<&str> = l.split(',').collect();
            assert_eq!(v.len(), head.len(), "{l}");
            head.iter()
                .cloned()
                .zip(v.iter().map(|s| s.to_string()))
                .collect()
        })
        .collect()
}

fn f(row: &HashMap<String, String>, k: &str) -> f64 {
    row[k]
        .parse()
        .unwrap_or_else(|_| panic!("{k} = {:?}", row[k]))
}

/// A HYPACK LNW file: (name, vertices) per line, checked against its own
/// `LNS` and `LIN` counts.
fn parse_lnw(text: &str) -> Vec<(String, Vec<[f64; 2]>)> {
    let mut it = text.lines().map(str::trim);
    let lns: usize = it
        .next()
        .unwrap()
        .strip_prefix("LNS ")
        .unwrap()
        .parse()
        .unwrap();
    let mut lines = Vec::new();
    while let Some(l) = it.next() {
        let k: usize = l.strip_prefix("LIN ").expect("LIN").parse().unwrap();
        let mut pts = Vec::new();
        let mut name = None;
        for l in it.by_ref() {
            if let Some(p) = l.strip_prefix("PTS ") {
                let v: Vec<f64> = p.split_whitespace().map(|x| x.parse().unwrap()).collect();
                pts.push([v[0], v[1]]);
            } else if let Some(n) = l.strip_prefix("LNN ") {
                name = Some(n.to_string());
            } else if l == "EOL" {
                break;
            } else {
                panic!("unexpected LNW line {l:?}");
            }
        }
        assert_eq!(pts.len(), k);
        lines.push((name.expect("LNN"), pts));
    }
    assert_eq!(lines.len(), lns);
    lines
}

/// QGC WPL 110 rows as (command, p2, lat, lon), index and field count checked.
fn parse_wpl(text: &str) -> Vec<(u32, f64, f64, f64)> {
    let mut it = text.lines();
    assert_eq!(it.next(), Some("QGC WPL 110"));
    it.enumerate()
        .map(|(i, l)| {
            let v: Vec<&str> = l.split('\t').collect();
            assert_eq!(v.len(), 12, "{l}");
            assert_eq!(v[0], i.to_string());
            assert_eq!(v[11], "1", "autocontinue");
            let cmd: u32 = v[3].parse().unwrap();
            if cmd == 16 && i > 0 {
                assert_eq!((v[2], v[10]), ("3", "0"), "frame 3, altitude 0");
            }
            if cmd == 16 {
                for k in [8, 9] {
                    assert_eq!(v[k].split('.').nth(1).map(str::len), Some(8), "{l}");
                }
            }
            let p = |k: usize| v[k].parse::<f64>().unwrap();
            (cmd, p(5), p(8), p(9))
        })
        .collect()
}

/// `ogrinfo` when installed; skips (returns None) only outside CI.
fn ogrinfo() -> Option<()> {
    match Command::new("ogrinfo").arg("--version").output() {
        Ok(o) if o.status.success() => Some(()),
        _ if std::env::var_os("CI").is_some() => {
            panic!("ogrinfo is missing in CI; tests/run installs gdal-bin")
        }
        _ => {
            eprintln!(
                "skipping the GDAL checks: ogrinfo is not installed (apt-get install gdal-bin)"
            );
            None
        }
    }
}

fn ogr(args: &[&str], path: &Path) -> String {
    let o = Command::new("ogrinfo")
        .args(args)
        .arg(path)
        .output()
        .expect("ogrinfo runs");
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success() && !text.contains("FAILURE"),
        "ogrinfo {}: {}{}",
        path.display(),
        text,
        String::from_utf8_lossy(&o.stderr)
    );
    text
}

/// Per layer of `ogrinfo -al -so`: feature count, the top-level EPSG code,
/// extent and `name: type` fields.
#[derive(Debug, Default)]
struct Layer {
    count: usize,
    epsg: Option<u32>,
    extent: Option<[f64; 4]>,
    fields: Vec<(String, String)>,
}

fn layers(text: &str) -> HashMap<String, Layer> {
    let mut out = HashMap::new();
    let mut cur: Option<(String, Layer)> = None;
    for l in text.lines() {
        if let Some(n) = l.strip_prefix("Layer name: ") {
            if let Some((k, v)) = cur.take() {
                out.insert(k, v);
            }
            cur = Some((n.to_string(), Layer::default()));
            continue;
        }
        let Some((_, lay)) = cur.as_mut() else {
            continue;
        };
        if let Some(c) = l.strip_prefix("Feature Count: ") {
            lay.count = c.trim().parse().unwrap();
        } else if let Some(e) = l.strip_prefix("Extent: ") {
            let v: Vec<f64> = e
                .split(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-'))
                .filter(|s| !s.is_empty() && *s != "-")
                .map(|s| s.parse().unwrap())
                .collect();
            lay.extent = Some([v[0], v[1], v[2], v[3]]);
        } else if let Some(id) = l.strip_prefix("    ID[\"EPSG\",") {
            lay.epsg = id.trim_end_matches(']').parse().ok();
        } else if let Some((name, ty)) = l.split_once(": ") {
            if !l.starts_with(' ') && ty.contains('(') && !name.contains(' ') {
                lay.fields.push((name.to_string(), ty.to_string()));
            }
        }
    }
    if let Some((k, v)) = cur.take() {
        out.insert(k, v);
    }
    out
}

#[test]
fn gdal_reads_shapefile_kml_and_geojson() {
    if ogrinfo().is_none() {
        return;
    }
    let t = tempfile::tempdir().unwrap();
    let out = plan(t.path(), &[]);
    let legs = csv(&out.join("legs.csv"));
    let summary = json(&out.join("summary.json"));
    let lnw = parse_lnw(&read(&out.join("plan.lnw")));

    // Shapefile: one feature per leg, the fields and types, EPSG from .prj.
    let text = ogr(&["-al", "-so"], &out.join("plan.shp"));
    let shp = &layers(&text)["plan"];
    eprintln!(
        "{}",
        text.lines()
            .filter(|l| !l.starts_with(' '))
            .collect::<Vec<_>>()
            .join("\n")
    );
    assert_eq!(shp.count, legs.len());
    assert_eq!(shp.epsg, Some(25830), "{text}");
    let want = [
        ("LEG_ID", "Integer (9.0)"),
        ("PLANNER", "String (8.0)"),
        ("REGION", "Integer (6.0)"),
        ("APERT_DEG", "Real (7.2)"),
        ("SWATH_M", "Real (10.2)"),
        ("DEPTH_MIN", "Real (9.2)"),
        ("DEPTH_MEAN", "Real (9.2)"),
        ("DEPTH_MAX", "Real (9.2)"),
        ("LENGTH_M", "Real (12.2)"),
        ("HEADING", "Real (6.1)"),
        ("SPEED_MS", "Real (6.2)"),
        ("DUR_S", "Real (11.1)"),
    ];
    for (i, (name, ty)) in want.iter().enumerate() {
        assert_eq!(
            (shp.fields[i].0.as_str(), shp.fields[i].1.as_str()),
            (*name, *ty)
        );
    }
    // dBase logical: GDAL ≥ 3.7 reads it as Integer(Boolean), 3.6 as String.
    assert_eq!(shp.fields[12].0, "LOGGING");
    assert!(
        ["String (1.0)", "Integer(Boolean) (1.0)"].contains(&shp.fields[12].1.as_str()),
        "{:?}",
        shp.fields[12]
    );
    let dbf = std::fs::read(out.join("plan.dbf")).unwrap();
    assert_eq!(
        dbf[32 + 12 * 32 + 11],
        b'L',
        "LOGGING is a dBase logical field"
    );
    assert_eq!(
        (shp.fields[13].0.as_str(), shp.fields[13].1.as_str()),
        ("KIND", "String (9.0)")
    );
    // Extent = the legs' vertices (read from the LNW by our own parser).
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in lnw.iter().flat_map(|l| &l.1) {
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    let e = shp.extent.unwrap();
    for k in 0..4 {
        assert!((e[k] - b[k]).abs() < 0.011, "extent {e:?} vs {b:?}");
    }
    // Attribute values per feature match legs.csv.
    let full = ogr(&["-al", "-geom=NO"], &out.join("plan.shp"));
    let ap: Vec<f64> = full
        .lines()
        .filter_map(|l| l.trim().strip_prefix("APERT_DEG (Real) = "))
        .map(|v| v.parse().unwrap())
        .collect();
    let want_ap: Vec<f64> = legs.iter().map(|r| f(r, "set_aperture_deg")).collect();
    assert_eq!(ap, want_ap);
    assert_eq!(read(&out.join("plan.cpg")), "UTF-8");

    // KML through LIBKML: a layer per folder, WGS 84, typed leg attributes.
    let text = ogr(&["-al", "-so"], &out.join("plan.kml"));
    eprintln!(
        "{}",
        text.lines()
            .filter(|l| l.starts_with("Layer name")
                || l.starts_with("Feature Count")
                || l.contains("driver"))
            .collect::<Vec<_>>()
            .join("\n")
    );
    let k = layers(&text);
    let survey = legs.iter().filter(|r| r["logging"] == "true").count();
    assert_eq!(k["Survey legs"].count, survey);
    assert_eq!(k["Transit legs"].count, legs.len() - survey);
    assert_eq!(k["ROI"].count, 1);
    assert_eq!(k["Gates"].count as u64, summary["gates"].as_u64().unwrap());
    assert!(k.contains_key("Legend"));
    assert_eq!(k["Survey legs"].epsg, Some(4326));
    let sf = &k["Survey legs"].fields;
    assert!(
        sf.contains(&("set_aperture_deg".into(), "Real (0.0)".into())),
        "{sf:?}"
    );
    assert!(
        sf.contains(&("leg_id".into(), "Integer (0.0)".into())),
        "{sf:?}"
    );
    // And through GDAL's plain KML driver (empty folders are not layers).
    let o = Command::new("ogrinfo")
        .args(["--config", "GDAL_SKIP", "LIBKML", "-al", "-so"])
        .arg(out.join("plan.kml"))
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(text.contains("using driver `KML'"), "{text}");
    assert_eq!(layers(&text)["Survey legs"].count, survey);

    // GeoJSON.
    let text = ogr(&["-al", "-so"], &out.join("plan.geojson"));
    let g = &layers(&text)["plan"];
    assert_eq!(g.count, legs.len());
    assert_eq!(g.epsg, Some(4326));
}

#[test]
fn line_file_and_missions_read_back_to_the_same_coordinates() {
    let t = tempfile::tempdir().unwrap();
    let out = plan(t.path(), &[]);
    let legs = csv(&out.join("legs.csv"));
    let lnw = parse_lnw(&read(&out.join("plan.lnw")));
    let gj = json(&out.join("plan.geojson"));
    let summary = json(&out.join("summary.json"));
    let crs = Crs::from_epsg(summary["epsg"].as_u64().unwrap() as u32).unwrap();
    let feats = gj["features"].as_array().unwrap();
    assert_eq!(lnw.len(), legs.len());
    assert_eq!(feats.len(), legs.len());

    // LNW against legs.csv (projected, 1 cm) and plan.geojson (1e-7°).
    for ((name, pts), (row, feat)) in lnw.iter().zip(legs.iter().zip(feats)) {
        assert_eq!(pts.len(), f(row, "vertices") as usize);
        let want = format!(
            "L{:03} AP={:.1}",
            f(row, "leg_id"),
            f(row, "set_aperture_deg")
        );
        assert!(name.starts_with(&want), "{name} vs {want}");
        let (a, b) = (pts[0], pts[pts.len() - 1]);
        for (got, key) in [
            (a[0], "start_x"),
            (a[1], "start_y"),
            (b[0], "end_x"),
            (b[1], "end_y"),
        ] {
            assert!(
                (got - f(row, key)).abs() <= 0.0051,
                "{key}: {got} vs {}",
                row[key]
            );
        }
        let mut geo = pts.clone();
        to_wgs84(&crs, &mut geo).unwrap();
        let coords = feat["geometry"]["coordinates"].as_array().unwrap();
        assert_eq!(coords.len(), geo.len());
        for (g, c) in geo.iter().zip(coords) {
            // 5 mm of LNW rounding is ~6e-8°.
            assert!((g[0] - c[0].as_f64().unwrap()).abs() < 1e-7);
            assert!((g[1] - c[1].as_f64().unwrap()).abs() < 1e-7);
        }
    }

    // WPL: home = first point, then the path's vertices in order, speed
    // changes as DO_CHANGE_SPEED; every leg's ends as in legs.csv (WGS 84).
    let rows = parse_wpl(&read(&out.join("plan.waypoints")));
    let (c0, _, lat0, lon0) = rows[0];
    assert_eq!(c0, 16);
    assert!((lat0 - f(&legs[0], "start_lat")).abs() < 1e-7);
    assert!((lon0 - f(&legs[0], "start_lon")).abs() < 1e-7);
    assert_eq!(rows.len() as u64, summary["waypoints"].as_u64().unwrap());
    assert_eq!(
        summary["waypoints_dropped"], 0,
        "the demo fits in 700 items"
    );
    assert!(summary["thinning_coverage_cost_pp"].is_null());
    let nav: Vec<[f64; 2]> = rows[1..]
        .iter()
        .filter(|r| r.0 == 16)
        .map(|r| [r.3, r.2])
        .collect();
    let mut path: Vec<[f64; 2]> = Vec::new();
    for feat in feats {
        for c in feat["geometry"]["coordinates"].as_array().unwrap() {
            let p = [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()];
            let new_point = match path.last() {
                Some(q) => (q[0] - p[0]).abs() + (q[1] - p[1]).abs() > 2e-8,
                None => true,
            };
            if new_point {
                path.push(p);
            }
        }
    }
    assert_eq!(nav.len(), path.len());
    for (a, b) in nav.iter().zip(&path) {
        assert!(
            (a[0] - b[0]).abs() < 1e-7 && (a[1] - b[1]).abs() < 1e-7,
            "{a:?} vs {b:?}"
        );
    }
    let speeds: Vec<f64> = rows.iter().filter(|r| r.0 == 178).map(|r| r.1).collect();
    assert_eq!(speeds.first(), Some(&f(&legs[0], "speed_ms")));
    assert!(speeds.windows(2).all(|w| w[0] != w[1]), "only changes");

    // QGroundControl .plan: the same items after home.
    let p = json(&out.join("plan.plan"));
    let m = &p["mission"];
    assert_eq!(
        (
            p["fileType"].as_str(),
            m["vehicleType"].as_u64(),
            m["firmwareType"].as_u64()
        ),
        (Some("Plan"), Some(11), Some(3))
    );
    let home = m["plannedHomePosition"].as_array().unwrap();
    assert!((home[0].as_f64().unwrap() - lat0).abs() < 1e-7);
    assert!((home[1].as_f64().unwrap() - lon0).abs() < 1e-7);
    let items = m["items"].as_array().unwrap();
    assert_eq!(items.len(), rows.len() - 1);
    for (it, r) in items.iter().zip(&rows[1..]) {
        assert_eq!(it["command"].as_u64(), Some(r.0 as u64));
        assert_eq!(it["type"], "SimpleItem");
        if r.0 == 16 {
            assert_eq!(it["frame"], 3);
            assert!((it["params"][4].as_f64().unwrap() - r.2).abs() < 1e-7);
            assert!((it["params"][5].as_f64().unwrap() - r.3).abs() < 1e-7);
        } else {
            assert_eq!(it["params"][1].as_f64(), Some(r.1));
        }
    }

    // The aperture schedule: first leg, then every change, at the leg starts.
    let sched = summary["aperture_schedule"].as_array().unwrap();
    assert_eq!(
        sched.len() as u64,
        summary["aperture_changes"].as_u64().unwrap() + 1
    );
    for s in sched {
        let row = &legs[s["leg_id"].as_u64().unwrap() as usize - 1];
        assert_eq!(s["aperture_deg"].as_f64(), Some(f(row, "set_aperture_deg")));
        assert!((s["at_lat"].as_f64().unwrap() - f(row, "start_lat")).abs() < 1e-7);
    }
}

#[test]
fn autopilot_files_are_thinned_to_the_limit() {
    let t = tempfile::tempdir().unwrap();
    let out = plan(
        t.path(),
        &["--max-waypoints", "40", "--format", "waypoints,plan,csv"],
    );
    for (name, present) in [
        ("plan.waypoints", true),
        ("plan.plan", true),
        ("legs.csv", true),
        ("summary.json", true),
        ("roi.geojson", true),
        ("plan.geojson", false),
        ("plan.shp", false),
        ("plan.kml", false),
        ("plan.lnw", false),
    ] {
        assert_eq!(out.join(name).exists(), present, "{name}");
    }
    let s = json(&out.join("summary.json"));
    eprintln!(
        "thinning on the demo at 0.25 m, --max-waypoints 40: waypoints {} dropped {} tolerance {} m cost {} pp (coverage {} %)",
        s["waypoints"], s["waypoints_dropped"], s["thinning_tolerance_m"], s["thinning_coverage_cost_pp"], s["coverage_pct"]
    );
    let rows = parse_wpl(&read(&out.join("plan.waypoints")));
    assert!(rows.len() <= 40);
    assert_eq!(rows.len() as u64, s["waypoints"].as_u64().unwrap());
    assert!(s["waypoints_dropped"].as_u64().unwrap() > 0);
    assert!(s["thinning_tolerance_m"].as_f64().unwrap() > 0.0);
    let cost = s["thinning_coverage_cost_pp"].as_f64().expect("evaluated");
    assert!(cost.is_finite());
    if cost > 0.5 {
        assert!(s["warnings"].to_string().contains("percentage points"));
    }
    // Leg ends, where the aperture changes, survive in order.
    let nav: Vec<(f64, f64)> = rows
        .iter()
        .filter(|r| r.0 == 16)
        .map(|r| (r.2, r.3))
        .collect();
    let mut k = 0;
    for row in csv(&out.join("legs.csv")) {
        for (la, lo) in [("start_lat", "start_lon"), ("end_lat", "end_lon")] {
            let want = (f(&row, la), f(&row, lo));
            while k < nav.len()
                && ((nav[k].0 - want.0).abs() > 1e-7 || (nav[k].1 - want.1).abs() > 1e-7)
            {
                k += 1;
            }
            assert!(
                k < nav.len(),
                "leg {} {la} missing from the thinned mission",
                row["leg_id"]
            );
        }
    }
}

#[test]
fn unknown_formats_are_refused_with_the_valid_list() {
    let o = run(&["demo", "--out", "unused", "--format", "shp,gpx"]);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    assert_eq!(e.lines().count(), 1, "{e}");
    assert!(
        e.contains("gpx") && e.contains("shp, kml, geojson, lnw, rtz, waypoints, plan, csv"),
        "{e}"
    );
}

/// Compares text token by token; numbers may differ by 1.5 units in the
/// golden file's last decimal place.
fn same_within_last_digit(got: &str, want: &str) -> Result<(), String> {
    let (g, w): (Vec<&str>, Vec<&str>) = (got.lines().collect(), want.lines().collect());
    if g.len() != w.len() {
        return Err(format!("{} lines, golden has {}", g.len(), w.len()));
    }
    for (i, (gl, wl)) in g.iter().zip(&w).enumerate() {
        let split = |s: &'_ str| -> Vec<String> {
            s.split([',', ' ', '=', '"']).map(String::from).collect()
        };
        let (gt, wt) = (split(gl), split(wl));
        let same = gt.len() == wt.len()
            && gt
                .iter()
                .zip(&wt)
                .all(|(a, b)| match (a.parse::<f64>(), b.parse::<f64>()) {
                    (Ok(x), Ok(y)) => {
                        let dec = b.split('.').nth(1).map_or(0, str::len) as i32;
                        (x - y).abs() <= 1.5 * 10f64.powi(-dec)
                    }
                    _ => a == b,
                });
        if !same {
            return Err(format!("line {}: {gl:?}\n golden: {wl:?}", i + 1));
        }
    }
    Ok(())
}

#[test]
fn legs_csv_lnw_and_rtz_match_the_golden_files() {
    let t = tempfile::tempdir().unwrap();
    let out = plan(t.path(), &["--no-evaluate", "--format", "csv,lnw,rtz"]);
    let golden = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/golden");
    let bless = std::env::var_os("SWATHPLAN_BLESS").is_some();
    for (file, gold) in [
        ("legs.csv", "harbour_legs.csv"),
        ("plan.lnw", "harbour_plan.lnw"),
        ("plan.rtz", "harbour_plan.rtz"),
    ] {
        let got = read(&out.join(file));
        let g = golden.join(gold);
        if bless {
            std::fs::create_dir_all(&golden).unwrap();
            std::fs::write(&g, &got).unwrap();
            eprintln!("blessed {}", g.display());
            continue;
        }
        let want = read(&g);
        if let Err(e) = same_within_last_digit(&got, &want) {
            panic!("{file} differs from {} ({e}); if the change is intended, rerun with SWATHPLAN_BLESS=1 and commit the file", g.display());
        }
    }
}

#[test]
fn the_tolerant_comparison_catches_real_differences() {
    assert!(same_within_last_digit("PTS 1.00 2.00", "PTS 1.01 2.00").is_ok());
    assert!(same_within_last_digit("PTS 1.00 2.00", "PTS 1.02 2.00").is_err());
    assert!(same_within_last_digit("LNN L001 AP=120.0", "LNN L002 AP=120.0").is_err());
    assert!(same_within_last_digit("a\nb", "a").is_err());
    assert!(same_within_last_digit("lat=\"1.01\"/>", "lat=\"1.00\"/>").is_ok());
    assert!(same_within_last_digit("lat=\"1.03\"/>", "lat=\"1.00\"/>").is_err());
}

// ---- RTZ (IEC 61174 route exchange) ----

const RTZ_NS: &str = "http://www.cirm.org/RTZ/1/0";

/// An `xsd:decimal` (no exponent, no NaN) within `[lo, hi)` (or `[lo, hi]`).
fn rtz_decimal(v: &str, lo: f64, hi: f64, hi_inclusive: bool) -> Result<f64, String> {
    let body = v.strip_prefix(['-', '+']).unwrap_or(v);
    let (int, frac) = body.split_once('.').unwrap_or((body, ""));
    let digits = |s: &str| s.bytes().all(|b| b.is_ascii_digit());
    if body.is_empty() || !(digits(int) && digits(frac)) || (int.is_empty() && frac.is_empty()) {
        return Err(format!("{v:?} is not an xsd:decimal"));
    }
    let x: f64 = v.parse().map_err(|e| format!("{v:?}: {e}"))?;
    if x < lo || x > hi || (x == hi && !hi_inclusive) {
        return Err(format!(
            "{v} is outside [{lo}, {hi}{}",
            if hi_inclusive { "]" } else { ")" }
        ));
    }
    Ok(x)
}

/// An element's attributes against the schema's list: every one allowed,
/// the required ones present, each value checked by `value`.
fn rtz_attributes(
    n: roxmltree::Node,
    allowed: &[&str],
    required: &[&str],
    value: impl Fn(&str, &str) -> Result<(), String>,
) -> Result<(), String> {
    let tag = n.tag_name().name();
    for a in n.attributes() {
        if a.namespace().is_some() || !allowed.contains(&a.name()) {
            return Err(format!(
                "<{tag}> has attribute {} the schema does not define",
                a.name()
            ));
        }
        value(a.name(), a.value()).map_err(|e| format!("<{tag} {}>: {e}", a.name()))?;
    }
    for r in required {
        if n.attribute(*r).is_none() {
            return Err(format!("<{tag}> lacks the required attribute {r}"));
        }
    }
    Ok(())
}

/// An element's child elements against a sequence of (name, min, max):
/// in the schema's order, in the RTZ namespace, no text content.
fn rtz_sequence<'a, 'i>(
    n: roxmltree::Node<'a, 'i>,
    seq: &[(&str, usize, usize)],
) -> Result<Vec<roxmltree::Node<'a, 'i>>, String> {
    let tag = n.tag_name().name();
    let kids: Vec<_> = n.children().filter(|c| c.is_element()).collect();
    for c in n.children().filter(|c| c.is_text()) {
        if !c.text().unwrap_or("").trim().is_empty() {
            return Err(format!(
                "<{tag}> has text content; the schema's types are element-only"
            ));
        }
    }
    let mut i = 0;
    for &(name, min, max) in seq {
        let mut k = 0;
        while i < kids.len() && kids[i].tag_name().name() == name {
            if kids[i].tag_name().namespace() != Some(RTZ_NS) {
                return Err(format!("<{name}> is not in the RTZ 1.0 namespace"));
            }
            i += 1;
            k += 1;
        }
        if k < min || k > max {
            return Err(format!(
                "<{tag}> has {k} <{name}>, the schema wants {min}..{max}"
            ));
        }
    }
    if i < kids.len() {
        return Err(format!(
            "<{tag}> has <{}> where the schema does not allow it",
            kids[i].tag_name().name()
        ));
    }
    Ok(kids)
}

const LEG_ATTRIBUTES: [&str; 16] = [
    "starboardXTD",
    "portsideXTD",
    "safetyContour",
    "safetyDepth",
    "geometryType",
    "speedMin",
    "speedMax",
    "draughtForward",
    "draughtAft",
    "staticUKC",
    "dynamicUKC",
    "masthead",
    "legReport",
    "legInfo",
    "legNote1",
    "legNote2",
];

fn rtz_leg(l: roxmltree::Node) -> Result<(), String> {
    rtz_sequence(l, &[])?;
    rtz_attributes(l, &LEG_ATTRIBUTES, &[], |k, v| match k {
        "geometryType" => ["Loxodrome", "Orthodrome"]
            .contains(&v)
            .then_some(())
            .ok_or(format!("{v:?} is not Loxodrome or Orthodrome")),
        "starboardXTD" | "portsideXTD" => rtz_decimal(v, 0.0, 10.0, false).map(|_| ()),
        "legReport" | "legInfo" | "legNote1" | "legNote2" => Ok(()),
        _ => rtz_decimal(v, 0.0, f64::INFINITY, true).map(|_| ()),
    })
}

/// The structure of the RTZ 1.0 schema (IEC 61174 Ed. 4.0:2015, Annex S;
/// `RTZ Schema version 1_0.xsd`) for what a plan's route can hold: `route`
/// (version fixed at 1.0) → `routeInfo` (routeName required) → `waypoints`
/// (at least two `waypoint`, each `position` then an optional `leg`), the
/// attributes and value ranges the schema gives them, waypoint ids unique.
/// Schedules and extensions are refused: a plan writes none, and an XSD
/// validator would have to check them.
fn check_rtz_1_0(xml: &str) -> Result<Vec<(u64, String, f64, f64)>, String> {
    let doc = roxmltree::Document::parse(xml).map_err(|e| format!("not well-formed XML: {e}"))?;
    let route = doc.root_element();
    if !route.has_tag_name((RTZ_NS, "route")) {
        return Err(format!(
            "root is {:?}, not RTZ 1.0 <route>",
            route.tag_name()
        ));
    }
    rtz_attributes(route, &["version"], &["version"], |_, v| {
        (v == "1.0")
            .then_some(())
            .ok_or(format!("version {v:?} is not the fixed 1.0"))
    })?;
    let kids = rtz_sequence(route, &[("routeInfo", 1, 1), ("waypoints", 1, 1)])?;
    let info = kids[0];
    rtz_sequence(info, &[])?;
    let info_attributes = [
        "routeName",
        "routeAuthor",
        "routeStatus",
        "validityPeriodStart",
        "validityPeriodStop",
        "vesselName",
        "vesselMMSI",
        "vesselIMO",
        "vesselVoyage",
        "vesselDisplacement",
        "vesselCargo",
        "vesselGM",
        "optimizationMethod",
        "vesselMaxRoll",
        "vesselMaxWave",
        "vesselMaxWind",
        "vesselSpeedMax",
        "vesselServiceMin",
        "vesselServiceMax",
        "routeChangesHistory",
    ];
    // Only the string-typed ones may be written without a value check.
    rtz_attributes(info, &info_attributes, &["routeName"], |k, _| {
        [
            "routeName",
            "routeAuthor",
            "routeStatus",
            "vesselName",
            "vesselVoyage",
            "optimizationMethod",
        ]
        .contains(&k)
        .then_some(())
        .ok_or(format!("{k} is not checked here"))
    })?;
    let wps = rtz_sequence(kids[1], &[("waypoint", 2, usize::MAX)])?;
    let mut seen = std::collections::HashSet::new();
    let mut out = Vec::new();
    for w in wps {
        rtz_attributes(
            w,
            &["id", "revision", "name", "radius"],
            &["id"],
            |k, v| match k {
                "id" | "revision" => (!v.is_empty() && v.bytes().all(|b| b.is_ascii_digit()))
                    .then_some(())
                    .ok_or(format!("{v:?} is not a nonNegativeInteger")),
                "radius" => rtz_decimal(v, 0.0, 10.0, false).map(|_| ()),
                _ => Ok(()),
            },
        )?;
        let id: u64 = w
            .attribute("id")
            .unwrap()
            .parse()
            .map_err(|e| format!("id: {e}"))?;
        if !seen.insert(id) {
            return Err(format!("waypoint id {id} is not unique"));
        }
        let parts = rtz_sequence(w, &[("position", 1, 1), ("leg", 0, 1)])?;
        let pos = parts[0];
        rtz_sequence(pos, &[])?;
        rtz_attributes(pos, &["lat", "lon"], &["lat", "lon"], |k, v| {
            let r = if k == "lat" {
                rtz_decimal(v, -90.0, 90.0, true)
            } else {
                rtz_decimal(v, -180.0, 180.0, false)
            };
            r.map(|_| ())
        })?;
        if let Some(l) = parts.get(1) {
            rtz_leg(*l)?;
        }
        out.push((
            id,
            w.attribute("name").unwrap_or("").to_string(),
            pos.attribute("lat").unwrap().parse().unwrap(),
            pos.attribute("lon").unwrap().parse().unwrap(),
        ));
    }
    Ok(out)
}

#[test]
fn the_rtz_check_refuses_what_the_schema_refuses() {
    let good = format!(
        "<route xmlns=\"{RTZ_NS}\" version=\"1.0\"><routeInfo routeName=\"r\"/><waypoints>\
         <waypoint id=\"7\"><position lat=\"1.5\" lon=\"-2\"/></waypoint>\
         <waypoint id=\"3\" name=\"b\"><position lat=\"-90\" lon=\"179.9\"/><leg geometryType=\"Loxodrome\" speedMax=\"3.5\"/></waypoint>\
         </waypoints></route>"
    );
    assert_eq!(check_rtz_1_0(&good).map(|w| w.len()), Ok(2));
    for (bad, why) in [
        (good.replace("id=\"3\"", "id=\"7\""), "not unique"),
        (good.replace("id=\"3\"", "id=\"-3\""), "nonNegativeInteger"),
        (good.replace(" routeName=\"r\"", ""), "routeName"),
        (good.replace("version=\"1.0\"", "version=\"1.1\""), "version"),
        (good.replace("RTZ/1/0", "RTZ/1/1"), "RTZ 1.0"),
        (good.replace("lon=\"179.9\"", "lon=\"180\""), "outside"),
        (good.replace("lat=\"1.5\"", "lat=\"1.5e0\""), "xsd:decimal"),
        (good.replace("lat=\"-90\"", "lat=\"-90.1\""), "outside"),
        (good.replace("Loxodrome", "GreatCircle"), "Loxodrome"),
        (good.replace("speedMax", "speed"), "does not define"),
        (good.replace("speedMax=\"3.5\"", "speedMax=\"-1\""), "outside"),
        (
            good.replace("<position lat=\"1.5\" lon=\"-2\"/>", ""),
            "position",
        ),
        (
            good.replace(
                "<position lat=\"-90\" lon=\"179.9\"/><leg geometryType=\"Loxodrome\" speedMax=\"3.5\"/>",
                "<leg/><position lat=\"-90\" lon=\"179.9\"/>",
            ),
            "has 0 <position>",
        ),
        (
            good.replace("<waypoint id=\"7\"><position lat=\"1.5\" lon=\"-2\"/></waypoint>", ""),
            "1 <waypoint>",
        ),
        (good.replace("<waypoints>", "<waypoints>x"), "text content"),
        (
            good.replace("</waypoints>", "</waypoints><schedules/>"),
            "not allow",
        ),
        (good.replace("</route>", "</rout>"), "well-formed"),
    ] {
        let e = check_rtz_1_0(&bad).expect_err(&bad);
        assert!(e.contains(why), "{why}: {e}");
    }
}

#[test]
fn rtz_route_is_valid_and_follows_the_legs() {
    let t = tempfile::tempdir().unwrap();
    let out = plan(t.path(), &["--no-evaluate", "--format", "geojson,csv,rtz"]);
    let rtz = out.join("plan.rtz");
    let wps = check_rtz_1_0(&read(&rtz)).unwrap_or_else(|e| panic!("plan.rtz: {e}"));
    // The official schema is not in the repository (IEC's text, without a
    // licence to redistribute it); given its path, xmllint judges too.
    if let Some(xsd) = std::env::var_os("SWATHPLAN_RTZ_XSD") {
        let o = Command::new("xmllint")
            .args(["--noout", "--schema"])
            .arg(&xsd)
            .arg(&rtz)
            .output()
            .expect("xmllint (libxml2-utils) runs");
        assert!(
            o.status.success(),
            "xmllint: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    let legs = csv(&out.join("legs.csv"));
    let gj = json(&out.join("plan.geojson"));
    let feats = gj["features"].as_array().unwrap();
    // The harbour plan is one continuous track: the legs' vertices, each
    // shared end once, are the route's waypoints in order, ids 1, 2, 3…
    let mut want: Vec<(String, [f64; 2])> = Vec::new();
    for (row, feat) in legs.iter().zip(feats) {
        let kind = if row["logging"] == "true" {
            format!("survey {:.1}deg", f(row, "set_aperture_deg"))
        } else {
            "transit".into()
        };
        let id = f(row, "leg_id") as u32;
        let coords = feat["geometry"]["coordinates"].as_array().unwrap();
        let n = coords.len();
        for (i, c) in coords.iter().enumerate() {
            let p = [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()];
            let at = if i + 1 == n { "end " } else { "" };
            if i == 0 {
                if want.is_empty() {
                    want.push((format!("L{id:03} start {kind}"), p));
                }
                continue;
            }
            want.push((format!("L{id:03} {at}{kind}"), p));
        }
    }
    assert_eq!(wps.len(), want.len());
    assert!(
        want.iter().any(|(n, _)| n.contains("transit")),
        "the harbour plan has transits"
    );
    for (k, ((id, name, lat, lon), (wname, p))) in wps.iter().zip(&want).enumerate() {
        assert_eq!(*id, k as u64 + 1);
        assert_eq!(name, wname);
        assert!(
            (lon - p[0]).abs() < 1.5e-8 && (lat - p[1]).abs() < 1.5e-8,
            "{name}: {lat} {lon} vs {p:?}"
        );
    }
}

/// GDAL's raw ENVI copy of band 1 of `src` (overview `ovr` when given) as
/// little-endian `u16`s with its width.
fn gdal_u16(src: &Path, ovr: Option<usize>, dst: &Path) -> (usize, Vec<u16>) {
    let mut args = vec!["-q".to_string(), "-of".into(), "ENVI".into()];
    if let Some(k) = ovr {
        args.extend(["-ovr".into(), k.to_string()]);
    }
    args.extend([src.display().to_string(), dst.display().to_string()]);
    let o = Command::new("gdal_translate")
        .args(&args)
        .output()
        .expect("gdal_translate runs");
    assert!(
        o.status.success(),
        "gdal_translate {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let hdr = read(&dst.with_extension("hdr"));
    let samples = hdr
        .lines()
        .find_map(|l| {
            l.strip_prefix("samples")
                .map(|v| v.trim_start_matches([' ', '=']).trim().parse().unwrap())
        })
        .expect("ENVI header gives the width");
    let bytes = std::fs::read(dst).unwrap();
    (
        samples,
        bytes
            .chunks_exact(2)
            .map(|b| u16::from_le_bytes([b[0], b[1]]))
            .collect(),
    )
}

/// coverage.tif is a Cloud Optimized GeoTIFF by GDAL's validator, with
/// internal overviews down to one tile, and each overview pixel the
/// fewest passes of the valid pixels beneath it (so a gap shows at every
/// zoom), as read back by GDAL.
#[test]
fn coverage_tif_is_a_cloud_optimized_geotiff_whose_overviews_keep_gaps() {
    if ogrinfo().is_none() {
        return;
    }
    let t = tempfile::tempdir().unwrap();
    let out = plan(t.path(), &["--format", "geojson"]);
    let tif = out.join("coverage.tif");
    let info: Value = serde_json::from_slice(
        &Command::new("gdalinfo")
            .args(["-json"])
            .arg(&tif)
            .output()
            .unwrap()
            .stdout,
    )
    .unwrap();
    let size = |v: &Value| {
        (
            v["size"][0].as_u64().unwrap(),
            v["size"][1].as_u64().unwrap(),
        )
    };
    let (w, h) = size(&info);
    let band = &info["bands"][0];
    assert_eq!(band["block"], serde_json::json!([256, 256]));
    let ovrs: Vec<(u64, u64)> = band["overviews"]
        .as_array()
        .expect("overviews")
        .iter()
        .map(size)
        .collect();
    assert!(!ovrs.is_empty());
    let mut prev = (w, h);
    for &o in &ovrs {
        assert_eq!(
            o,
            (prev.0.div_ceil(2), prev.1.div_ceil(2)),
            "overviews {ovrs:?} of {w}x{h}"
        );
        prev = o;
    }
    assert!(
        prev.0 <= 256 && prev.1 <= 256,
        "the smallest overview {prev:?} fits one tile"
    );

    // GDAL's own COG validator (python3-gdal, which Debian's gdal-bin
    // depends on).
    let validator = [
        "/usr/lib/python3/dist-packages/osgeo_utils/samples/validate_cloud_optimized_geotiff.py",
        "/usr/share/doc/python3-gdal/examples/validate_cloud_optimized_geotiff.py",
    ]
    .into_iter()
    .find(|p| Path::new(p).is_file());
    match validator {
        Some(v) => {
            let o = Command::new("/usr/bin/python3")
                .arg(v)
                .arg(&tif)
                .output()
                .expect("python3 runs");
            let text = String::from_utf8_lossy(&o.stdout);
            assert!(
                o.status.success() && text.contains("is a valid cloud optimized GeoTIFF"),
                "{text}{}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        None if std::env::var_os("CI").is_some() => {
            panic!("GDAL's validate_cloud_optimized_geotiff.py is missing in CI (apt-get install python3-gdal)")
        }
        None => eprintln!("skipping the COG validator: python3-gdal is not installed"),
    }

    // Overview 0 from the full resolution, both as GDAL reads them.
    let (fw, full) = gdal_u16(&tif, None, &t.path().join("full.raw"));
    let (ow, ovr) = gdal_u16(&tif, Some(0), &t.path().join("ovr0.raw"));
    let fh = full.len() / fw;
    assert_eq!((ow as u64, (ovr.len() / ow) as u64), ovrs[0]);
    let nodata = u16::MAX;
    let (mut gaps, mut checked) = (0, 0);
    for (i, &got) in ovr.iter().enumerate() {
        let (r, c) = (i / ow, i % ow);
        let want = (2 * r..(2 * r + 2).min(fh))
            .flat_map(|y| (2 * c..(2 * c + 2).min(fw)).map(move |x| (y, x)))
            .map(|(y, x)| full[y * fw + x])
            .filter(|&v| v != nodata)
            .min()
            .unwrap_or(nodata);
        assert_eq!(got, want, "overview pixel ({c}, {r})");
        checked += 1;
        gaps += usize::from(got == 0);
    }
    assert!(
        checked > 100_000 && gaps > 0,
        "{checked} pixels, {gaps} gaps"
    );
}
