//! The zip container for the browser's shapefile download, written with the
//! `zip` crate: deflated members (level 9), no directories, and every field
//! that could vary pinned (timestamp, "made by" system, permissions) so
//! identical inputs give identical archives on every target.

use super::ExportError;
use std::io::{Cursor, Write};

/// Zips `files` (name, bytes), deflating each.
///
/// ```
/// let z = swathplan_core::export::zip::zip(&[("a.txt".into(), b"hello".to_vec())]).unwrap();
/// assert_eq!(&z[..4], b"PK\x03\x04");
/// ```
pub fn zip(files: &[(String, Vec<u8>)]) -> Result<Vec<u8>, ExportError> {
    let fail = |e: &dyn std::fmt::Display| ExportError::Encode {
        format: "zip",
        reason: e.to_string(),
    };
    // 1 January 2024, 00:00: the members have no real mtime.
    let when = ::zip::DateTime::from_date_and_time(2024, 1, 1, 0, 0, 0).map_err(|e| fail(&e))?;
    let options = ::zip::write::SimpleFileOptions::default()
        .compression_method(::zip::CompressionMethod::Deflated)
        .compression_level(Some(9))
        .last_modified_time(when)
        .system(::zip::System::Unix)
        .unix_permissions(0o644);
    let mut w = ::zip::ZipWriter::new(Cursor::new(Vec::new()));
    for (name, data) in files {
        w.start_file(name.as_str(), options).map_err(|e| fail(&e))?;
        w.write_all(data).map_err(|e| fail(&e))?;
    }
    Ok(w.finish().map_err(|e| fail(&e))?.into_inner())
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
            p += 46 + nlen + u16_at(p + 30) + u16_at(p + 32);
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
