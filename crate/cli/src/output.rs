//! Running the subcommands: read inputs, call the core, write outputs
//! atomically (a staging folder inside the target folder, each file renamed
//! into place at the end).

use crate::args::{DemoArgs, OutputArgs, PlanArgs};
use crate::progress::Reporter;
use crate::Failure;
use std::fs;
use std::path::{Path, PathBuf};
use swathplan_core::export::bundle::{plan_files, BundleOptions};
use swathplan_core::export::geojson::polygons_geojson;
use swathplan_core::pipeline::EvaluateOptions;
use swathplan_core::report::summary::Summary;
use swathplan_core::{plan, Inputs, PlanOptions, PlanOutput};

pub(crate) fn read_file(path: &Path, what: &str) -> Result<Vec<u8>, Failure> {
    fs::read(path).map_err(|e| {
        Failure::input(format!(
            "{}: cannot read the {what} ({e}); check the path",
            path.display()
        ))
    })
}

/// Maps a core error to a failure naming the file it concerns.
pub(crate) fn core_failure(e: swathplan_core::Error, dem: &Path, roi: Option<&Path>) -> Failure {
    let roi = roi.map(|r| r.display().to_string());
    let msg = e.located(&dem.display().to_string(), roi.as_deref());
    if e.is_cancelled() {
        Failure {
            code: 130,
            message: msg,
        }
    } else if e.is_user_error() {
        Failure::input(msg)
    } else {
        Failure::internal(msg)
    }
}

/// Where a file's bytes go while it is being written: a real file, or in
/// tests a writer that runs out of space.
pub(crate) trait Sink: std::io::Write {
    /// Flushes the bytes to stable storage.
    fn sync(&mut self) -> std::io::Result<()>;
}

impl Sink for fs::File {
    fn sync(&mut self) -> std::io::Result<()> {
        self.sync_all()
    }
}

type Opener<'a> = &'a dyn Fn(&Path) -> std::io::Result<Box<dyn Sink>>;

/// Prefix of the hidden staging folder a run writes its files into.
const STAGING: &str = ".swathplan-partial-";

/// Writes each file completely or not at all: all of them go into a hidden
/// staging folder inside `dir` (`.swathplan-partial-<pid>`), are synced,
/// and only when every write succeeded are renamed into place one by one
/// (a rename within a file system is atomic). A run killed at any moment
/// therefore leaves every output name either at its previous content or at
/// the new one, never half-written; the staging folder it leaves behind is
/// removed by the next run into the same folder.
pub fn write_atomic(dir: &Path, files: &[(String, Vec<u8>)]) -> Result<Vec<PathBuf>, Failure> {
    write_atomic_with(dir, files, &|p| Ok(Box::new(fs::File::create(p)?)))
}

pub(crate) fn write_atomic_with(
    dir: &Path,
    files: &[(String, Vec<u8>)],
    open: Opener,
) -> Result<Vec<PathBuf>, Failure> {
    fs::create_dir_all(dir).map_err(|e| {
        Failure::input(format!(
            "{}: cannot create the output folder ({e}); choose a writable --out",
            dir.display()
        ))
    })?;
    remove_stale_staging(dir);
    let staging = dir.join(format!("{STAGING}{}", std::process::id()));
    let fail = |what: String| {
        let _ = fs::remove_dir_all(&staging);
        Failure::input(what)
    };
    fs::create_dir(&staging).map_err(|e| {
        fail(format!(
            "{}: cannot write into the output folder ({e}); choose a writable --out",
            dir.display()
        ))
    })?;
    // Test hook: a pause after each file staged and each rename, so a test
    // can kill the process in the middle of writing (tests/cli.rs).
    let pause = std::env::var("SWATHPLAN_TEST_WRITE_PAUSE_MS")
        .ok()
        .and_then(|v| v.parse().ok())
        .map(std::time::Duration::from_millis);
    let pause = || {
        if let Some(d) = pause {
            std::thread::sleep(d);
        }
    };
    for (name, bytes) in files {
        pause();
        let res = (|| -> std::io::Result<()> {
            let mut f = open(&staging.join(name))?;
            f.write_all(bytes)?;
            f.sync()
        })();
        if let Err(e) = res {
            return Err(fail(format!(
                "{}: cannot write {name} ({e}); choose a writable --out with free space",
                dir.display()
            )));
        }
    }
    let mut done = Vec::new();
    for (name, _) in files {
        pause();
        let dst = dir.join(name);
        if let Err(e) = fs::rename(staging.join(name), &dst) {
            return Err(fail(format!(
                "{}: cannot move {name} into place ({e}); choose a writable --out",
                dir.display()
            )));
        }
        done.push(dst);
    }
    let _ = fs::remove_dir(&staging);
    // The renames are durable once the folder itself is synced.
    if let Ok(d) = fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(done)
}

/// Removes staging folders left by runs that were killed (their process is
/// gone). Best effort: a folder that cannot be removed is left alone.
fn remove_stale_staging(dir: &Path) {
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name();
        let Some(pid) = name.to_str().and_then(|n| n.strip_prefix(STAGING)) else {
            continue;
        };
        let alive = Path::new("/proc").join(pid).exists();
        if !alive && Path::new("/proc/self").exists() {
            let _ = fs::remove_dir_all(e.path());
        }
    }
}

/// Every output file of a plan (the core's bundle plus the picture), and
/// the summary as written (with the autopilot thinning figures).
fn output_files(
    out: &PlanOutput,
    inputs: &Inputs,
    o: &OutputArgs,
    eval: Option<&EvaluateOptions>,
    rep: &mut Reporter,
) -> Result<(Vec<(String, Vec<u8>)>, Summary), Failure> {
    let opts = BundleOptions {
        formats: o.formats(),
        max_waypoints: o.max_waypoints as usize,
    };
    let (mut files, summary) =
        plan_files(out, inputs, &opts, eval, rep).map_err(|e| Failure::internal(e.to_string()))?;
    let png = swathplan_core::export::picture::plan_png(
        out,
        inputs,
        o.png_width.unwrap_or(1400),
        o.png_mesh,
    )
    .map_err(|e| Failure::internal(format!("rendering plan.png: {e}")))?;
    files.push(("plan.png".into(), png));
    Ok((files, summary))
}

fn human_summary(s: &Summary) -> String {
    let mut t = format!(
        "{}: {} regions, {} gates, {} aperture changes, {} legs ({} survey), path {:.0} m, survey time {:.1} min, footprint W = {:.1} m, plan {:.0} ms\n",
        s.planner,
        s.regions.len(),
        s.gates,
        s.aperture_changes,
        s.legs,
        s.survey_legs,
        s.path_length_m,
        s.survey_time_s / 60.0,
        s.footprint_width_m,
        s.plan_ms
    );
    for r in &s.regions {
        t +=
            &format!(
            "  region {:>2}: depth {:6.2}–{:6.2} m (mean {:6.2}), aperture {:6.2}°{}, {} faces\n",
            r.id,
            r.depth_min_m,
            r.depth_max_m,
            r.depth_mean_m,
            r.aperture_deg,
            if r.clamped { " (clamped: swath < W)" } else { "" },
            r.faces
        );
    }
    t
}

fn finish(
    out: &PlanOutput,
    inputs: &Inputs,
    o: &OutputArgs,
    eval: Option<&EvaluateOptions>,
    rep: &mut Reporter,
) -> Result<(), Failure> {
    for w in &out.summary.warnings {
        rep.note(&format!("warning: {w}"));
    }
    let mut summary = out.summary.clone();
    if let Some(dir) = &o.out {
        let (files, s) = output_files(out, inputs, o, eval, rep)?;
        summary = s;
        let written = write_atomic(dir, &files)?;
        rep.note(&format!(
            "wrote {} files to {}",
            written.len(),
            dir.display()
        ));
    }
    rep.finish();
    if let Some(c) = &out.summary.coverage {
        rep.note(&format!(
            "coverage: swath {:.2} %, soundings {:.2} %, overlap {:.2} %, {:.1} soundings/cell, gaps {:.0} m² ({} cells at {} m, {:.0} ms)",
            c.coverage_pct, c.sounding_coverage_pct, c.overlap_pct, c.soundings_per_cell, c.gap_area_m2, c.valid_cells, out.summary.resolution_m, c.evaluate_ms
        ));
    }
    if o.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&summary).map_err(|e| Failure::internal(e.to_string()))?
        );
    } else if !o.quiet {
        print!("{}", human_summary(&summary));
    }
    Ok(())
}

pub fn run_plan(a: &PlanArgs) -> Result<(), Failure> {
    let config = a.survey.to_config()?;
    let evaluate = a.eval.to_options()?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let inputs = crate::commands::load_inputs(&a.input, &mut rep)?;
    let opts = PlanOptions {
        config,
        start_lonlat: a.survey.start,
        evaluate,
        order: a.survey.order,
        tvu: a.survey.tvu()?,
        gaps: None,
    };
    let out = plan(&inputs, &opts, &mut rep)
        .map_err(|e| core_failure(e, &a.input.dem, a.input.roi.as_deref()))?;
    finish(&out, &inputs, &a.output, opts.evaluate.as_ref(), &mut rep)
}

/// `infill`: the adaptive planner over the gaps of a coverage raster.
pub fn run_infill(a: &crate::args::InfillArgs) -> Result<(), Failure> {
    use crate::args::PlannerArg;
    let p = &a.plan;
    if !matches!(p.survey.planner, PlannerArg::Mdnuc | PlannerArg::Adaptive) {
        return Err(Failure::input(
            "infill plans with the adaptive planner only; drop --planner or give --planner adaptive",
        ));
    }
    let mut config = p.survey.to_config()?;
    config.planner = swathplan_core::config::Planner::Adaptive;
    let evaluate = p.eval.to_options()?;
    let tvu = p.survey.tvu()?;
    let mut rep = Reporter::new(p.output.progress, p.output.quiet);
    let inputs = crate::commands::load_inputs(&p.input, &mut rep)?;
    let bytes = read_file(&a.coverage, "coverage raster")?;
    let raster = swathplan_core::input::raster::read_raster(&bytes, &Default::default())
        .map_err(|e| Failure::input(format!("{}: {e}", a.coverage.display())))?;
    let passes = p.survey.order.map_or(1, |o| o.passes());
    let gaps =
        swathplan_core::input::gaps::GapRaster::from_coverage(&raster, &inputs.depth, passes)
            .map_err(|e| Failure::input(format!("{}: {e}", a.coverage.display())))?;
    rep.note(&format!(
        "{}: {} of {} cells are gaps ({:.0} m²)",
        a.coverage.display(),
        gaps.gap_cells(),
        gaps.valid_cells,
        gaps.gap_cells() as f64 * gaps.grid.cell_m * gaps.grid.cell_m
    ));
    let opts = PlanOptions {
        config,
        start_lonlat: p.survey.start,
        evaluate,
        order: p.survey.order,
        tvu,
        gaps: Some(gaps),
    };
    let out = plan(&inputs, &opts, &mut rep)
        .map_err(|e| core_failure(e, &p.input.dem, p.input.roi.as_deref()))?;
    if out.plan.legs.is_empty() {
        return Err(Failure::input(format!(
            "{}: the coverage raster has no gaps inside the ROI; nothing to infill",
            a.coverage.display()
        )));
    }
    finish(&out, &inputs, &p.output, opts.evaluate.as_ref(), &mut rep)
}

pub fn run_demo(a: &DemoArgs) -> Result<(), Failure> {
    use swathplan_core::input::scene::{scene, SceneKind};
    let s = scene(SceneKind::Harbour, 1.0, None).map_err(|e| Failure::internal(e.to_string()))?;
    let mut rep = Reporter::new(a.output.progress, a.output.quiet);
    let crs = swathplan_core::input::crs::Crs::from_epsg(s.raster.epsg.unwrap_or(25830))
        .map_err(|e| Failure::internal(e.to_string()))?;
    let roi_proj = geo::MultiPolygon(vec![s.roi.clone()]);
    let roi_json = polygons_geojson(&roi_proj, &crs)
        .map_err(|e| Failure::internal(e.to_string()))?
        .to_string();
    let tif = swathplan_core::input::raster::write_raster_f32(&s.raster, -9999.0)
        .map_err(|e| Failure::internal(e.to_string()))?;
    let inputs = Inputs::from_raster(s.raster.clone(), Default::default(), Some(&roi_json))
        .map_err(|e| Failure::internal(e.to_string()))?;
    for n in &inputs.notes {
        rep.note(n);
    }
    let config = swathplan_core::config::PlanConfig {
        sensor: swathplan_core::config::sensor::SensorConfig {
            resolution_m: 0.1,
            ..Default::default()
        },
        banding: swathplan_core::config::Banding::Breaks(s.depth_breaks_m.clone()),
        ..Default::default()
    };
    config
        .validate()
        .map_err(|e| Failure::internal(e.to_string()))?;
    let eval = EvaluateOptions::default();
    let out = plan(
        &inputs,
        &PlanOptions {
            config,
            start_lonlat: None,
            evaluate: Some(eval.clone()),
            ..Default::default()
        },
        &mut rep,
    )
    .map_err(|e| Failure::internal(e.to_string()))?;
    let dir = a
        .output
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("demo"));
    let (mut files, _) = output_files(&out, &inputs, &a.output, Some(&eval), &mut rep)?;
    files.push(("harbour_depth.tif".into(), tif));
    files.push(("harbour_roi.geojson".into(), roi_json.into_bytes()));
    write_atomic(&dir, &files)?;
    rep.note(&format!(
        "demo: planned the built-in harbour ({}) with MDNUC at 10 cm, 256 beams, bands split at 15 m; files in {}/ (plan.png, plan.geojson, plan.shp, plan.kml, plan.lnw, plan.waypoints, plan.plan, legs.csv, summary.json, coverage.tif, harbour_depth.tif, harbour_roi.geojson)",
        "350 × 350 m, 3.26–25.96 m deep",
        dir.display()
    ));
    let o = OutputArgs {
        out: None,
        ..a.output.clone()
    };
    finish(&out, &inputs, &o, Some(&eval), &mut rep)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::io::Write;
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Arc;

    /// A file on a "disk" with `room` bytes left in all.
    struct Limited {
        file: fs::File,
        room: Arc<AtomicUsize>,
    }

    impl Write for Limited {
        fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
            let left = self.room.load(Ordering::SeqCst);
            if left == 0 {
                return Err(std::io::Error::from_raw_os_error(28)); // ENOSPC
            }
            let n = buf.len().min(left);
            self.room.fetch_sub(n, Ordering::SeqCst);
            self.file.write(&buf[..n])
        }
        fn flush(&mut self) -> std::io::Result<()> {
            self.file.flush()
        }
    }

    impl Sink for Limited {
        fn sync(&mut self) -> std::io::Result<()> {
            self.file.sync_all()
        }
    }

    fn files() -> Vec<(String, Vec<u8>)> {
        vec![
            ("a.txt".into(), vec![b'a'; 1000]),
            ("b.txt".into(), vec![b'b'; 1000]),
        ]
    }

    #[test]
    fn a_full_disk_leaves_the_previous_files_and_no_partial_one() {
        let t = tempfile::tempdir().unwrap();
        let old = vec![
            ("a.txt".into(), b"old a".to_vec()),
            ("b.txt".into(), b"old b".to_vec()),
        ];
        write_atomic(t.path(), &old).unwrap();
        let room = Arc::new(AtomicUsize::new(1500));
        let r = room.clone();
        let open = move |p: &Path| -> std::io::Result<Box<dyn Sink>> {
            Ok(Box::new(Limited {
                file: fs::File::create(p)?,
                room: r.clone(),
            }))
        };
        let e = write_atomic_with(t.path(), &files(), &open).unwrap_err();
        assert_eq!(e.code, 2);
        assert!(e.message.contains("cannot write b.txt"), "{}", e.message);
        assert!(e.message.contains("os error 28"), "{}", e.message);
        assert!(e.message.contains("free space"), "{}", e.message);
        let mut names: Vec<String> = fs::read_dir(t.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, ["a.txt", "b.txt"]);
        assert_eq!(fs::read(t.path().join("a.txt")).unwrap(), b"old a");
        assert_eq!(fs::read(t.path().join("b.txt")).unwrap(), b"old b");
        // With room enough the same writer succeeds.
        room.store(10_000, Ordering::SeqCst);
        write_atomic_with(t.path(), &files(), &open).unwrap();
        assert_eq!(fs::read(t.path().join("b.txt")).unwrap(), vec![b'b'; 1000]);
    }

    #[test]
    fn staging_left_by_a_killed_run_is_removed() {
        let t = tempfile::tempdir().unwrap();
        // No process has pid 0 in /proc.
        let stale = t.path().join(format!("{STAGING}0"));
        fs::create_dir(&stale).unwrap();
        fs::write(stale.join("plan.geojson"), b"{\"type\":").unwrap();
        write_atomic(t.path(), &files()).unwrap();
        assert!(!stale.exists());
        let live = t.path().join(format!("{STAGING}1")); // pid 1 is alive
        fs::create_dir(&live).unwrap();
        write_atomic(t.path(), &files()).unwrap();
        assert!(live.exists(), "a live run's staging folder must be kept");
    }
}
