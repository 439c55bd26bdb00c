//! What a plan is judged by: the summary, IHO S-44 compliance and the
//! lower bound of path length.

pub mod ideal;
pub mod s44;
pub mod summary;
