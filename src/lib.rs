//! csc3d: shortest flyable 3D CSC paths for a fixed-wing UAV whose minimum turn radius depends on
//! the inclination of the turn's plane, served over HTTP.
//!
//! # Layout
//! - [`model`]: the vehicle and its radius law `r(psi)`, poses, the validated [`model::Problem`]. Pure.
//! - [`solver`]: the four CSC candidates with verified geometry, and the optimal one. Pure.
//! - [`path`]: evaluating and sampling a built path by arc length. Pure.
//! - [`mission`]: routes through waypoints (free directions chosen) and pair-cost tables, composed
//!   of plans. Pure, parallel with rayon, stopped by a [`deadline::Deadline`].
//! - [`deadline`]: when long work must stop. Pure.
//! - [`export`]: WGS-84 coordinates and the writers of GeoJSON, KML, QGroundControl plans, WPL
//!   and CSV, from domain tracks. Pure.
//! - [`compute`]: the pool of compute threads that handlers hand heavy work to, with admission
//!   control and cancellation.
//! - [`lifecycle`]: readiness and the requests in flight, shared by the server and the handlers.
//! - [`problem`]: the RFC 9457 problem document, and the problems the connection layer answers
//!   itself.
//! - [`server`]: the accept loop: connection cap, header size and time limits, readiness and a
//!   shutdown bounded by its grace period.
//! - [`api`]: axum routes, DTOs, the request validator (DTO -> domain), errors as problem+json.
//! - [`openapi`]: the fixed parts of the OpenAPI document; the rest comes from the routes.
//!
//! Data flows one way: request -> DTO -> [`api::validate::PlanInput`] -> [`solver::plan_until`]
//! -> [`solver::Plan`] -> response bytes, on the thread that received a plain plan and on the
//! [`compute::ComputePool`]'s plan lane for one with samples or an export;
//! for missions, request -> DTO -> [`mission::Mission`] -> the pool's mission lane running
//! [`mission::route`] or [`mission::table`] -> response bytes.

pub mod api;
pub mod compute;
pub mod deadline;
pub mod export;
pub mod lifecycle;
pub mod mission;
pub mod model;
pub mod openapi;
pub mod path;
pub mod problem;
pub mod server;
pub mod solver;
