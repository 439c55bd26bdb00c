//! GeoTIFF reader on arbitrary bytes: an error is fine, a panic is a bug.
#![no_main]
use libfuzzer_sys::fuzz_target;
use swathplan_core::input::raster::{read_raster, RasterOptions};

fuzz_target!(|data: &[u8]| {
    let mut bytes = data.to_vec();
    // Steer most inputs into the TIFF path (either byte order).
    if bytes.len() >= 4 && bytes[0] & 1 == 0 {
        let magic = if bytes[1] & 1 == 0 { b"II*\0" } else { b"MM\0*" };
        bytes[..4].copy_from_slice(magic);
    }
    if let Ok(r) = read_raster(&bytes, &RasterOptions::default()) {
        assert_eq!(r.values.len(), r.width * r.height);
    }
});
