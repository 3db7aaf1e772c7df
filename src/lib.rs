//! csc3d: shortest flyable 3D CSC paths for a fixed-wing UAV whose minimum turn radius depends on
//! the inclination of the turn's plane, served over HTTP.
//!
//! # Layout
//! - [`model`]: the vehicle and its radius law `r(psi)`, poses, the validated [`model::Problem`].
//! - [`solver`]: the four CSC candidates with verified geometry, and the optimal one. Pure.
//! - [`path`]: evaluating and sampling a built path by arc length. Pure.

pub mod model;
pub mod path;
pub mod solver;
