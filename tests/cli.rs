//! End-to-end tests of the `swathplan` binary: each runs the real program in
//! a temporary folder, on inputs the tests make themselves (the built-in
//! harbour scene) or, when present, the real grids in ../shared/data.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_swathplan"))
}

fn run(args: &[&str]) -> Output {
    bin().args(args).output().expect("swathplan runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Demo output (harbour raster + ROI) made once per test that needs it.
fn demo(dir: &Path) -> (PathBuf, PathBuf) {
    let o = run(&["demo", "--out", dir.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "demo failed: {}", stderr(&o));
    (
        dir.join("harbour_depth.tif"),
        dir.join("harbour_roi.geojson"),
    )
}

fn read_json(p: &Path) -> Value {
    serde_json::from_slice(&std::fs::read(p).unwrap_or_else(|e| panic!("{}: {e}", p.display())))
        .unwrap()
}

#[test]
fn demo_writes_a_complete_plan() {
    let t = tempfile::tempdir().unwrap();
    let o = run(&["demo", "--out", t.path().to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&t.path().join("summary.json"));
    for key in [
        "planner",
        "resolution_m",
        "beams",
        "footprint_width_m",
        "regions",
        "gates",
        "aperture_changes",
        "legs",
        "path_length_m",
        "survey_time_s",
        "plan_ms",
    ] {
        assert!(s.get(key).is_some(), "summary lacks {key}");
    }
    assert_eq!(s["planner"], "mdnuc");
    let regions = s["regions"].as_array().unwrap();
    assert!(
        regions.len() >= 2,
        "the harbour has shallow and deep regions"
    );
    for r in regions {
        for key in [
            "id",
            "depth_min_m",
            "depth_mean_m",
            "depth_max_m",
            "aperture_deg",
            "faces",
            "clamped",
        ] {
            assert!(r.get(key).is_some(), "region lacks {key}");
        }
    }
    assert_eq!(
        s["aperture_changes"].as_u64().unwrap(),
        2 * (regions.len() as u64 - s["parts"].as_u64().unwrap())
    );
    let g = read_json(&t.path().join("plan.geojson"));
    let feats = g["features"].as_array().unwrap();
    assert_eq!(feats.len() as u64, s["legs"].as_u64().unwrap());
    // The ECDIS route beside the other exports: RTZ 1.0, named after its
    // file, a waypoint per vertex (tests/exports.rs checks it in depth).
    let rtz = std::fs::read_to_string(t.path().join("plan.rtz")).expect("plan.rtz written");
    assert!(rtz.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<route xmlns=\"http://www.cirm.org/RTZ/1/0\" version=\"1.0\">"));
    assert!(rtz.contains("<routeInfo routeName=\"plan\""));
    assert!(rtz.matches("<waypoint ").count() > feats.len());
    let p = &feats[0]["properties"];
    for key in [
        "leg_id",
        "planner",
        "region",
        "aperture_deg",
        "swath_m",
        "depth_min_m",
        "depth_mean_m",
        "depth_max_m",
        "length_m",
        "heading_deg",
        "speed_ms",
        "duration_s",
        "logging",
    ] {
        assert!(p.get(key).is_some(), "leg lacks {key}");
    }
    // RFC 7946: WGS 84 lon/lat, here off Pasaia (43.3 N, 1.9 W).
    let c = &feats[0]["geometry"]["coordinates"][0];
    let (lon, lat) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
    assert!(
        (-2.1..-1.7).contains(&lon) && (43.2..43.5).contains(&lat),
        "{lon},{lat}"
    );
    // No temporary files left behind.
    for e in std::fs::read_dir(t.path()).unwrap() {
        let n = e.unwrap().file_name().into_string().unwrap();
        assert!(!n.starts_with('.'), "leftover {n}");
    }
}

#[test]
fn plan_json_matches_summary_file_and_planners_differ() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    for planner in ["mdnuc", "nuc", "bf", "mdbf"] {
        let out = t.path().join(planner);
        let o = run(&[
            "plan",
            "--dem",
            dem.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            "--planner",
            planner,
            "--resolution",
            "0.1",
            "--depth-breaks",
            "15",
            "--out",
            out.to_str().unwrap(),
            "--json",
            "--quiet",
        ]);
        assert!(o.status.success(), "{planner}: {}", stderr(&o));
        let printed: Value = serde_json::from_slice(&o.stdout).unwrap();
        let file = read_json(&out.join("summary.json"));
        assert_eq!(printed, file);
        assert_eq!(file["planner"], planner);
        let apertures: std::collections::BTreeSet<String> = read_json(&out.join("plan.geojson"))
            ["features"]
            .as_array()
            .unwrap()
            .iter()
            .map(|f| f["properties"]["aperture_deg"].to_string())
            .collect();
        match planner {
            "nuc" | "bf" => assert_eq!(apertures.len(), 1, "{planner} uses one aperture"),
            _ => assert!(apertures.len() >= 2, "{planner} adapts the aperture"),
        }
    }
}

#[test]
fn progress_json_has_a_timing_line_per_step() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let out = t.path().join("plan");
    let o = run(&[
        "plan",
        "--dem",
        dem.to_str().unwrap(),
        "--roi",
        roi.to_str().unwrap(),
        "--resolution",
        "0.25",
        "--max-waypoints",
        "20",
        "--out",
        out.to_str().unwrap(),
        "--progress",
        "json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut steps = Vec::new();
    let mut stages = 0;
    for line in stderr(&o).lines() {
        let v: Value = serde_json::from_str(line).unwrap_or_else(|e| panic!("{line}: {e}"));
        // Every record is one of three kinds; the progress ones unchanged.
        if let Some(step) = v.get("timing") {
            assert!(
                v.get("stage").is_none() && v.get("message").is_none(),
                "{line}"
            );
            assert!(v["ms"].as_f64().is_some_and(|ms| ms >= 0.0), "{line}");
            steps.push(step.as_str().unwrap().to_string());
        } else if v.get("stage").is_some() {
            assert!(v["fraction"].as_f64().is_some(), "{line}");
            stages += 1;
        } else {
            assert!(v["message"].is_string(), "{line}");
        }
    }
    assert!(stages > 0);
    for step in [
        "load",
        "setup",
        "planning",
        "repair",
        "legs",
        "safety",
        "coverage",
        "geojson",
        "shp",
        "rtz",
        "thinning",
        "autopilot",
        "coverage_tif",
        "plan_png",
        "write",
    ] {
        assert_eq!(
            steps.iter().filter(|s| *s == step).count(),
            1,
            "{step} in {steps:?}"
        );
    }
    assert_eq!(steps.last().map(String::as_str), Some("total"));
}

/// Runs a bad invocation: exit code 2, one line on stderr naming `needle`,
/// and nothing written to `out`.
fn refuses(args: &[&str], needle: &str, out: &Path) {
    let o = run(args);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
    let e = stderr(&o);
    // Notes (what was detected) may precede it; the error is one line, last.
    let errors: Vec<&str> = e.lines().filter(|l| l.starts_with("error")).collect();
    assert_eq!(errors.len(), 1, "{args:?} printed {e}");
    assert!(
        e.trim_end().lines().last().unwrap().starts_with("error: "),
        "{e}"
    );
    assert!(
        e.to_lowercase().contains(&needle.to_lowercase()),
        "{args:?}: '{e}' lacks '{needle}'"
    );
    assert!(
        !out.exists() || std::fs::read_dir(out).unwrap().next().is_none(),
        "{args:?} left output behind"
    );
}

#[test]
fn bad_inputs_get_one_line_errors_and_no_output() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    let junk = t.path().join("junk.tif");
    std::fs::write(&junk, b"this is not a raster").unwrap();
    let far = t.path().join("far.geojson");
    std::fs::write(&far, r#"{"type":"Polygon","coordinates":[[[10,10],[10.01,10],[10.01,10.01],[10,10.01],[10,10]]]}"#).unwrap();
    let empty = t.path().join("points.geojson");
    std::fs::write(&empty, r#"{"type":"Point","coordinates":[1,2]}"#).unwrap();

    refuses(
        &["plan", "--dem", "/nonexistent/dem.tif", "--out", o],
        "/nonexistent/dem.tif",
        &out,
    );
    refuses(
        &["plan", "--dem", junk.to_str().unwrap(), "--out", o],
        "junk.tif",
        &out,
    );
    refuses(
        &["plan", "--dem", dem, "--resolution", "0", "--out", o],
        "resolution",
        &out,
    );
    refuses(
        &["plan", "--dem", dem, "--resolution", "-1", "--out", o],
        "resolution",
        &out,
    );
    refuses(
        &["plan", "--dem", dem, "--beams", "0", "--out", o],
        "beam",
        &out,
    );
    refuses(
        &[
            "plan",
            "--dem",
            dem,
            "--aperture-min",
            "120",
            "--aperture-max",
            "60",
            "--out",
            o,
        ],
        "aperture",
        &out,
    );
    refuses(
        &[
            "plan",
            "--dem",
            dem,
            "--roi",
            roi,
            "--depth-breaks",
            "20,10",
            "--out",
            o,
        ],
        "breaks",
        &out,
    );
    refuses(
        &[
            "plan",
            "--dem",
            dem,
            "--roi",
            roi,
            "--depth-breaks",
            "99",
            "--out",
            o,
        ],
        "break",
        &out,
    );
    refuses(
        &[
            "plan",
            "--dem",
            dem,
            "--roi",
            far.to_str().unwrap(),
            "--out",
            o,
        ],
        "far.geojson",
        &out,
    );
    refuses(
        &[
            "plan",
            "--dem",
            dem,
            "--roi",
            empty.to_str().unwrap(),
            "--out",
            o,
        ],
        "polygon",
        &out,
    );
    refuses(
        &["plan", "--dem", dem, "--min-depth", "500", "--out", o],
        "min-depth",
        &out,
    );
}

/// `--aperture`: a fixed-angle sonar plans with that angle on every leg
/// (each leg's swath `2·d·tan(60°)` at its mean depth), the summary says
/// so; bad angles and the angle with the limits are refused in one line
/// naming the flags, exit 2, nothing written.
#[test]
fn fixed_aperture_plans_every_leg_at_its_angle() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let out = t.path().join("fixed");
    let common = [
        "plan",
        "--dem",
        dem,
        "--roi",
        roi,
        "--resolution",
        "0.5",
        "--no-soundings",
        "--format",
        "geojson",
        "--quiet",
    ];
    let o = run(&[
        &common[..],
        &["--aperture", "120", "--out", out.to_str().unwrap()],
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["aperture_fixed_deg"], 120.0);
    assert_eq!(
        (
            s["aperture_min_deg"].as_f64(),
            s["aperture_max_deg"].as_f64()
        ),
        (Some(120.0), Some(120.0))
    );
    assert_eq!(s["aperture_changes"], 0);
    let legs = read_json(&out.join("plan.geojson"));
    let features = legs["features"].as_array().unwrap();
    assert!(!features.is_empty());
    let tan60 = 60f64.to_radians().tan();
    for f in features {
        let p = &f["properties"];
        assert_eq!(p["aperture_deg"].as_f64(), Some(120.0), "{p}");
        if let (Some(d), Some(w)) = (p["depth_mean_m"].as_f64(), p["swath_m"].as_f64()) {
            // Rounded in the export.
            assert!((w - 2.0 * d * tan60).abs() < 0.01 + 1e-3 * w, "{p}");
        }
    }
    // Without --aperture the same plan sets other angles (clamped at the
    // 150° limit here), so the check above is not met by chance.
    let ranged = t.path().join("ranged");
    let o = run(&[&common[..], &["--out", ranged.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(read_json(&ranged.join("summary.json"))["aperture_fixed_deg"].is_null());
    let other = read_json(&ranged.join("plan.geojson"))["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["aperture_deg"].as_f64() != Some(120.0))
        .count();
    assert!(other > 0);

    let bad = t.path().join("bad");
    let b = bad.to_str().unwrap();
    for v in ["0", "180", "-5", "NaN"] {
        refuses(
            &["plan", "--dem", dem, "--aperture", v, "--out", b],
            "--aperture",
            &bad,
        );
    }
    refuses(
        &["plan", "--dem", dem, "--aperture", "abc", "--out", b],
        "'--aperture <DEG>'",
        &bad,
    );
    for limits in [
        &["--aperture-min", "20"][..],
        &["--aperture-max", "140"][..],
        &["--aperture-min", "20", "--aperture-max", "140"][..],
    ] {
        let args = [
            &["plan", "--dem", dem, "--aperture", "120", "--out", b][..],
            limits,
        ]
        .concat();
        refuses(&args, "--aperture 120", &bad);
        let e = stderr(&run(&args));
        for flag in limits.iter().step_by(2) {
            assert!(e.contains(flag), "{e} lacks {flag}");
        }
        assert!(e.contains("give --aperture alone"), "{e}");
    }
    // Equal limits are still a range the wrong way; the message points at --aperture.
    let args = [
        "plan",
        "--dem",
        dem,
        "--aperture-min",
        "120",
        "--aperture-max",
        "120",
        "--out",
        b,
    ];
    refuses(&args, "give --aperture 120", &bad);
    // compare takes it too.
    let o = run(&[
        "compare",
        "--dem",
        dem,
        "--roi",
        roi,
        "--resolution",
        "0.5",
        "--no-soundings",
        "--aperture",
        "120",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// The hostile-input catalogue (crate/testkit; the wasm and QGIS
/// suites run the same manifest): every case gets its one-line error and
/// leaves no output, or plans with the expected warning.
#[test]
fn hostile_input_catalogue() {
    let t = tempfile::tempdir().unwrap();
    let dir = t.path().join("catalogue");
    let cases = swathplan_testkit::write_catalogue(&dir).unwrap();
    assert!(cases.len() >= 30, "{} cases", cases.len());
    for (i, c) in cases.iter().enumerate() {
        let out = t.path().join(format!("out{i}"));
        let dem = dir.join(&c.dem);
        let roi = c.roi.as_ref().map(|r| dir.join(r));
        let mut args: Vec<&str> = vec!["plan", "--dem", dem.to_str().unwrap()];
        if let Some(r) = &roi {
            args.extend(["--roi", r.to_str().unwrap()]);
        }
        let avoid: Vec<String> = c
            .avoid
            .iter()
            .map(|a| dir.join(a).to_str().unwrap().to_string())
            .collect();
        for a in &avoid {
            args.extend(["--avoid", a.as_str()]);
        }
        args.extend(c.args.iter().map(String::as_str));
        args.extend(["--out", out.to_str().unwrap()]);
        if c.expect == "error" {
            refuses(&args, c.needle, &out);
        } else {
            let o = run(&args);
            assert_eq!(o.status.code(), Some(0), "{}: {}", c.name, stderr(&o));
            let e = stderr(&o).to_lowercase();
            assert!(
                e.contains(&c.needle.to_lowercase()),
                "{}: '{e}' lacks '{}'",
                c.name,
                c.needle
            );
            assert!(out.join("plan.geojson").exists(), "{}", c.name);
        }
    }
}

#[test]
fn unwritable_output_folder_is_refused() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let file = t.path().join("a-file");
    std::fs::write(&file, b"x").unwrap();
    // A folder under a regular file, and one in /proc: not writable even
    // for root, so the test holds in CI containers.
    for out in [file.join("out"), PathBuf::from("/proc/swathplan-out")] {
        let o = run(&[
            "plan",
            "--dem",
            dem.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            "--no-evaluate",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert_eq!(
            e.lines().filter(|l| l.starts_with("error")).count(),
            1,
            "{e}"
        );
        assert!(
            e.contains("--out") && e.contains(out.to_str().unwrap()),
            "{e}"
        );
        assert!(!out.exists());
    }
}

/// Every file of one run's output folder, by name (staging folders aside).
fn folder_files(dir: &Path) -> std::collections::BTreeMap<String, Vec<u8>> {
    std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap())
        .filter(|e| e.file_type().unwrap().is_file())
        .map(|e| {
            let n = e.file_name().into_string().unwrap();
            (n, std::fs::read(e.path()).unwrap())
        })
        .collect()
}

/// `summary.json` without its wall-clock timings.
fn summary_without_timings(bytes: &[u8]) -> Value {
    let mut v: Value = serde_json::from_slice(bytes).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("plan_ms");
    o.remove("evaluate_ms");
    v
}

#[test]
fn the_same_inputs_give_byte_identical_outputs() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let run_into = |name: &str| {
        let out = t.path().join(name);
        let o = run(&[
            "plan",
            "--dem",
            dem.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            "--resolution",
            "0.25",
            "--track-error-m",
            "0.5",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        folder_files(&out)
    };
    let (a, b) = (run_into("a"), run_into("b"));
    assert_eq!(a.keys().collect::<Vec<_>>(), b.keys().collect::<Vec<_>>());
    assert!(a.len() >= 12, "{:?}", a.keys());
    for (name, bytes) in &a {
        if name == "summary.json" {
            assert_eq!(
                summary_without_timings(bytes),
                summary_without_timings(&b[name])
            );
        } else {
            assert!(
                bytes == &b[name],
                "{name} differs between two identical runs"
            );
        }
    }
}

/// SIGKILL in the middle of writing: every output name holds either the
/// previous run's bytes or the new run's, never a partial file, and the
/// staging folder left behind is cleared by the next run.
#[test]
fn a_run_killed_while_writing_leaves_no_partial_file() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let args = |planner: &str, out: &Path| -> Vec<String> {
        [
            "plan",
            "--dem",
            dem.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            "--planner",
            planner,
            "--resolution",
            "0.25",
            "--no-soundings",
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect()
    };
    let reference = |planner: &str| {
        let out = t.path().join(format!("ref-{planner}"));
        let o = bin().args(args(planner, &out)).output().unwrap();
        assert!(o.status.success(), "{}", stderr(&o));
        folder_files(&out)
    };
    let (old, new) = (reference("bf"), reference("mdnuc"));
    let out = t.path().join("out");
    let staged = |d: &Path| {
        std::fs::read_dir(d)
            .map(|r| {
                r.flatten().any(|e| {
                    e.file_name()
                        .to_string_lossy()
                        .starts_with(".swathplan-partial-")
                })
            })
            .unwrap_or(false)
    };
    // Kill points: while files are being staged, and while they are being
    // renamed into place (writing pauses 40 ms per step; ~16 files).
    for wait_ms in [0u64, 300, 700, 900, 1100, 1500] {
        // The previous run's files in place.
        std::fs::remove_dir_all(&out).ok();
        let o = bin().args(args("bf", &out)).output().unwrap();
        assert!(o.status.success());
        let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_swathplan"))
            .args(args("mdnuc", &out))
            .env("SWATHPLAN_TEST_WRITE_PAUSE_MS", "40")
            .spawn()
            .unwrap();
        let t0 = std::time::Instant::now();
        while !staged(&out) && t0.elapsed() < std::time::Duration::from_secs(60) {
            std::thread::sleep(std::time::Duration::from_millis(2));
        }
        std::thread::sleep(std::time::Duration::from_millis(wait_ms));
        child.kill().unwrap(); // SIGKILL
        child.wait().unwrap();
        let same = |name: &str, a: &[u8], b: Option<&Vec<u8>>| match b {
            Some(b) if name == "summary.json" => {
                summary_without_timings(a) == summary_without_timings(b)
            }
            Some(b) => a == &b[..],
            None => false,
        };
        let (mut from_old, mut from_new) = (0, 0);
        for (name, bytes) in folder_files(&out) {
            if same(&name, &bytes, old.get(&name)) {
                from_old += 1;
            } else if same(&name, &bytes, new.get(&name)) {
                from_new += 1;
            } else {
                panic!(
                    "{name} is neither the previous nor the new file (killed after {wait_ms} ms)"
                );
            }
        }
        assert!(from_old + from_new >= old.len().min(new.len()));
        if wait_ms == 0 {
            assert!(staged(&out), "the kill should land while staging");
            assert_eq!(from_new, 0);
        }
        eprintln!("killed after {wait_ms} ms: {from_old} previous, {from_new} new files");
    }
    // The next run clears what the killed one left.
    let o = bin().args(args("mdnuc", &out)).output().unwrap();
    assert!(o.status.success());
    assert!(!staged(&out));
}

#[test]
fn help_has_examples() {
    for sub in ["plan", "demo", "compare", "evaluate", "infill", "scene"] {
        let o = run(&[sub, "--help"]);
        assert!(o.status.success());
        assert!(
            String::from_utf8_lossy(&o.stdout).contains("Example"),
            "{sub} --help lacks an example"
        );
    }
}

/// The real grids in ../shared/data, when present (they live outside the
/// project; a fresh clone without them still runs every other test).
fn shared_data() -> Option<PathBuf> {
    let p = std::env::var_os("SWATHPLAN_DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../../../shared/data"));
    p.is_dir().then_some(p)
}

#[test]
fn real_grids_plan_when_present() {
    let Some(data) = shared_data() else {
        eprintln!(
            "skipped: ../shared/data not found (set SWATHPLAN_DATA to run the real-grid checks)"
        );
        return;
    };
    let t = tempfile::tempdir().unwrap();
    let cases: [(&str, Option<&str>, &[&str]); 3] = [
        (
            "medes_islands_10m/medes_islands_10m_elev.tif",
            Some("medes_islands_10m/roi_cove_wgs84.geojson"),
            &["--depth-breaks", "15", "--resolution", "0.25"],
        ),
        (
            "puget_sound_F00788_8m/F00788_SR_8m_elev.tif",
            None,
            &["--resolution", "0.25"],
        ),
        (
            "portsmouth_tiny_0p5m/tiny_sr_elev.tif",
            None,
            &["--resolution", "0.05", "--beams", "128"],
        ),
    ];
    for (i, (dem, roi, extra)) in cases.iter().enumerate() {
        let out = t.path().join(i.to_string());
        let mut args = vec![
            "plan".to_string(),
            "--dem".into(),
            data.join(dem).to_string_lossy().into_owned(),
            "--out".into(),
            out.to_string_lossy().into_owned(),
            "--quiet".into(),
        ];
        if let Some(r) = roi {
            args.extend(["--roi".into(), data.join(r).to_string_lossy().into_owned()]);
        }
        args.extend(extra.iter().map(|s| s.to_string()));
        let o = bin().args(&args).output().unwrap();
        assert!(o.status.success(), "{dem}: {}", stderr(&o));
        let s = read_json(&out.join("summary.json"));
        assert_eq!(
            s["value_convention"], "elevation",
            "{dem}: shared grids store elevation"
        );
        assert!(s["legs"].as_u64().unwrap() > 0);
    }
}

#[test]
fn scenes_have_their_specified_depths() {
    let t = tempfile::tempdir().unwrap();
    for (kind, lo, hi) in [
        ("saddle", 10.0, 60.0),
        ("shaft", 5.0, 30.0),
        ("harbour", 3.26, 25.96),
    ] {
        let tif = t.path().join(format!("{kind}.tif"));
        let roi = t.path().join(format!("{kind}.geojson"));
        let o = run(&[
            "scene",
            kind,
            "--out",
            tif.to_str().unwrap(),
            "--roi-out",
            roi.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{kind}: {}", stderr(&o));
        let r = swathplan_core::input::raster::read_raster(
            &std::fs::read(&tif).unwrap(),
            &Default::default(),
        )
        .unwrap();
        assert_eq!(r.epsg, Some(25830));
        let d =
            swathplan_core::input::depth::DepthModel::from_raster(&r, Default::default()).unwrap();
        assert!(
            (d.stats.min_m - lo).abs() < 0.2 && (d.stats.max_m - hi).abs() < 0.2,
            "{kind}: {:?}",
            d.stats
        );
        let g = read_json(&roi);
        assert_eq!(g["features"][0]["geometry"]["type"], "MultiPolygon");
    }
}

#[test]
fn compare_runs_four_planners_and_evaluate_agrees_with_plan() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let cmp = t.path().join("cmp");
    let o = run(&[
        "compare",
        "--dem",
        dem,
        "--roi",
        roi,
        "--resolution",
        "0.25",
        "--depth-breaks",
        "15",
        "--no-soundings",
        "--json",
        "--quiet",
        "--out",
        cmp.to_str().unwrap(),
        "--png-width",
        "400",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows: Vec<Value> = serde_json::from_slice(&o.stdout).unwrap();
    let names: Vec<&str> = rows
        .iter()
        .map(|r| r["planner"].as_str().unwrap())
        .collect();
    // Every planner of the enum, the paper's four first.
    assert_eq!(&names[..4], ["bf", "mdbf", "nuc", "mdnuc"]);
    assert!(names.contains(&"adaptive"), "{names:?}");
    for r in &rows {
        assert!(r["turns"].as_u64().is_some(), "no turns key: {r}");
    }
    for r in &rows {
        let c = r["coverage_pct"].as_f64().unwrap();
        assert!((0.0..=100.0).contains(&c));
    }
    for f in [
        "bf.png",
        "mdbf.png",
        "nuc.png",
        "mdnuc.png",
        "adaptive.png",
        "compare.png",
        "compare.md",
        "compare.json",
    ] {
        assert!(cmp.join(f).is_file(), "compare --out lacks {f}");
    }
    // Scoring the written plan.geojson again reproduces the plan's own figure.
    let out = t.path().join("plan");
    let o = run(&[
        "plan",
        "--dem",
        dem,
        "--roi",
        roi,
        "--resolution",
        "0.25",
        "--depth-breaks",
        "15",
        "--no-soundings",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&out.join("summary.json"));
    let o = run(&[
        "evaluate",
        "--dem",
        dem,
        "--roi",
        roi,
        "--plan",
        out.join("plan.geojson").to_str().unwrap(),
        "--resolution",
        "0.25",
        "--no-soundings",
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let e: Value = serde_json::from_slice(&o.stdout).unwrap();
    let (a, b) = (
        s["coverage_pct"].as_f64().unwrap(),
        e["coverage"]["coverage_pct"].as_f64().unwrap(),
    );
    assert!((a - b).abs() < 0.05, "plan says {a} %, evaluate says {b} %");
    // Without apertures in the file and without --aperture: a clear refusal.
    let bare = t.path().join("bare.geojson");
    std::fs::write(&bare, r#"{"type":"FeatureCollection","features":[{"type":"Feature","properties":{},"geometry":{"type":"LineString","coordinates":[[-1.93,43.33],[-1.929,43.33]]}}]}"#).unwrap();
    let o = run(&["evaluate", "--dem", dem, "--plan", bare.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("--aperture"), "{}", stderr(&o));
}

#[test]
fn footprint_roi_and_start_point() {
    let t = tempfile::tempdir().unwrap();
    let (dem, _) = demo(&t.path().join("demo"));
    let out = t.path().join("fp");
    // Launch near the harbour's north-east corner.
    let start = "-1.9313,43.3580";
    let o = run(&[
        "plan",
        "--dem",
        dem.to_str().unwrap(),
        "--resolution",
        "0.25",
        "--no-evaluate",
        "--start",
        start,
        "--format",
        "geojson",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let roi = read_json(&out.join("roi.geojson"));
    assert_eq!(roi["features"][0]["geometry"]["type"], "MultiPolygon");
    let g = read_json(&out.join("plan.geojson"));
    let c = &g["features"][0]["geometry"]["coordinates"][0];
    let (lon, lat) = (c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
    // Within about one mesh face (89 m at 25 cm) of the launch point.
    let dx = (lon - -1.9313) * 111_320.0 * 43.357f64.to_radians().cos();
    let dy = (lat - 43.3580) * 111_000.0;
    assert!(
        dx.hypot(dy) < 130.0,
        "tour starts {:.0} m from the launch point",
        dx.hypot(dy)
    );
    assert!(
        !out.join("coverage.tif").exists(),
        "--no-evaluate writes no coverage"
    );
}

#[test]
fn export_rewrites_a_plan_geojson_into_the_same_navigation_files() {
    let t = tempfile::tempdir().unwrap();
    let d = t.path().join("demo");
    demo(&d);
    let summary = read_json(&d.join("summary.json"));
    let out = t.path().join("nav");
    let o = run(&[
        "export",
        "--plan",
        d.join("plan.geojson").to_str().unwrap(),
        "--crs",
        "EPSG:25830",
        "--format",
        "lnw,rtz,waypoints,plan,csv",
        "--out",
        out.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["legs"], summary["legs"]);
    assert_eq!(r["epsg"], 25830);
    // The HYPACK file carries no thinning: the same lines and names as
    // plan's own, coordinates within a centimetre (they went through WGS 84
    // at 1e-8° and back, and LNW prints centimetres).
    same_within(&out.join("plan.lnw"), &d.join("plan.lnw"), 0.0101);
    if summary["waypoints_dropped"] == 0 {
        same_within(&out.join("plan.waypoints"), &d.join("plan.waypoints"), 1e-7);
    }
    assert!(out.join("legs.csv").exists() && out.join("plan.plan").exists());
    assert!(!out.join("plan.kml").exists(), "--format chose a subset");
    // The route too: the same waypoints (ids and names) as plan's own.
    let waypoints = |p: &Path| -> Vec<String> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| l.contains("<waypoint "))
            .map(String::from)
            .collect()
    };
    let route = waypoints(&out.join("plan.rtz"));
    assert!(route.len() > 2);
    assert_eq!(route, waypoints(&d.join("plan.rtz")));

    // Thinning to a small mission: the WPL file has at most that many rows
    // (the demo's 13 legs need 54 items: their ends and the vertices that
    // keep the mission on water).
    let small = t.path().join("small");
    let o = run(&[
        "export",
        "--plan",
        d.join("plan.geojson").to_str().unwrap(),
        "--dem",
        d.join("harbour_depth.tif").to_str().unwrap(),
        "--format",
        "waypoints",
        "--max-waypoints",
        "60",
        "--out",
        small.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["epsg"], 25830, "the --dem's CRS is the default");
    let rows = std::fs::read_to_string(small.join("plan.waypoints"))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert!(rows <= 60, "{rows} mission items");
    assert!(r["waypoints_dropped"].as_u64().unwrap() > 0);

    // A budget too small to stay on water: the smallest safe mission, with
    // a warning that gives its size, never the unthinned path.
    let tiny = t.path().join("tiny");
    let o = run(&[
        "export",
        "--plan",
        d.join("plan.geojson").to_str().unwrap(),
        "--dem",
        d.join("harbour_depth.tif").to_str().unwrap(),
        "--format",
        "waypoints",
        "--max-waypoints",
        "3",
        "--out",
        tiny.to_str().unwrap(),
        "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    let n = r["waypoints"].as_u64().unwrap();
    assert!(
        stderr(&o).contains(&format!("needs at least {n} items")),
        "{}",
        stderr(&o)
    );
    assert!(n > 3 && r["waypoints_dropped"].as_u64().unwrap() > 0, "{r}");

    let (geo, nolines) = (t.path().join("geo"), t.path().join("nolines"));
    refuses(
        &[
            "export",
            "--plan",
            d.join("plan.geojson").to_str().unwrap(),
            "--crs",
            "EPSG:4326",
            "--out",
            geo.to_str().unwrap(),
        ],
        "projected CRS",
        &geo,
    );
    refuses(
        &[
            "export",
            "--plan",
            d.join("summary.json").to_str().unwrap(),
            "--out",
            nolines.to_str().unwrap(),
        ],
        "no LineString",
        &nolines,
    );
}

/// Two text files with the same tokens, numbers equal within `tol`.
fn same_within(a: &Path, b: &Path, tol: f64) {
    let (ta, tb) = (
        std::fs::read_to_string(a).unwrap(),
        std::fs::read_to_string(b).unwrap(),
    );
    let (wa, wb): (Vec<&str>, Vec<&str>) = (
        ta.split_whitespace().collect(),
        tb.split_whitespace().collect(),
    );
    assert_eq!(wa.len(), wb.len(), "{} vs {}", a.display(), b.display());
    for (x, y) in wa.iter().zip(&wb) {
        match (x.parse::<f64>(), y.parse::<f64>()) {
            (Ok(u), Ok(v)) => assert!((u - v).abs() <= tol, "{x} vs {y} in {}", a.display()),
            _ => assert_eq!(x, y, "in {}", a.display()),
        }
    }
}
#[test]
fn order_sets_the_target_and_reports_compliance() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let plan = |extra: &[&str]| -> Value {
        let mut args = vec![
            "plan",
            "--dem",
            dem,
            "--roi",
            roi,
            "--resolution",
            "0.25",
            "--planner",
            "adaptive",
            "--no-soundings",
            "--json",
            "--quiet",
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{}", stderr(&o));
        serde_json::from_slice(&o.stdout).unwrap()
    };
    let none = plan(&[]);
    assert!(none["compliance"].is_null());
    let sp = plan(&["--order", "special"]);
    let c = &sp["compliance"];
    assert_eq!(c["order"], "special");
    assert_eq!(c["coverage_target_pct"], 100.0);
    assert_eq!(c["passes_required"], 1);
    // One-pass gaps are the coverage stage's gaps; the largest is part of them.
    let gap = c["gap_area_m2"].as_f64().unwrap();
    assert!((gap - sp["gap_area_m2"].as_f64().unwrap()).abs() < 1e-6);
    let largest = c["largest_gap_m2"].as_f64().unwrap();
    assert!(largest <= gap + 1e-9 && (gap == 0.0) == (c["gaps"] == 0));
    assert_eq!(
        c["meets_coverage"],
        sp["coverage_pct"].as_f64().unwrap() >= 100.0
    );
    let tvu = c["tvu_ok_pct"].as_f64().unwrap();
    assert!((0.0..=100.0).contains(&tvu) && c["tvu_samples"].as_u64().unwrap() > 0);
    // Order 2 allows more TVU than Special; a worse sensor passes less.
    let o2 = plan(&["--order", "2"]);
    assert!(o2["compliance"]["tvu_ok_pct"].as_f64().unwrap() >= tvu);
    let bad = plan(&["--order", "special", "--tvu-angle", "1.0"]);
    assert!(bad["compliance"]["tvu_ok_pct"].as_f64().unwrap() < tvu);
    // Exclusive: 200 %, a second crossing set of lines.
    let ex = plan(&["--order", "exclusive"]);
    assert_eq!(ex["compliance"]["passes_required"], 2);
    assert!(ex["path_length_m"].as_f64().unwrap() > 1.5 * sp["path_length_m"].as_f64().unwrap());
    let achieved = ex["compliance"]["coverage_achieved_pct"].as_f64().unwrap();
    assert!(achieved > 190.0, "exclusive reaches {achieved} %");
    // A bad order is a one-line refusal.
    let o = run(&["plan", "--dem", dem, "--order", "3", "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("exclusive, special, 1a, 1b, 2"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn infill_plans_only_the_gaps_of_a_coverage_raster() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    // A day's survey with gaps: back-and-forth at the mean-depth aperture.
    let day = t.path().join("day");
    let o = run(&[
        "plan",
        "--dem",
        dem,
        "--roi",
        roi,
        "--resolution",
        "0.25",
        "--planner",
        "bf",
        "--no-soundings",
        "--quiet",
        "--out",
        day.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = read_json(&day.join("summary.json"));
    let cov = day.join("coverage.tif");
    let out = t.path().join("infill");
    let o = run(&[
        "infill",
        "--dem",
        dem,
        "--roi",
        roi,
        "--coverage",
        cov.to_str().unwrap(),
        "--resolution",
        "0.25",
        "--no-soundings",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&out.join("summary.json"));
    assert_eq!(s["planner"], "adaptive");
    let inf = &s["infill"];
    let gap_before = inf["gap_area_before_m2"].as_f64().unwrap();
    assert!((gap_before - before["gap_area_m2"].as_f64().unwrap()).abs() < 1.0);
    let combined = inf["combined_coverage_pct"].as_f64().unwrap();
    let was = before["coverage_pct"].as_f64().unwrap();
    assert!(
        combined > was + 5.0 && combined >= 99.0,
        "{was} % → {combined} %"
    );
    // The infill lines alone cover less: they fill gaps, not the area.
    let own = s["coverage_pct"].as_f64().unwrap();
    assert!(
        own < combined - 1.0,
        "infill alone {own} %, with the day {combined} %"
    );
    for f in ["plan.geojson", "plan.shp", "legs.csv", "coverage.tif"] {
        assert!(out.join(f).is_file(), "infill --out lacks {f}");
    }
    // The wrong planner, or a file that is not a raster: one-line refusals.
    let o = run(&[
        "infill",
        "--dem",
        dem,
        "--coverage",
        cov.to_str().unwrap(),
        "--planner",
        "nuc",
        "--quiet",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("adaptive"), "{}", stderr(&o));
    let o = run(&["infill", "--dem", dem, "--coverage", roi, "--quiet"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("roi") || stderr(&o).contains(".geojson"),
        "{}",
        stderr(&o)
    );
}

/// `capabilities --json`: what the QGIS plugin reads instead of `--help`.
#[test]
fn capabilities_list_planners_formats_stages_defaults_and_flags() {
    let o = run(&["capabilities", "--json"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c: Value = serde_json::from_slice(&o.stdout).unwrap();
    let names = |k: &str| -> Vec<String> {
        c[k].as_array()
            .unwrap()
            .iter()
            .map(|v| v["name"].as_str().unwrap().to_string())
            .collect()
    };
    let planners = names("planners");
    assert_eq!(
        planners,
        ["bf", "mdbf", "nuc", "mdnuc", "mdnuc+", "adaptive"]
    );
    assert!(c["planners"][0]["label"].as_str().unwrap().len() > 3);
    assert!(c["planners"][0]["description"]
        .as_str()
        .unwrap()
        .ends_with('.'));
    assert_eq!(
        names("formats"),
        [
            "shp",
            "kml",
            "geojson",
            "lnw",
            "rtz",
            "waypoints",
            "plan",
            "csv"
        ]
    );
    assert_eq!(c["stages"][0], "mesh");
    assert!(c["stages"].as_array().unwrap().contains(&"coverage".into()));
    let d = &c["defaults"];
    assert_eq!(d["planner"], "mdnuc");
    assert_eq!(d["resolution_m"], 0.25);
    assert_eq!(d["beams"], 256);
    assert_eq!(c["flags"]["resolution_m"], "--resolution");
    assert_eq!(c["flags"]["min_depth_m"], "--min-depth");
    // The defaults are the ones `plan --help` shows.
    let help = String::from_utf8(run(&["plan", "--help"]).stdout).unwrap();
    for (flag, key) in [
        ("--resolution", "resolution_m"),
        ("--face-factor", "face_factor"),
    ] {
        let at = help.find(&format!("{flag} <")).unwrap();
        let shown = format!("[default: {}]", d[key]);
        assert!(help[at..].contains(&shown), "{flag}: {shown}");
    }
    // The readable form names the same planners.
    let text = String::from_utf8(run(&["capabilities"]).stdout).unwrap();
    assert!(planners.iter().all(|p| text.contains(p.as_str())));
}

/// Depth (positive down) of a GeoTIFF of elevations at a projected point,
/// bilinear, the nearest cell deciding next to no data; `None` on land,
/// no data or off the grid. Written here, not the core's safety check.
fn harbour_depth(r: &swathplan_core::input::raster::Raster, x: f64, y: f64) -> Option<f64> {
    let t = &r.transform;
    let (gx, gy) = ((x - t.x0) / t.dx - 0.5, (t.y0 - y) / t.dy - 0.5);
    let (w, h) = (r.width, r.height);
    if !(gx > -0.5 && gy > -0.5 && gx < w as f64 - 0.5 && gy < h as f64 - 0.5) {
        return None;
    }
    let at = |c: f64, r_: f64| {
        let (c, rr) = (c.clamp(0.0, w as f64 - 1.0), r_.clamp(0.0, h as f64 - 1.0));
        r.values[rr as usize * w + c as usize]
    };
    let (c0, r0) = (gx.floor(), gy.floor());
    let (fx, fy) = (gx - c0, gy - r0);
    let v = [
        at(c0, r0),
        at(c0 + 1.0, r0),
        at(c0, r0 + 1.0),
        at(c0 + 1.0, r0 + 1.0),
    ];
    let z = if v.iter().all(|v| v.is_finite()) {
        let top = v[0] as f64 * (1.0 - fx) + v[1] as f64 * fx;
        let bot = v[2] as f64 * (1.0 - fx) + v[3] as f64 * fx;
        top * (1.0 - fy) + bot * fy
    } else {
        let n = at(gx.round(), gy.round());
        if !n.is_finite() {
            return None;
        }
        n as f64
    };
    Some(-z)
}

/// Issue 14: an avoid polygon across the harbour channel, every planner;
/// the exported plan.geojson resampled every 0.125 m (a quarter cell).
#[test]
fn avoid_and_clearance_keep_every_planner_on_safe_water() {
    use swathplan_core::input::crs::{from_wgs84, Crs};
    let t = tempfile::tempdir().unwrap();
    let dem = t.path().join("h.tif");
    let roi = t.path().join("roi.geojson");
    let o = run(&[
        "scene",
        "harbour",
        "--out",
        dem.to_str().unwrap(),
        "--roi-out",
        roi.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let raster = swathplan_core::input::raster::read_raster(
        &std::fs::read(&dem).unwrap(),
        &Default::default(),
    )
    .unwrap();
    let crs = Crs::from_epsg(25830).unwrap();
    // Across the channel (x 175–200 m from the west edge, 60–75 m wide).
    let (ax0, ay0, ax1, ay1) = (586_430.0, 4_801_000.0, 586_540.0, 4_801_015.0);
    let avoid = t.path().join("cable.wkt");
    std::fs::write(
        &avoid,
        format!("POLYGON(({ax0} {ay0}, {ax1} {ay0}, {ax1} {ay1}, {ax0} {ay1}, {ax0} {ay0}))"),
    )
    .unwrap();
    let min_depth = 4.0;
    let half_cell = 0.25;
    for clearance in [0.0, 5.0] {
        for planner in ["mdnuc", "nuc", "bf", "mdbf", "mdnuc+", "adaptive"] {
            let out = t.path().join(format!("{planner}-{clearance}"));
            let o = run(&[
                "plan",
                "--dem",
                dem.to_str().unwrap(),
                "--roi",
                roi.to_str().unwrap(),
                "--avoid",
                avoid.to_str().unwrap(),
                "--clearance",
                &clearance.to_string(),
                "--min-depth",
                &min_depth.to_string(),
                "--depth-breaks",
                "15",
                "--planner",
                planner,
                "--no-evaluate",
                "--format",
                "geojson",
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ]);
            assert!(o.status.success(), "{planner}: {}", stderr(&o));
            let s = read_json(&out.join("summary.json"));
            let safety = &s["safety"];
            assert!(safety["samples"].as_u64().unwrap() > 1000, "{planner}");
            assert!(
                safety["min_depth_m"].as_f64().unwrap() >= min_depth,
                "{planner}"
            );
            let closest = safety["closest_approach_m"].as_f64().unwrap();
            assert!(closest >= clearance - half_cell, "{planner}: {closest}");
            assert_eq!(s["avoid"][0]["area_m2"], 1650.0, "{planner}");
            let g = read_json(&out.join("plan.geojson"));
            let mut n = 0;
            for f in g["features"].as_array().unwrap() {
                let mut pts: Vec<[f64; 2]> = f["geometry"]["coordinates"]
                    .as_array()
                    .unwrap()
                    .iter()
                    .map(|p| [p[0].as_f64().unwrap(), p[1].as_f64().unwrap()])
                    .collect();
                from_wgs84(&crs, &mut pts).unwrap();
                for w in pts.windows(2) {
                    let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                    let k = (len / 0.125).ceil().max(1.0) as usize;
                    for i in 0..=k {
                        let u = i as f64 / k as f64;
                        let (x, y) = (
                            w[0][0] + u * (w[1][0] - w[0][0]),
                            w[0][1] + u * (w[1][1] - w[0][1]),
                        );
                        n += 1;
                        // 1 cm for the GeoJSON's 1e-8° rounding.
                        let inside =
                            x > ax0 + 0.01 && x < ax1 - 0.01 && y > ay0 + 0.01 && y < ay1 - 0.01;
                        assert!(
                            !inside,
                            "{planner}: ({x:.2}, {y:.2}) inside the avoid polygon"
                        );
                        // The GeoJSON's 1e-8° rounding moves a point by up to
                        // 0.56 mm: the planned point is somewhere within 1 mm
                        // of the exported one, so the deepest of the points
                        // 1 mm around counts (a vertex planned on a land
                        // cell's edge or on the minimum-depth isobath can
                        // round to just across it).
                        let d = [
                            (0.0, 0.0),
                            (0.001, 0.0),
                            (-0.001, 0.0),
                            (0.0, 0.001),
                            (0.0, -0.001),
                        ]
                        .iter()
                        .filter_map(|(ex, ey)| harbour_depth(&raster, x + ex, y + ey))
                        .reduce(f64::max);
                        assert!(
                            d.is_some_and(|d| d >= min_depth - 1e-3),
                            "{planner} clearance {clearance}: ({x:.2}, {y:.2}) depth {d:?}"
                        );
                    }
                }
            }
            assert!(n > 1000, "{planner}: {n} samples");
            eprintln!(
                "{planner} clearance {clearance}: {n} samples resampled, closest approach {closest} m, repair {} runs cut",
                safety["runs_cut"]
            );
        }
    }
}

/// Issue 15 item 3: survey legs slow down with depth so pings stay
/// `--resolution` apart along track. On the saddle (10–60 m) with the
/// footprint `W = N·r` held at 64 m the path is the same at every
/// resolution, so the survey time grows only by the slowing as the
/// resolution shrinks; every survey leg in legs.csv sails at
/// `min(--speed, r·min(f_max, c/2R))`, R the outer beam's slant range at
/// the leg's deepest point, and transits keep the transit speed.
#[test]
fn survey_speed_follows_the_ping_rate_at_each_legs_deepest_point() {
    let t = tempfile::tempdir().unwrap();
    let (tif, roi) = (t.path().join("saddle.tif"), t.path().join("saddle.geojson"));
    let o = run(&[
        "scene",
        "saddle",
        "--scale",
        "0.5",
        "--out",
        tif.to_str().unwrap(),
        "--roi-out",
        roi.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let (c, fmax, speed, transit): (f64, f64, f64, f64) = (1500.0, 50.0, 2.0, 3.0);
    let mut runs = Vec::new();
    for (r, beams) in [(0.25, 256), (0.125, 512), (0.0625, 1024)] {
        let out = t.path().join(format!("r{r}"));
        let o = run(&[
            "plan",
            "--dem",
            tif.to_str().unwrap(),
            "--roi",
            roi.to_str().unwrap(),
            "--resolution",
            &r.to_string(),
            "--beams",
            &beams.to_string(),
            "--transit-speed",
            &transit.to_string(),
            "--no-evaluate",
            "--format",
            "csv",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "r = {r}: {}", stderr(&o));
        let s = read_json(&out.join("summary.json"));
        let csv = std::fs::read_to_string(out.join("legs.csv")).unwrap();
        let mut lines = csv.lines();
        let head: Vec<&str> = lines.next().unwrap().split(',').collect();
        let col = |n: &str| head.iter().position(|h| *h == n).unwrap();
        let (lg, ap, dmax, sp) = (
            col("logging"),
            col("aperture_deg"),
            col("depth_max_m"),
            col("speed_ms"),
        );
        let mut slowed = 0;
        for row in lines {
            let f: Vec<&str> = row.split(',').collect();
            let v = |i: usize| f[i].parse::<f64>().unwrap();
            if f[lg] == "false" {
                assert_eq!(v(sp), transit, "{row}");
                continue;
            }
            let slant = v(dmax) / (v(ap).to_radians() / 2.0).cos();
            let want = speed.min(r * fmax.min(c / (2.0 * slant)));
            // legs.csv rounds speed, depth and aperture to 2 decimals.
            assert!(v(sp) <= want + 0.006, "r = {r}: {row} over {want}");
            assert!(
                (v(sp) - want).abs() <= 0.006 + 1e-3 * want,
                "r = {r}: {row} vs {want}"
            );
            slowed += usize::from(want < speed);
        }
        let warned = s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(Value::as_str)
            .find(|w| w.contains("slowed below 2 m/s"));
        assert_eq!(warned.is_some(), slowed > 0, "r = {r}: {:?}", s["warnings"]);
        if let Some(w) = warned {
            assert!(w.starts_with(&format!("{slowed} survey leg")), "{w}");
            assert!(
                w.contains(&format!("keep {r} m along-track spacing")),
                "{w}"
            );
        }
        runs.push((
            r,
            slowed,
            s["path_length_m"].as_f64().unwrap(),
            s["survey_time_s"].as_f64().unwrap(),
        ));
    }
    // 60 m deep at W = 64 m: about 56°, R ≈ 68 m, 11 Hz; 0.25 m · 11 Hz
    // is faster than 2 m/s, 0.125 m and 0.0625 m are not.
    assert_eq!(runs[0].1, 0, "{runs:?}");
    assert!(runs[1].1 > 0 && runs[2].1 >= runs[1].1, "{runs:?}");
    for w in runs.windows(2) {
        assert!(
            (w[0].2 - w[1].2).abs() < 1e-6 * w[0].2,
            "same path: {runs:?}"
        );
        assert!(w[1].3 > w[0].3, "survey time grows as r shrinks: {runs:?}");
    }
}

/// `--ping-rate-max` and `--sound-speed` refuse what is not a positive
/// number in one line naming the flag, exit 2, nothing written.
#[test]
fn bad_ping_rate_and_sound_speed_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    for (flag, value) in [
        ("--ping-rate-max", "0"),
        ("--ping-rate-max", "-1"),
        ("--ping-rate-max", "abc"),
        ("--ping-rate-max", "inf"),
        ("--sound-speed", "0"),
        ("--sound-speed", "-1500"),
    ] {
        refuses(
            &["plan", "--dem", dem, "--roi", roi, flag, value, "--out", o],
            flag,
            &out,
        );
    }
    // The sound speed reaches `evaluate` too.
    refuses(
        &[
            "evaluate",
            "--dem",
            dem,
            "--plan",
            roi,
            "--sound-speed",
            "0",
        ],
        "--sound-speed",
        &out,
    );
}

/// Issue 15 item 2: with `--run-in 15 --run-out 10` every survey line of the
/// adaptive plan over the harbour is led in and out by straight runs on its
/// own heading, not logging, at the line's speed; where safe water ends
/// (the quay, the shore) the run is shorter and the summary counts it; the
/// missions switch the logging relay on after each run-in and off before
/// each run-out.
#[test]
fn survey_lines_get_straight_run_ins_and_run_outs() {
    let t = tempfile::tempdir().unwrap();
    let (tif, roi) = (t.path().join("h.tif"), t.path().join("h.geojson"));
    let o = run(&[
        "scene",
        "harbour",
        "--out",
        tif.to_str().unwrap(),
        "--roi-out",
        roi.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    // The harbour's ROI is its whole raster; survey its middle (60 %
    // across), so open water lies beyond the area's edge for the runs.
    let mut area = read_json(&roi);
    let ring = area["features"][0]["geometry"]["coordinates"][0][0]
        .as_array_mut()
        .unwrap();
    let n = (ring.len() - 1) as f64;
    let c: Vec<f64> = (0..2)
        .map(|k| {
            ring[..ring.len() - 1]
                .iter()
                .map(|p| p[k].as_f64().unwrap())
                .sum::<f64>()
                / n
        })
        .collect();
    for p in ring.iter_mut() {
        for k in 0..2 {
            p[k] = Value::from(c[k] + 0.6 * (p[k].as_f64().unwrap() - c[k]));
        }
    }
    std::fs::write(&roi, area.to_string()).unwrap();
    let out = t.path().join("p");
    let o = run(&[
        "plan",
        "--planner",
        "adaptive",
        "--dem",
        tif.to_str().unwrap(),
        "--roi",
        roi.to_str().unwrap(),
        "--run-in",
        "15",
        "--run-out",
        "10",
        "--no-evaluate",
        "--format",
        "geojson,csv,waypoints",
        "--quiet",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&out.join("summary.json"));
    let r = &s["run_in_out"];
    let legs = read_json(&out.join("plan.geojson"))["features"]
        .as_array()
        .unwrap()
        .clone();
    let kind = |i: usize| legs[i]["properties"]["kind"].as_str().unwrap().to_string();
    let prop = |i: usize, k: &str| legs[i]["properties"][k].as_f64().unwrap();
    let coords = |i: usize| -> Vec<[f64; 2]> {
        legs[i]["geometry"]["coordinates"]
            .as_array()
            .unwrap()
            .iter()
            .map(|c| [c[0].as_f64().unwrap(), c[1].as_f64().unwrap()])
            .collect()
    };
    // Local metres from WGS 84 (the harbour is 0.1° across at most).
    let lat0 = coords(0)[0][1].to_radians();
    let m = |a: [f64; 2], b: [f64; 2]| {
        [
            (b[0] - a[0]).to_radians() * 6_371_000.0 * lat0.cos(),
            (b[1] - a[1]).to_radians() * 6_371_000.0,
        ]
    };
    let heading = |v: [f64; 2]| v[0].atan2(v[1]).to_degrees();
    let (mut ins, mut outs, mut short) = (0, 0, 0);
    for (i, leg) in legs.iter().enumerate() {
        let k = kind(i);
        if k != "run_in" && k != "run_out" {
            continue;
        }
        assert_eq!(leg["properties"]["logging"], false);
        let p = coords(i);
        assert_eq!(p.len(), 2, "a run is straight: leg {i}");
        let v = m(p[0], p[1]);
        let len = v[0].hypot(v[1]);
        let (want, line) = if k == "run_in" {
            ins += 1;
            (15.0, i + 1)
        } else {
            outs += 1;
            (10.0, i - 1)
        };
        assert_eq!(kind(line), "survey", "leg {i} {k} joins a survey line");
        assert!(len <= want + 0.05, "leg {i}: {len} m");
        short += usize::from(len < want - 0.05);
        // On the line's own heading where it starts (run-in) or ends.
        let lp = coords(line);
        let lv = if k == "run_in" {
            m(lp[0], lp[1])
        } else {
            m(lp[lp.len() - 2], lp[lp.len() - 1])
        };
        let dh = (heading(v) - heading(lv) + 540.0).rem_euclid(360.0) - 180.0;
        if lv[0].hypot(lv[1]) > 1.0 && len > 1.0 {
            assert!(dh.abs() < 1.0, "leg {i}: {dh}° off its line's heading");
        }
        assert_eq!(prop(i, "speed_ms"), prop(line, "speed_ms"), "leg {i}");
    }
    assert!(ins >= 3 && outs >= 3, "{r}");
    assert_eq!(r["run_ins"].as_u64().unwrap() as usize, ins, "{r}");
    assert_eq!(r["run_outs"].as_u64().unwrap() as usize, outs, "{r}");
    assert!(short <= r["shortened"].as_u64().unwrap() as usize, "{r}");
    // Every survey line is led in: a run-in before it, unless shortened to
    // nothing or a pause continues the previous line.
    let lines = r["lines"].as_u64().unwrap() as usize;
    let missing = lines - ins;
    assert!(
        missing
            <= r["shortened"].as_u64().unwrap() as usize + r["pauses"].as_u64().unwrap() as usize,
        "{r}"
    );
    // ArduPilot: DO_SET_RELAY 0 on where logging starts, off where it stops.
    let wpl = std::fs::read_to_string(out.join("plan.waypoints")).unwrap();
    let relay: Vec<&str> = wpl
        .lines()
        .skip(2)
        .map(|l| l.split('\t').collect::<Vec<_>>())
        .filter(|f| f[3] == "181")
        .map(|f| f[5])
        .collect::<Vec<_>>()
        .into_iter()
        .map(|v| if v == "1" { "on" } else { "off" })
        .collect();
    assert_eq!(relay.first(), Some(&"on"));
    assert!(relay.windows(2).all(|w| w[0] != w[1]), "{relay:?}");
    assert!(relay.len() >= 2 * (lines - r["pauses"].as_u64().unwrap() as usize) - 1);
    // Crosslines are lines too: with --crosslines every line's end (main
    // scheme and crosslines, the main scheme's last included) has its
    // run-out and every start its run-in, but where shortened to nothing
    // or a pause.
    let cross = t.path().join("cross");
    let o = run(&[
        "plan",
        "--planner",
        "adaptive",
        "--dem",
        tif.to_str().unwrap(),
        "--roi",
        roi.to_str().unwrap(),
        "--run-in",
        "15",
        "--run-out",
        "10",
        "--crosslines",
        "5",
        "--no-evaluate",
        "--format",
        "csv",
        "--quiet",
        "--out",
        cross.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&cross.join("summary.json"));
    let r = &s["run_in_out"];
    let csv = std::fs::read_to_string(cross.join("legs.csv")).unwrap();
    let kinds: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap())
        .collect();
    assert!(kinds.contains(&"crossline"), "{kinds:?}");
    let logs = |k: &str| k == "survey" || k == "crossline";
    let (mut starts, mut ends, mut led_in, mut led_out) = (0, 0, 0, 0);
    for i in 0..kinds.len() {
        if !logs(kinds[i]) {
            continue;
        }
        if i == 0 || kinds[i - 1] != kinds[i] {
            starts += 1;
            led_in += usize::from(i > 0 && kinds[i - 1] == "run_in");
        }
        if i + 1 == kinds.len() || kinds[i + 1] != kinds[i] {
            ends += 1;
            led_out += usize::from(i + 1 < kinds.len() && kinds[i + 1] == "run_out");
        }
    }
    // A pause leaves one line's end and the next one's start without runs.
    let excused = (r["shortened"].as_u64().unwrap() + 2 * r["pauses"].as_u64().unwrap()) as usize;
    assert!(starts - led_in + ends - led_out <= excused, "{r} {kinds:?}");
    assert!(led_in > 0 && led_out > 0);
    assert_eq!(r["lines"].as_u64().unwrap() as usize, starts, "{r}");
    // Off by default: no runs, no relay.
    let plain = t.path().join("plain");
    let o = run(&[
        "plan",
        "--planner",
        "adaptive",
        "--dem",
        tif.to_str().unwrap(),
        "--roi",
        roi.to_str().unwrap(),
        "--no-evaluate",
        "--format",
        "waypoints",
        "--quiet",
        "--out",
        plain.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let wpl = std::fs::read_to_string(plain.join("plan.waypoints")).unwrap();
    assert!(!wpl.lines().any(|l| l.split('\t').nth(3) == Some("181")));
}

/// `--run-in` and `--run-out` refuse negative, huge and non-numbers in one
/// line naming the flag, exit 2, nothing written.
#[test]
fn bad_run_in_and_run_out_are_refused() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let out = t.path().join("out");
    let o = out.to_str().unwrap();
    for (flag, value) in [
        ("--run-in", "-1"),
        ("--run-in", "abc"),
        ("--run-in", "nan"),
        ("--run-out", "1e9"),
        ("--run-out", "-0.5"),
    ] {
        refuses(
            &["plan", "--dem", dem, "--roi", roi, flag, value, "--out", o],
            flag,
            &out,
        );
    }
}

/// legs.csv as rows of fields, header apart.
fn csv_rows(p: &Path) -> Vec<Vec<String>> {
    std::fs::read_to_string(p)
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(str::to_string).collect())
        .collect()
}

#[test]
fn reverse_and_resume_on_the_harbour() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let plan = |name: &str, extra: &[&str]| -> (Value, Vec<Vec<String>>) {
        let out = t.path().join(name);
        let mut args = vec![
            "plan",
            "--dem",
            dem,
            "--roi",
            roi,
            "--resolution",
            "0.25",
            "--no-soundings",
            "--format",
            "csv",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        (
            read_json(&out.join("summary.json")),
            csv_rows(&out.join("legs.csv")),
        )
    };
    let (full, full_legs) = plan("full", &[]);
    let (rev, rev_legs) = plan("rev", &["--reverse"]);
    let f = |s: &Value, k: &str| s[k].as_f64().unwrap();
    // Reversed: the same track the other way, so the same coverage and length.
    let (lf, lr) = (f(&full, "path_length_m"), f(&rev, "path_length_m"));
    assert!((lf - lr).abs() <= 1e-6 * lf, "path {lf} vs {lr}");
    assert!(
        (f(&full, "coverage_pct") - f(&rev, "coverage_pct")).abs() < 0.01,
        "coverage {} vs {}",
        full["coverage_pct"],
        rev["coverage_pct"]
    );
    assert_eq!(rev["reversed"], true);
    assert_eq!(full["reversed"], false);
    assert_eq!(rev_legs.len(), full_legs.len());
    // Columns: 0 leg_id, 3 logging, 5 aperture_deg, 10 length_m, 15-18 start/end x, y.
    for (i, (r, o)) in rev_legs.iter().zip(full_legs.iter().rev()).enumerate() {
        assert_eq!(r[0], (i + 1).to_string());
        assert_eq!((&r[3], &r[5], &r[10]), (&o[3], &o[5], &o[10]));
        assert_eq!(
            (&r[15], &r[16]),
            (&o[17], &o[18]),
            "leg {} starts where it ended",
            r[0]
        );
    }
    // Resume from leg 3 of the full plan, the vessel off the harbour's north-east corner.
    let start = "-1.9313,43.3580";
    let (res, res_legs) = plan("resume", &["--resume-from", "3", "--start", start]);
    assert_eq!(res["resumed_from_leg"], 3);
    // Leg 0, the routed transit from the vessel, then legs 3..n exactly as in the full plan.
    assert_eq!(res_legs[0][0], "0");
    assert_eq!(res_legs[0][3], "false");
    assert_eq!(&res_legs[1..], &full_legs[2..]);
    assert_eq!(res_legs[0][17..19], res_legs[1][15..17]);
    // Resuming a reordered plan: the legs of that plan (planned without the
    // vessel's position as a launch point) from LEG on.
    let (_, l4_legs) = plan("first4", &["--first-line", "4"]);
    let (_, l4_res) = plan(
        "first4-resume",
        &["--first-line", "4", "--resume-from", "9", "--start", start],
    );
    assert_eq!(l4_res[0][0], "0");
    assert_eq!(&l4_res[1..], &l4_legs[8..]);
    // First line at the south-west corner: the survey starts nearer it than the last point.
    let (fl, fl_legs) = plan("first", &["--first-line", "sw"]);
    assert_eq!(fl["first_line"], "sw");
    let lf2 = f(&fl, "path_length_m");
    assert!(
        (lf2 - lf).abs() <= 1e-6 * lf,
        "closed tour rotated: {lf} vs {lf2}"
    );
    // Its first survey point is the survey vertex nearest the corner: no
    // survey leg of the full plan starts nearer (lon/lat columns 19, 20).
    let r = read_json(Path::new(roi));
    let mut sw = [f64::MAX, f64::MAX];
    for p in r["features"][0]["geometry"]["coordinates"][0][0]
        .as_array()
        .unwrap()
    {
        sw = [
            sw[0].min(p[0].as_f64().unwrap()),
            sw[1].min(p[1].as_f64().unwrap()),
        ];
    }
    let d = |l: &Vec<String>| {
        let (x, y): (f64, f64) = (l[19].parse().unwrap(), l[20].parse().unwrap());
        ((x - sw[0]) * 43.36f64.to_radians().cos()).hypot(y - sw[1])
    };
    let first = fl_legs.iter().find(|l| l[3] == "true").unwrap();
    for l in full_legs.iter().filter(|l| l[3] == "true") {
        assert!(
            d(first) <= d(l) + 1e-5,
            "leg {} starts nearer the corner",
            l[0]
        );
    }
    // Bad values: one line naming the flag, exit 2, nothing written.
    let out = t.path().join("bad");
    let o = out.to_str().unwrap();
    let base = [
        "plan",
        "--dem",
        dem,
        "--roi",
        roi,
        "--resolution",
        "0.25",
        "--out",
        o,
    ];
    for (extra, needle) in [
        (
            &["--resume-from", "0", "--start", start][..],
            "--resume-from",
        ),
        (
            &["--resume-from", "999", "--start", start][..],
            "--resume-from",
        ),
        (&["--resume-from", "3"][..], "--start"),
        (
            &["--resume-from", "-1", "--start", start][..],
            "--resume-from",
        ),
        (&["--first-line", "xx"][..], "--first-line"),
        (&["--first-line", "0"][..], "--first-line"),
        (&["--first-line", "999"][..], "--first-line"),
        (&["--reverse", "--order", "exclusive"][..], "--reverse"),
    ] {
        let mut args = base.to_vec();
        args.extend_from_slice(extra);
        refuses(&args, needle, &out);
    }
}

/// `--crosslines 5` on the harbour: legs of kind crossline after the main
/// scheme in legs.csv and plan.geojson, their own folder and style in
/// plan.kml, and summary.json's `crosslines` with a share of at least 5 %;
/// without the flag there is no `crosslines` key and no crossline leg, and
/// `--crosslines 101` is refused naming the flag.
#[test]
fn crosslines_are_planned_exported_and_reported() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let common = [
        "plan",
        "--dem",
        dem,
        "--roi",
        roi,
        "--planner",
        "adaptive",
        "--no-soundings",
        "--format",
        "geojson,kml,csv",
        "--quiet",
    ];
    let on = t.path().join("on");
    let o = run(&[
        &common[..],
        &["--crosslines", "5", "--out", on.to_str().unwrap()],
    ]
    .concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&on.join("summary.json"));
    let c = &s["crosslines"];
    assert_eq!(c["requested_pct"], 5.0);
    assert!(c["share_pct"].as_f64().unwrap() >= 5.0, "{c}");
    assert!(c["legs"].as_u64().unwrap() >= 1);
    assert!(c["main_lines"].as_u64().unwrap() >= 1);
    assert_eq!(
        c["main_lines_crossed"].as_u64().unwrap()
            + c["not_crossed"].as_array().unwrap().len() as u64,
        c["main_lines"].as_u64().unwrap()
    );
    let csv = std::fs::read_to_string(on.join("legs.csv")).unwrap();
    let kinds: Vec<&str> = csv
        .lines()
        .skip(1)
        .map(|l| l.rsplit(',').next().unwrap())
        .collect();
    let first_cross = kinds
        .iter()
        .position(|k| *k == "crossline")
        .expect("a crossline leg");
    let last_survey = kinds.iter().rposition(|k| *k == "survey").unwrap();
    assert!(
        first_cross > last_survey,
        "crosslines after the main scheme"
    );
    let g = read_json(&on.join("plan.geojson"));
    let crossline_features = g["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|f| f["properties"]["kind"] == "crossline")
        .count();
    assert_eq!(crossline_features, c["legs"].as_u64().unwrap() as usize);
    let kml = std::fs::read_to_string(on.join("plan.kml")).unwrap();
    assert!(kml.contains("<Folder><name>Crosslines</name>"));
    assert!(kml.contains("<styleUrl>#crossline</styleUrl>"));
    assert!(on.join("plan.png").exists());

    let off = t.path().join("off");
    let o = run(&[&common[..], &["--out", off.to_str().unwrap()]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let s = read_json(&off.join("summary.json"));
    assert!(s.get("crosslines").is_none());
    let csv = std::fs::read_to_string(off.join("legs.csv")).unwrap();
    assert!(!csv.contains(",crossline"));
    let kml = std::fs::read_to_string(off.join("plan.kml")).unwrap();
    assert!(!kml.contains("Crosslines"));

    let bad = t.path().join("bad");
    refuses(
        &[
            &common[..],
            &["--crosslines", "101", "--out", bad.to_str().unwrap()],
        ]
        .concat(),
        "--crosslines",
        &bad,
    );
}

/// Sorties and fleets (issue 16) on the demo harbour: every sortie within
/// the endurance less the reserve, from and back to its vessel's launch
/// point (legs.csv), the union's coverage the unsplit plan's, each
/// sortie's route files written, the same survey legs as the unsplit plan.
#[test]
fn sorties_and_fleets_keep_the_budget_the_launch_points_and_the_coverage() {
    let t = tempfile::tempdir().unwrap();
    let (dem, roi) = demo(&t.path().join("demo"));
    let (dem, roi) = (dem.to_str().unwrap(), roi.to_str().unwrap());
    let plan_to = |dir: &str, extra: &[&str]| -> PathBuf {
        let out = t.path().join(dir);
        let mut args = vec![
            "plan",
            "--dem",
            dem,
            "--roi",
            roi,
            "--resolution",
            "0.25",
            "--no-soundings",
            "--quiet",
            "--out",
            out.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let o = run(&args);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        out
    };
    let whole = plan_to("whole", &[]);
    let launch = "-1.9313,43.3580";
    let split = plan_to(
        "split",
        &["--endurance", "20", "--vessels", "2", "--launch", launch],
    );
    let a = read_json(&whole.join("summary.json"));
    let b = read_json(&split.join("summary.json"));
    assert!(
        (a["coverage_pct"].as_f64().unwrap() - b["coverage_pct"].as_f64().unwrap()).abs() < 0.1,
        "{} vs {}",
        a["coverage_pct"],
        b["coverage_pct"]
    );
    let s = &b["sorties"];
    assert_eq!(s["vessels"].as_array().unwrap().len(), 2);
    assert_eq!(s["budget_s"].as_f64().unwrap(), 20.0 * 60.0 * 0.8);
    let n = s["sorties"].as_u64().unwrap();
    assert!(n >= 2, "{n} sorties");
    // legs.csv: per sortie, its time and its ends.
    let csv = std::fs::read_to_string(split.join("legs.csv")).unwrap();
    let mut lines = csv.lines();
    let head: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |n: &str| head.iter().position(|c| *c == n).unwrap();
    let mut by: std::collections::BTreeMap<(u32, u32), Vec<Vec<String>>> = Default::default();
    for l in lines {
        let r: Vec<String> = l.split(',').map(str::to_string).collect();
        let key = (
            r[col("vessel")].parse().unwrap(),
            r[col("sortie")].parse().unwrap(),
        );
        by.entry(key).or_default().push(r);
    }
    assert_eq!(by.len() as u64, n);
    let (lon0, lat0) = (-1.9313, 43.3580);
    for ((v, k), rows) in &by {
        let dur: f64 = rows
            .iter()
            .map(|r| r[col("duration_s")].parse::<f64>().unwrap())
            .sum();
        // legs.csv rounds each duration to 0.1 s.
        assert!(
            dur <= 960.0 + 0.05 * rows.len() as f64,
            "vessel {v} sortie {k}: {dur} s"
        );
        let f = |r: &Vec<String>, c: &str| r[col(c)].parse::<f64>().unwrap();
        let (first, last) = (&rows[0], rows.last().unwrap());
        for (lon, lat) in [
            (f(first, "start_lon"), f(first, "start_lat")),
            (f(last, "end_lon"), f(last, "end_lat")),
        ] {
            assert!(
                (lon - lon0).abs() < 1e-7 && (lat - lat0).abs() < 1e-7,
                "{v}/{k}: {lon},{lat}"
            );
        }
        let dir = split.join(format!("vessel{v}/sortie{k:02}"));
        for f in [
            "plan.rtz",
            "plan.lnw",
            "plan.waypoints",
            "plan.plan",
            "legs.csv",
        ] {
            assert!(dir.join(f).is_file(), "{}/{f}", dir.display());
        }
    }
    assert!(split.join("sorties.csv").is_file());
    // The same survey legs, each once: survey length unchanged.
    let survey = |s: &Value| s["survey_length_m"].as_f64().unwrap();
    assert!(
        (survey(&a) - survey(&b)).abs() < 1e-3,
        "{} vs {}",
        survey(&a),
        survey(&b)
    );
    // The GeoJSON and shapefile carry the fields.
    let g = read_json(&split.join("plan.geojson"));
    assert!(g["features"][0]["properties"]["vessel"].is_u64());
    let dbf = std::fs::read(split.join("plan.dbf")).unwrap();
    assert!(dbf.windows(6).any(|w| w == b"SORTIE"));
    // Unsplit plans have no such fields.
    let g = read_json(&whole.join("plan.geojson"));
    assert!(g["features"][0]["properties"].get("vessel").is_none());
    // `export` of the split plan's GeoJSON (a plan edited elsewhere) writes
    // the same sortie folders, each with its sortie's legs.
    let nav = t.path().join("nav");
    let o = run(&[
        "export",
        "--plan",
        split.join("plan.geojson").to_str().unwrap(),
        "--dem",
        dem,
        "--out",
        nav.to_str().unwrap(),
        "--json",
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let r: Value = serde_json::from_slice(&o.stdout).unwrap();
    assert_eq!(r["sorties"].as_u64(), Some(n));
    for (v, k) in by.keys() {
        let dir = format!("vessel{v}/sortie{k:02}");
        let names = |root: &Path| {
            folder_files(&root.join(&dir))
                .into_keys()
                .collect::<Vec<_>>()
        };
        assert_eq!(names(&nav), names(&split), "{dir}");
        let legs = |root: &Path| {
            std::fs::read_to_string(root.join(&dir).join("legs.csv"))
                .unwrap()
                .lines()
                .count()
        };
        assert_eq!(legs(&nav), legs(&split), "{dir}: legs.csv rows");
    }
    assert!(!nav.join("vessel1/sortie00").exists());
    // A feature with a vessel and no sortie, or vessel 0: one line, no output.
    let text = std::fs::read_to_string(split.join("plan.geojson")).unwrap();
    for (from, to, needle) in [
        ("\"sortie\":1", "\"sortie\":null", "a vessel and no sortie"),
        ("\"vessel\":1", "\"vessel\":0", "vessel 0"),
    ] {
        assert!(text.contains(from), "{from}");
        let bad = t.path().join("bad.geojson");
        std::fs::write(&bad, text.replacen(from, to, 1)).unwrap();
        let out = t.path().join("bad-out");
        refuses(
            &[
                "export",
                "--plan",
                bad.to_str().unwrap(),
                "--dem",
                dem,
                "--out",
                out.to_str().unwrap(),
            ],
            needle,
            &out,
        );
    }
}
