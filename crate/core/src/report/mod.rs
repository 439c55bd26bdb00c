//! What a plan is judged by: the summary and IHO S-44 compliance.

pub mod s44;
pub mod summary;
