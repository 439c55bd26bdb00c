//! `scene`: writes a synthetic test seabed.

use crate::args::{SceneArg, SceneArgs};
use crate::failure::Failure;
use crate::io::write_atomic;

pub fn run_scene(a: &SceneArgs) -> Result<(), Failure> {
    use swathplan_core::input::scene::{scene, SceneKind};
    let kind = match a.kind {
        SceneArg::Saddle => SceneKind::Saddle,
        SceneArg::Shaft => SceneKind::Shaft,
        SceneArg::Harbour => SceneKind::Harbour,
    };
    let s = scene(kind, a.scale, a.cell).map_err(|e| Failure::input(e.to_string()))?;
    let tif = swathplan_core::input::raster::write_raster_f32(&s.raster, -9999.0)
        .map_err(|e| Failure::internal(e.to_string()))?;
    let dir = a
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(std::path::Path::new("."));
    let name = a
        .out
        .file_name()
        .ok_or_else(|| Failure::input(format!("{}: --out must name a file", a.out.display())))?
        .to_string_lossy()
        .into_owned();
    let mut files = vec![(name, tif)];
    let mut roi_dir = None;
    if let Some(r) = &a.roi_out {
        let crs =
            swathplan_core::input::crs::Crs::from_epsg(swathplan_core::input::scene::SCENE_EPSG)
                .map_err(|e| Failure::internal(e.to_string()))?;
        let gj = swathplan_core::export::geojson::polygons_geojson(
            &geo::MultiPolygon(vec![s.roi.clone()]),
            &crs,
        )
        .map_err(|e| Failure::internal(e.to_string()))?;
        let rname = r
            .file_name()
            .ok_or_else(|| Failure::input(format!("{}: --roi-out must name a file", r.display())))?
            .to_string_lossy()
            .into_owned();
        let rdir = r
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(std::path::Path::new("."))
            .to_path_buf();
        if rdir == dir {
            files.push((rname, gj.to_string().into_bytes()));
        } else {
            roi_dir = Some((rdir, rname, gj.to_string().into_bytes()));
        }
    }
    write_atomic(dir, &files)?;
    if let Some((d, n, b)) = roi_dir {
        write_atomic(&d, &[(n, b)])?;
    }
    let (lo, hi) = s
        .raster
        .values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f32::MAX, f32::MIN), |(a, b), &v| (a.min(-v), b.max(-v)));
    eprintln!(
        "{}: {} scene, {}×{} cells of {} m in EPSG:{}, depth {:.2}–{:.2} m; suggested bands: {}",
        a.out.display(),
        kind.as_str(),
        s.raster.width,
        s.raster.height,
        s.raster.transform.dx,
        swathplan_core::input::scene::SCENE_EPSG,
        lo,
        hi,
        match s.bands {
            Some(k) => format!("--bands {k}"),
            None => format!(
                "--depth-breaks {}",
                s.depth_breaks_m
                    .iter()
                    .map(|b| b.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            ),
        }
    );
    Ok(())
}
