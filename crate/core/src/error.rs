//! The top-level error: every stage's error folded into one enum, each
//! tagged with the input it concerns so adapters can name the file.

use crate::config::ConfigError;
use crate::input::crs::CrsError;
use crate::input::depth::DepthError;
use crate::input::raster::RasterError;
use crate::input::roi::RoiError;
use crate::planners::PlanError;
use thiserror::Error;

/// Which input an error is about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Input {
    Dem,
    Roi,
    Settings,
    Plan,
    /// A line plan given to `evaluate`.
    Lines,
    /// An avoid (no-go areas) file.
    Avoid,
}

#[derive(Debug, Error)]
pub enum Error {
    #[error("{0}")]
    Raster(#[from] RasterError),
    #[error("{0}")]
    Depth(#[from] DepthError),
    #[error("{0}")]
    DemCrs(CrsError),
    #[error("{0}")]
    Roi(#[from] RoiError),
    #[error("{0}")]
    Plan(#[from] PlanError),
    #[error("{0}")]
    Coverage(#[from] crate::coverage::CoverageError),
    #[error("{0}")]
    Lines(#[from] crate::route::lines::LinesError),
    #[error("{source}")]
    Avoid {
        file: String,
        source: crate::input::avoid::AvoidError,
    },
    #[error("start point: {0}")]
    Start(String),
    #[error("{0}")]
    Settings(String),
}

impl Error {
    /// The input the user should look at.
    pub fn input(&self) -> Input {
        match self {
            Error::Raster(_) | Error::Depth(_) | Error::DemCrs(_) => Input::Dem,
            Error::Roi(_) => Input::Roi,
            Error::Avoid { .. } => Input::Avoid,
            Error::Lines(_) => Input::Lines,
            Error::Plan(PlanError::Config(_)) | Error::Start(_) | Error::Settings(_) => {
                Input::Settings
            }
            Error::Plan(PlanError::Mesh(_) | PlanError::NoSurveyLine { .. }) => Input::Roi,
            Error::Plan(_) | Error::Coverage(_) => Input::Plan,
        }
    }

    /// Bad input (exit code 2) rather than cancellation or an internal fault.
    pub fn is_user_error(&self) -> bool {
        !matches!(
            self,
            Error::Plan(PlanError::Cancelled | PlanError::Invariant { .. })
                | Error::Coverage(crate::coverage::CoverageError::Cancelled)
        )
    }

    /// The one-line message every adapter shows: prefixed with the name of
    /// the input it concerns (`dem` and `roi` are file names; without an
    /// ROI the data footprint of the raster is meant).
    pub fn located(&self, dem: &str, roi: Option<&str>) -> String {
        match self.input() {
            Input::Dem => format!("{dem}: {self}"),
            Input::Roi => match roi {
                Some(r) => format!("{r}: {self}"),
                None => format!("{dem} (data footprint): {self}"),
            },
            Input::Avoid => match self {
                Error::Avoid { file, .. } => format!("{file}: {self}"),
                _ => self.to_string(),
            },
            _ => self.to_string(),
        }
    }

    /// The setting at fault, when the error is a setting's: adapters
    /// render it with [`ConfigError::message`] in their own names.
    pub fn config_error(&self) -> Option<&ConfigError> {
        match self {
            Error::Plan(PlanError::Config(c)) => Some(c),
            _ => None,
        }
    }

    pub fn is_cancelled(&self) -> bool {
        matches!(
            self,
            Error::Plan(PlanError::Cancelled)
                | Error::Coverage(crate::coverage::CoverageError::Cancelled)
        )
    }
}
