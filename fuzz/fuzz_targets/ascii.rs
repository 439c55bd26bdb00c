//! ESRI ASCII grid reader on arbitrary text after a plausible header.
#![no_main]
use libfuzzer_sys::fuzz_target;
use swathplan_core::input::raster::{read_raster, RasterOptions};

fuzz_target!(|data: &[u8]| {
    let mut bytes = Vec::new();
    if data.first().is_some_and(|b| b & 1 == 0) {
        bytes.extend_from_slice(b"ncols ");
    }
    bytes.extend_from_slice(data);
    let opts = RasterOptions {
        epsg: Some(25830),
        ..RasterOptions::default()
    };
    if let Ok(r) = read_raster(&bytes, &opts) {
        assert_eq!(r.values.len(), r.width * r.height);
    }
});
