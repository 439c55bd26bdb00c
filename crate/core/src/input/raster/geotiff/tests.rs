use super::*;
use crate::input::raster::{read_raster, RasterOptions};

fn sample_raster() -> Raster {
    let (width, height) = (7, 5);
    let values = (0..width * height)
        .map(|i| {
            if i == 3 {
                f32::NAN
            } else {
                -(i as f32) * 0.25 - 3.5
            }
        })
        .collect();
    Raster {
        width,
        height,
        transform: GeoTransform {
            x0: 586_500.0,
            y0: 4_801_000.0,
            dx: 0.5,
            dy: 0.5,
        },
        epsg: Some(25830),
        values,
    }
}

fn same_values(a: &[f32], b: &[f32]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(x, y)| x.to_bits() == y.to_bits() || (x.is_nan() && y.is_nan()))
}

#[test]
fn f32_round_trip() {
    let r = sample_raster();
    let bytes = write_raster_f32(&r, -9999.0).unwrap();
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    assert_eq!((back.width, back.height), (r.width, r.height));
    assert_eq!(back.transform, r.transform);
    assert_eq!(back.epsg, Some(25830));
    assert!(same_values(&back.values, &r.values));
    assert!(back.values[3].is_nan());
}

#[test]
fn integer_round_trip_and_geographic_keys() {
    let t = GeoTransform {
        x0: -2.0,
        y0: 43.5,
        dx: 0.001,
        dy: 0.001,
    };
    let data: Vec<u16> = (0..12).collect();
    let bytes = write_geotiff(4, 3, &t, Some(4326), &data, Some(0.0)).unwrap();
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    assert_eq!(back.epsg, Some(4326));
    assert_eq!(back.transform, t);
    assert!(back.values[0].is_nan());
    assert_eq!(back.values[11], 11.0);

    let data: Vec<u32> = vec![70_000, 1, 2, 3];
    let bytes = write_geotiff(2, 2, &t, None, &data, None).unwrap();
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    assert_eq!(back.epsg, None);
    assert_eq!(back.values, vec![70_000.0, 1.0, 2.0, 3.0]);
}

#[test]
fn one_by_one_raster() {
    let t = GeoTransform {
        x0: 0.0,
        y0: 1.0,
        dx: 1.0,
        dy: 1.0,
    };
    let bytes = write_geotiff(1, 1, &t, Some(25830), &[42.0f32], None).unwrap();
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    assert_eq!(back.values, vec![42.0]);
    let opts = RasterOptions {
        band: 2,
        ..Default::default()
    };
    assert_eq!(
        read_raster(&bytes, &opts).unwrap_err(),
        RasterError::BandOutOfRange { band: 2, bands: 1 }
    );
}

#[test]
fn writer_refuses_bad_input() {
    let t = GeoTransform {
        x0: 0.0,
        y0: 1.0,
        dx: 1.0,
        dy: 1.0,
    };
    assert!(write_geotiff(2, 2, &t, None, &[1.0f32; 3], None).is_err());
    assert!(write_geotiff(0, 0, &t, None, &[0.0f32; 0], None).is_err());
    let flipped = GeoTransform { dy: -1.0, ..t };
    assert!(write_geotiff(1, 1, &flipped, None, &[1.0f32], None).is_err());
    assert_eq!(
        write_geotiff(1, 1, &t, Some(100_000), &[1.0f32], None).unwrap_err(),
        RasterError::EpsgNotEncodable(100_000)
    );
}

#[test]
fn nodata_formatting_round_trips() {
    for v in [
        -9999.0,
        0.0,
        1e-3,
        f64::from(f32::MIN),
        f64::from(f32::MAX),
        -1e300,
    ] {
        assert_eq!(format_nodata(v).parse::<f64>().unwrap(), v);
    }
    assert!(format_nodata(f64::NAN).parse::<f64>().unwrap().is_nan());
    // f32::MIN nodata on a float32 raster is matched after casting.
    let mut r = sample_raster();
    r.values[0] = f32::NAN;
    let bytes = write_raster_f32(&r, f32::MIN).unwrap();
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    assert!(back.values[0].is_nan() && back.values[3].is_nan());
}

#[test]
fn geokeys_pick_the_right_code() {
    let k = GeoKeys::parse(&[
        1, 1, 0, 3, 1024, 0, 1, 1, 2048, 0, 1, 4258, 3072, 0, 1, 32767,
    ]);
    assert_eq!(
        k.epsg(),
        None,
        "user-defined projected CS must not fall back to its datum"
    );
    let k = GeoKeys::parse(&[1, 1, 0, 1, 3072, 0, 1, 25830]);
    assert_eq!(k.epsg(), Some(25830));
    let k = GeoKeys::parse(&[1, 1, 0, 2, 1024, 0, 1, 2, 2048, 0, 1, 4326]);
    assert_eq!(k.epsg(), Some(4326));
    // Declared more keys than present: no panic.
    let k = GeoKeys::parse(&[1, 1, 0, 9, 3072, 0, 1, 25830, 1]);
    assert_eq!(k.epsg(), Some(25830));
    assert_eq!(GeoKeys::parse(&[1]).epsg(), None);
}

/// Byte offset of a tag's out-of-line data in a little-endian classic
/// TIFF written by our encoder, to make malformed-but-parseable files.
fn tag_data_offset(bytes: &[u8], tag: u16) -> usize {
    let ifd = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
    let n = u16::from_le_bytes(bytes[ifd..ifd + 2].try_into().unwrap()) as usize;
    (0..n)
        .map(|i| ifd + 2 + 12 * i)
        .find(|&e| u16::from_le_bytes(bytes[e..e + 2].try_into().unwrap()) == tag)
        .map(|e| u32::from_le_bytes(bytes[e + 8..e + 12].try_into().unwrap()) as usize)
        .expect("tag present")
}

fn patch_f64_tag(bytes: &mut [u8], tag: u16, values: &[f64]) {
    let off = tag_data_offset(bytes, tag);
    for (k, v) in values.iter().enumerate() {
        bytes[off + 8 * k..off + 8 * k + 8].copy_from_slice(&v.to_le_bytes());
    }
}

#[test]
fn pixel_is_point_is_shifted_half_a_pixel() {
    let r = sample_raster();
    let mut bytes = write_raster_f32(&r, -9999.0).unwrap();
    let off = tag_data_offset(&bytes, 34735);
    let keys: Vec<u16> = (0..20)
        .map(|k| u16::from_le_bytes([bytes[off + 2 * k], bytes[off + 2 * k + 1]]))
        .collect();
    let entry = (1..5).find(|&e| keys[4 * e] == KEY_GT_RASTER_TYPE).unwrap();
    let at = off + 2 * (4 * entry + 3);
    bytes[at..at + 2].copy_from_slice(&RASTER_PIXEL_IS_POINT.to_le_bytes());
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    let t = r.transform;
    assert_eq!(
        back.transform,
        GeoTransform {
            x0: t.x0 - 0.25,
            y0: t.y0 + 0.25,
            ..t
        }
    );
}

#[test]
fn south_up_is_flipped() {
    let r = sample_raster();
    let mut bytes = write_raster_f32(&r, -9999.0).unwrap();
    // Negative y scale: the file's first row is the southern one.
    patch_f64_tag(&mut bytes, 33550, &[0.5, -0.5, 0.0]);
    patch_f64_tag(
        &mut bytes,
        33922,
        &[0.0, 0.0, 0.0, 586_500.0, 4_800_997.5, 0.0],
    );
    let back = read_raster(&bytes, &RasterOptions::default()).unwrap();
    assert_eq!(back.transform, r.transform);
    for row in 0..r.height {
        for col in 0..r.width {
            let (a, b) = (back.get(col, row), r.get(col, r.height - 1 - row));
            assert!(a == b || (a.is_nan() && b.is_nan()));
        }
    }

    let keys = GeoKeys {
        raster_type: Some(RASTER_PIXEL_IS_POINT),
        ..Default::default()
    };
    assert_eq!(keys.raster_type, Some(2));
}

#[test]
fn zero_pixel_size_is_refused() {
    let mut bytes = write_raster_f32(&sample_raster(), -9999.0).unwrap();
    patch_f64_tag(&mut bytes, 33550, &[0.0, 0.5, 0.0]);
    assert!(matches!(
        read_raster(&bytes, &RasterOptions::default()),
        Err(RasterError::BadGeoreference(_))
    ));
}

#[test]
fn no_georeferencing_is_refused() {
    let mut out = Cursor::new(Vec::new());
    TiffEncoder::new(&mut out)
        .unwrap()
        .write_image::<colortype::Gray32Float>(2, 2, &[1.0, 2.0, 3.0, 4.0])
        .unwrap();
    let e = read_raster(out.get_ref(), &RasterOptions::default()).unwrap_err();
    assert_eq!(e, RasterError::NoGeoreference);
    assert!(e.to_string().contains("gdal_edit.py"));
}

#[test]
fn truncations_and_byte_flips_never_panic() {
    let r = sample_raster();
    let files = [
        write_raster_f32(&r, -9999.0).unwrap(),
        write_geotiff(
            3,
            2,
            &r.transform,
            Some(25830),
            &[1u16, 2, 3, 4, 5, 6],
            Some(0.0),
        )
        .unwrap(),
    ];
    let opts = RasterOptions::default();
    for bytes in &files {
        for len in 0..bytes.len() {
            let _ = read_raster(&bytes[..len], &opts);
        }
        // Deterministic xorshift: flip bytes one and two at a time.
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for i in 0..bytes.len() {
            for flip in [0xFFu8, 0x80, 0x01] {
                let mut b = bytes.clone();
                b[i] ^= flip;
                let _ = read_raster(&b, &opts);
            }
        }
        for _ in 0..3000 {
            let mut b = bytes.clone();
            for _ in 0..3 {
                let i = (next() % b.len() as u64) as usize;
                b[i] = next() as u8;
            }
            let _ = read_raster(&b, &opts);
        }
    }
}

#[test]
fn huge_declared_size_is_refused_before_allocating() {
    let r = sample_raster();
    let mut bytes = write_raster_f32(&r, -9999.0).unwrap();
    // Patch ImageWidth/ImageLength (SHORT or LONG inline values).
    let ifd = u32::from_le_bytes(bytes[4..8].try_into().unwrap()) as usize;
    let n = u16::from_le_bytes(bytes[ifd..ifd + 2].try_into().unwrap()) as usize;
    for i in 0..n {
        let e = ifd + 2 + 12 * i;
        let tag = u16::from_le_bytes(bytes[e..e + 2].try_into().unwrap());
        if tag == 256 || tag == 257 {
            bytes[e + 2..e + 4].copy_from_slice(&4u16.to_le_bytes());
            bytes[e + 8..e + 12].copy_from_slice(&100_000u32.to_le_bytes());
        }
    }
    let e = read_raster(&bytes, &RasterOptions::default()).unwrap_err();
    assert!(
        matches!(
            e,
            RasterError::TooLarge { .. } | RasterError::CorruptTiff(_)
        ),
        "{e}"
    );
}
