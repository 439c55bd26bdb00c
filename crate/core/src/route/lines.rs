//! Lines: reading a line plan made elsewhere (GeoJSON LineString /
//! MultiLineString features) into legs, so `evaluate` can score plans from
//! other tools on the same seabed model.
//!
//! Coordinates are RFC 7946 WGS 84 unless a legacy `crs` member names an
//! EPSG code. The aperture comes from each feature's `aperture_deg` (or
//! `APERT_DEG`) property, else from the fixed aperture given; `logging`
//! (default true), `kind` (survey, crossline, transit, run_in, run_out) and
//! `speed_ms` are honoured when present.
//!
//! Owns: `parse_lines`.

use crate::config::Planner;
use crate::input::crs::{Crs, Transformer, WGS84};
use crate::input::roi::{legacy_crs, RoiError};
use crate::route::legs::{Leg, LegKind, SortieTag};
use serde_json::Value;
use thiserror::Error;

#[derive(Debug, Error, PartialEq)]
pub enum LinesError {
    #[error("the plan is not valid GeoJSON ({0}); give a FeatureCollection of LineStrings, e.g. a plan.geojson")]
    Syntax(String),
    #[error("the plan has no LineString or MultiLineString feature; give survey lines")]
    NoLines,
    #[error("line feature {0} has no aperture_deg property; add one per feature or give a fixed --aperture")]
    NoAperture(usize),
    #[error("line feature {index} has aperture {value}°; apertures must lie in (0, 180)")]
    BadAperture { index: usize, value: f64 },
    #[error("line feature {0} has a non-finite or out-of-range coordinate")]
    BadCoordinate(usize),
    #[error("line feature {index} has {what} {value}; give vessel and sortie as whole numbers from 1, both or neither")]
    BadSortie {
        index: usize,
        what: &'static str,
        value: String,
    },
    #[error("plan CRS: {0}")]
    Crs(String),
}

impl From<RoiError> for LinesError {
    fn from(e: RoiError) -> Self {
        LinesError::Crs(e.to_string())
    }
}

fn number(props: &Value, keys: &[&str]) -> Option<f64> {
    keys.iter()
        .find_map(|k| props.get(*k).and_then(Value::as_f64))
}

/// A feature's vessel and sortie (`vessel`/`sortie`, or the shapefile's
/// `VESSEL`/`SORTIE`, as a split plan writes them): both whole numbers
/// from 1, or neither (null or absent).
fn sortie_tag(props: &Value, index: usize) -> Result<Option<SortieTag>, LinesError> {
    let field = |keys: [&'static str; 2]| -> Result<Option<u32>, LinesError> {
        let Some(v) = keys
            .iter()
            .find_map(|k| props.get(*k))
            .filter(|v| !v.is_null())
        else {
            return Ok(None);
        };
        v.as_u64()
            .or_else(|| {
                v.as_f64()
                    .filter(|x| x.fract() == 0.0 && *x >= 1.0)
                    .map(|x| x as u64)
            })
            .filter(|&n| (1..=u32::MAX as u64).contains(&n))
            .map(|n| Some(n as u32))
            .ok_or_else(|| LinesError::BadSortie {
                index,
                what: keys[0],
                value: v.to_string(),
            })
    };
    match (field(["vessel", "VESSEL"])?, field(["sortie", "SORTIE"])?) {
        (Some(vessel), Some(sortie)) => Ok(Some(SortieTag { vessel, sortie })),
        (None, None) => Ok(None),
        (Some(v), None) => Err(LinesError::BadSortie {
            index,
            what: "a vessel and no sortie: vessel",
            value: v.to_string(),
        }),
        (None, Some(s)) => Err(LinesError::BadSortie {
            index,
            what: "a sortie and no vessel: sortie",
            value: s.to_string(),
        }),
    }
}

/// Reads line features into legs in `target`'s projected coordinates,
/// with their vessel and sortie when the features carry them.
pub fn parse_lines(
    text: &str,
    target: &Crs,
    fixed_aperture_deg: Option<f64>,
    default_speed_ms: f64,
) -> Result<Vec<Leg>, LinesError> {
    let doc: Value = serde_json::from_str(text.trim_start_matches('\u{feff}'))
        .map_err(|e| LinesError::Syntax(e.to_string()))?;
    let source_code = match doc.get("crs") {
        Some(c) => legacy_crs(c)?,
        None => WGS84,
    };
    let source = Crs::from_epsg(source_code).map_err(|e| LinesError::Crs(e.to_string()))?;
    let t = Transformer::new(&source, target);
    let features: Vec<&Value> = match doc.get("type").and_then(Value::as_str) {
        Some("FeatureCollection") => doc
            .get("features")
            .and_then(Value::as_array)
            .map(|a| a.iter().collect())
            .unwrap_or_default(),
        Some("Feature") => vec![&doc],
        _ => vec![],
    };
    let mut legs = Vec::new();
    for (i, f) in features.iter().enumerate() {
        let Some(g) = f.get("geometry") else { continue };
        let props = f.get("properties").cloned().unwrap_or(Value::Null);
        let parts: Vec<&Value> = match g.get("type").and_then(Value::as_str) {
            Some("LineString") => g.get("coordinates").into_iter().collect(),
            Some("MultiLineString") => g
                .get("coordinates")
                .and_then(Value::as_array)
                .map(|a| a.iter().collect())
                .unwrap_or_default(),
            _ => continue,
        };
        let aperture = number(&props, &["aperture_deg", "APERT_DEG"])
            .or(fixed_aperture_deg)
            .ok_or(LinesError::NoAperture(i))?;
        if !(aperture > 0.0 && aperture < 180.0) {
            return Err(LinesError::BadAperture {
                index: i,
                value: aperture,
            });
        }
        let kind = props
            .get("kind")
            .and_then(Value::as_str)
            .and_then(LegKind::from_name);
        let logging = props
            .get("logging")
            .and_then(Value::as_bool)
            .or(kind.map(LegKind::logs))
            .unwrap_or(true);
        // A kind that contradicts the logging flag gives way to the flag.
        let kind = kind
            .filter(|k| k.logs() == logging)
            .unwrap_or(LegKind::plain(logging));
        let sortie = sortie_tag(&props, i)?;
        let speed = number(&props, &["speed_ms", "SPEED_MS"])
            .filter(|s| *s > 0.0)
            .unwrap_or(default_speed_ms);
        for part in parts {
            let mut pts: Vec<[f64; 2]> = part
                .as_array()
                .ok_or(LinesError::BadCoordinate(i))?
                .iter()
                .map(|c| {
                    match (
                        c.get(0).and_then(Value::as_f64),
                        c.get(1).and_then(Value::as_f64),
                    ) {
                        (Some(x), Some(y)) => Ok([x, y]),
                        _ => Err(LinesError::BadCoordinate(i)),
                    }
                })
                .collect::<Result<_, _>>()?;
            if pts.len() < 2 {
                continue;
            }
            t.transform(&mut pts)
                .map_err(|_| LinesError::BadCoordinate(i))?;
            let length_m: f64 = pts
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
                .sum();
            legs.push(Leg {
                leg_id: legs.len() as u32 + 1,
                planner: Planner::Mdnuc,
                region: None,
                aperture_deg: aperture,
                swath_m: f64::NAN,
                depth_min_m: f64::NAN,
                depth_mean_m: f64::NAN,
                depth_max_m: f64::NAN,
                length_m,
                heading_deg: f64::NAN,
                speed_ms: speed,
                duration_s: length_m / speed,
                logging,
                kind,
                sortie,
                points_proj: pts,
            });
        }
    }
    if legs.is_empty() {
        return Err(LinesError::NoLines);
    }
    Ok(legs)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_plan_geojson_back() {
        let utm = Crs::from_epsg(32631).unwrap();
        let text = r#"{"type":"FeatureCollection","features":[
          {"type":"Feature","properties":{"aperture_deg":120.5,"logging":true},"geometry":{"type":"LineString","coordinates":[[3.2,42.04],[3.201,42.04]]}},
          {"type":"Feature","properties":{"logging":false},"geometry":{"type":"LineString","coordinates":[[3.201,42.04],[3.201,42.041]]}}]}"#;
        assert_eq!(
            parse_lines(text, &utm, None, 2.0).unwrap_err(),
            LinesError::NoAperture(1)
        );
        let legs = parse_lines(text, &utm, Some(90.0), 2.0).unwrap();
        assert_eq!(legs.len(), 2);
        assert_eq!(legs[0].aperture_deg, 120.5);
        assert_eq!(legs[1].aperture_deg, 90.0);
        assert!(!legs[1].logging);
        // 0.001° of longitude at 42.04° N is about 82.7 m.
        assert!(
            (legs[0].length_m - 82.7).abs() < 0.5,
            "{}",
            legs[0].length_m
        );
        assert_eq!(
            parse_lines("{}", &utm, Some(90.0), 2.0).unwrap_err(),
            LinesError::NoLines
        );
        assert!(matches!(
            parse_lines("nope", &utm, None, 2.0),
            Err(LinesError::Syntax(_))
        ));
    }

    #[test]
    fn reads_vessel_and_sortie_both_or_neither() {
        let utm = Crs::from_epsg(32631).unwrap();
        let line = |props: &str| {
            format!(
                r#"{{"type":"Feature","properties":{{"aperture_deg":120{props}}},"geometry":{{"type":"LineString","coordinates":[[3.2,42.04],[3.201,42.04]]}}}}"#
            )
        };
        let tag = |props: &str| parse_lines(&line(props), &utm, None, 2.0).map(|l| l[0].sortie);
        assert_eq!(tag(""), Ok(None));
        assert_eq!(tag(r#","vessel":null,"sortie":null"#), Ok(None));
        assert_eq!(
            tag(r#","vessel":2,"sortie":3"#),
            Ok(Some(SortieTag {
                vessel: 2,
                sortie: 3
            }))
        );
        // The shapefile's field names, a whole number written as a float.
        assert_eq!(
            tag(r#","VESSEL":1.0,"SORTIE":4"#),
            Ok(Some(SortieTag {
                vessel: 1,
                sortie: 4
            }))
        );
        for bad in [
            r#","vessel":0,"sortie":1"#,
            r#","vessel":1.5,"sortie":1"#,
            r#","vessel":"a","sortie":1"#,
            r#","vessel":1"#,
            r#","sortie":1"#,
        ] {
            let e = tag(bad).unwrap_err();
            assert!(
                matches!(e, LinesError::BadSortie { index: 0, .. }),
                "{bad}: {e:?}"
            );
            assert!(e.to_string().contains("whole numbers from 1"), "{e}");
        }
    }
}
