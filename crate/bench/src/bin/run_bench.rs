//! Whole-run benchmark (issue 18): the release `swathplan plan` run as a
//! user runs it, on the Medes islands ROI, timed from outside (wall clock
//! and the child's peak resident memory from `wait4`), with each stage's
//! own time from its `--progress json` timing lines and the evaluation's
//! from `summary.json`. Prints the table: the figures the issue
//! was filed with next to the ones measured in this run, and the ratio
//! whole run / evaluation alone (both from the same run).
//!
//! `cargo build --release -p swathplan && cargo run --release -p swathplan-bench --bin run_bench`
//!
//! env: `SWATHPLAN` (the CLI, default `target/release/swathplan`), `DATA`
//! (the Medes folder, default `../shared/data/medes_islands_10m`), `BIG=1`
//! adds the 50 km² synthetic area at 25 cm (about 10 minutes on 2 cores).
//! Linux (peak memory from `wait4`'s `ru_maxrss`). One run per case: the
//! machine is shared, so read wall times as rough and compare the ratios.

use std::collections::BTreeMap;
use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

/// One measured run of the CLI.
struct Run {
    wall_s: f64,
    peak_mb: f64,
    /// Stage → milliseconds, from the `--progress json` timing lines.
    stages: BTreeMap<String, f64>,
    evaluate_s: Option<f64>,
    coverage_pct: Option<f64>,
}

/// Runs `cli args…` to completion, its stderr read for timing lines.
fn run(cli: &Path, args: &[String]) -> Result<Run, String> {
    let t0 = Instant::now();
    let child = Command::new(cli)
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .map_err(|e| format!("{}: {e}", cli.display()))?;
    let pid = child.id() as libc::pid_t;
    let mut stderr = child.stderr.expect("piped stderr");
    // Read stderr on a thread so the child never blocks on a full pipe.
    let reader = std::thread::spawn(move || {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut stderr, &mut s).ok();
        s
    });
    let mut status = 0;
    // SAFETY: a zeroed rusage is a valid value of that plain C struct.
    let mut usage: libc::rusage = unsafe { std::mem::zeroed() };
    // SAFETY: pid is our own child, not yet waited for; both pointers are
    // to live locals.
    let r = unsafe { libc::wait4(pid, &mut status, 0, &mut usage) };
    let wall_s = t0.elapsed().as_secs_f64();
    let err = reader.join().unwrap_or_default();
    if r != pid {
        return Err(format!("wait4 failed for {}", cli.display()));
    }
    let code = std::process::ExitStatus::from_raw(status);
    if !code.success() {
        let last = err.lines().rfind(|l| !l.starts_with('{')).unwrap_or("");
        return Err(format!(
            "swathplan {} failed ({code}): {last}",
            args.join(" ")
        ));
    }
    let mut stages = BTreeMap::new();
    for line in err.lines().filter(|l| l.starts_with('{')) {
        if let Ok(v) = serde_json::from_str::<serde_json::Value>(line) {
            if let (Some(k), Some(ms)) = (v["timing"].as_str(), v["ms"].as_f64()) {
                *stages.entry(k.to_string()).or_insert(0.0) += ms;
            }
        }
    }
    let out = args
        .iter()
        .position(|a| a == "--out")
        .map(|i| PathBuf::from(&args[i + 1]));
    let summary = out
        .and_then(|o| std::fs::read_to_string(o.join("summary.json")).ok())
        .and_then(|s| serde_json::from_str::<serde_json::Value>(&s).ok());
    Ok(Run {
        wall_s,
        peak_mb: usage.ru_maxrss as f64 / 1024.0,
        stages,
        evaluate_s: summary
            .as_ref()
            .and_then(|s| s["evaluate_ms"].as_f64())
            .map(|ms| ms / 1e3),
        coverage_pct: summary.as_ref().and_then(|s| s["coverage_pct"].as_f64()),
    })
}

fn main() {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..");
    let cli = std::env::var_os("SWATHPLAN")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/release/swathplan"));
    let data = std::env::var_os("DATA")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("../shared/data/medes_islands_10m"));
    let dem = data.join("medes_islands_10m_elev.tif");
    let roi = data.join("roi_islands_wgs84.geojson");
    if !cli.exists() {
        eprintln!(
            "{} not found: build it with `cargo build --release -p swathplan` or set SWATHPLAN",
            cli.display()
        );
        std::process::exit(2);
    }
    if !dem.exists() || !roi.exists() {
        eprintln!(
            "Medes data not found in {} (set DATA to the folder of medes_islands_10m_elev.tif)",
            data.display()
        );
        std::process::exit(2);
    }
    let tmp = std::env::temp_dir().join(format!("swathplan-run-bench-{}", std::process::id()));
    // `plan` on a raster and ROI into tmp/out, timing lines on, then `flags`.
    let plan = |dem: &Path, roi: &Path, out: &str, flags: &[&str]| -> Vec<String> {
        let mut a: Vec<String> = vec!["plan".into(), "--dem".into(), dem.display().to_string()];
        a.extend(["--roi".into(), roi.display().to_string()]);
        a.extend(["--progress".into(), "json".into(), "--out".into()]);
        a.push(tmp.join(out).display().to_string());
        a.extend(flags.iter().map(|s| s.to_string()));
        a
    };
    let base = |res: &str, out: &str, extra: &[&str]| -> Vec<String> {
        let mut flags = vec!["--resolution", res, "--depth-breaks", "15"];
        flags.extend_from_slice(extra);
        plan(&dem, &roi, out, &flags)
    };
    // (label, args, the figures when it was filed)
    let mut cases: Vec<(String, Vec<String>, &str)> = vec![
        (
            "Medes islands 25 cm, whole default run (MDNUC)".into(),
            base("0.25", "m25", &[]),
            "8.8 s / 256 MB",
        ),
        (
            "Medes islands 25 cm, --format geojson only".into(),
            base("0.25", "m25g", &["--format", "geojson"]),
            "3.6 s / 177 MB",
        ),
        (
            "Medes islands 10 cm, whole default run (MDNUC)".into(),
            base("0.1", "m10", &[]),
            "52.6 s / 1.33 GB",
        ),
        (
            "Medes islands 25 cm, --planner adaptive".into(),
            base("0.25", "a25", &["--planner", "adaptive"]),
            "not in the issue",
        ),
    ];
    if std::env::var("BIG").is_ok_and(|v| v == "1") {
        let tif = tmp.join("saddle50.tif");
        let groi = tmp.join("saddle50_roi.geojson");
        std::fs::create_dir_all(&tmp).expect("temp dir");
        let made = Command::new(&cli)
            .args(["scene", "saddle", "--scale", "88.4", "--cell", "5", "--out"])
            .arg(&tif)
            .arg("--roi-out")
            .arg(&groi)
            .status();
        if made.is_ok_and(|s| s.success()) {
            cases.push((
                "saddle 50 km² at 25 cm (8·10⁸ cells), --bands 4".into(),
                plan(
                    &tif,
                    &groi,
                    "big",
                    &["--resolution", "0.25", "--bands", "4"],
                ),
                "refused / out of memory",
            ));
        } else {
            eprintln!("BIG=1: `swathplan scene saddle --scale 88.4 --cell 5` failed; the 50 km² case is left out");
        }
    }
    println!(
        "CLI {}; {} cores; one run per case",
        cli.display(),
        std::thread::available_parallelism().map_or(1, |n| n.get())
    );
    println!();
    println!("| case | issue (when filed) | wall | peak RSS | evaluation | whole / evaluation | coverage % |");
    println!("|---|---:|---:|---:|---:|---:|---:|");
    let mut profiles = Vec::new();
    for (label, args, then) in &cases {
        match run(&cli, args) {
            Ok(r) => {
                let eval = r.evaluate_s.map_or("—".into(), |e| format!("{e:.2} s"));
                let ratio = r
                    .evaluate_s
                    .map_or("—".into(), |e| format!("{:.2}", r.wall_s / e));
                let cov = r.coverage_pct.map_or("—".into(), |c| format!("{c:.2}"));
                println!(
                    "| {label} | {then} | {:.2} s | {:.0} MB | {eval} | {ratio} | {cov} |",
                    r.wall_s, r.peak_mb
                );
                profiles.push((label.clone(), r.stages));
            }
            Err(e) => println!("| {label} | {then} | failed: {e} | | | | |"),
        }
    }
    println!();
    println!("Stages (`--progress json` timing lines, s; a stage timed twice is summed; under 10 ms left out):");
    for (label, stages) in profiles {
        let mut s: Vec<_> = stages
            .into_iter()
            .filter(|(k, ms)| k != "total" && *ms >= 10.0)
            .collect();
        s.sort_by(|a, b| b.1.total_cmp(&a.1));
        let line: Vec<String> = s
            .iter()
            .map(|(k, ms)| format!("{k} {:.2}", ms / 1e3))
            .collect();
        println!("- {label}: {}", line.join(", "));
    }
    println!();
    println!("Targets (issue 18): 25 cm ≤ 2.5 s; 10 cm ≤ 12 s and ≤ 400 MB; whole / evaluation ≤ 1.3; 50 km² runs within 1 GB.");
    println!("The browser / native ratio is web/bench/bench.mjs.");
    std::fs::remove_dir_all(&tmp).ok();
}
