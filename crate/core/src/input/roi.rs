//! The region of interest (ROI): the area the user wants surveyed.
//!
//! Owns: reading the ROI from GeoJSON or WKT text ([`parse_roi`]),
//! reprojecting it into the planning CRS, validating and repairing it, and
//! tracing the raster's valid-data footprint ([`footprint`]) which stands in
//! for the ROI when none is given.
//!
//! Coordinates: [`Roi::area`] is in the target *projected* CRS (metres);
//! [`Roi::translated`] gives it in local coordinates; [`footprint`] works in
//! the [`DepthModel`]'s local coordinates.

use crate::input::crs::{parse_crs, Crs, CrsError, Transformer, WGS84};
use crate::input::depth::DepthModel;
use geo::orient::Direction;
use geo::{
    Area, BooleanOps, BoundingRect, Coord, LineString, MultiPolygon, OpType, Orient, Polygon,
    Translate, Validation,
};
use std::collections::HashMap;
use thiserror::Error;

/// Errors of reading an ROI. Each message names the input and the fix.
#[derive(Debug, Error, Clone, PartialEq)]
pub enum RoiError {
    /// The ROI's bounding box misses the raster altogether.
    #[error("the ROI (E {:.0}–{:.0}, N {:.0}–{:.0}) does not overlap the depth raster (E {:.0}–{:.0}, N {:.0}–{:.0}, EPSG:{epsg}); check the ROI's CRS or draw it over the data", roi[0], roi[2], roi[1], roi[3], raster[0], raster[2], raster[1], raster[3])]
    OutsideRaster {
        roi: [f64; 4],
        raster: [f64; 4],
        epsg: u32,
    },
    /// The text is neither GeoJSON nor WKT.
    #[error("the ROI is neither GeoJSON (starting with '{{') nor WKT (POLYGON/MULTIPOLYGON); give the survey area in one of these formats")]
    UnknownFormat,
    /// The GeoJSON text is not valid JSON / GeoJSON.
    #[error("cannot read the ROI GeoJSON at line {line}, column {column}: {msg}; fix the file (a GeoJSON validator shows the spot)")]
    GeoJsonSyntax {
        line: usize,
        column: usize,
        msg: String,
    },
    /// The GeoJSON is structurally wrong in a way serde cannot place.
    #[error("the ROI GeoJSON is malformed: {0}; give a FeatureCollection, Feature or Polygon/MultiPolygon geometry")]
    GeoJsonStructure(String),
    /// The WKT text does not parse.
    #[error("cannot read the ROI WKT: {0}; give POLYGON((x y, ...)) or MULTIPOLYGON(((x y, ...))) in the raster CRS")]
    WktSyntax(String),
    /// Nothing polygonal in the input.
    #[error("the ROI {0} contains no Polygon or MultiPolygon; draw the survey area as a polygon")]
    NoPolygon(&'static str),
    /// The GeoJSON `crs` member is not a named EPSG CRS.
    #[error("the ROI GeoJSON crs member {0} is not understood; use {{\"type\":\"name\",\"properties\":{{\"name\":\"urn:ogc:def:crs:EPSG::32631\"}}}} or drop it and give WGS 84 lon/lat")]
    BadCrsMember(String),
    /// The CRS named by the input (or the target) is unusable.
    #[error("the ROI's CRS: {0}")]
    Crs(CrsError),
    /// The target CRS is geographic; areas must be planned in metres.
    #[error("the planning CRS EPSG:{0} is geographic (degrees); plan in a projected CRS such as EPSG:32631 (WGS 84 / UTM 31N)")]
    GeographicTarget(u32),
    /// A vertex is NaN or infinite.
    #[error(
        "the ROI has a non-finite coordinate ({x}, {y}) in {place}; fix or remove that vertex"
    )]
    NonFinite { x: f64, y: f64, place: String },
    /// A vertex is finite but far off the Earth in a projected CRS (the
    /// polygon repair panics or stalls on such spans).
    #[error("the ROI has a vertex at ({x:e}, {y:e}) in {place}, beyond ±{MAX_COORD:e} m of any projected CRS; fix that vertex or give the ROI's CRS")]
    OutOfRange { x: f64, y: f64, place: String },
    /// A position has fewer than two numbers.
    #[error("the ROI has a position with {n} number(s) in {place}; every position needs x and y")]
    ShortPosition { n: usize, place: String },
    /// WGS 84 was assumed but the numbers are not longitudes/latitudes.
    #[error("the ROI coordinates ({x}, {y}) are not WGS 84 lon/lat, but the GeoJSON has no crs member; add \"crs\":{{\"type\":\"name\",\"properties\":{{\"name\":\"EPSG:<code>\"}}}} or export it as WGS 84")]
    LooksProjected { x: f64, y: f64 },
    /// Reprojection failed.
    #[error("cannot reproject the ROI: {0}")]
    Transform(CrsError),
    /// The (repaired) area is zero.
    #[error("the ROI has zero area{0}; draw the survey area as a polygon with at least 3 distinct, non-collinear vertices")]
    ZeroArea(String),
    /// A self-intersecting polygon could not be turned into a valid one.
    #[error("the ROI polygon {place} is invalid ({problem}) and could not be repaired; redraw it without crossing edges")]
    Unrepairable { place: String, problem: String },
    /// The repair of a self-intersecting polygon falls apart into more
    /// pieces than a drawn survey area has (checking and merging them would
    /// take minutes); the polygon is not what the user meant.
    #[error("the ROI polygon {place} is invalid ({problem}); repairing it gives {pieces} separate polygons (more than {MAX_REPAIR_PIECES}), so it is not the area meant; redraw it without crossing edges (in QGIS: Vector geometry > Fix geometries, then check the result)")]
    Shattered {
        place: String,
        problem: String,
        pieces: usize,
    },
}

/// Most polygons the repair of one self-intersecting ROI polygon may give
/// (a bow-tie gives 2; a spike ring from a typo gave 7 328 and took 50 s to
/// validate).
pub const MAX_REPAIR_PIECES: usize = 100;

/// A region of interest in the planning CRS.
#[derive(Clone, Debug)]
pub struct Roi {
    /// The area, in the target projected CRS (metres). Valid polygons
    /// (OGC rules), exteriors counter-clockwise, holes clockwise.
    pub area: MultiPolygon<f64>,
    /// Things the user should know that did not stop parsing (ignored
    /// features, repaired polygons), one line each.
    pub warnings: Vec<String>,
}

impl Roi {
    /// Area in square metres (holes excluded).
    pub fn area_m2(&self) -> f64 {
        self.area.unsigned_area()
    }

    /// The area shifted by (dx, dy); for the local coordinates of a
    /// [`DepthModel`] use `roi.translated(-dm.origin[0], -dm.origin[1])`.
    pub fn translated(&self, dx: f64, dy: f64) -> MultiPolygon<f64> {
        self.area.translate(dx, dy)
    }

    /// Bounding box `[xmin, ymin, xmax, ymax]` in the target CRS; `None`
    /// for an empty area (which `parse_roi` never returns).
    pub fn bounds(&self) -> Option<[f64; 4]> {
        self.area
            .bounding_rect()
            .map(|r| [r.min().x, r.min().y, r.max().x, r.max().y])
    }
}

/// Edges whose reprojected midpoint strays from the reprojected chord by
/// more than this many target units (metres) are split (adaptively).
const DENSIFY_TOLERANCE_M: f64 = 0.01;
/// Maximum halvings per edge (2^12 pieces), bounding the work.
const DENSIFY_MAX_DEPTH: u32 = 12;

/// A polygon as raw rings (first = exterior), with where it came from.
struct RawPolygon {
    place: String,
    rings: Vec<Vec<[f64; 2]>>,
}

/// Largest coordinate magnitude accepted in a projected CRS, metres. The
/// Earth fits within ±2·10⁷ m in any projected CRS (false origins
/// included); this leaves room. Beyond it the polygon repair (i_overlay's
/// integer snapping) panics or stalls.
pub const MAX_COORD: f64 = 1e8;

/// Reads an ROI from `text` and returns it in `target` (a projected CRS).
///
/// **Formats**, detected by content:
/// * GeoJSON (text starting with `{`): a FeatureCollection, a Feature or a
///   bare geometry. Polygon, MultiPolygon and GeometryCollections of them are
///   used; several features make one ROI (their union); other geometries and
///   features without geometry are skipped with a warning. Coordinates are
///   WGS 84 lon/lat (RFC 7946) unless a legacy `crs` member names an EPSG
///   code (`{"type":"name","properties":{"name":"urn:ogc:def:crs:EPSG::32631"}}`,
///   also the 2008 `{"type":"EPSG","properties":{"code":32631}}`). A legacy
///   EPSG:4326 is read lon/lat, as everyone writes it. A third ordinate is
///   ignored.
/// * WKT (`POLYGON`, `MULTIPOLYGON`, or a `GEOMETRYCOLLECTION` of them), in
///   the target CRS, or in the CRS of an EWKT `SRID=n;` prefix.
///
/// **Reprojection** transforms every vertex; an edge is split where its
/// straight line in the source CRS bends by more than 1 cm in the target,
/// so long lon/lat edges keep their shape.
///
/// **Validation and repair**: unclosed rings are closed silently;
/// non-finite coordinates are refused. Each polygon is checked against the
/// OGC rules after reprojection. An invalid one (self-intersecting "bowtie",
/// hole crossing the exterior, …) is *repaired*, with a warning: each ring is
/// resolved on its own into the region it encloses (non-zero winding, so
/// both lobes of a bowtie stay), and the holes are subtracted from the
/// exterior. We repair rather than refuse because hand-drawn survey areas
/// often cross themselves by a few metres at the closing vertex, and the
/// enclosed region is then what the user meant. Refused (with
/// [`RoiError::Unrepairable`]) only if the repaired geometry is still
/// invalid. All polygons are then unioned (overlapping features merge).
/// A zero-area result is refused ([`RoiError::ZeroArea`]).
///
/// Not handled: rings crossing the antimeridian (split them first).
///
/// ```
/// use swathplan_core::input::{crs::Crs, roi::parse_roi};
/// let utm = Crs::from_epsg(32631).unwrap();
/// let roi = parse_roi("POLYGON((0 0, 100 0, 100 50, 0 50))", &utm).unwrap();
/// assert!((roi.area_m2() - 5000.0).abs() < 1e-9);
/// ```
pub fn parse_roi(text: &str, target: &Crs) -> Result<Roi, RoiError> {
    if target.is_geographic() {
        return Err(RoiError::GeographicTarget(target.epsg()));
    }
    let trimmed = text.trim_start_matches('\u{feff}').trim();
    let mut warnings = Vec::new();
    let (raw, source_code, format) = if trimmed.starts_with('{') {
        let (raw, code) = read_geojson(trimmed, &mut warnings)?;
        (raw, code, "GeoJSON")
    } else if looks_like_wkt(trimmed) {
        let (raw, srid) = read_wkt(trimmed, &mut warnings)?;
        (raw, srid.unwrap_or(target.epsg()), "WKT")
    } else {
        return Err(RoiError::UnknownFormat);
    };
    if raw.is_empty() {
        return Err(RoiError::NoPolygon(format));
    }
    for p in &raw {
        for r in &p.rings {
            if let Some(q) = r.iter().find(|q| !(q[0].is_finite() && q[1].is_finite())) {
                return Err(RoiError::NonFinite {
                    x: q[0],
                    y: q[1],
                    place: p.place.clone(),
                });
            }
        }
    }

    let source = if source_code == target.epsg() {
        target.clone()
    } else {
        Crs::from_epsg(source_code).map_err(RoiError::Crs)?
    };
    if !source.is_geographic() {
        for p in &raw {
            if let Some(q) = p
                .rings
                .iter()
                .flatten()
                .find(|q| !(q[0].abs() <= MAX_COORD && q[1].abs() <= MAX_COORD))
            {
                return Err(RoiError::OutOfRange {
                    x: q[0],
                    y: q[1],
                    place: p.place.clone(),
                });
            }
        }
    }
    if source.is_geographic() {
        for p in &raw {
            if let Some(q) = p
                .rings
                .iter()
                .flatten()
                .find(|q| q[1].abs() > 90.0 || q[0].abs() > 360.0)
            {
                return Err(RoiError::LooksProjected { x: q[0], y: q[1] });
            }
        }
    }
    let transformer = (source.epsg() != target.epsg()).then(|| Transformer::new(&source, target));

    let mut polys: Vec<Polygon<f64>> = Vec::new();
    let total_in = raw.len();
    for p in raw {
        // Degenerate in the source CRS (e.g. all vertices on one parallel):
        // reprojection must not conjure up area from curvature.
        if p.rings.first().is_none_or(|r| is_degenerate(r)) {
            warnings.push(format!(
                "ROI polygon ({}) has no area and was dropped",
                p.place
            ));
            continue;
        }
        let mut rings = Vec::with_capacity(p.rings.len());
        for r in p.rings {
            let r = match &transformer {
                Some(t) => reproject_ring(t, &r).map_err(RoiError::Transform)?,
                None => r,
            };
            rings.push(LineString::from(
                r.into_iter()
                    // `+ 0.0` turns -0 into +0: geo's validity check
                    // (relate) panics when a ring closes on (0, -0) after
                    // starting at (0, 0).
                    .map(|[x, y]| Coord {
                        x: x + 0.0,
                        y: y + 0.0,
                    })
                    .collect::<Vec<_>>(),
            ));
        }
        if let Some(c) = rings
            .iter()
            .flat_map(|r| r.coords())
            .find(|c| !(c.x.abs() <= MAX_COORD && c.y.abs() <= MAX_COORD))
        {
            return Err(RoiError::OutOfRange {
                x: c.x,
                y: c.y,
                place: p.place,
            });
        }
        let mut it = rings.into_iter();
        let ext = it.next().unwrap_or_else(|| LineString::new(vec![]));
        let poly = Polygon::new(ext, it.collect());
        match poly.validation_errors().first() {
            None => polys.push(poly.orient(Direction::Default)),
            Some(problem) => {
                let problem = problem.to_string();
                let fixed = repair(&poly);
                if fixed.0.is_empty() {
                    warnings.push(format!(
                        "ROI polygon ({}) is degenerate ({problem}) and was dropped",
                        p.place
                    ));
                    continue;
                }
                if fixed.0.len() > MAX_REPAIR_PIECES {
                    return Err(RoiError::Shattered {
                        place: p.place,
                        problem,
                        pieces: fixed.0.len(),
                    });
                }
                if !fixed.is_valid() {
                    return Err(RoiError::Unrepairable {
                        place: p.place,
                        problem,
                    });
                }
                warnings.push(format!(
                    "ROI polygon ({}) was invalid ({problem}); repaired it into {} polygon(s) of {:.1} m²; check that this is the area you meant",
                    p.place,
                    fixed.0.len(),
                    fixed.unsigned_area()
                ));
                polys.extend(fixed.0);
            }
        }
    }

    let area = if polys.len() == 1 {
        MultiPolygon::new(polys)
    } else {
        // All inputs are valid and oriented (CCW exterior, CW holes), so the
        // union's positive fill rule merges overlaps correctly.
        geo::unary_union(&polys).orient(Direction::Default)
    };
    let a = area.unsigned_area();
    if !(a > 0.0) || area.0.is_empty() {
        return Err(RoiError::ZeroArea(format!(
            " (all {total_in} polygon(s) are degenerate: repeated or collinear vertices)"
        )));
    }
    Ok(Roi { area, warnings })
}

/// True when a ring has no extent or all its vertices lie on one straight
/// line (up to rounding): it encloses no area in its own CRS.
fn is_degenerate(ring: &[[f64; 2]]) -> bool {
    let Some(&o) = ring.first() else { return true };
    let dist2 = |q: &[f64; 2]| (q[0] - o[0]).powi(2) + (q[1] - o[1]).powi(2);
    let far = ring
        .iter()
        .fold(o, |f, q| if dist2(q) > dist2(&f) { *q } else { f });
    let d = [far[0] - o[0], far[1] - o[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if !(len2 > 0.0) {
        return true;
    }
    // |cross| / |d| is the distance from the line o→far.
    ring.iter()
        .all(|q| ((q[0] - o[0]) * d[1] - (q[1] - o[1]) * d[0]).abs() <= 1e-9 * len2)
}

/// Resolves an invalid polygon into the valid region its rings mean:
/// each ring's enclosed region (non-zero winding), exterior minus holes.
fn repair(poly: &Polygon<f64>) -> MultiPolygon<f64> {
    let empty = MultiPolygon::<f64>::new(vec![]);
    let resolve = |ring: &LineString<f64>| -> MultiPolygon<f64> {
        let p = Polygon::new(ring.clone(), vec![]);
        p.boolean_op_with_fill_rule(&empty, OpType::Union, geo::bool_ops::FillRule::NonZero)
    };
    let ext = resolve(poly.exterior());
    if poly.interiors().is_empty() {
        return ext.orient(Direction::Default);
    }
    let mut holes = MultiPolygon::new(vec![]);
    for h in poly.interiors() {
        holes = holes.union(&resolve(h));
    }
    ext.difference(&holes).orient(Direction::Default)
}

/// Transforms a ring, splitting edges whose image bends (see
/// [`DENSIFY_TOLERANCE_M`]). The ring is treated as closed.
fn reproject_ring(t: &Transformer, ring: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, CrsError> {
    let mut img = ring.to_vec();
    t.transform(&mut img)?;
    let n = ring.len();
    let mut out = Vec::with_capacity(n);
    for k in 0..n {
        out.push(img[k]);
        if n < 2 {
            break;
        }
        let k2 = (k + 1) % n;
        if k2 == 0 && ring[0] == ring[n - 1] {
            break; // already closed: no edge from the last vertex back
        }
        densify_edge(t, ring[k], img[k], ring[k2], img[k2], 0, &mut out)?;
    }
    Ok(out)
}

/// Pushes the interior points of edge a→b (source `a`, `b`; images `ia`,
/// `ib`) needed to follow its image within the tolerance.
fn densify_edge(
    t: &Transformer,
    a: [f64; 2],
    ia: [f64; 2],
    b: [f64; 2],
    ib: [f64; 2],
    depth: u32,
    out: &mut Vec<[f64; 2]>,
) -> Result<(), CrsError> {
    if depth >= DENSIFY_MAX_DEPTH {
        return Ok(());
    }
    let m = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1])];
    let mut im = [m];
    t.transform(&mut im)?;
    let im = im[0];
    let chord = [0.5 * (ia[0] + ib[0]), 0.5 * (ia[1] + ib[1])];
    if (im[0] - chord[0]).hypot(im[1] - chord[1]) <= DENSIFY_TOLERANCE_M {
        return Ok(());
    }
    densify_edge(t, a, ia, m, im, depth + 1, out)?;
    out.push(im);
    densify_edge(t, m, im, b, ib, depth + 1, out)
}

fn looks_like_wkt(t: &str) -> bool {
    let body = strip_srid(t).1.trim_start();
    let upper: String = body
        .chars()
        .take(20)
        .collect::<String>()
        .to_ascii_uppercase();
    ["POLYGON", "MULTIPOLYGON", "GEOMETRYCOLLECTION"]
        .iter()
        .any(|k| upper.starts_with(k))
}

/// Splits an EWKT `SRID=n;` prefix off.
fn strip_srid(t: &str) -> (Option<&str>, &str) {
    // `get` rather than slicing: the text may start with multi-byte chars.
    if t.get(..5).is_some_and(|p| p.eq_ignore_ascii_case("srid=")) {
        if let Some(i) = t.find(';') {
            return (Some(t[5..i].trim()), &t[i + 1..]);
        }
    }
    (None, t)
}

fn read_wkt(
    text: &str,
    warnings: &mut Vec<String>,
) -> Result<(Vec<RawPolygon>, Option<u32>), RoiError> {
    let (srid, body) = strip_srid(text);
    let srid = match srid {
        Some(s) => Some(parse_crs(s).map_err(RoiError::Crs)?),
        None => None,
    };
    let w: wkt::Wkt<f64> = body
        .trim()
        .parse()
        .map_err(|e: &str| RoiError::WktSyntax(e.to_string()))?;
    let g = geo::Geometry::<f64>::try_from(w).map_err(|e| RoiError::WktSyntax(e.to_string()))?;
    let mut out = Vec::new();
    collect_geo(&g, "WKT".to_string(), &mut out, warnings);
    Ok((out, srid))
}

fn collect_geo(
    g: &geo::Geometry<f64>,
    place: String,
    out: &mut Vec<RawPolygon>,
    warnings: &mut Vec<String>,
) {
    let ring = |l: &LineString<f64>| l.0.iter().map(|c| [c.x, c.y]).collect::<Vec<_>>();
    let poly = |p: &Polygon<f64>, place: String| RawPolygon {
        place,
        rings: std::iter::once(p.exterior())
            .chain(p.interiors())
            .map(ring)
            .collect(),
    };
    match g {
        geo::Geometry::Polygon(p) => out.push(poly(p, place)),
        geo::Geometry::MultiPolygon(mp) => {
            for (i, p) in mp.0.iter().enumerate() {
                out.push(poly(p, format!("{place} part {}", i + 1)));
            }
        }
        geo::Geometry::GeometryCollection(gc) => {
            for (i, g) in gc.0.iter().enumerate() {
                collect_geo(g, format!("{place} member {}", i + 1), out, warnings);
            }
        }
        other => warnings.push(format!(
            "ignored {place}: a {} is not an area",
            geo_type_name(other)
        )),
    }
}

fn geo_type_name(g: &geo::Geometry<f64>) -> &'static str {
    match g {
        geo::Geometry::Point(_) => "Point",
        geo::Geometry::Line(_) => "Line",
        geo::Geometry::LineString(_) => "LineString",
        geo::Geometry::Polygon(_) => "Polygon",
        geo::Geometry::MultiPoint(_) => "MultiPoint",
        geo::Geometry::MultiLineString(_) => "MultiLineString",
        geo::Geometry::MultiPolygon(_) => "MultiPolygon",
        geo::Geometry::GeometryCollection(_) => "GeometryCollection",
        geo::Geometry::Rect(_) => "Rect",
        geo::Geometry::Triangle(_) => "Triangle",
    }
}

fn read_geojson(
    text: &str,
    warnings: &mut Vec<String>,
) -> Result<(Vec<RawPolygon>, u32), RoiError> {
    let value: serde_json::Value =
        serde_json::from_str(text).map_err(|e| RoiError::GeoJsonSyntax {
            line: e.line(),
            column: e.column(),
            msg: strip_serde_position(&e.to_string()),
        })?;
    let code = match value.get("crs") {
        None | Some(serde_json::Value::Null) => WGS84,
        Some(c) => legacy_crs(c)?,
    };
    let gj: geojson::GeoJson = serde_json::from_str(text).map_err(|e| {
        if e.line() > 0 {
            RoiError::GeoJsonSyntax {
                line: e.line(),
                column: e.column(),
                msg: strip_serde_position(&e.to_string()),
            }
        } else {
            RoiError::GeoJsonStructure(e.to_string())
        }
    })?;
    let mut out = Vec::new();
    match &gj {
        geojson::GeoJson::Geometry(g) => collect_geojson(g, "geometry".into(), &mut out, warnings)?,
        geojson::GeoJson::Feature(f) => collect_feature(f, "feature 1".into(), &mut out, warnings)?,
        geojson::GeoJson::FeatureCollection(fc) => {
            for (i, f) in fc.features.iter().enumerate() {
                collect_feature(f, format!("feature {}", i + 1), &mut out, warnings)?;
            }
        }
    }
    Ok((out, code))
}

/// serde_json appends " at line L column C"; we report those separately.
fn strip_serde_position(msg: &str) -> String {
    match msg.rfind(" at line ") {
        Some(i) => msg[..i].to_string(),
        None => msg.to_string(),
    }
}

/// Reads a 2008-style GeoJSON `crs` member to an EPSG code.
pub(crate) fn legacy_crs(c: &serde_json::Value) -> Result<u32, RoiError> {
    let bad = || RoiError::BadCrsMember(c.to_string().chars().take(120).collect());
    let props = c.get("properties").ok_or_else(bad)?;
    match c.get("type").and_then(|t| t.as_str()) {
        Some("name") => {
            let name = props.get("name").and_then(|n| n.as_str()).ok_or_else(bad)?;
            parse_crs(name).map_err(RoiError::Crs)
        }
        Some("EPSG") | Some("epsg") => match props.get("code") {
            Some(serde_json::Value::Number(n)) => n
                .as_u64()
                .and_then(|v| u32::try_from(v).ok())
                .ok_or_else(bad),
            Some(serde_json::Value::String(s)) => parse_crs(s).map_err(RoiError::Crs),
            _ => Err(bad()),
        },
        _ => Err(bad()),
    }
}

fn collect_feature(
    f: &geojson::Feature,
    place: String,
    out: &mut Vec<RawPolygon>,
    warnings: &mut Vec<String>,
) -> Result<(), RoiError> {
    let label = match f.property("name").and_then(|n| n.as_str()) {
        Some(n) => format!("{place} ('{n}')"),
        None => place,
    };
    match &f.geometry {
        Some(g) => collect_geojson(g, label, out, warnings),
        None => {
            warnings.push(format!("ignored {label}: it has no geometry"));
            Ok(())
        }
    }
}

fn collect_geojson(
    g: &geojson::Geometry,
    place: String,
    out: &mut Vec<RawPolygon>,
    warnings: &mut Vec<String>,
) -> Result<(), RoiError> {
    use geojson::GeometryValue as V;
    let ring = |r: &Vec<geojson::Position>, place: &str| -> Result<Vec<[f64; 2]>, RoiError> {
        r.iter()
            .map(|p| {
                let s = p.as_slice();
                if s.len() < 2 {
                    Err(RoiError::ShortPosition {
                        n: s.len(),
                        place: place.to_string(),
                    })
                } else {
                    Ok([s[0], s[1]])
                }
            })
            .collect()
    };
    let poly =
        |rings: &Vec<Vec<geojson::Position>>, place: String| -> Result<RawPolygon, RoiError> {
            let rings = rings
                .iter()
                .map(|r| ring(r, &place))
                .collect::<Result<Vec<_>, _>>()?;
            Ok(RawPolygon { place, rings })
        };
    match &g.value {
        V::Polygon { coordinates } => out.push(poly(coordinates, place)?),
        V::MultiPolygon { coordinates } => {
            for (i, p) in coordinates.iter().enumerate() {
                out.push(poly(p, format!("{place} part {}", i + 1))?);
            }
        }
        V::GeometryCollection { geometries } => {
            for (i, g) in geometries.iter().enumerate() {
                collect_geojson(g, format!("{place} member {}", i + 1), out, warnings)?;
            }
        }
        other => warnings.push(format!(
            "ignored {place}: a {} is not an area",
            other.type_name()
        )),
    }
    Ok(())
}

// ---------------------------------------------------------------------------
// Footprint tracing
// ---------------------------------------------------------------------------

/// Lattice directions, counter-clockwise in world coordinates (y up).
const E: u8 = 0;
const N: u8 = 1;
const W: u8 = 2;
const S: u8 = 3;

/// The valid-data footprint of `depth` (cells with a finite depth) as
/// polygons with holes, in the model's local coordinates, along cell edges.
///
/// Method: 4-connected components of valid cells are labelled by flood fill;
/// every boundary edge is oriented with valid data on its left, and rings are
/// followed from a lattice vertex preferring a left turn, so diagonal-only
/// contacts between valid cells separate polygons (valid data 4-connected,
/// no-data 8-connected). A ring that passes through the same saddle vertex
/// twice is split there, so every ring is simple (rings may touch at a
/// point, which OGC allows). Counter-clockwise rings are exteriors, clockwise
/// ones holes of the component on their left. Vertices are emitted only
/// where the direction changes, so there are no collinear vertices.
///
/// The area is exact: valid cells × `dx·dy`. Cost is linear in the number
/// of cells (one flood fill, one scan, each boundary edge walked once).
/// Returns an empty MultiPolygon when no cell is valid.
pub fn footprint(depth: &DepthModel) -> MultiPolygon<f64> {
    let mask: Vec<bool> = depth.depth.iter().map(|d| d.is_finite()).collect();
    let b = depth.bounds();
    trace_mask(
        &mask,
        depth.width,
        depth.height,
        b[0],
        b[3],
        depth.dx,
        depth.dy,
    )
}

/// [`footprint`] on a plain row-major mask (row 0 north); `x0`, `y_top` are
/// the coordinates of the north-west cell corner.
fn trace_mask(
    mask: &[bool],
    w: usize,
    h: usize,
    x0: f64,
    y_top: f64,
    dx: f64,
    dy: f64,
) -> MultiPolygon<f64> {
    debug_assert_eq!(mask.len(), w * h);
    let (wi, hi) = (w as i64, h as i64);
    let valid =
        |c: i64, r: i64| c >= 0 && r >= 0 && c < wi && r < hi && mask[(r * wi + c) as usize];
    // Left and right cells of the edge leaving lattice vertex (i, j) in direction d.
    let sides = |i: i64, j: i64, d: u8| -> ((i64, i64), (i64, i64)) {
        match d {
            E => ((i, j - 1), (i, j)),
            N => ((i - 1, j - 1), (i, j - 1)),
            W => ((i - 1, j), (i - 1, j - 1)),
            S | 4..=u8::MAX => ((i, j), (i - 1, j)),
        }
    };
    let boundary = |i: i64, j: i64, d: u8| {
        let ((lc, lr), (rc, rr)) = sides(i, j, d);
        valid(lc, lr) && !valid(rc, rr)
    };
    let step = |i: i64, j: i64, d: u8| match d {
        E => (i + 1, j),
        N => (i, j - 1),
        W => (i - 1, j),
        S | 4..=u8::MAX => (i, j + 1),
    };
    let saddle = |i: i64, j: i64| {
        let (nw, ne, sw, se) = (
            valid(i - 1, j - 1),
            valid(i, j - 1),
            valid(i - 1, j),
            valid(i, j),
        );
        nw == se && ne == sw && nw != ne
    };

    let (label, ncomp) = component_labels(mask, w, h);

    // Walk rings. Every ring has a westward edge, so starting only from
    // untraced westward edges (the top edge of a valid cell whose north
    // neighbour has no data) finds them all.
    let mut traced_w = vec![false; w * h]; // keyed by the cell left of the W edge
    let mut exteriors: Vec<Option<Polygon<f64>>> = vec![None; ncomp as usize];
    let mut holes: Vec<Vec<LineString<f64>>> = vec![Vec::new(); ncomp as usize];
    let mut extra: Vec<Polygon<f64>> = Vec::new();
    let mut corners: Vec<(i64, i64)> = Vec::new();
    let mut seen: HashMap<(i64, i64), usize> = HashMap::new();
    let to_xy = |(i, j): (i64, i64)| Coord {
        x: x0 + i as f64 * dx,
        y: y_top - j as f64 * dy,
    };
    for r in 0..h {
        for c in 0..w {
            let k = r * w + c;
            if !mask[k] || traced_w[k] || (r > 0 && mask[k - w]) {
                continue;
            }
            let comp = label[k] as usize;
            let start = (c as i64 + 1, r as i64, W);
            let (mut i, mut j, mut d) = start;
            corners.clear();
            loop {
                if d == W {
                    traced_w[(j * wi + i - 1) as usize] = true;
                }
                (i, j) = step(i, j, d);
                let l = (d + 1) % 4;
                let nd = if boundary(i, j, l) {
                    l
                } else if boundary(i, j, d) {
                    d
                } else {
                    debug_assert!(boundary(i, j, (d + 3) % 4));
                    (d + 3) % 4
                };
                if nd != d {
                    corners.push((i, j));
                }
                if (i, j, nd) == start {
                    break;
                }
                d = nd;
            }
            let rings = split_at_saddles(&corners, &saddle, &mut seen);
            for ring in rings {
                if ring.len() < 4 {
                    debug_assert!(false, "degenerate traced ring {ring:?}");
                    continue;
                }
                // Twice the signed area in world orientation (y = −j).
                let mut a2: i64 = 0;
                for q in 0..ring.len() {
                    let (p0, p1) = (ring[q], ring[(q + 1) % ring.len()]);
                    a2 += p0.0 * (-p1.1) - p1.0 * (-p0.1);
                }
                let mut pts: Vec<Coord<f64>> = ring.iter().map(|&v| to_xy(v)).collect();
                pts.push(pts[0]);
                let ls = LineString::from(pts);
                if a2 > 0 {
                    match exteriors[comp] {
                        None => exteriors[comp] = Some(Polygon::new(ls, vec![])),
                        Some(_) => {
                            debug_assert!(false, "component with two exteriors");
                            extra.push(Polygon::new(ls, vec![]));
                        }
                    }
                } else {
                    holes[comp].push(ls);
                }
            }
        }
    }
    let mut polys: Vec<Polygon<f64>> = Vec::with_capacity(ncomp as usize);
    for (ext, hs) in exteriors.into_iter().zip(holes) {
        if let Some(p) = ext {
            let (e, _) = p.into_inner();
            polys.push(Polygon::new(e, hs));
        }
    }
    polys.extend(extra);
    MultiPolygon::new(polys)
}

/// 4-connected component labels of the true cells of `mask` (`u32::MAX`
/// on false cells) and the number of components.
fn component_labels(mask: &[bool], w: usize, h: usize) -> (Vec<u32>, u32) {
    let mut label = vec![u32::MAX; w * h];
    let mut ncomp = 0u32;
    let mut stack = Vec::new();
    for start in 0..w * h {
        if !mask[start] || label[start] != u32::MAX {
            continue;
        }
        label[start] = ncomp;
        stack.push(start);
        while let Some(k) = stack.pop() {
            let (c, r) = (k % w, k / w);
            let mut visit = |n: usize| {
                if mask[n] && label[n] == u32::MAX {
                    label[n] = ncomp;
                    stack.push(n);
                }
            };
            if c > 0 {
                visit(k - 1);
            }
            if c + 1 < w {
                visit(k + 1);
            }
            if r > 0 {
                visit(k - w);
            }
            if r + 1 < h {
                visit(k + w);
            }
        }
        ncomp += 1;
    }
    (label, ncomp)
}

/// Splits a traced boundary (its corner vertices in order) at repeated
/// saddle vertices into simple rings; `seen` is scratch space.
fn split_at_saddles(
    corners: &[(i64, i64)],
    saddle: &impl Fn(i64, i64) -> bool,
    seen: &mut HashMap<(i64, i64), usize>,
) -> Vec<Vec<(i64, i64)>> {
    let mut rings: Vec<Vec<(i64, i64)>> = Vec::new();
    let mut st: Vec<(i64, i64)> = Vec::with_capacity(corners.len());
    seen.clear();
    for &v in corners {
        if saddle(v.0, v.1) {
            if let Some(&pos) = seen.get(&v) {
                if pos < st.len() && st[pos] == v {
                    rings.push(st.split_off(pos));
                    st.push(v);
                    continue;
                }
            }
            seen.insert(v, st.len());
        }
        st.push(v);
    }
    rings.push(st);
    rings
}

#[cfg(test)]
mod tests;
