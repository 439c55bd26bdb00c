//! ROI parser (GeoJSON / WKT) on arbitrary text, into a projected CRS.
#![no_main]
use libfuzzer_sys::fuzz_target;
use swathplan_core::input::crs::Crs;
use swathplan_core::input::roi::parse_roi;

fuzz_target!(|data: &[u8]| {
    let Ok(text) = std::str::from_utf8(data) else {
        return;
    };
    let crs = Crs::from_epsg(25830).unwrap();
    if let Ok(roi) = parse_roi(text, &crs) {
        use geo::Area;
        assert!(roi.area.unsigned_area().is_finite());
    }
});
