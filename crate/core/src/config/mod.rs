//! Settings: the sensor physics and every planning option.

pub mod sensor;
