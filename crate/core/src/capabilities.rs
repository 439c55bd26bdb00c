//! What the core offers, as one serialisable value for the adapters: the
//! planners (name, label, description), export formats, S-44 orders,
//! progress stages, the settings errors can name, and every default.
//!
//! The CLI prints it (`swathplan capabilities --json`), the wasm API
//! returns it (`capabilities()`, and `planners()`/`formats()`/`defaults()`
//! from it), the QGIS plugin reads the CLI's. None of them restates a list
//! or a default the core holds. Depends on `config`, `export::bundle`,
//! `pipeline`, `progress` and `report::s44` (their option types and
//! defaults only).

use crate::config::{Banding, PlanConfig, Planner, Setting};
use crate::export::bundle::{BundleOptions, Format};
use crate::pipeline::EvaluateOptions;
use crate::progress::Stage;
use crate::report::s44::{Order, TvuModel};
use serde::Serialize;

/// Everything an adapter needs to build its menus and defaults.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Capabilities {
    /// The core's version (the workspace version).
    pub version: &'static str,
    /// In the order `compare` runs them.
    pub planners: Vec<PlannerInfo>,
    pub formats: Vec<FormatInfo>,
    /// S-44 order names (`--order`, `order`).
    pub orders: Vec<&'static str>,
    /// Progress stage names ([`Stage::as_str`]), in the order a plan runs them.
    pub stages: Vec<&'static str>,
    /// Settings an error can name ([`Setting::id`]) with what they are.
    pub settings: Vec<SettingInfo>,
    pub defaults: Defaults,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlannerInfo {
    /// [`Planner::as_str`]: what `--planner` / `planner` take.
    pub name: &'static str,
    pub label: &'static str,
    pub description: &'static str,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FormatInfo {
    /// [`Format::name`]: what `--format` / `formats` take.
    pub name: &'static str,
    /// The file it is written to.
    pub file: &'static str,
}

#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SettingInfo {
    pub id: &'static str,
    pub noun: &'static str,
}

/// The default of every setting, keyed by [`Setting::id`] where there is one.
/// Options without a default (heading, transit speed, longest leg, depth
/// breaks, S-44 order, the fixed aperture of a fixed-angle head, the launch
/// point, the first line and the resume leg) are
/// absent: they are unset by default.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Defaults {
    pub planner: &'static str,
    pub resolution_m: f64,
    pub beams: u32,
    pub aperture_min_deg: f64,
    pub aperture_max_deg: f64,
    pub draft_m: f64,
    pub tide_m: f64,
    pub speed_ms: f64,
    /// The sonar's top ping rate, Hz (survey legs slow to keep the
    /// along-track spacing).
    pub ping_rate_max_hz: f64,
    /// Sound speed in water, m/s.
    pub sound_speed_ms: f64,
    pub min_depth_m: f64,
    /// Distance kept from land, nodata and no-go areas.
    pub clearance_m: f64,
    /// Straight run before and after each survey line, metres (0 = none).
    pub run_in_m: f64,
    pub run_out_m: f64,
    /// Crossline length, % of the main scheme (0 = no crosslines).
    pub crosslines_pct: f64,
    /// Share of the sortie endurance kept back, % (`--reserve`).
    pub reserve_pct: f64,
    /// Vessels sharing the survey (`--vessels`).
    pub vessels: u32,
    /// Growth of every no-go area, metres ([`crate::config::AVOID_BUFFER_M`]).
    pub avoid_buffer_m: f64,
    /// Equal-width depth bands when no breaks are given.
    pub bands: usize,
    pub face_factor: f64,
    pub min_region_faces: usize,
    pub max_faces: usize,
    pub tree: crate::config::TreeKind,
    pub aperture_per: crate::config::AperturePer,
    pub min_leg_m: f64,
    pub depth_quantile: f64,
    pub overlap: f64,
    pub turn_radius_m: f64,
    pub beam_mode: crate::coverage::BeamMode,
    pub track_error_m: f64,
    pub seed: u64,
    /// Simulate individual soundings.
    pub sounding: bool,
    pub tvu_fixed_m: f64,
    pub tvu_range_fraction: f64,
    pub tvu_angle_deg: f64,
    pub formats: Vec<&'static str>,
    pub max_waypoints: usize,
    /// Raster band, 1-based.
    pub band: usize,
    /// Raster value convention.
    pub values: crate::input::depth::ValueConvention,
    /// The plan sailed in its own order (`reverse` off).
    pub reverse: bool,
    /// Lanes of bf/mdbf in nearest-end order (`skip_lanes` off).
    pub skip_lanes: bool,
}

impl Default for Defaults {
    fn default() -> Self {
        let c = PlanConfig::default();
        let e = EvaluateOptions::default();
        let t = TvuModel::default();
        let b = BundleOptions::default();
        Defaults {
            reverse: c.reverse,
            skip_lanes: c.skip_lanes,
            planner: c.planner.as_str(),
            resolution_m: c.sensor.resolution_m,
            beams: c.sensor.beams,
            aperture_min_deg: c.sensor.aperture.limits().0,
            aperture_max_deg: c.sensor.aperture.limits().1,
            draft_m: c.draft_m,
            tide_m: c.tide_m,
            speed_ms: c.speed_ms,
            ping_rate_max_hz: c.ping_rate_max_hz,
            sound_speed_ms: c.sound_speed_ms,
            min_depth_m: c.min_depth_m,
            clearance_m: c.clearance_m,
            run_in_m: c.run_in_m,
            run_out_m: c.run_out_m,
            crosslines_pct: c.crosslines_pct,
            reserve_pct: c.reserve_pct,
            vessels: c.vessels,
            avoid_buffer_m: crate::config::AVOID_BUFFER_M,
            bands: match c.banding {
                Banding::Equal(k) => k,
                _ => unreachable!("the default banding is equal-width bands"),
            },
            face_factor: c.face_factor,
            min_region_faces: c.min_region_faces,
            max_faces: c.max_faces,
            tree: c.tree,
            aperture_per: c.aperture_per,
            min_leg_m: c.min_leg_m,
            depth_quantile: c.depth_quantile,
            overlap: c.overlap,
            turn_radius_m: c.turn_radius_m,
            beam_mode: e.beam_mode,
            track_error_m: e.track_error_m,
            seed: e.seed,
            sounding: e.sounding,
            tvu_fixed_m: t.fixed_m,
            tvu_range_fraction: t.range_fraction,
            tvu_angle_deg: t.angle_deg,
            formats: b.formats.iter().map(|f| f.name()).collect(),
            max_waypoints: b.max_waypoints,
            band: crate::input::raster::RasterOptions::default().band,
            values: crate::input::depth::ValueConvention::default(),
        }
    }
}

/// The one description of what the core offers.
pub fn capabilities() -> Capabilities {
    Capabilities {
        version: env!("CARGO_PKG_VERSION"),
        planners: Planner::ALL
            .iter()
            .map(|&p| PlannerInfo {
                name: p.as_str(),
                label: p.label(),
                description: p.description(),
            })
            .collect(),
        formats: Format::ALL
            .iter()
            .map(|&f| FormatInfo {
                name: f.name(),
                file: f.file_name(),
            })
            .collect(),
        orders: Order::ALL.iter().map(|o| o.as_str()).collect(),
        stages: Stage::ALL.iter().map(|s| s.as_str()).collect(),
        settings: Setting::ALL
            .iter()
            .map(|&s| SettingInfo {
                id: s.id(),
                noun: s.noun(),
            })
            .collect(),
        defaults: Defaults::default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lists_every_planner_format_and_stage() {
        let c = capabilities();
        assert_eq!(c.planners.len(), Planner::ALL.len());
        assert_eq!(c.formats.len(), Format::ALL.len());
        assert_eq!(c.stages.len(), Stage::ALL.len());
        assert!(c.planners.iter().any(|p| p.name == c.defaults.planner));
        for p in &c.planners {
            assert_eq!(p.name.parse::<Planner>().unwrap().as_str(), p.name);
        }
        let v = serde_json::to_value(&c).unwrap();
        assert_eq!(v["defaults"]["tree"], "bfs");
        assert_eq!(v["defaults"]["values"], "auto");
        assert_eq!(v["defaults"]["beam_mode"], "equiangular");
        assert_eq!(v["stages"][0], "mesh");
    }

    /// Every setting id with a default is a key of `defaults`.
    #[test]
    fn setting_ids_key_the_defaults() {
        let v = serde_json::to_value(Defaults::default()).unwrap();
        for s in Setting::ALL {
            let unset = matches!(
                s,
                Setting::TransitSpeed
                    | Setting::DepthBreaks
                    | Setting::Heading
                    | Setting::Aperture
                    | Setting::Start
                    | Setting::FirstLine
                    | Setting::ResumeFrom
                    | Setting::Endurance
                    | Setting::EnduranceKm
                    | Setting::Launch
            );
            assert_eq!(v.get(s.id()).is_some(), !unset, "{}", s.id());
        }
    }
}
