//! The JavaScript API under Node (wasm-bindgen-test-runner):
//! `cargo test -p swathplan-wasm --target wasm32-unknown-unknown`.
//! Fixtures are made by the core's own scene generator.
#![cfg(target_arch = "wasm32")]

use js_sys::{Array, Function, Reflect, Uint8Array};
use serde_json::Value;
use swathplan_wasm as api;
use wasm_bindgen::prelude::*;
use wasm_bindgen_test::*;

fn get(v: &JsValue, key: &str) -> JsValue {
    Reflect::get(v, &JsValue::from_str(key)).unwrap()
}

fn to_json(v: &JsValue) -> Value {
    let s: String = js_sys::JSON::stringify(v).unwrap().into();
    serde_json::from_str(&s).unwrap()
}

fn options(json: &str) -> JsValue {
    js_sys::JSON::parse(json).unwrap()
}

fn message(e: JsValue) -> String {
    let e: js_sys::Error = e.dyn_into().unwrap();
    e.message().into()
}

/// The harbour scene, small: a 4× coarser cell keeps the test quick.
fn harbour() -> (Vec<u8>, String) {
    let s = api::scene("harbour", Some(0.5), None)
        .map_err(JsValue::from)
        .unwrap();
    let tif = Uint8Array::new(&get(&s, "tif")).to_vec();
    let roi = get(&s, "roi").as_string().unwrap();
    (tif, roi)
}

const OPTS: &str =
    r#"{"resolutionM":0.1,"depthBreaks":[15],"demName":"harbour.tif","roiName":"roi.geojson"}"#;

#[wasm_bindgen_test]
fn plan_returns_summary_legs_and_coverage_and_exports_every_format() {
    let (tif, roi) = harbour();
    let r = api::plan(&tif, Some(roi), options(OPTS), None)
        .map_err(JsValue::from)
        .unwrap();
    let summary = to_json(&get(&r, "summary"));
    assert_eq!(summary["planner"], "mdnuc");
    assert_eq!(summary["resolution_m"], 0.1);
    assert_eq!(summary["epsg"], 25830);
    let cov = summary["coverage_pct"].as_f64().unwrap();
    assert!(cov > 90.0 && cov <= 100.0, "{cov}");
    // Thinning figures are there, as in summary.json.
    assert!(summary["waypoints"].as_u64().unwrap() >= 3);
    let legs = to_json(&get(&r, "legs"));
    assert_eq!(legs["type"], "FeatureCollection");
    assert_eq!(
        legs["features"].as_array().unwrap().len() as u64,
        summary["legs"].as_u64().unwrap()
    );
    let c = get(&r, "coverage");
    let cells = Uint8Array::new(&get(&c, "cells")).to_vec();
    let w = get(&c, "width").as_f64().unwrap() as usize;
    let h = get(&c, "height").as_f64().unwrap() as usize;
    assert_eq!(cells.len(), w * h);
    assert!(cells.iter().any(|&v| v >= 2) && cells.iter().all(|&v| v <= 3));
    // Every format, and summary.json is the summary returned.
    for f in api::formats() {
        let bytes = api::export_plan(&f).map_err(JsValue::from).unwrap();
        assert!(!bytes.is_empty(), "{f}");
    }
    let zip = api::export_plan("shp").map_err(JsValue::from).unwrap();
    assert_eq!(&zip[..4], b"PK\x03\x04");
    // summary.json as the page would read it (JSON.parse), equal to the summary.
    let text =
        String::from_utf8(api::export_plan("summary").map_err(JsValue::from).unwrap()).unwrap();
    let sj = to_json(&js_sys::JSON::parse(&text).unwrap());
    assert_eq!(sj, summary);
    let kml = String::from_utf8(api::export_plan("kml").map_err(JsValue::from).unwrap()).unwrap();
    assert!(kml.contains("<kml") && kml.contains("SwathPlan mdnuc plan"));
    assert!(api::export_plan("gpx").is_err());
    // Not split into sorties: no sorties zip, and the message says how.
    let msg = message(
        api::export_plan("sorties")
            .map_err(JsValue::from)
            .unwrap_err(),
    );
    assert!(msg.contains("not split into sorties"), "{msg}");
}

#[wasm_bindgen_test]
fn bad_input_gives_the_cli_message() {
    let e = api::plan(
        b"II*\0garbage",
        None,
        options(r#"{"demName":"broken.tif"}"#),
        None,
    )
    .map_err(JsValue::from)
    .unwrap_err();
    let msg = message(e);
    // The CLI builds its message from the same core error.
    let core = swathplan_core::Inputs::load(
        b"II*\0garbage",
        &Default::default(),
        Default::default(),
        None,
    )
    .unwrap_err()
    .located("broken.tif", None);
    assert_eq!(msg, core);
    assert!(msg.starts_with("broken.tif: "), "{msg}");
    let e = api::plan(&harbour().0, None, options(r#"{"resolutionM":-1}"#), None)
        .map_err(JsValue::from)
        .unwrap_err();
    assert!(
        message(e).contains("set resolutionM"),
        "the option key, not a CLI flag"
    );
    let e = api::plan(&harbour().0, None, options(r#"{"resolution":0.1}"#), None)
        .map_err(JsValue::from)
        .unwrap_err();
    assert!(message(e).contains("unknown field `resolution`"));
}

#[wasm_bindgen_test]
fn progress_is_reported_and_false_cancels() {
    let (tif, roi) = harbour();
    let seen = Array::new();
    let log = Closure::<dyn FnMut(String, f64) -> bool>::new({
        let seen = seen.clone();
        move |stage: String, _f: f64| {
            seen.push(&JsValue::from_str(&stage));
            true
        }
    });
    let f: &Function = log.as_ref().unchecked_ref();
    api::plan(&tif, Some(roi.clone()), options(OPTS), Some(f.clone()))
        .map_err(JsValue::from)
        .unwrap();
    let stages: Vec<String> = seen.iter().filter_map(|v| v.as_string()).collect();
    assert!(stages.iter().any(|s| s == "coverage"), "{stages:?}");
    assert!(stages.len() > 5);
    let stop = Closure::<dyn FnMut(String, f64) -> bool>::new(|_s: String, _f: f64| false);
    let e = api::plan(
        &tif,
        Some(roi),
        options(OPTS),
        Some(stop.as_ref().unchecked_ref::<Function>().clone()),
    )
    .map_err(JsValue::from)
    .unwrap_err();
    assert!(message(e).contains("cancelled"));
}

#[wasm_bindgen_test]
fn compare_runs_every_planner_and_evaluate_scores_the_plan() {
    let (tif, roi) = harbour();
    let r = api::compare(&tif, Some(roi.clone()), options(OPTS), None)
        .map_err(JsValue::from)
        .unwrap();
    let rows = to_json(&get(&r, "rows"));
    let names: Vec<&str> = rows
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["planner"].as_str().unwrap())
        .collect();
    assert_eq!(names, api::planners());
    let table = get(&r, "table").as_string().unwrap();
    assert!(table.starts_with("| planner | coverage %"));
    assert_eq!(table.lines().count(), 2 + names.len());
    // Score the MDNUC plan's own GeoJSON: same coverage within rounding of
    // the WGS 84 round trip.
    let p = api::plan(&tif, Some(roi.clone()), options(OPTS), None)
        .map_err(JsValue::from)
        .unwrap();
    let planned = to_json(&get(&p, "summary"))["coverage_pct"]
        .as_f64()
        .unwrap();
    let lines =
        String::from_utf8(api::export_plan("geojson").map_err(JsValue::from).unwrap()).unwrap();
    let rep = api::evaluate(&tif, Some(roi), &lines, options(OPTS), None)
        .map_err(JsValue::from)
        .unwrap();
    let rep = to_json(&rep);
    let scored = rep["coverage"]["coverage_pct"].as_f64().unwrap();
    assert!((scored - planned).abs() < 0.5, "{scored} vs {planned}");
    assert_eq!(rep["plan"], "plan");
}

#[wasm_bindgen_test]
fn raster_for_display_and_proj4() {
    let (tif, _) = harbour();
    let r = api::load_raster(&tif, JsValue::UNDEFINED)
        .map_err(JsValue::from)
        .unwrap();
    assert_eq!(get(&r, "epsg").as_f64(), Some(25830.0));
    assert!(get(&r, "proj4")
        .as_string()
        .unwrap()
        .contains("+proj=utm +zone=30"));
    let w = get(&r, "width").as_f64().unwrap() as u32;
    let h = get(&r, "height").as_f64().unwrap() as u32;
    assert_eq!(js_sys::Float32Array::new(&get(&r, "depth")).length(), w * h);
    assert!(api::proj4_def(4326)
        .map_err(JsValue::from)
        .unwrap()
        .contains("longlat"));
    assert!(api::proj4_def(1).is_err());
    let d = to_json(&api::defaults().map_err(JsValue::from).unwrap());
    assert_eq!(d["resolutionM"], 0.25);
    assert_eq!(d["beams"], 256);
}
