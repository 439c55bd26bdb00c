//! From a planner's visiting order to sailed legs: the path of runs,
//! transits on safe water, per-leg apertures and the legs themselves.

pub mod aperture;
pub mod crosslines;
pub mod legs;
pub mod lines;
pub mod order;
pub mod path;
pub mod repair;
pub mod runin;
pub mod sorties;
pub mod transit;
