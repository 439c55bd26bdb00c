//! ESRI ASCII grid (`.asc`, GDAL's AAIGrid) reading, and the EPSG code of a
//! `.prj` beside it.
//!
//! Owns: header parsing (case-insensitive keys, corner/centre origin, square
//! `cellsize` or GDAL's `dx`/`dy`), row checking and `.prj` WKT sniffing.

use super::{check_size, GeoTransform, Raster, RasterError};

/// An ASCII grid starts (after blanks) with an `ncols` or `nrows` key.
pub(super) fn is_ascii_grid(bytes: &[u8]) -> bool {
    let start = bytes
        .iter()
        .position(|b| !b.is_ascii_whitespace())
        .unwrap_or(bytes.len());
    let head = &bytes[start..bytes.len().min(start + 5)];
    head.eq_ignore_ascii_case(b"ncols") || head.eq_ignore_ascii_case(b"nrows")
}

#[derive(Default)]
struct Header {
    ncols: Option<u64>,
    nrows: Option<u64>,
    xll: Option<(f64, bool)>, // (value, is_centre)
    yll: Option<(f64, bool)>,
    cellsize: Option<f64>,
    dx: Option<f64>,
    dy: Option<f64>,
    nodata: Option<f64>,
}

/// The header: `key value` lines until the first line starting with a
/// number, which is left in `lines`.
fn read_header(
    lines: &mut std::iter::Peekable<std::iter::Enumerate<std::str::Lines<'_>>>,
) -> Result<Header, RasterError> {
    let mut h = Header::default();
    while let Some(&(i, line)) = lines.peek() {
        let mut tokens = line.split_whitespace();
        let Some(key) = tokens.next() else {
            lines.next();
            continue;
        };
        if key.parse::<f64>().is_ok() {
            break;
        }
        let line_no = i + 1;
        let value = tokens.next().ok_or_else(|| {
            RasterError::AsciiHeader(format!("line {line_no}: key {key:?} has no value"))
        })?;
        let num = || {
            value.parse::<f64>().map_err(|_| {
                RasterError::AsciiHeader(format!(
                    "line {line_no}: {key} value {value:?} is not a number"
                ))
            })
        };
        let count = || {
            value.parse::<u64>().map_err(|_| {
                RasterError::AsciiHeader(format!(
                    "line {line_no}: {key} value {value:?} is not a whole number"
                ))
            })
        };
        match key.to_ascii_lowercase().as_str() {
            "ncols" => h.ncols = Some(count()?),
            "nrows" => h.nrows = Some(count()?),
            "xllcorner" => h.xll = Some((num()?, false)),
            "xllcenter" | "xllcentre" => h.xll = Some((num()?, true)),
            "yllcorner" => h.yll = Some((num()?, false)),
            "yllcenter" | "yllcentre" => h.yll = Some((num()?, true)),
            "cellsize" => h.cellsize = Some(num()?),
            "dx" | "xcellsize" => h.dx = Some(num()?),
            "dy" | "ycellsize" => h.dy = Some(num()?),
            "nodata_value" | "nodata" => h.nodata = Some(num()?),
            _ => {
                return Err(RasterError::AsciiHeader(format!(
                    "line {line_no}: unknown key {key:?}"
                )))
            }
        }
        lines.next();
    }
    Ok(h)
}

pub(super) fn read_ascii_grid(bytes: &[u8], prj: Option<&str>) -> Result<Raster, RasterError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        RasterError::AsciiHeader(format!(
            "not plain text (invalid byte at offset {})",
            e.valid_up_to()
        ))
    })?;
    let mut lines = text.lines().enumerate().peekable();
    let h = read_header(&mut lines)?;

    let missing = |k: &str| RasterError::AsciiHeader(format!("missing {k}"));
    let ncols = h.ncols.ok_or_else(|| missing("ncols"))?;
    let nrows = h.nrows.ok_or_else(|| missing("nrows"))?;
    let (xll, x_centre) = h.xll.ok_or_else(|| missing("xllcorner or xllcenter"))?;
    let (yll, y_centre) = h.yll.ok_or_else(|| missing("yllcorner or yllcenter"))?;
    let (dx, dy) = match (h.cellsize, h.dx, h.dy) {
        (_, Some(dx), Some(dy)) => (dx, dy),
        (Some(c), _, _) => (c, c),
        _ => return Err(missing("cellsize (or dx and dy)")),
    };
    let valid = dx > 0.0 && dy > 0.0 && dx.is_finite() && dy.is_finite();
    if !(valid && xll.is_finite() && yll.is_finite()) {
        return Err(RasterError::AsciiHeader(format!(
            "cell size {dx} × {dy} and origin ({xll}, {yll}) must be finite with positive cell size"
        )));
    }
    let cells = check_size(ncols, nrows)?;
    let (width, height) = (ncols as usize, nrows as usize);

    let x0 = if x_centre { xll - 0.5 * dx } else { xll };
    let y_bottom = if y_centre { yll - 0.5 * dy } else { yll };
    let transform = GeoTransform {
        x0,
        y0: y_bottom + height as f64 * dy,
        dx,
        dy,
    };

    let nodata = h.nodata;
    let is_nodata = |v: f64| match nodata {
        Some(n) => v == n || (v as f32) == (n as f32),
        None => false,
    };
    // Never reserve more than the text could hold (≥ 2 bytes per value).
    let mut values = Vec::with_capacity(cells.min(bytes.len() / 2 + 1));
    let mut rows = 0usize;
    let mut total = 0usize;
    let mut first_bad: Option<(usize, usize, usize)> = None; // (row, line, count)
    for (i, line) in lines {
        let mut found = 0usize;
        for token in line.split_whitespace() {
            let v: f64 = token.parse().map_err(|_| RasterError::BadValue {
                line: i + 1,
                token: token.to_string(),
            })?;
            found += 1;
            if values.len() < cells {
                values.push(if !v.is_finite() || is_nodata(v) {
                    f32::NAN
                } else {
                    v as f32
                });
            }
        }
        if found == 0 {
            continue;
        }
        rows += 1;
        total += found;
        if found != width && first_bad.is_none() {
            first_bad = Some((rows, i + 1, found));
        }
    }
    match first_bad {
        // Every line one row: the layout GDAL and ArcGIS write.
        None if rows == height => {}
        // Rows wrapped over several lines, yet the right number of values.
        Some(_) if total == cells && rows != height => {}
        Some((row, line, found)) => {
            return Err(RasterError::RaggedRow {
                row,
                line,
                found,
                expected: width,
            })
        }
        None => {
            return Err(RasterError::RowCount {
                found: rows,
                expected: height,
            })
        }
    }
    let epsg = prj.and_then(epsg_from_prj);
    Ok(Raster {
        width,
        height,
        transform,
        epsg,
        values,
    })
}

/// The EPSG code of the CRS described by a `.prj` (WKT1, WKT2 or ESRI WKT),
/// or `None` when it cannot be told without a CRS database.
///
/// Takes the root `AUTHORITY["EPSG","n"]` / `ID["EPSG",n]` (for a compound
/// CRS, the horizontal component's). ESRI WKT — what GDAL writes beside an
/// `.asc` — has no authorities, so the common UTM names
/// (`WGS_1984_UTM_Zone_30N`, `ETRS_1989_UTM_Zone_30N`, `NAD_1983_UTM_Zone_…`)
/// and `GCS_WGS_1984`/`GCS_ETRS_1989` are recognised by name.
pub fn epsg_from_prj(wkt: &str) -> Option<u32> {
    let wkt = wkt.trim();
    let root = wkt.split(['[', '(']).next()?.trim().to_ascii_uppercase();
    let compound = root == "COMPD_CS" || root == "COMPOUNDCRS";
    let wanted_depth = if compound { 2 } else { 1 };
    let mut depth = 0usize;
    let mut in_quote = false;
    let mut word_start = 0usize;
    let b = wkt.as_bytes();
    for (i, &c) in b.iter().enumerate() {
        match c {
            b'"' => in_quote = !in_quote,
            _ if in_quote => {}
            b'[' | b'(' => {
                let word = wkt[word_start..i].trim().to_ascii_uppercase();
                if depth == wanted_depth && (word == "AUTHORITY" || word == "ID") {
                    if let Some(code) = parse_authority(&wkt[i + 1..]) {
                        return Some(code);
                    }
                }
                depth += 1;
                word_start = i + 1;
            }
            b']' | b')' => {
                depth = depth.saturating_sub(1);
                word_start = i + 1;
            }
            b',' => word_start = i + 1,
            _ => {}
        }
    }
    esri_name_to_epsg(wkt)
}

/// `"EPSG","25830"]` or `"EPSG",25830]` → 25830.
fn parse_authority(rest: &str) -> Option<u32> {
    let end = rest.find([']', ')'])?;
    let mut parts = rest[..end].split(',');
    let auth = parts.next()?.trim().trim_matches('"');
    if !auth.eq_ignore_ascii_case("EPSG") {
        return None;
    }
    parts.next()?.trim().trim_matches('"').parse().ok()
}

fn esri_name_to_epsg(wkt: &str) -> Option<u32> {
    let name = wkt.split('"').nth(1)?;
    let upper = name.to_ascii_uppercase();
    if wkt.trim_start().to_ascii_uppercase().starts_with("GEOGCS") {
        return match upper.as_str() {
            "GCS_WGS_1984" => Some(4326),
            "GCS_ETRS_1989" => Some(4258),
            _ => None,
        };
    }
    let (datum, zone) = upper.split_once("_UTM_ZONE_")?;
    let (num, hemi) = zone.split_at(zone.len().checked_sub(1)?);
    let num: u32 = num.parse().ok()?;
    match (datum, hemi) {
        ("WGS_1984", "N") if (1..=60).contains(&num) => Some(32600 + num),
        ("WGS_1984", "S") if (1..=60).contains(&num) => Some(32700 + num),
        ("ETRS_1989", "N") if (28..=38).contains(&num) => Some(25800 + num),
        ("NAD_1983", "N") if (1..=23).contains(&num) => Some(26900 + num),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::input::raster::{read_raster, RasterOptions};

    const GRID: &str = "NCOLS 3\nnrows 2\nxllcorner 586500\nYllCorner 4801000\ncellsize 0.5\nNODATA_value -9999\n1 2.5 3\n-4 -9999 6\n";

    #[test]
    fn reads_a_simple_grid() {
        let r = read_raster(GRID.as_bytes(), &RasterOptions::default()).unwrap();
        assert_eq!((r.width, r.height), (3, 2));
        assert_eq!(
            r.transform,
            GeoTransform {
                x0: 586_500.0,
                y0: 4_801_001.0,
                dx: 0.5,
                dy: 0.5
            }
        );
        assert_eq!(r.get(1, 0), 2.5);
        assert_eq!(r.get(0, 1), -4.0);
        assert!(r.get(1, 1).is_nan());
        assert_eq!(r.epsg, None);
        let opts = RasterOptions {
            epsg: Some(25830),
            ..Default::default()
        };
        assert_eq!(
            read_raster(GRID.as_bytes(), &opts).unwrap().epsg,
            Some(25830)
        );
    }

    #[test]
    fn centre_origin_and_dx_dy() {
        let g = "ncols 2\nnrows 2\nxllcenter 10.5\nyllcenter 20.25\ndx 1\ndy 0.5\n1 2\n3 4\n";
        let r = read_raster(g.as_bytes(), &RasterOptions::default()).unwrap();
        assert_eq!(
            r.transform,
            GeoTransform {
                x0: 10.0,
                y0: 21.0,
                dx: 1.0,
                dy: 0.5
            }
        );
    }

    #[test]
    fn ragged_row_is_named() {
        let g = "ncols 3\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2 3\n4 5\n7 8 9\n";
        let e = read_raster(g.as_bytes(), &RasterOptions::default()).unwrap_err();
        assert_eq!(
            e,
            RasterError::RaggedRow {
                row: 2,
                line: 7,
                found: 2,
                expected: 3
            }
        );
        assert!(e.to_string().contains("row 2"));
        let g = "ncols 2\nnrows 3\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n";
        let e = read_raster(g.as_bytes(), &RasterOptions::default()).unwrap_err();
        assert_eq!(
            e,
            RasterError::RowCount {
                found: 2,
                expected: 3
            }
        );
        // Wrapped rows with the right total are accepted.
        let g = "ncols 4\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 2\n3 4\n5 6\n7 8\n";
        assert!(read_raster(g.as_bytes(), &RasterOptions::default()).is_ok());
    }

    #[test]
    fn header_errors() {
        let cases = [
            "ncols 2\nnrows 2\nxllcorner 0\n1 2\n3 4\n",
            "ncols x\nnrows 2\n",
            "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize -1\n1 2\n3 4\n",
            "ncols 2\nnrows 2\nxllcorner 0\nyllcorner 0\ncellsize 1\nfoo 3\n1 2\n3 4\n",
            "ncols 0\nnrows 0\nxllcorner 0\nyllcorner 0\ncellsize 1\n",
            "ncols 100000\nnrows 100000\nxllcorner 0\nyllcorner 0\ncellsize 1\n1\n",
            "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 1\n1 abc\n",
            "ncols",
            "nrows 5 \n\n\n",
        ];
        for c in cases {
            assert!(
                read_raster(c.as_bytes(), &RasterOptions::default()).is_err(),
                "{c}"
            );
        }
        let e = read_raster(cases[5].as_bytes(), &RasterOptions::default()).unwrap_err();
        assert!(matches!(e, RasterError::TooLarge { .. }));
    }

    #[test]
    fn truncations_never_panic() {
        for len in 0..GRID.len() {
            let _ = read_raster(&GRID.as_bytes()[..len], &RasterOptions::default());
        }
    }

    #[test]
    fn prj_epsg() {
        let wkt1 = r#"PROJCS["ETRS89 / UTM zone 30N",GEOGCS["ETRS89",DATUM["European_Terrestrial_Reference_System_1989",SPHEROID["GRS 1980",6378137,298.257222101,AUTHORITY["EPSG","7019"]],AUTHORITY["EPSG","6258"]],AUTHORITY["EPSG","4258"]],PROJECTION["Transverse_Mercator"],UNIT["metre",1,AUTHORITY["EPSG","9001"]],AUTHORITY["EPSG","25830"]]"#;
        assert_eq!(epsg_from_prj(wkt1), Some(25830));
        let wkt2 = r#"PROJCRS["ETRS89 / UTM zone 30N",BASEGEOGCRS["ETRS89",ID["EPSG",4258]],CONVERSION["UTM zone 30N",ID["EPSG",16030]],ID["EPSG",25830]]"#;
        assert_eq!(epsg_from_prj(wkt2), Some(25830));
        let esri = r#"PROJCS["ETRS_1989_UTM_Zone_30N",GEOGCS["GCS_ETRS_1989",DATUM["D_ETRS_1989",SPHEROID["GRS_1980",6378137.0,298.257222101]]],PROJECTION["Transverse_Mercator"],UNIT["Meter",1.0]]"#;
        assert_eq!(epsg_from_prj(esri), Some(25830));
        assert_eq!(
            epsg_from_prj(r#"PROJCS["WGS_1984_UTM_Zone_30S",GEOGCS[]]"#),
            Some(32730)
        );
        let compound = r#"COMPD_CS["x",PROJCS["y",GEOGCS["z",AUTHORITY["EPSG","4326"]],AUTHORITY["EPSG","32630"]],VERT_CS["h",AUTHORITY["EPSG","5773"]],AUTHORITY["EPSG","9999"]]"#;
        assert_eq!(epsg_from_prj(compound), Some(32630));
        assert_eq!(epsg_from_prj(r#"PROJCS["Custom",GEOGCS["x"]]"#), None);
        assert_eq!(epsg_from_prj(""), None);
        let opts = RasterOptions {
            prj: Some(esri.to_string()),
            ..Default::default()
        };
        assert_eq!(
            read_raster(GRID.as_bytes(), &opts).unwrap().epsg,
            Some(25830)
        );
    }
}
