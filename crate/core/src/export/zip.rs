//! A minimal zip writer (PKWARE APPNOTE 6.3): deflated members, no
//! directories, no zip64, a fixed timestamp so identical inputs give
//! identical archives.
//!
//! Written by hand over `flate2` (its pure-Rust miniz_oxide backend) and
//! `crc32fast`, both already in the dependency tree through `tiff`: the `zip`
//! crate would add a dozen crates for what is ~100 lines here, and it builds
//! for wasm32 because those two do.

use super::ExportError;
use std::io::Write;

/// DOS date/time of 1 January 2024, 00:00 (the files have no real mtime).
const DOS_TIME: u16 = 0;
const DOS_DATE: u16 = ((2024 - 1980) << 9) | (1 << 5) | 1;

/// Zips `files` (name, bytes), deflating each.
///
/// ```
/// let z = swathplan_core::export::zip::zip(&[("a.txt".into(), b"hello".to_vec())]).unwrap();
/// assert_eq!(&z[..4], b"PK\x03\x04");
/// ```
pub fn zip(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>, ExportError> {
    let too_big = || ExportError::Encode {
        format: "zip",
        reason: "a member or the archive exceeds 4 GB (zip64 is not supported)".into(),
    };
    let mut out = Vec::new();
    let mut central = Vec::new();
    for (name, data) in files {
        let mut enc = flate2::write::DeflateEncoder::new(Vec::new(), flate2::Compression::best());
        enc.write_all(data).map_err(|e| ExportError::Encode {
            format: "zip",
            reason: e.to_string(),
        })?;
        let packed = enc.finish().map_err(|e| ExportError::Encode {
            format: "zip",
            reason: e.to_string(),
        })?;
        let (method, body): (u16, &[u8]) = if packed.len() < data.len() {
            (8, &packed)
        } else {
            (0, data)
        };
        let crc = crc32fast::hash(data);
        let offset = u32::try_from(out.len()).map_err(|_| too_big())?;
        let csize = u32::try_from(body.len()).map_err(|_| too_big())?;
        let usize_ = u32::try_from(data.len()).map_err(|_| too_big())?;
        let nlen = u16::try_from(name.len()).map_err(|_| too_big())?;
        // Local file header.
        out.extend_from_slice(&0x0403_4b50u32.to_le_bytes());
        for v in [20u16, 0x0800, method, DOS_TIME, DOS_DATE] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        for v in [crc, csize, usize_] {
            out.extend_from_slice(&v.to_le_bytes());
        }
        out.extend_from_slice(&nlen.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out.extend_from_slice(name.as_bytes());
        out.extend_from_slice(body);
        // Central directory entry (flag 0x0800: names are UTF-8).
        central.extend_from_slice(&0x0201_4b50u32.to_le_bytes());
        for v in [20u16, 20, 0x0800, method, DOS_TIME, DOS_DATE] {
            central.extend_from_slice(&v.to_le_bytes());
        }
        for v in [crc, csize, usize_] {
            central.extend_from_slice(&v.to_le_bytes());
        }
        for v in [nlen, 0, 0, 0, 0] {
            central.extend_from_slice(&v.to_le_bytes());
        }
        central.extend_from_slice(&0u32.to_le_bytes());
        central.extend_from_slice(&offset.to_le_bytes());
        central.extend_from_slice(name.as_bytes());
    }
    let cd_offset = u32::try_from(out.len()).map_err(|_| too_big())?;
    let cd_size = u32::try_from(central.len()).map_err(|_| too_big())?;
    let n = u16::try_from(files.len()).map_err(|_| too_big())?;
    out.extend_from_slice(&central);
    out.extend_from_slice(&0x0605_4b50u32.to_le_bytes());
    for v in [0u16, 0, n, n] {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&cd_size.to_le_bytes());
    out.extend_from_slice(&cd_offset.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Reads the archive back with flate2 (an independent inflater).
    fn unzip(z: &[u8]) -> Vec<(String, Vec<u8>)> {
        use std::io::Read;
        let u16_at = |i: usize| u16::from_le_bytes([z[i], z[i + 1]]) as usize;
        let u32_at = |i: usize| u32::from_le_bytes(z[i..i + 4].try_into().unwrap()) as usize;
        let eocd = z.len() - 22;
        assert_eq!(u32_at(eocd), 0x0605_4b50);
        let (n, mut p) = (u16_at(eocd + 10), u32_at(eocd + 16));
        let mut out = Vec::new();
        for _ in 0..n {
            assert_eq!(u32_at(p), 0x0201_4b50);
            let (method, crc) = (u16_at(p + 10), u32_at(p + 16));
            let (csize, usize_) = (u32_at(p + 20), u32_at(p + 24));
            let nlen = u16_at(p + 28);
            let name = String::from_utf8(z[p + 46..p + 46 + nlen].to_vec()).unwrap();
            let lh = u32_at(p + 42);
            let start = lh + 30 + u16_at(lh + 26) + u16_at(lh + 28);
            let body = &z[start..start + csize];
            let data = if method == 8 {
                let mut d = Vec::new();
                flate2::read::DeflateDecoder::new(body)
                    .read_to_end(&mut d)
                    .unwrap();
                d
            } else {
                body.to_vec()
            };
            assert_eq!(data.len(), usize_);
            assert_eq!(crc32fast::hash(&data) as usize, crc);
            out.push((name, data));
            p += 46 + nlen;
        }
        out
    }

    #[test]
    fn round_trips_stored_and_deflated_members() {
        let files = vec![
            ("tiny.cpg".to_string(), b"UTF-8".to_vec()),
            ("big.txt".to_string(), b"PTS 1.00 2.00\n".repeat(500)),
            ("empty".to_string(), Vec::new()),
        ];
        let z = zip(&files).unwrap();
        assert!(z.len() < 1000, "the repetitive member is deflated");
        assert_eq!(unzip(&z), files);
        assert_eq!(z, zip(&files).unwrap(), "deterministic");
    }
}
