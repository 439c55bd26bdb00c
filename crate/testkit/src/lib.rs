//! Test-input generators for SwathPlan's suites.
//!
//! [`write_catalogue`] writes the hostile-input catalogue into a
//! folder: broken and awkward rasters, ROIs and settings, each with the
//! flags to run it with and what must happen (a one-line error naming a
//! given word, or success with a given warning). The CLI tests, the wasm
//! tests under Node and the QGIS tests all run the same `manifest.json`, so
//! the three entry points are held to the same catalogue.
//!
//! Valid rasters come from the core's own GeoTIFF writer. The malformed ones
//! are written by [`Tiff`], a deliberately minimal hand-written TIFF builder:
//! no encoder library writes a JPEG tag over garbage, a 0×0 image or a
//! sheared ModelTransformation on purpose, and that is the point here.

use serde::Serialize;
use std::path::Path;
use swathplan_core::config::Banding;
use swathplan_core::config::Planner;
use swathplan_core::input::depth::ValueConvention;
use swathplan_core::input::raster::{write_geotiff, GeoTransform, Raster};
use swathplan_core::pipeline::EvaluateOptions;
use swathplan_core::{Inputs, PlanOptions};

/// EPSG:25830 (ETRS89 / UTM 30N), off Pasaia like the built-in scenes.
pub const EPSG: u32 = 25830;
const X0: f64 = 586_000.0;
const Y0: f64 = 4_797_000.0;
/// Base grid: `W × H` cells of 1 m, depths 6–24 m sloping west → east.
const W: usize = 160;
const H: usize = 120;

/// One entry of the catalogue.
#[derive(Clone, Debug, Serialize)]
pub struct Case {
    /// Stable name (also the test's name in reports).
    pub name: &'static str,
    /// What is hostile about it.
    pub what: &'static str,
    /// Depth raster file, relative to the catalogue folder.
    pub dem: String,
    /// ROI file, relative to the catalogue folder, if any.
    pub roi: Option<String>,
    /// Extra `swathplan plan` flags (besides `--dem`, `--roi`, `--out`).
    pub args: Vec<String>,
    /// `"error"`: a one-line error containing `needle`, no output files;
    /// `"ok"`: a plan, with `needle` among the notes/warnings.
    pub expect: &'static str,
    /// Case-insensitive text the message must contain.
    pub needle: &'static str,
    /// No-go area files (`swathplan plan --avoid FILE` each), relative to
    /// the catalogue folder.
    pub avoid: Vec<String>,
}

/// The manifest written next to the files.
#[derive(Debug, Serialize)]
pub struct Manifest {
    pub about: &'static str,
    pub cases: Vec<Case>,
}

/// Depth (positive down) of the base grid at cell (col, row).
fn base_depth(col: usize, _row: usize) -> f64 {
    6.0 + 18.0 * col as f64 / (W - 1) as f64
}

/// Elevations (negative under water) of the base grid, north row first.
fn base_elevations(f: impl Fn(usize, usize) -> f32) -> Vec<f32> {
    (0..H)
        .flat_map(|r| (0..W).map(move |c| (c, r)))
        .map(|(c, r)| f(c, r))
        .collect()
}

fn base_transform() -> GeoTransform {
    GeoTransform {
        x0: X0,
        y0: Y0 + H as f64,
        dx: 1.0,
        dy: 1.0,
    }
}

fn geotiff(values: &[f32], nodata: Option<f64>) -> Vec<u8> {
    write_geotiff(W, H, &base_transform(), Some(EPSG), values, nodata)
        .expect("the base grid is a valid GeoTIFF")
}

/// A polygon ROI in EPSG:25830 (legacy GeoJSON `crs` member), rings in
/// projected metres.
fn roi_geojson(rings: &[Vec<[f64; 2]>], epsg: u32) -> String {
    let rings: Vec<Vec<[f64; 2]>> = rings.to_vec();
    serde_json::json!({
        "type": "FeatureCollection",
        "crs": {"type": "name", "properties": {"name": format!("urn:ogc:def:crs:EPSG::{epsg}")}},
        "features": [{"type": "Feature", "properties": {"name": "roi"},
                      "geometry": {"type": "Polygon", "coordinates": rings}}]
    })
    .to_string()
}

/// An axis-aligned rectangle ring, local metres from the grid's SW corner.
fn rect(x0: f64, y0: f64, x1: f64, y1: f64) -> Vec<[f64; 2]> {
    [[x0, y0], [x1, y0], [x1, y1], [x0, y1], [x0, y0]]
        .iter()
        .map(|p| [X0 + p[0], Y0 + p[1]])
        .collect()
}

/// Minimal little-endian baseline TIFF builder, one strip.
#[derive(Clone, Debug)]
pub struct Tiff {
    pub width: u32,
    pub height: u32,
    pub bits: u16,
    /// TIFF SampleFormat: 1 unsigned, 2 signed, 3 float, 6 complex float.
    pub sample_format: u16,
    /// TIFF Compression: 1 none, 7 JPEG, 50000 ZSTD, …
    pub compression: u16,
    pub strip: Vec<u8>,
    pub pixel_scale: Option<[f64; 3]>,
    pub tiepoint: Option<[f64; 6]>,
    pub transformation: Option<[f64; 16]>,
    pub geokeys: Option<Vec<u16>>,
}

impl Tiff {
    /// A float32 image of the base grid's size, georeferenced in EPSG:25830.
    pub fn base(values: &[f32]) -> Tiff {
        Tiff {
            width: W as u32,
            height: H as u32,
            bits: 32,
            sample_format: 3,
            compression: 1,
            strip: values.iter().flat_map(|v| v.to_le_bytes()).collect(),
            pixel_scale: Some([1.0, 1.0, 0.0]),
            tiepoint: Some([0.0, 0.0, 0.0, X0, Y0 + H as f64, 0.0]),
            transformation: None,
            geokeys: Some(geokeys(EPSG)),
        }
    }

    pub fn bytes(&self) -> Vec<u8> {
        // (tag, type, count, payload); types: 2 ASCII, 3 SHORT, 4 LONG, 12 DOUBLE.
        let mut entries: Vec<(u16, u16, u32, Vec<u8>)> = Vec::new();
        let short = |v: u16| v.to_le_bytes().to_vec();
        let long = |v: u32| v.to_le_bytes().to_vec();
        let doubles = |v: &[f64]| v.iter().flat_map(|x| x.to_le_bytes()).collect::<Vec<u8>>();
        entries.push((256, 4, 1, long(self.width)));
        entries.push((257, 4, 1, long(self.height)));
        entries.push((258, 3, 1, short(self.bits)));
        entries.push((259, 3, 1, short(self.compression)));
        entries.push((262, 3, 1, short(1)));
        entries.push((273, 4, 1, long(0))); // patched below
        entries.push((277, 3, 1, short(1)));
        entries.push((278, 4, 1, long(self.height.max(1))));
        entries.push((279, 4, 1, long(self.strip.len() as u32)));
        entries.push((339, 3, 1, short(self.sample_format)));
        if let Some(s) = &self.pixel_scale {
            entries.push((33550, 12, 3, doubles(s)));
        }
        if let Some(t) = &self.tiepoint {
            entries.push((33922, 12, 6, doubles(t)));
        }
        if let Some(m) = &self.transformation {
            entries.push((34264, 12, 16, doubles(m)));
        }
        if let Some(k) = &self.geokeys {
            let b: Vec<u8> = k.iter().flat_map(|v| v.to_le_bytes()).collect();
            entries.push((34735, 3, k.len() as u32, b));
        }
        // Layout: header (8) | IFD | out-of-line values | strip.
        let ifd_len = 2 + 12 * entries.len() + 4;
        let mut extra = Vec::new();
        let extra_at = 8 + ifd_len;
        let mut ifd = Vec::new();
        ifd.extend((entries.len() as u16).to_le_bytes());
        let mut strip_offset_pos = 0;
        for (tag, typ, count, payload) in &entries {
            ifd.extend(tag.to_le_bytes());
            ifd.extend(typ.to_le_bytes());
            ifd.extend(count.to_le_bytes());
            if *tag == 273 {
                strip_offset_pos = 8 + ifd.len();
            }
            if payload.len() <= 4 {
                let mut v = payload.clone();
                v.resize(4, 0);
                ifd.extend(v);
            } else {
                let at = (extra_at + extra.len()) as u32;
                ifd.extend(at.to_le_bytes());
                extra.extend(payload);
                if extra.len() % 2 == 1 {
                    extra.push(0);
                }
            }
        }
        ifd.extend(0u32.to_le_bytes());
        let mut out = b"II*\0".to_vec();
        out.extend(8u32.to_le_bytes());
        out.extend(ifd);
        out.extend(extra);
        let strip_at = out.len() as u32;
        out[strip_offset_pos..strip_offset_pos + 4].copy_from_slice(&strip_at.to_le_bytes());
        out.extend(&self.strip);
        out
    }
}

/// GeoKeyDirectory for a projected EPSG code, PixelIsArea.
fn geokeys(epsg: u32) -> Vec<u16> {
    vec![
        1,
        1,
        0,
        3,
        1024,
        0,
        1,
        1,
        1025,
        0,
        1,
        1,
        3072,
        0,
        1,
        epsg as u16,
    ]
}

/// The base grid as an ESRI ASCII grid; `short_row` (0-based) loses its
/// last three values.
fn ascii_grid(short_row: Option<usize>) -> String {
    let mut asc = format!(
        "ncols {W}\nnrows {H}\nxllcorner {X0}\nyllcorner {Y0}\ncellsize 1\nNODATA_value -9999\n"
    );
    for r in 0..H {
        let n = if short_row == Some(r) { W - 3 } else { W };
        let row: Vec<String> = (0..n)
            .map(|c| format!("{:.2}", -base_depth(c, r)))
            .collect();
        asc.push_str(&row.join(" "));
        asc.push('\n');
    }
    asc
}

fn args(a: &[&str]) -> Vec<String> {
    a.iter().map(|s| s.to_string()).collect()
}

/// Writes every catalogue file into `dir` plus `manifest.json`, and returns
/// the cases.
/// A point on the water of `good.tif` (lon, lat), the vessel's position of
/// the resume cases.
const START: &str = "-1.93911682,43.32126194";

pub fn write_catalogue(dir: &Path) -> std::io::Result<Vec<Case>> {
    std::fs::create_dir_all(dir)?;
    let put = |name: &str, bytes: &[u8]| std::fs::write(dir.join(name), bytes);
    let water = base_elevations(|c, r| -base_depth(c, r) as f32);
    let good = geotiff(&water, Some(-9999.0));
    put("good.tif", &good)?;
    let roi = roi_geojson(&[rect(10.0, 10.0, 150.0, 110.0)], EPSG);
    put("roi.geojson", roi.as_bytes())?;

    let mut cases = Vec::new();
    let mut case = |name, what, dem: &str, roi: Option<&str>, a: &[&str], expect, needle| {
        cases.push(Case {
            name,
            what,
            dem: dem.to_string(),
            roi: roi.map(str::to_string),
            args: args(a),
            expect,
            needle,
            avoid: Vec::new(),
        })
    };

    // --- Rasters.
    put("truncated.tif", &good[..good.len() / 2])?;
    case(
        "truncated_tiff",
        "GeoTIFF cut at half its length (a half-finished download)",
        "truncated.tif",
        None,
        &[],
        "error",
        "truncated.tif",
    );
    let mut magic = good.clone();
    magic[..4].copy_from_slice(b"IX*\0");
    put("wrong_magic.tif", &magic)?;
    case(
        "wrong_magic",
        "TIFF with a wrong magic number",
        "wrong_magic.tif",
        None,
        &[],
        "error",
        "gdal_translate",
    );
    let mut no_keys = Tiff::base(&water);
    no_keys.geokeys = None;
    put("no_geokeys.tif", &no_keys.bytes())?;
    case(
        "no_geokeys",
        "georeferenced TIFF without GeoKeys (no CRS)",
        "no_geokeys.tif",
        None,
        &[],
        "error",
        "--crs",
    );
    case(
        "no_geokeys_with_crs",
        "the same, with the CRS given on the command line",
        "no_geokeys.tif",
        Some("roi.geojson"),
        &["--crs", "EPSG:25830", "--resolution", "0.5"],
        "ok",
        "",
    );
    let mut no_georef = Tiff::base(&water);
    no_georef.pixel_scale = None;
    no_georef.tiepoint = None;
    put("no_georef.tif", &no_georef.bytes())?;
    case(
        "no_georef",
        "plain TIFF with no georeferencing at all",
        "no_georef.tif",
        None,
        &[],
        "error",
        "georeferencing",
    );
    let mut rotated = Tiff::base(&water);
    let (s, c) = (0.2f64.sin(), 0.2f64.cos());
    rotated.pixel_scale = None;
    rotated.tiepoint = None;
    rotated.transformation = Some([
        c, -s, 0.0, X0, s, -c, 0.0, Y0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    put("rotated.tif", &rotated.bytes())?;
    case(
        "rotated_geotransform",
        "ModelTransformation rotated by 0.2 rad",
        "rotated.tif",
        None,
        &[],
        "error",
        "gdalwarp",
    );
    let mut sheared = rotated.clone();
    sheared.transformation = Some([
        1.0, 0.3, 0.0, X0, 0.0, -1.0, 0.0, Y0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0,
    ]);
    put("sheared.tif", &sheared.bytes())?;
    case(
        "sheared_geotransform",
        "ModelTransformation with a shear term",
        "sheared.tif",
        None,
        &[],
        "error",
        "gdalwarp",
    );
    for (name, file, code, what) in [
        (
            "jpeg_compression",
            "jpeg.tif",
            7u16,
            "JPEG-compressed (tag 7) strip",
        ),
        (
            "zstd_compression",
            "zstd.tif",
            50000,
            "ZSTD-compressed (tag 50000) strip",
        ),
    ] {
        let mut t = Tiff::base(&water);
        t.compression = code;
        t.strip.truncate(1000);
        put(file, &t.bytes())?;
        case(name, what, file, None, &[], "error", "COMPRESS=DEFLATE");
    }
    let mut complex = Tiff::base(&water);
    complex.bits = 64;
    complex.sample_format = 6;
    complex.strip = water
        .iter()
        .flat_map(|v| [v.to_le_bytes(), 0f32.to_le_bytes()])
        .flatten()
        .collect();
    put("complex.tif", &complex.bytes())?;
    case(
        "complex_samples",
        "complex float32 samples (CFloat32)",
        "complex.tif",
        None,
        &[],
        "error",
        "-ot Float32",
    );
    let mut bit = Tiff::base(&water);
    bit.bits = 1;
    bit.sample_format = 1;
    bit.strip = vec![0x55; W.div_ceil(8) * H];
    put("one_bit.tif", &bit.bytes())?;
    case(
        "one_bit_samples",
        "1-bit samples (a mask, not depths)",
        "one_bit.tif",
        None,
        &[],
        "error",
        "-ot Float32",
    );
    let mut empty = Tiff::base(&[]);
    empty.width = 0;
    empty.height = 0;
    put("empty_0x0.tif", &empty.bytes())?;
    case(
        "raster_0x0",
        "a 0×0 raster",
        "empty_0x0.tif",
        None,
        &[],
        "error",
        "0×0",
    );
    let one =
        write_geotiff(1, 1, &base_transform(), Some(EPSG), &[-10.0f32], None).expect("1×1 GeoTIFF");
    put("one_by_one.tif", &one)?;
    case(
        "raster_1x1",
        "a 1×1 raster",
        "one_by_one.tif",
        None,
        &[],
        "error",
        "1×1",
    );
    let all_nodata = vec![-9999.0f32; W * H];
    put("all_nodata.tif", &geotiff(&all_nodata, Some(-9999.0)))?;
    case(
        "all_nodata",
        "every cell is nodata",
        "all_nodata.tif",
        None,
        &[],
        "error",
        "no valid",
    );
    let specials =
        base_elevations(|c, r| [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][(c + r) % 3]);
    put("nan_inf.tif", &geotiff(&specials, None))?;
    case(
        "nan_and_inf_depths",
        "every cell NaN, +inf or −inf",
        "nan_inf.tif",
        None,
        &[],
        "error",
        "no valid",
    );
    let some_specials = base_elevations(|c, r| {
        if (c * 7 + r * 3) % 41 == 0 {
            [f32::NAN, f32::INFINITY, f32::NEG_INFINITY][(c + r) % 3]
        } else {
            -base_depth(c, r) as f32
        }
    });
    put("some_inf.tif", &geotiff(&some_specials, None))?;
    case(
        "some_nan_and_inf_depths",
        "scattered NaN and ±inf cells in valid water (treated as nodata)",
        "some_inf.tif",
        Some("roi.geojson"),
        &["--resolution", "0.5"],
        "ok",
        "",
    );
    let land = base_elevations(|c, r| base_depth(c, r) as f32);
    put("all_land.tif", &geotiff(&land, Some(-9999.0)))?;
    case(
        "all_land",
        "positive elevations only (all land)",
        "all_land.tif",
        None,
        &["--values", "elevation"],
        "error",
        "water",
    );
    let asc = ascii_grid(Some(17));
    put("ragged.asc", asc.as_bytes())?;
    case(
        "ascii_ragged_row",
        "ESRI ASCII grid whose row 18 is 3 values short",
        "ragged.asc",
        None,
        &["--crs", "EPSG:25830"],
        "error",
        "row",
    );
    let good_asc = ascii_grid(None);
    put("good.asc", good_asc.as_bytes())?;
    case(
        "ascii_grid_with_crs",
        "a valid ESRI ASCII grid, CRS given with --crs",
        "good.asc",
        Some("roi.geojson"),
        &["--crs", "EPSG:25830", "--resolution", "0.5"],
        "ok",
        "",
    );
    case(
        "unknown_epsg_flag",
        "--crs names an EPSG code that does not exist",
        "good.asc",
        None,
        &["--crs", "EPSG:99999"],
        "error",
        "99999",
    );

    // --- ROIs.
    let far: Vec<[f64; 2]> = rect(10.0, 10.0, 50.0, 50.0)
        .iter()
        .map(|p| [p[0] + 50_000.0, p[1]])
        .collect();
    put("roi_outside.geojson", roi_geojson(&[far], EPSG).as_bytes())?;
    case(
        "roi_outside_raster",
        "ROI 50 km east of the raster",
        "good.tif",
        Some("roi_outside.geojson"),
        &[],
        "error",
        "does not overlap",
    );
    let bow = [
        [20.0, 20.0],
        [140.0, 100.0],
        [140.0, 20.0],
        [20.0, 100.0],
        [20.0, 20.0],
    ]
    .iter()
    .map(|p| [X0 + p[0], Y0 + p[1]])
    .collect();
    put("roi_bowtie.geojson", roi_geojson(&[bow], EPSG).as_bytes())?;
    case(
        "roi_self_intersecting",
        "bow-tie ROI: repaired into its two triangles, with a warning",
        "good.tif",
        Some("roi_bowtie.geojson"),
        &["--resolution", "0.5"],
        "ok",
        "self-intersect",
    );
    let flat = [[20.0, 20.0], [80.0, 50.0], [140.0, 80.0], [20.0, 20.0]]
        .iter()
        .map(|p| [X0 + p[0], Y0 + p[1]])
        .collect();
    put(
        "roi_zero_area.geojson",
        roi_geojson(&[flat], EPSG).as_bytes(),
    )?;
    case(
        "roi_zero_area",
        "ROI whose vertices are collinear (zero area)",
        "good.tif",
        Some("roi_zero_area.geojson"),
        &[],
        "error",
        "roi_zero_area.geojson",
    );
    put(
        "roi_tiny.geojson",
        roi_geojson(&[rect(60.0, 60.0, 62.0, 62.0)], EPSG).as_bytes(),
    )?;
    case(
        "roi_smaller_than_a_face",
        "ROI of 2 m × 2 m, smaller than one mesh face",
        "good.tif",
        Some("roi_tiny.geojson"),
        &[],
        "error",
        "face",
    );
    let points = serde_json::json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [-1.9, 43.3]}},
        {"type": "Feature", "properties": {}, "geometry": {"type": "LineString", "coordinates": [[-1.9, 43.3], [-1.8, 43.3]]}}]});
    put("roi_no_polygon.geojson", points.to_string().as_bytes())?;
    case(
        "roi_without_polygon",
        "GeoJSON holding a point and a line, no polygon",
        "good.tif",
        Some("roi_no_polygon.geojson"),
        &[],
        "error",
        "polygon",
    );
    put(
        "roi_unknown_epsg.geojson",
        roi_geojson(&[rect(10.0, 10.0, 150.0, 110.0)], 99999).as_bytes(),
    )?;
    case(
        "roi_unknown_epsg",
        "ROI whose legacy crs member names EPSG:99999",
        "good.tif",
        Some("roi_unknown_epsg.geojson"),
        &[],
        "error",
        "99999",
    );

    // --- Settings.
    let r = Some("roi.geojson");
    for (name, what, a, needle) in [
        (
            "resolution_zero",
            "--resolution 0",
            &["--resolution", "0"][..],
            "resolution",
        ),
        (
            "resolution_negative",
            "--resolution -1",
            &["--resolution", "-1"][..],
            "resolution",
        ),
        (
            "resolution_nan",
            "--resolution NaN",
            &["--resolution", "NaN"][..],
            "resolution",
        ),
        ("beams_zero", "--beams 0", &["--beams", "0"][..], "beams"),
        (
            "beams_100000",
            "--beams 100000",
            &["--beams", "100000"][..],
            "beams",
        ),
        (
            "aperture_min_over_max",
            "--aperture-min 120 --aperture-max 60",
            &["--aperture-min", "120", "--aperture-max", "60"][..],
            "aperture",
        ),
        (
            "aperture_fixed_zero",
            "--aperture 0",
            &["--aperture", "0"][..],
            "aperture",
        ),
        (
            "aperture_fixed_180",
            "--aperture 180",
            &["--aperture", "180"][..],
            "aperture",
        ),
        (
            "aperture_fixed_with_limits",
            "--aperture 120 --aperture-max 140",
            &["--aperture", "120", "--aperture-max", "140"][..],
            "aperture",
        ),
        (
            "depth_breaks_unsorted",
            "--depth-breaks 20,10",
            &["--depth-breaks", "20,10"][..],
            "breaks",
        ),
        (
            "depth_breaks_outside_data",
            "--depth-breaks 99 (data is 6–24 m)",
            &["--depth-breaks", "99"][..],
            "break",
        ),
        (
            "min_depth_deeper_than_water",
            "--min-depth 500",
            &["--min-depth", "500"][..],
            "min-depth",
        ),
        (
            "ping_rate_max_zero",
            "--ping-rate-max 0",
            &["--ping-rate-max", "0"][..],
            "ping rate",
        ),
        (
            "ping_rate_max_negative",
            "--ping-rate-max -1",
            &["--ping-rate-max", "-1"][..],
            "ping rate",
        ),
        (
            "sound_speed_zero",
            "--sound-speed 0",
            &["--sound-speed", "0"][..],
            "sound speed",
        ),
        (
            "run_in_negative",
            "--run-in -1",
            &["--run-in", "-1"][..],
            "run-in",
        ),
        (
            "run_out_huge",
            "--run-out 1e6",
            &["--run-out", "1e6"][..],
            "run-out",
        ),
        (
            "resume_from_zero",
            "--resume-from 0 (leg ids start at 1)",
            &["--resume-from", "0", "--start", START][..],
            "resume leg",
        ),
        (
            "resume_from_past_the_last_leg",
            "--resume-from 999 (the plan has 3 legs)",
            &["--resume-from", "999", "--start", START][..],
            "resume leg",
        ),
        (
            "resume_from_without_start",
            "--resume-from 2 without --start (the vessel's position)",
            &["--resume-from", "2"][..],
            "vessel's position",
        ),
        (
            "first_line_not_a_line",
            "--first-line xx",
            &["--first-line", "xx"][..],
            "survey leg number",
        ),
        (
            "first_line_past_the_last_survey_leg",
            "--first-line 999",
            &["--first-line", "999"][..],
            "past the plan's last survey leg",
        ),
        (
            "crosslines_over_100",
            "--crosslines 101",
            &["--crosslines", "101"][..],
            "crossline",
        ),
        (
            "crosslines_negative",
            "--crosslines -5",
            &["--crosslines", "-5"][..],
            "crossline",
        ),
        (
            "endurance_zero",
            "--endurance 0",
            &["--endurance", "0"][..],
            "endurance",
        ),
        (
            "endurance_shorter_than_the_return_trip",
            "--endurance 0.01 (36 s: no line end is that close to the launch point)",
            &["--endurance", "0.01", "--launch", START][..],
            "too short",
        ),
        (
            "vessels_zero",
            "--vessels 0",
            &["--vessels", "0"][..],
            "vessel count",
        ),
        (
            "vessels_negative",
            "--vessels -2",
            &["--vessels", "-2"][..],
            "vessel count",
        ),
        (
            "reserve_over_90",
            "--reserve 95",
            &["--endurance", "90", "--reserve", "95"][..],
            "reserve",
        ),
        (
            "launch_outside_the_raster",
            "--launch 0,0 (far outside the raster)",
            &["--endurance", "90", "--launch", "0,0"][..],
            "launch point",
        ),
    ] {
        case(name, what, "good.tif", r, a, "error", needle);
    }

    // --- No-go areas (--avoid).
    let points = serde_json::json!({"type": "FeatureCollection", "features": [
        {"type": "Feature", "properties": {}, "geometry": {"type": "Point", "coordinates": [-1.9, 43.3]}}]});
    put("avoid_points.geojson", points.to_string().as_bytes())?;
    put(
        "avoid_far.geojson",
        br#"{"type":"Polygon","coordinates":[[[10,10],[10.01,10],[10.01,10.01],[10,10.01],[10,10]]]}"#,
    )?;
    put(
        "avoid_everything.geojson",
        roi_geojson(&[rect(-10.0, -10.0, 170.0, 130.0)], EPSG).as_bytes(),
    )?;
    for (name, what, file, needle) in [
        (
            "avoid_not_polygons",
            "--avoid file holding a point, no polygon",
            "avoid_points.geojson",
            "polygon",
        ),
        (
            "avoid_outside_raster",
            "--avoid polygon far from the raster (lon/lat 10, 10)",
            "avoid_far.geojson",
            "outside the depth raster",
        ),
        (
            "avoid_covers_roi",
            "--avoid polygon covering the whole ROI",
            "avoid_everything.geojson",
            "covers the whole survey area",
        ),
    ] {
        cases.push(Case {
            name,
            what,
            dem: "good.tif".to_string(),
            roi: r.map(str::to_string),
            args: Vec::new(),
            expect: "error",
            needle,
            avoid: vec![file.to_string()],
        });
    }

    let manifest = Manifest {
        about: "SwathPlan hostile-input catalogue, written by swathplan-hostile; paths are relative to this folder",
        cases: cases.clone(),
    };
    let json = serde_json::to_string_pretty(&manifest).expect("manifest serialises");
    put("manifest.json", json.as_bytes())?;
    Ok(cases)
}

/// Reads fuzz bytes as an input stream, zeros past the end.
struct Bytes<'a>(&'a [u8], usize);

impl Bytes<'_> {
    fn next(&mut self) -> u8 {
        let b = self.0.get(self.1).copied().unwrap_or(0);
        self.1 += 1;
        b
    }
}

/// The `plan` fuzz target's input decoding: a small raster (2–31 cells a
/// side, NaN and land cells), an optional quadrilateral ROI over or off
/// it, and random settings. Shared with the regression tests so a saved
/// fuzz input replays under `cargo test`. `None` when the inputs are
/// refused (that is a correct answer, not a finding).
pub fn plan_case_from_bytes(data: &[u8]) -> Option<(Inputs, PlanOptions)> {
    let mut b = Bytes(data, 0);
    let (w, h) = (2 + (b.next() % 30) as usize, 2 + (b.next() % 30) as usize);
    let cell = 0.5 + f64::from(b.next()) / 16.0;
    let values: Vec<f32> = (0..w * h)
        .map(|_| match b.next() {
            255 => f32::NAN,
            254 => 3.0, // land
            v => -(f32::from(v) / 4.0),
        })
        .collect();
    let (x0, y0) = (586_000.0, 4_797_000.0);
    let raster = Raster {
        width: w,
        height: h,
        transform: GeoTransform {
            x0,
            y0,
            dx: cell,
            dy: cell,
        },
        epsg: Some(25830),
        values,
    };
    // An optional quadrilateral ROI over (or off) the grid.
    let roi = (b.next() & 1 == 1).then(|| {
        let span = (w.max(h) as f64) * cell * 1.5;
        let pts: Vec<String> = (0..4)
            .map(|_| {
                let (u, v) = (f64::from(b.next()) / 255.0, f64::from(b.next()) / 255.0);
                format!("{} {}", x0 - 0.25 * span + u * span, y0 - span + v * span)
            })
            .collect();
        format!(
            "POLYGON(({}, {}, {}, {}, {}))",
            pts[0], pts[1], pts[2], pts[3], pts[0]
        )
    });
    let Ok(inputs) = Inputs::from_raster(raster, ValueConvention::Auto, roi.as_deref()) else {
        return None;
    };
    let mut opts = PlanOptions::default();
    let c = &mut opts.config;
    c.planner = [Planner::Mdnuc, Planner::Nuc, Planner::Bf, Planner::Mdbf][(b.next() % 4) as usize];
    c.sensor.beams = 8 + u32::from(b.next()) * 2;
    c.sensor.resolution_m = 0.02 + f64::from(b.next()) / 400.0;
    c.banding = match b.next() % 3 {
        0 => Banding::Equal(1 + (b.next() % 4) as usize),
        1 => Banding::Quantile(1 + (b.next() % 4) as usize),
        _ => Banding::Breaks(vec![f64::from(b.next()) / 4.0]),
    };
    c.min_depth_m = f64::from(b.next() % 8);
    c.heading_deg = Some(f64::from(b.next()) * 360.0 / 256.0);
    c.max_faces = 20_000;
    c.check_invariants = true;
    opts.evaluate = (b.next() & 1 == 1).then(|| EvaluateOptions {
        sounding: b.next() & 1 == 1,
        max_memory_bytes: Some(64 << 20),
        ..EvaluateOptions::default()
    });
    Some((inputs, opts))
}

/// What an `Ok` plan must satisfy (the `plan` fuzz target and the replayed
/// regressions): legs, apertures inside (0°, 180°), finite lengths, a
/// coverage percentage in [0, 100].
pub fn check_plan_output(out: &swathplan_core::PlanOutput) -> Result<(), String> {
    let legs = &out.plan.legs;
    if legs.is_empty() {
        return Err("an Ok plan has no legs".into());
    }
    for l in legs {
        if !(l.aperture_deg > 0.0 && l.aperture_deg < 180.0) {
            return Err(format!("leg {} aperture {}", l.leg_id, l.aperture_deg));
        }
        if !(l.length_m.is_finite() && l.length_m >= 0.0) {
            return Err(format!("leg {} length {}", l.leg_id, l.length_m));
        }
    }
    if let Some(cov) = &out.coverage {
        let p = cov.stats.coverage_pct;
        if !(0.0..=100.0).contains(&p) {
            return Err(format!("coverage {p} %"));
        }
    }
    Ok(())
}
