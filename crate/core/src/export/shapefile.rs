//! ESRI shapefile of the legs: one PolyLine per leg in the plan's projected
//! CRS, attributes in a dBase III table, the CRS as WKT in `.prj`, the
//! encoding in `.cpg` (ESRI Shapefile Technical Description, July 1998;
//! dBase III table file format).
//!
//! Written by hand rather than with the `shapefile` crate: the format is a
//! few fixed-size records, we need exact control over the dBase field types
//! (numeric with decimals, character, logical), and `dbase` needs a wasm
//! clock shim (`time` + `wasm-bindgen`) in the core.

use super::{fixed, ExportError};
use crate::input::crs::Crs;
use crate::route::legs::Leg;

/// dBase field: name (≤ 10 chars), type (N, C, L), width, decimals.
struct Field {
    name: &'static str,
    kind: u8,
    width: usize,
    decimals: usize,
}

const fn f(name: &'static str, kind: u8, width: usize, decimals: usize) -> Field {
    Field {
        name,
        kind,
        width,
        decimals,
    }
}

/// The attribute table's fields, in order.
const FIELDS: [Field; 14] = [
    f("LEG_ID", b'N', 9, 0),
    f("PLANNER", b'C', 8, 0),
    f("REGION", b'N', 6, 0),
    f("APERT_DEG", b'N', 7, 2),
    f("SWATH_M", b'N', 10, 2),
    f("DEPTH_MIN", b'N', 9, 2),
    f("DEPTH_MEAN", b'N', 9, 2),
    f("DEPTH_MAX", b'N', 9, 2),
    f("LENGTH_M", b'N', 12, 2),
    f("HEADING", b'N', 6, 1),
    f("SPEED_MS", b'N', 6, 2),
    f("DUR_S", b'N', 11, 1),
    f("LOGGING", b'L', 1, 0),
    f("KIND", b'C', 9, 0),
];

/// The fields a plan split into sorties adds (`route::sorties`).
const SORTIE_FIELDS: [Field; 2] = [f("VESSEL", b'N', 4, 0), f("SORTIE", b'N', 5, 0)];

/// The fields of `legs`: [`FIELDS`], and [`SORTIE_FIELDS`] when any leg is
/// in a sortie.
fn fields_of(legs: &[Leg]) -> Vec<&'static Field> {
    let mut v: Vec<&Field> = FIELDS.iter().collect();
    if legs.iter().any(|l| l.sortie.is_some()) {
        v.extend(SORTIE_FIELDS.iter());
    }
    v
}

/// The field names, for tests and documentation.
pub fn field_names() -> Vec<&'static str> {
    FIELDS.iter().map(|f| f.name).collect()
}

/// The shapefile set for `legs`: `(file name, bytes)` for `{stem}.shp`,
/// `.shx`, `.dbf`, `.prj` and `.cpg`. Values too wide for their field
/// (a 10 000 km leg) are written as null rather than truncated.
///
/// ```
/// # use swathplan_core::{input::crs::Crs, export::shapefile::shapefile_files};
/// let files = shapefile_files(&[], &Crs::from_epsg(25830).unwrap(), "plan").unwrap();
/// assert_eq!(files.len(), 5);
/// ```
pub fn shapefile_files(
    legs: &[Leg],
    crs: &Crs,
    stem: &str,
) -> Result<Vec<(String, Vec<u8>)>, ExportError> {
    let prj = crs.wkt().ok_or(ExportError::NoWkt(crs.epsg()))?;
    let (shp, shx) = shp_shx(legs)?;
    Ok(vec![
        (format!("{stem}.shp"), shp),
        (format!("{stem}.shx"), shx),
        (format!("{stem}.dbf"), dbf(legs)?),
        (format!("{stem}.prj"), prj.into_bytes()),
        (format!("{stem}.cpg"), b"UTF-8".to_vec()),
    ])
}

/// The shapefile set zipped for a browser download (`{stem}.shp` … inside).
pub fn shapefile_zip(legs: &[Leg], crs: &Crs, stem: &str) -> Result<Vec<u8>, ExportError> {
    super::zip::zip(&shapefile_files(legs, crs, stem)?)
}

fn bbox(points: impl Iterator<Item = [f64; 2]>) -> [f64; 4] {
    let mut b = [f64::MAX, f64::MAX, f64::MIN, f64::MIN];
    for p in points {
        b = [
            b[0].min(p[0]),
            b[1].min(p[1]),
            b[2].max(p[0]),
            b[3].max(p[1]),
        ];
    }
    if b[0] > b[2] {
        [0.0; 4]
    } else {
        b
    }
}

fn header(file_len_bytes: usize, b: [f64; 4]) -> Result<Vec<u8>, ExportError> {
    let words = i32::try_from(file_len_bytes / 2).map_err(|_| ExportError::TooLarge)?;
    let mut h = Vec::with_capacity(100);
    h.extend_from_slice(&9994i32.to_be_bytes());
    h.extend_from_slice(&[0u8; 20]);
    h.extend_from_slice(&words.to_be_bytes());
    h.extend_from_slice(&1000i32.to_le_bytes());
    h.extend_from_slice(&3i32.to_le_bytes()); // PolyLine
    for v in b {
        h.extend_from_slice(&v.to_le_bytes());
    }
    h.extend_from_slice(&[0u8; 32]); // Z and M ranges
    Ok(h)
}

fn shp_shx(legs: &[Leg]) -> Result<(Vec<u8>, Vec<u8>), ExportError> {
    let all = bbox(legs.iter().flat_map(|l| l.points_proj.iter().copied()));
    let mut records = Vec::new();
    let mut index = Vec::new();
    let mut offset = 100usize;
    for (i, l) in legs.iter().enumerate() {
        let n = l.points_proj.len();
        let content = 44 + 4 + 16 * n;
        let b = bbox(l.points_proj.iter().copied());
        let too_large = |_| ExportError::TooLarge;
        index.extend_from_slice(&i32::try_from(offset / 2).map_err(too_large)?.to_be_bytes());
        index.extend_from_slice(&i32::try_from(content / 2).map_err(too_large)?.to_be_bytes());
        records.extend_from_slice(&(i as i32 + 1).to_be_bytes());
        records.extend_from_slice(&i32::try_from(content / 2).map_err(too_large)?.to_be_bytes());
        records.extend_from_slice(&3i32.to_le_bytes());
        for v in b {
            records.extend_from_slice(&v.to_le_bytes());
        }
        records.extend_from_slice(&1i32.to_le_bytes()); // one part
        records.extend_from_slice(&(n as i32).to_le_bytes());
        records.extend_from_slice(&0i32.to_le_bytes()); // it starts at point 0
        for p in &l.points_proj {
            records.extend_from_slice(&p[0].to_le_bytes());
            records.extend_from_slice(&p[1].to_le_bytes());
        }
        offset += 8 + content;
    }
    let mut shp = header(100 + records.len(), all)?;
    shp.extend_from_slice(&records);
    let mut shx = header(100 + index.len(), all)?;
    shx.extend_from_slice(&index);
    Ok((shp, shx))
}

/// Right-aligned number of `width` characters, or blanks (null) when it is
/// not finite or does not fit.
fn numeric(x: f64, f: &Field) -> String {
    let s = fixed(x, f.decimals);
    if s.len() > f.width {
        " ".repeat(f.width)
    } else {
        format!("{s:>w$}", w = f.width)
    }
}

fn dbf(legs: &[Leg]) -> Result<Vec<u8>, ExportError> {
    let fields = fields_of(legs);
    let record_len = 1 + fields.iter().map(|f| f.width).sum::<usize>();
    let header_len = 32 + 32 * fields.len() + 1;
    let n = u32::try_from(legs.len()).map_err(|_| ExportError::TooLarge)?;
    let mut d = Vec::with_capacity(header_len + record_len * legs.len() + 1);
    // dBase III, last update 2024-01-01 (fixed: the core has no clock and
    // identical plans should give identical files).
    d.extend_from_slice(&[0x03, 124, 1, 1]);
    d.extend_from_slice(&n.to_le_bytes());
    d.extend_from_slice(&(header_len as u16).to_le_bytes());
    d.extend_from_slice(&(record_len as u16).to_le_bytes());
    d.extend_from_slice(&[0u8; 20]);
    for f in &fields {
        let mut name = [0u8; 11];
        name[..f.name.len()].copy_from_slice(f.name.as_bytes());
        d.extend_from_slice(&name);
        d.push(f.kind);
        d.extend_from_slice(&[0u8; 4]);
        d.push(f.width as u8);
        d.push(f.decimals as u8);
        d.extend_from_slice(&[0u8; 14]);
    }
    d.push(0x0D);
    for l in legs {
        d.push(b' ');
        let mut values = vec![
            numeric(l.leg_id as f64, &FIELDS[0]),
            format!("{:<8}", l.planner.as_str()),
            numeric(l.region.map_or(f64::NAN, f64::from), &FIELDS[2]),
            numeric(l.aperture_deg, &FIELDS[3]),
            numeric(l.swath_m, &FIELDS[4]),
            numeric(l.depth_min_m, &FIELDS[5]),
            numeric(l.depth_mean_m, &FIELDS[6]),
            numeric(l.depth_max_m, &FIELDS[7]),
            numeric(l.length_m, &FIELDS[8]),
            numeric(
                super::heading(l.heading_deg).parse().unwrap_or(f64::NAN),
                &FIELDS[9],
            ),
            numeric(l.speed_ms, &FIELDS[10]),
            numeric(l.duration_s, &FIELDS[11]),
            if l.logging { "T" } else { "F" }.to_string(),
            format!("{:<9}", l.kind.name()),
        ];
        if fields.len() > FIELDS.len() {
            let t = l.sortie.map(|t| (f64::from(t.vessel), f64::from(t.sortie)));
            values.push(numeric(t.map_or(f64::NAN, |t| t.0), &SORTIE_FIELDS[0]));
            values.push(numeric(t.map_or(f64::NAN, |t| t.1), &SORTIE_FIELDS[1]));
        }
        for (v, f) in values.iter().zip(&fields) {
            debug_assert_eq!(v.len(), f.width, "{}", f.name);
            d.extend_from_slice(v.as_bytes());
        }
    }
    d.push(0x1A);
    Ok(d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;

    fn i32be(b: &[u8], i: usize) -> i32 {
        i32::from_be_bytes(b[i..i + 4].try_into().unwrap())
    }
    fn i32le(b: &[u8], i: usize) -> i32 {
        i32::from_le_bytes(b[i..i + 4].try_into().unwrap())
    }
    fn f64le(b: &[u8], i: usize) -> f64 {
        f64::from_le_bytes(b[i..i + 8].try_into().unwrap())
    }

    #[test]
    fn writes_consistent_shp_shx_dbf() {
        let legs = testutil::legs();
        let files = shapefile_files(&legs, &testutil::crs(), "plan").unwrap();
        let names: Vec<&str> = files.iter().map(|f| f.0.as_str()).collect();
        assert_eq!(
            names,
            ["plan.shp", "plan.shx", "plan.dbf", "plan.prj", "plan.cpg"]
        );
        let (shp, shx, dbf) = (&files[0].1, &files[1].1, &files[2].1);
        assert_eq!(i32be(shp, 24) as usize * 2, shp.len());
        assert_eq!(i32be(shx, 24) as usize * 2, shx.len());
        assert_eq!(shx.len(), 100 + 8 * legs.len());
        assert_eq!(i32le(shp, 32), 3);
        assert_eq!(f64le(shp, 36), 680_000.0);
        assert_eq!(f64le(shp, 60), 4_160_160.0);
        // Every index entry points at its record, whose points are the leg's.
        for (i, l) in legs.iter().enumerate() {
            let off = i32be(shx, 100 + 8 * i) as usize * 2;
            assert_eq!(i32be(shp, off), i as i32 + 1);
            assert_eq!(i32le(shp, off + 8), 3);
            assert_eq!(i32le(shp, off + 48) as usize, l.points_proj.len());
            let p0 = off + 8 + 48;
            for (k, p) in l.points_proj.iter().enumerate() {
                assert_eq!(f64le(shp, p0 + 16 * k), p[0]);
                assert_eq!(f64le(shp, p0 + 16 * k + 8), p[1]);
            }
        }
        // dBase: header, 14 fields, fixed-width records.
        assert_eq!(dbf[0], 3);
        assert_eq!(u32::from_le_bytes(dbf[4..8].try_into().unwrap()), 3);
        let hl = u16::from_le_bytes([dbf[8], dbf[9]]) as usize;
        let rl = u16::from_le_bytes([dbf[10], dbf[11]]) as usize;
        assert_eq!(hl, 32 + 32 * 14 + 1);
        assert_eq!(dbf.len(), hl + 3 * rl + 1);
        assert_eq!(&dbf[32..38], b"LEG_ID");
        let rec2 = std::str::from_utf8(&dbf[hl + rl..hl + 2 * rl]).unwrap();
        assert!(
            rec2.starts_with(&format!(" {:>9}{:<8}{:6}", 2, "mdnuc", "")),
            "{rec2:?}"
        );
        assert!(rec2.contains(" 122.60"), "{rec2:?}");
        assert!(rec2.ends_with("Ftransit  "), "{rec2:?}");
        assert!(String::from_utf8_lossy(&files[3].1).contains("25830"));
    }

    #[test]
    fn nulls_and_overflow_become_blanks() {
        let f = &FIELDS[9];
        assert_eq!(numeric(f64::NAN, f), "      ");
        assert_eq!(numeric(1e9, f), "      ");
        assert_eq!(numeric(359.94, f), " 359.9");
    }

    #[test]
    fn zips_the_set() {
        let z = shapefile_zip(&testutil::legs(), &testutil::crs(), "plan").unwrap();
        assert_eq!(&z[..4], b"PK\x03\x04");
        assert!(z.windows(8).any(|w| w == b"plan.prj"));
    }
}
