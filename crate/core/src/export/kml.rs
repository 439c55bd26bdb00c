//! KML 2.2 of a plan for Google Earth and QGIS: WGS 84 lon/lat, a Style per
//! 10° aperture class on a colour ramp (blue = narrow to red = wide) with a
//! "Legend" folder listing the classes, one Placemark per leg with every
//! attribute in `ExtendedData` and a readable `description`, and folders
//! for survey legs, transit legs, the ROI and the gates.
//!
//! Written as text (escaped) rather than with the `kml` crate: the crate's
//! writer has no typed `ExtendedData`/`Folder` styling helpers we need and
//! this keeps the element order exactly as the KML 2.2 schema wants it.

use super::geojson::leg_properties;
use super::{legs_wgs84, ExportError};
use crate::input::crs::{to_wgs84, Crs};
use crate::input::depth::DepthModel;
use crate::planners::GateInfo;
use crate::route::legs::{Leg, LegKind};
use geo::MultiPolygon;
use serde_json::Value;
use std::fmt::Write;

static DUMMY: Leg = Leg {
    leg_id: 0,
    planner: crate::config::Planner::Mdnuc,
    region: None,
    aperture_deg: 0.0,
    swath_m: 0.0,
    depth_min_m: 0.0,
    depth_mean_m: 0.0,
    depth_max_m: 0.0,
    length_m: 0.0,
    heading_deg: 0.0,
    speed_ms: 0.0,
    duration_s: 0.0,
    logging: false,
    kind: crate::route::path::LegKind::Transit,
    sortie: None,
    points_proj: Vec::new(),
};

/// Width of an aperture class, degrees.
pub const CLASS_DEG: f64 = 10.0;

/// The aperture class (lower bound, degrees) of an aperture.
pub fn aperture_class(aperture_deg: f64) -> u32 {
    ((aperture_deg / CLASS_DEG).floor().clamp(0.0, 17.0) * CLASS_DEG) as u32
}

/// KML colour (`aabbggrr`) at position `t` in [0, 1] of the ramp: hue from
/// 240° (blue, the narrowest class in the plan) to 0° (red, the widest).
pub fn ramp_colour(t: f64) -> String {
    let h = 240.0 * (1.0 - t.clamp(0.0, 1.0));
    let (r, g, b) = hsv(h, 0.9, 1.0);
    format!("ff{b:02x}{g:02x}{r:02x}")
}

fn hsv(h: f64, s: f64, v: f64) -> (u8, u8, u8) {
    let c = v * s;
    let x = c * (1.0 - ((h / 60.0) % 2.0 - 1.0).abs());
    let m = v - c;
    let (r, g, b) = match (h / 60.0) as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let q = |u: f64| ((u + m) * 255.0).round() as u8;
    (q(r), q(g), q(b))
}

/// XML text escaping.
fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for ch in s.chars() {
        match ch {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            c => o.push(c),
        }
    }
    o
}

fn coords(pts: &[[f64; 2]]) -> String {
    pts.iter()
        .map(|p| format!("{:.8},{:.8},0", p[0], p[1]))
        .collect::<Vec<_>>()
        .join(" ")
}

/// The readable description of a leg.
pub fn leg_description(l: &Leg) -> String {
    let mut s = format!(
        "Set aperture to {:.1}° at the start of this leg. ",
        l.aperture_deg
    );
    if l.kind == LegKind::Crossline {
        let _ = write!(s, "Crossline leg {} (logging)", l.leg_id);
    } else if l.logging {
        let _ = write!(
            s,
            "{} leg {} (logging) in region {}",
            if l.kind == LegKind::Crossline {
                "Crossline"
            } else {
                "Survey"
            },
            l.leg_id,
            l.region.map_or("–".to_string(), |r| r.to_string())
        );
    } else {
        let mut what = l.kind.label().to_string();
        what[..1].make_ascii_uppercase();
        let _ = write!(s, "{what} leg {} ({})", l.leg_id, l.kind.logging_note());
    }
    let _ = write!(
        s,
        ": {:.1} m at {:.2} m/s ({:.0} s), heading {:.1}° grid",
        l.length_m, l.speed_ms, l.duration_s, l.heading_deg
    );
    if l.depth_mean_m.is_finite() {
        let _ = write!(
            s,
            ", depth {:.2}–{:.2} m (mean {:.2} m), swath {:.1} m",
            l.depth_min_m, l.depth_max_m, l.depth_mean_m, l.swath_m
        );
    }
    s.push('.');
    s
}

/// What goes beside the legs: the ROI (plan CRS) and the gates (local
/// coordinates, converted with the depth model).
pub struct KmlExtras<'a> {
    pub roi_proj: Option<&'a MultiPolygon<f64>>,
    pub gates: &'a [GateInfo],
    pub depth: Option<&'a DepthModel>,
}

/// The plan as a KML document named `name`.
///
/// About 160 lines on purpose: it writes the document top to bottom in the
/// order a KML reader shows it (styles, schema, legend folder, survey and
/// transit legs, ROI, gates), each part a few lines of markup around one
/// loop; split into functions each would take the same writer, legs and
/// classes and the document order would no longer be visible in one place.
pub fn plan_kml(
    legs: &[Leg],
    crs: &Crs,
    extras: &KmlExtras,
    name: &str,
) -> Result<Vec<u8>, ExportError> {
    let geo = legs_wgs84(legs, crs)?;
    let mut classes: Vec<u32> = legs
        .iter()
        .filter(|l| l.logging)
        .map(|l| aperture_class(l.aperture_deg))
        .collect();
    classes.sort_unstable();
    classes.dedup();

    let mut k = String::new();
    k += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<kml xmlns=\"http://www.opengis.net/kml/2.2\">\n<Document>\n";
    let _ = writeln!(k, "<name>{}</name>", esc(name));
    let _ = writeln!(k, "<description>{}</description>", esc(&format!(
        "{} legs ({} survey), {} aperture classes of {CLASS_DEG:.0}°; plan CRS EPSG:{} ({}). See the Legend folder for the colours.",
        legs.len(), legs.iter().filter(|l| l.logging).count(), classes.len(), crs.epsg(), crs.name()
    )));
    let colour = |c: u32| {
        let i = classes.iter().position(|&x| x == c).unwrap_or(0);
        ramp_colour(i as f64 / (classes.len().max(2) - 1) as f64)
    };
    for &c in &classes {
        let _ = writeln!(
            k,
            "<Style id=\"ap{c}\"><LineStyle><color>{}</color><width>4</width></LineStyle></Style>",
            colour(c)
        );
    }
    let has_crosslines = legs.iter().any(|l| l.kind == LegKind::Crossline);
    if has_crosslines {
        k += "<Style id=\"crossline\"><LineStyle><color>ff0050ff</color><width>4</width></LineStyle></Style>\n";
    }
    k += "<Style id=\"transit\"><LineStyle><color>ff9e9e9e</color><width>2</width></LineStyle></Style>\n";
    k += "<Style id=\"roi\"><LineStyle><color>ff00ffff</color><width>2</width></LineStyle><PolyStyle><color>3300ffff</color></PolyStyle></Style>\n";
    k += "<Style id=\"gate\"><LineStyle><color>ffff00ff</color><width>5</width></LineStyle></Style>\n";
    // Typed attributes, so GIS readers get numbers rather than strings.
    k += "<Schema name=\"leg\" id=\"leg\">";
    let mut props = leg_properties(legs.first().unwrap_or(&DUMMY));
    props.insert("set_aperture_deg".into(), Value::Null);
    for key in props.keys() {
        let ty = match key.as_str() {
            "leg_id" | "region" => "int",
            "planner" => "string",
            "logging" => "bool",
            _ => "double",
        };
        let _ = write!(k, "<SimpleField type=\"{ty}\" name=\"{key}\"/>");
    }
    k += "</Schema>\n";

    // Legend: a folder whose description lists the classes with swatches
    // (a ScreenOverlay would need an image file).
    let mut legend = String::from("<table>");
    for &c in &classes {
        let col = colour(c);
        let rgb = format!("#{}{}{}", &col[6..8], &col[4..6], &col[2..4]);
        let _ = write!(
            legend,
            "<tr><td style=\"background:{rgb};width:2em\">&#160;</td><td>aperture {c}°–{}°</td></tr>",
            c + CLASS_DEG as u32
        );
    }
    if has_crosslines {
        legend += "<tr><td style=\"background:#ff5000\">&#160;</td><td>crossline (check line, logging)</td></tr>";
    }
    legend += "<tr><td style=\"background:#9e9e9e\">&#160;</td><td>transit (not logging)</td></tr></table>";
    let _ = writeln!(
        k,
        "<Folder><name>Legend</name><description>{}</description></Folder>",
        esc(&legend)
    );

    // Folder of a leg: survey, crossline, transit.
    let folder = |l: &Leg| match (l.kind, l.logging) {
        (LegKind::Crossline, _) => 1,
        (_, true) => 0,
        _ => 2,
    };
    for (title, f) in [("Survey legs", 0), ("Crosslines", 1), ("Transit legs", 2)] {
        if f == 1 && !has_crosslines {
            continue;
        }
        let _ = writeln!(k, "<Folder><name>{title}</name>");
        for (l, g) in legs.iter().zip(&geo).filter(|(l, _)| folder(l) == f) {
            if g.len() < 2 {
                continue;
            }
            let style = if f == 1 {
                "crossline".into()
            } else if l.logging {
                format!("ap{}", aperture_class(l.aperture_deg))
            } else {
                "transit".into()
            };
            let _ = writeln!(
                k,
                "<Placemark><name>{}</name><description>{}</description><styleUrl>#{style}</styleUrl>",
                esc(&super::lnw::line_name(l)),
                esc(&leg_description(l))
            );
            k += "<ExtendedData><SchemaData schemaUrl=\"#leg\">";
            let mut props = leg_properties(l);
            props.insert("set_aperture_deg".into(), props["aperture_deg"].clone());
            for (key, v) in &props {
                let text = match v {
                    Value::Null => continue,
                    Value::String(s) => s.clone(),
                    Value::Bool(b) => u8::from(*b).to_string(),
                    other => other.to_string(),
                };
                let _ = write!(k, "<SimpleData name=\"{key}\">{}</SimpleData>", esc(&text));
            }
            k += "</SchemaData>";
            let _ = writeln!(
                k,
                "</ExtendedData><LineString><tessellate>1</tessellate><coordinates>{}</coordinates></LineString></Placemark>",
                coords(g)
            );
        }
        k += "</Folder>\n";
    }

    if let Some(roi) = extras.roi_proj {
        k += "<Folder><name>ROI</name>\n";
        for (i, p) in roi.iter().enumerate() {
            let ring = |ls: &geo::LineString<f64>| -> Result<String, ExportError> {
                let mut pts: Vec<[f64; 2]> = ls.coords().map(|c| [c.x, c.y]).collect();
                to_wgs84(crs, &mut pts)?;
                Ok(format!(
                    "<LinearRing><coordinates>{}</coordinates></LinearRing>",
                    coords(&pts)
                ))
            };
            let _ = write!(
                k,
                "<Placemark><name>ROI {}</name><styleUrl>#roi</styleUrl><Polygon><outerBoundaryIs>{}</outerBoundaryIs>",
                i + 1,
                ring(p.exterior())?
            );
            for h in p.interiors() {
                let _ = write!(k, "<innerBoundaryIs>{}</innerBoundaryIs>", ring(h)?);
            }
            k += "</Polygon></Placemark>\n";
        }
        k += "</Folder>\n";
    }
    if let (Some(depth), false) = (extras.depth, extras.gates.is_empty()) {
        k += "<Folder><name>Gates</name>\n";
        for (i, g) in extras.gates.iter().enumerate() {
            let mut pts = [
                depth.to_projected(g.edge_local[0]),
                depth.to_projected(g.edge_local[1]),
            ];
            to_wgs84(crs, &mut pts)?;
            let _ = writeln!(
                k,
                "<Placemark><name>Gate {}: region {} → {}</name><description>{}</description><styleUrl>#gate</styleUrl><ExtendedData><Data name=\"from_region\"><value>{}</value></Data><Data name=\"to_region\"><value>{}</value></Data><Data name=\"slope\"><value>{:.4}</value></Data></ExtendedData><LineString><tessellate>1</tessellate><coordinates>{}</coordinates></LineString></Placemark>",
                i + 1,
                g.from_region,
                g.to_region,
                esc(&format!("The path crosses this edge to enter region {} from region {}.", g.to_region, g.from_region)),
                g.from_region,
                g.to_region,
                g.slope,
                coords(&pts)
            );
        }
        k += "</Folder>\n";
    }
    k += "</Document>\n</kml>\n";
    Ok(k.into_bytes())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testutil;

    #[test]
    fn classes_and_colours() {
        assert_eq!(aperture_class(122.6), 120);
        assert_eq!(aperture_class(179.9), 170);
        assert_eq!(ramp_colour(0.0), "ffff1919");
        assert_eq!(ramp_colour(1.0), "ff1919ff");
        assert_eq!(esc("a<b & 'c'"), "a&lt;b &amp; &apos;c&apos;");
    }

    #[test]
    fn document_has_styles_folders_and_data() {
        let legs = testutil::legs();
        let roi = MultiPolygon(vec![geo::Polygon::new(
            vec![
                (680_000.0, 4_160_000.0),
                (680_200.0, 4_160_000.0),
                (680_200.0, 4_160_200.0),
                (680_000.0, 4_160_000.0),
            ]
            .into(),
            vec![],
        )]);
        let ex = KmlExtras {
            roi_proj: Some(&roi),
            gates: &[],
            depth: None,
        };
        let k = String::from_utf8(plan_kml(&legs, &testutil::crs(), &ex, "plan").unwrap()).unwrap();
        assert_eq!(k.matches("<Placemark>").count(), 4);
        assert_eq!(k.matches("<LineString>").count(), 3);
        assert!(k.contains("<Style id=\"ap120\">") && k.contains("<Style id=\"ap130\">"));
        for f in ["Legend", "Survey legs", "Transit legs", "ROI"] {
            assert!(k.contains(&format!("<Folder><name>{f}</name>")), "{f}");
        }
        assert!(k.contains("Set aperture to 122.6° at the start of this leg."));
        assert!(k.contains("<SimpleData name=\"set_aperture_deg\">131.25</SimpleData>"));
        assert!(k.contains("<SimpleField type=\"int\" name=\"region\"/>"));
        assert_eq!(
            k.matches("<SimpleData name=\"region\">").count(),
            2,
            "null for the transit"
        );
        assert!(k.contains("<Style id=\"ap120\"><LineStyle><color>ffff1919</color>"));
        // Balanced tags (a cheap well-formedness check).
        for t in ["Folder", "Placemark", "ExtendedData", "Document"] {
            assert_eq!(
                k.matches(&format!("<{t}>")).count(),
                k.matches(&format!("</{t}>")).count(),
                "{t}"
            );
        }
    }
}
