//! RFC 7946 GeoJSON of the legs: one LineString Feature per leg in WGS 84
//! lon/lat, with every leg attribute as a property.

use crate::input::crs::{to_wgs84, Crs, CrsError};
use crate::route::legs::Leg;
use serde_json::{json, Map, Value};

/// Rounds degrees to 1e-8 (about 1 mm) so files stay small and stable.
fn deg(x: f64) -> f64 {
    (x * 1e8).round() / 1e8
}

fn num(x: f64, scale: f64) -> Value {
    if x.is_finite() {
        json!((x * scale).round() / scale)
    } else {
        Value::Null
    }
}

/// The properties of a leg, shared by every attribute-carrying format.
pub fn leg_properties(l: &Leg) -> Map<String, Value> {
    let mut m = Map::new();
    m.insert("leg_id".into(), json!(l.leg_id));
    m.insert("planner".into(), json!(l.planner.as_str()));
    m.insert("region".into(), l.region.map_or(Value::Null, |r| json!(r)));
    m.insert("aperture_deg".into(), num(l.aperture_deg, 100.0));
    m.insert("swath_m".into(), num(l.swath_m, 100.0));
    m.insert("depth_min_m".into(), num(l.depth_min_m, 100.0));
    m.insert("depth_mean_m".into(), num(l.depth_mean_m, 100.0));
    m.insert("depth_max_m".into(), num(l.depth_max_m, 100.0));
    m.insert("length_m".into(), num(l.length_m, 100.0));
    m.insert("heading_deg".into(), num(l.heading_deg, 10.0));
    m.insert("speed_ms".into(), num(l.speed_ms, 100.0));
    m.insert("duration_s".into(), num(l.duration_s, 10.0));
    m.insert("logging".into(), json!(l.logging));
    m.insert("kind".into(), json!(l.kind.name()));
    if let Some(t) = l.sortie {
        m.insert("vessel".into(), json!(t.vessel));
        m.insert("sortie".into(), json!(t.sortie));
    }
    m
}

/// The legs as an RFC 7946 FeatureCollection (WGS 84).
pub fn legs_geojson(legs: &[Leg], crs: &Crs) -> Result<Value, CrsError> {
    let mut features = Vec::with_capacity(legs.len());
    let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
    for l in legs {
        let mut pts = l.points_proj.clone();
        to_wgs84(crs, &mut pts)?;
        let coords: Vec<Value> = pts
            .iter()
            .map(|p| {
                x0 = x0.min(p[0]);
                x1 = x1.max(p[0]);
                y0 = y0.min(p[1]);
                y1 = y1.max(p[1]);
                json!([deg(p[0]), deg(p[1])])
            })
            .collect();
        features.push(json!({
            "type": "Feature",
            "properties": Value::Object(leg_properties(l)),
            "geometry": {"type": "LineString", "coordinates": coords},
        }));
    }
    let mut fc = json!({"type": "FeatureCollection", "features": features});
    if !legs.is_empty() {
        fc["bbox"] = json!([deg(x0), deg(y0), deg(x1), deg(y1)]);
    }
    Ok(fc)
}

/// Polygons (plan CRS) as an RFC 7946 FeatureCollection in WGS 84.
pub fn polygons_geojson(area: &geo::MultiPolygon<f64>, crs: &Crs) -> Result<Value, CrsError> {
    let ring = |ls: &geo::LineString<f64>| -> Result<Value, CrsError> {
        let mut pts: Vec<[f64; 2]> = ls.coords().map(|c| [c.x, c.y]).collect();
        to_wgs84(crs, &mut pts)?;
        Ok(Value::Array(
            pts.iter().map(|p| json!([deg(p[0]), deg(p[1])])).collect(),
        ))
    };
    use geo::orient::{Direction, Orient};
    // RFC 7946 §3.1.6: exterior rings counter-clockwise, holes clockwise.
    let area = area.orient(Direction::Default);
    let mut polys = Vec::new();
    for p in &area {
        let mut rings = vec![ring(p.exterior())?];
        for h in p.interiors() {
            rings.push(ring(h)?);
        }
        polys.push(Value::Array(rings));
    }
    Ok(json!({
        "type": "FeatureCollection",
        "features": [{"type": "Feature", "properties": {"name": "ROI"}, "geometry": {"type": "MultiPolygon", "coordinates": polys}}],
    }))
}
