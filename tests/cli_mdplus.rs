//! End-to-end tests of `--planner mdnuc+`, `--tree`, `--aperture-per` and
//! `--min-leg-m`: the real `swathplan` binary on the
//! harbour scene it writes itself.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_swathplan"))
        .args(args)
        .output()
        .expect("swathplan runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn scene(dir: &Path) -> (PathBuf, PathBuf) {
    let (dem, roi) = (dir.join("harbour.tif"), dir.join("harbour_roi.geojson"));
    let o = run(&[
        "scene",
        "harbour",
        "--out",
        dem.to_str().unwrap(),
        "--roi-out",
        roi.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    (dem, roi)
}

/// Plans the harbour at `resolution` with extra flags; the summary and the
/// plan's GeoJSON features.
fn plan(dir: &Path, name: &str, resolution: &str, extra: &[&str]) -> (Value, Vec<Value>) {
    let (dem, roi) = (dir.join("harbour.tif"), dir.join("harbour_roi.geojson"));
    let out = dir.join(name);
    let mut args = vec![
        "plan",
        "--dem",
        dem.to_str().unwrap(),
        "--roi",
        roi.to_str().unwrap(),
        "--resolution",
        resolution,
        "--depth-breaks",
        "15",
        "--no-soundings",
        "--format",
        "geojson,csv",
        "--out",
        out.to_str().unwrap(),
        "--json",
        "--quiet",
    ];
    args.extend_from_slice(extra);
    let o = run(&args);
    assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
    let s: Value = serde_json::from_slice(&o.stdout).unwrap();
    let g: Value =
        serde_json::from_slice(&std::fs::read(out.join("plan.geojson")).unwrap()).unwrap();
    (s, g["features"].as_array().unwrap().clone())
}

#[test]
fn mdnuc_plus_refines_shallow_regions_and_covers_more() {
    let t = tempfile::tempdir().unwrap();
    scene(t.path());
    // At 25 cm the footprint is 64 m: the whole harbour is depth-limited.
    let (md, _) = plan(t.path(), "md", "0.25", &["--planner", "mdnuc"]);
    let (plus, feats) = plan(t.path(), "plus", "0.25", &["--planner", "mdnuc+"]);
    assert_eq!(plus["planner"], "mdnuc+");
    assert!(feats.iter().all(|f| f["properties"]["planner"] == "mdnuc+"));
    let base = plus["face_side_m"].as_f64().unwrap();
    assert_eq!(base, md["face_side_m"].as_f64().unwrap());
    let regions = plus["regions"].as_array().unwrap();
    assert!(regions
        .iter()
        .any(|r| r["face_side_m"].as_f64().unwrap() < base - 1e-6));
    assert!(plus["mesh_faces"].as_u64() > md["mesh_faces"].as_u64());
    let cov = |s: &Value| s["coverage_pct"].as_f64().unwrap();
    assert!(
        cov(&plus) > cov(&md) + 1.0,
        "{} vs {}",
        cov(&plus),
        cov(&md)
    );
}

#[test]
fn comb_tree_and_per_leg_apertures_run_for_every_planner() {
    let t = tempfile::tempdir().unwrap();
    scene(t.path());
    let (region, _) = plan(t.path(), "region", "0.1", &["--planner", "mdnuc+"]);
    let (comb, _) = plan(
        t.path(),
        "comb",
        "0.1",
        &["--planner", "mdnuc+", "--tree", "comb"],
    );
    assert_eq!(comb["mesh_faces"], region["mesh_faces"]);
    assert_ne!(comb["path_length_m"], region["path_length_m"]);
    for planner in ["mdnuc", "nuc", "bf", "mdbf", "mdnuc+"] {
        let (s, feats) = plan(
            t.path(),
            &format!("leg-{planner}"),
            "0.1",
            &[
                "--planner",
                planner,
                "--aperture-per",
                "leg",
                "--min-leg-m",
                "30",
            ],
        );
        let survey: Vec<&Value> = feats
            .iter()
            .filter(|f| f["properties"]["logging"] == true)
            .collect();
        let aps: Vec<f64> = survey
            .iter()
            .map(|f| f["properties"]["aperture_deg"].as_f64().unwrap())
            .collect();
        assert!(
            aps.iter().all(|&a| (10.0..=150.0).contains(&a)),
            "{planner}: {aps:?}"
        );
        // Changes are counted and the exports carry the per-leg apertures.
        let changes = feats
            .windows(2)
            .filter(|w| w[0]["properties"]["aperture_deg"] != w[1]["properties"]["aperture_deg"])
            .count();
        assert_eq!(
            s["aperture_changes"].as_u64().unwrap() as usize,
            changes,
            "{planner}"
        );
        assert!(changes >= 1, "{planner}: one aperture everywhere");
        let csv =
            std::fs::read_to_string(t.path().join(format!("leg-{planner}/legs.csv"))).unwrap();
        assert_eq!(csv.lines().count(), feats.len() + 1, "{planner}");
        // Stretches of one aperture between two changes are at least 30 m.
        // Apertures are grouped within a survey run, so a stretch that
        // begins or ends at a transit (the path's ends, a repair's detour
        // round a point on land) is exempt.
        let mut stretch = 0.0;
        let mut prev: Option<f64> = None;
        let mut after_transit = true;
        for f in &feats {
            let p = &f["properties"];
            if p["logging"] != true {
                (stretch, prev, after_transit) = (0.0, None, true);
                continue;
            }
            let a = p["aperture_deg"].as_f64().unwrap();
            if prev.is_some_and(|q| q != a) {
                assert!(
                    after_transit || stretch >= 30.0 - 0.05,
                    "{planner}: stretch of {stretch} m"
                );
                (stretch, after_transit) = (0.0, false);
            }
            stretch += p["length_m"].as_f64().unwrap();
            prev = Some(a);
        }
    }
}

#[test]
fn bad_new_flags_get_one_line_errors() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = scene(t.path());
    let out = t.path().join("bad");
    for (flag, value, needle) in [
        ("--depth-quantile", "1.5", "depth quantile"),
        ("--min-leg-m", "-3", "--min-leg-m"),
        ("--tree", "star", "star"),
        ("--aperture-per", "ping", "ping"),
    ] {
        let o = run(&[
            "plan",
            "--dem",
            dem.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            flag,
            value,
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert_eq!(o.status.code(), Some(2), "{flag} {value}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains(needle), "{flag}: {e}");
        assert!(!out.exists() || std::fs::read_dir(&out).unwrap().next().is_none());
    }
}

/// Issue 13, item 5: the paper's saddle at its own 80 m scale, 10 cm, four
/// bands, planned with MDNUC as the command does (the ROI through
/// WGS 84 GeoJSON). Faces at the area's edge are kept and refined, so the
/// boundary strip is swept: 83.9 % before, 99.1 % now (the paper: 99.34 %).
/// NUC goes from 83.5 % to 98.1 %.
#[test]
fn mdnuc_sweeps_the_saddle_edge_at_its_own_scale() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = (t.path().join("s.tif"), t.path().join("s_roi.geojson"));
    let o = run(&[
        "scene",
        "saddle",
        "--out",
        dem.to_str().unwrap(),
        "--roi-out",
        roi.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for (planner, target) in [("mdnuc", 99.0), ("nuc", 97.5)] {
        let out = t.path().join(planner);
        let o = run(&[
            "plan",
            "--planner",
            planner,
            "--dem",
            dem.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            "--bands",
            "4",
            "--resolution",
            "0.1",
            "--no-soundings",
            "--format",
            "geojson",
            "--out",
            out.to_str().unwrap(),
            "--json",
            "--quiet",
        ]);
        assert!(o.status.success(), "{planner}: {}", stderr(&o));
        let s: Value = serde_json::from_slice(&o.stdout).unwrap();
        let cov = s["coverage_pct"].as_f64().unwrap();
        assert!(cov >= target, "{planner} covers {cov} % of the saddle");
        // The refinement keeps every point of the plan on safe water.
        assert_eq!(s["safety"]["pieces_dropped"], 0, "{planner}");
    }
}
