//! GDAL as an independent judge of the raster readers and writers.
//!
//! We write GeoTIFFs with our writer and check what `gdalinfo -json` says
//! about them (size, geotransform, CRS, nodata); then `gdal_translate` makes
//! the variants real survey grids come in (tiled, LZW, Deflate with
//! predictors 2 and 3, int16, float64, BigTIFF, multi-band, PixelIsPoint,
//! AAIGrid + .prj) and our reader must return exactly the same values and
//! the same georeferencing GDAL reports.
//!
//! Needs `gdal-bin`. Without it the test is skipped locally and fails in CI
//! (env `CI` set), so a CI machine that forgot to install it cannot pass.

use std::path::{Path, PathBuf};
use std::process::Command;
use swathplan_core::input::raster::{
    epsg_from_prj, read_raster, write_geotiff, write_raster_f32, GeoTransform, Raster,
    RasterOptions,
};

const NODATA: f32 = -9999.0;
const EPSG: u32 = 25830;

fn gdal_available() -> bool {
    let found = Command::new("gdalinfo")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !found {
        if std::env::var_os("CI").is_some() {
            panic!("gdalinfo not found on PATH: install gdal-bin (apt-get install -y gdal-bin) on the CI machine");
        }
        println!("skipped: gdal-bin not installed");
    }
    found
}

/// A fresh scratch directory under the system temp dir (no tempfile crate:
/// only `[dependencies]` may change).
fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("swathplan-gdal-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("create scratch dir");
    dir
}

fn run(program: &str, args: &[&str]) -> String {
    let out = Command::new(program)
        .args(args)
        .output()
        .expect("run GDAL tool");
    assert!(
        out.status.success(),
        "{program} {args:?} failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).into_owned()
}

fn translate(src: &Path, dst: &Path, extra: &[&str]) {
    let mut args: Vec<&str> = vec!["-q"];
    args.extend_from_slice(extra);
    args.push(src.to_str().expect("utf-8 path"));
    args.push(dst.to_str().expect("utf-8 path"));
    run("gdal_translate", &args);
}

fn gdalinfo(path: &Path) -> serde_json::Value {
    let text = run("gdalinfo", &["-json", path.to_str().expect("utf-8 path")]);
    serde_json::from_str(&text).expect("gdalinfo -json output is JSON")
}

fn read(path: &Path, opts: &RasterOptions) -> Raster {
    let bytes = std::fs::read(path).expect("read file");
    read_raster(&bytes, opts).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// 150 × 130 cells so 64 × 64 tiles do not divide it; quarter-metre values
/// (exact in every float type), a few NaN holes.
fn source_raster(integer_valued: bool) -> Raster {
    let (width, height) = (150, 130);
    let values = (0..width * height)
        .map(|i| {
            let (c, r) = (i % width, i / width);
            if (c + 2 * r) % 97 == 0 {
                f32::NAN
            } else if integer_valued {
                (c as f32) * 3.0 - (r as f32) * 7.0
            } else {
                -3.25 - 0.25 * ((c * 31 + r * 17) % 91) as f32
            }
        })
        .collect();
    Raster {
        width,
        height,
        transform: GeoTransform {
            x0: 586_400.0,
            y0: 4_801_150.0,
            dx: 0.5,
            dy: 0.5,
        },
        epsg: Some(EPSG),
        values,
    }
}

fn assert_same_values(what: &str, got: &Raster, want: &Raster) {
    assert_eq!(
        (got.width, got.height),
        (want.width, want.height),
        "{what}: size"
    );
    for (i, (g, w)) in got.values.iter().zip(&want.values).enumerate() {
        let same = g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan());
        assert!(
            same,
            "{what}: cell {i} (col {}, row {}) is {g}, want {w}",
            i % want.width,
            i / want.width
        );
    }
}

/// Our reader's georeferencing equals what GDAL reports for the same file.
fn assert_georef_matches_gdal(what: &str, path: &Path, got: &Raster) {
    let info = gdalinfo(path);
    let gt: Vec<f64> = info["geoTransform"]
        .as_array()
        .expect("geoTransform")
        .iter()
        .map(|v| v.as_f64().expect("number"))
        .collect();
    let t = got.transform;
    assert_eq!(
        gt,
        vec![t.x0, t.dx, 0.0, t.y0, 0.0, -t.dy],
        "{what}: geotransform"
    );
    let wkt = info["coordinateSystem"]["wkt"].as_str().unwrap_or("");
    assert_eq!(epsg_from_prj(wkt), got.epsg, "{what}: CRS");
}

#[test]
fn gdal_reads_what_we_write() {
    if !gdal_available() {
        return;
    }
    let dir = scratch("write");
    let r = source_raster(false);
    let path = dir.join("ours.tif");
    std::fs::write(&path, write_raster_f32(&r, NODATA).expect("write")).expect("save");

    let info = gdalinfo(&path);
    assert_eq!(info["size"], serde_json::json!([150, 130]));
    assert_eq!(
        info["geoTransform"],
        serde_json::json!([586_400.0, 0.5, 0.0, 4_801_150.0, 0.0, -0.5])
    );
    let wkt = info["coordinateSystem"]["wkt"].as_str().expect("a CRS");
    assert!(wkt.contains("ETRS89 / UTM zone 30N"), "{wkt}");
    assert_eq!(epsg_from_prj(wkt), Some(EPSG));
    let band = &info["bands"][0];
    assert_eq!(band["type"], "Float32");
    assert_eq!(band["noDataValue"].as_f64(), Some(f64::from(NODATA)));
    assert_eq!(info["metadata"][""]["AREA_OR_POINT"], "Area");

    // Integer writers, and a geographic CRS.
    let t = GeoTransform {
        x0: -1.95,
        y0: 43.33,
        dx: 0.0001,
        dy: 0.0001,
    };
    let counts: Vec<u16> = (0..60).collect();
    let p16 = dir.join("counts.tif");
    std::fs::write(
        &p16,
        write_geotiff(10, 6, &t, Some(4326), &counts, Some(0.0)).expect("write"),
    )
    .expect("save");
    let info = gdalinfo(&p16);
    assert_eq!(info["bands"][0]["type"], "UInt16");
    assert_eq!(info["bands"][0]["noDataValue"].as_f64(), Some(0.0));
    assert_eq!(
        epsg_from_prj(info["coordinateSystem"]["wkt"].as_str().unwrap_or("")),
        Some(4326)
    );
    let labels: Vec<u32> = (0..60).map(|i| i * 100_000).collect();
    let p32 = dir.join("labels.tif");
    std::fs::write(
        &p32,
        write_geotiff(10, 6, &t, Some(EPSG), &labels, None).expect("write"),
    )
    .expect("save");
    assert_eq!(gdalinfo(&p32)["bands"][0]["type"], "UInt32");
    // Through gdal_translate (a GDAL-written file) and back.
    let back = dir.join("labels_gdal.tif");
    translate(&p32, &back, &["-co", "COMPRESS=LZW"]);
    let got = read(&back, &RasterOptions::default());
    assert_eq!(
        got.values,
        labels.iter().map(|&v| v as f32).collect::<Vec<_>>()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn we_read_what_gdal_writes() {
    if !gdal_available() {
        return;
    }
    let dir = scratch("read");
    let r = source_raster(false);
    let src = dir.join("src.tif");
    std::fs::write(&src, write_raster_f32(&r, NODATA).expect("write")).expect("save");
    let ri = source_raster(true);
    let src_int = dir.join("src_int.tif");
    std::fs::write(&src_int, write_raster_f32(&ri, NODATA).expect("write")).expect("save");

    let variants: &[(&str, &Path, &Raster, &[&str])] = &[
        (
            "tiled64",
            &src,
            &r,
            &[
                "-co",
                "TILED=YES",
                "-co",
                "BLOCKXSIZE=64",
                "-co",
                "BLOCKYSIZE=64",
            ],
        ),
        ("lzw", &src, &r, &["-co", "COMPRESS=LZW"]),
        ("none", &src, &r, &["-co", "COMPRESS=NONE"]),
        (
            "deflate_pred3_f32",
            &src,
            &r,
            &["-co", "COMPRESS=DEFLATE", "-co", "PREDICTOR=3"],
        ),
        (
            "deflate_pred3_tiled_f64",
            &src,
            &r,
            &[
                "-ot",
                "Float64",
                "-co",
                "COMPRESS=DEFLATE",
                "-co",
                "PREDICTOR=3",
                "-co",
                "TILED=YES",
            ],
        ),
        ("f64", &src, &r, &["-ot", "Float64"]),
        (
            "int16_pred2",
            &src_int,
            &ri,
            &[
                "-ot",
                "Int16",
                "-co",
                "COMPRESS=DEFLATE",
                "-co",
                "PREDICTOR=2",
            ],
        ),
        (
            "int32_lzw_pred2",
            &src_int,
            &ri,
            &["-ot", "Int32", "-co", "COMPRESS=LZW", "-co", "PREDICTOR=2"],
        ),
        (
            "bigtiff",
            &src,
            &r,
            &["-co", "BIGTIFF=YES", "-co", "COMPRESS=DEFLATE"],
        ),
        ("pixel_is_point", &src, &r, &["-mo", "AREA_OR_POINT=Point"]),
    ];
    for (name, from, want, args) in variants {
        let path = dir.join(format!("{name}.tif"));
        translate(from, &path, args);
        let got = read(&path, &RasterOptions::default());
        assert_same_values(name, &got, want);
        assert_eq!(got.transform, want.transform, "{name}: transform");
        assert_eq!(got.epsg, Some(EPSG), "{name}: EPSG");
        assert_georef_matches_gdal(name, &path, &got);
    }

    // Multi-band, pixel- and band-interleaved: band 2 is the integer grid.
    let vrt = dir.join("stack.vrt");
    run(
        "gdalbuildvrt",
        &[
            "-q",
            "-separate",
            vrt.to_str().expect("path"),
            src.to_str().expect("path"),
            src_int.to_str().expect("path"),
        ],
    );
    for interleave in ["PIXEL", "BAND"] {
        let path = dir.join(format!("stack_{interleave}.tif"));
        let co = format!("INTERLEAVE={interleave}");
        translate(
            &vrt,
            &path,
            &["-ot", "Float32", "-co", &co, "-co", "COMPRESS=DEFLATE"],
        );
        for (band, want) in [(1, &r), (2, &ri)] {
            let got = read(
                &path,
                &RasterOptions {
                    band,
                    ..Default::default()
                },
            );
            assert_same_values(&format!("{interleave} band {band}"), &got, want);
        }
        let bytes = std::fs::read(&path).expect("read");
        let e = read_raster(
            &bytes,
            &RasterOptions {
                band: 3,
                ..Default::default()
            },
        )
        .unwrap_err();
        assert!(e.to_string().contains("has 2 band"), "{e}");
    }

    // ESRI ASCII grid with GDAL's (ESRI-style) .prj beside it.
    let asc = dir.join("grid.asc");
    translate(&src, &asc, &["-of", "AAIGrid"]);
    let prj = std::fs::read_to_string(dir.join("grid.prj")).expect("GDAL writes a .prj");
    let got = read(
        &asc,
        &RasterOptions {
            prj: Some(prj),
            ..Default::default()
        },
    );
    assert_same_values("AAIGrid", &got, &r);
    assert_eq!(got.transform, r.transform, "AAIGrid transform");
    assert_eq!(got.epsg, Some(EPSG), "AAIGrid CRS from .prj");
    let got = read(&asc, &RasterOptions::default());
    assert_eq!(got.epsg, None, "no .prj, no CRS");

    // Unsupported compression is named.
    let packed = dir.join("lerc.tif");
    let lerc = Command::new("gdal_translate")
        .args(["-q", "-co", "COMPRESS=LERC"])
        .arg(&src)
        .arg(&packed)
        .output()
        .is_ok_and(|o| o.status.success());
    if lerc {
        let e = read_raster(
            &std::fs::read(&packed).expect("read"),
            &RasterOptions::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("LERC"), "{e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}
