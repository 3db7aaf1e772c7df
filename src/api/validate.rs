//! The request validator: DTOs become domain types here, and only here (parse, don't validate).
//!
//! Every problem with a request is reported with a JSON Pointer to the offending field; all field
//! problems are collected before the existence check `|Xf - X0| > 4 r_v`, which needs them all.

use nalgebra::Vector3;

use super::dto::{FieldError, PlanRequest, PoseDto, VehicleDto};
use super::error::ApiError;
use crate::model::{End, ModelError, Pose, Problem, STANDARD_GRAVITY, Vehicle};

/// A validated planning request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanInput {
    /// The problem for the solver.
    pub problem: Problem,
    /// Sampling step in metres, if samples were asked for (finite, > 0).
    pub sample_step: Option<f64>,
}

impl TryFrom<PlanRequest> for PlanInput {
    type Error = ApiError;

    fn try_from(req: PlanRequest) -> Result<Self, ApiError> {
        let mut errors = Vec::new();
        let start = pose(&req.start, "/start", &mut errors);
        let goal = pose(&req.goal, "/goal", &mut errors);
        let vehicle = vehicle(&req.vehicle, &mut errors);
        let sample_step = match req.sample_step {
            Some(step) if !(step.is_finite() && step > 0.0) => {
                errors.push(FieldError {
                    pointer: "/sample_step".into(),
                    detail: format!("sample_step must be a finite number of metres > 0, got {step}"),
                });
                None
            }
            step => step,
        };
        let (Some(start), Some(goal), Some(vehicle)) = (start, goal, vehicle) else {
            return Err(ApiError::Invalid(errors));
        };
        if !errors.is_empty() {
            return Err(ApiError::Invalid(errors));
        }
        let problem = Problem::new(start, goal, vehicle).map_err(|e| match e {
            ModelError::TooClose { distance, min_distance } => {
                ApiError::InfeasibleDistance { distance, min_distance }
            }
            ModelError::OutOfRange { end: End::Start, .. } => {
                ApiError::field("/start/position", e.to_string())
            }
            other => ApiError::field("/goal/position", other.to_string()),
        })?;
        Ok(Self { problem, sample_step })
    }
}

fn pose(dto: &PoseDto, at: &str, errors: &mut Vec<FieldError>) -> Option<Pose> {
    let position = Vector3::from(dto.position.0);
    let direction = Vector3::from(dto.direction.0);
    match Pose::new(position, direction) {
        Ok(p) => Some(p),
        Err(ModelError::Position) => {
            errors.push(FieldError {
                pointer: format!("{at}/position"),
                detail: "position must be three finite numbers (metres)".into(),
            });
            None
        }
        Err(e) => {
            errors.push(FieldError {
                pointer: format!("{at}/direction"),
                detail: match e {
                    ModelError::Direction(norm) if norm.is_nan() => {
                        "direction must be three finite numbers".to_owned()
                    }
                    other => format!("{other} (any such vector is normalised)"),
                },
            });
            None
        }
    }
}

fn vehicle(dto: &VehicleDto, errors: &mut Vec<FieldError>) -> Option<Vehicle> {
    let performance = dto.airspeed.is_some() || dto.max_load_factor.is_some() || dto.gravity.is_some();
    let radii = dto.horizontal_turn_radius.is_some() || dto.vertical_turn_radius.is_some();
    let mut missing = |field: &str, form: &str| {
        errors.push(FieldError {
            pointer: format!("/vehicle/{field}"),
            detail: format!("`{field}` is required in the {form} form of the vehicle"),
        });
    };
    let result = match (performance, radii) {
        (true, true) | (false, false) => {
            errors.push(FieldError {
                pointer: "/vehicle".into(),
                detail: "give the vehicle either as {airspeed, max_load_factor, gravity?} or as \
                         {horizontal_turn_radius, vertical_turn_radius}, not both and not neither"
                    .into(),
            });
            return None;
        }
        (true, false) => {
            let (Some(va), Some(eta)) = (dto.airspeed, dto.max_load_factor) else {
                if dto.airspeed.is_none() {
                    missing("airspeed", "performance");
                }
                if dto.max_load_factor.is_none() {
                    missing("max_load_factor", "performance");
                }
                return None;
            };
            Vehicle::from_performance(va, eta, dto.gravity.unwrap_or(STANDARD_GRAVITY))
        }
        (false, true) => {
            let (Some(rh), Some(rv)) = (dto.horizontal_turn_radius, dto.vertical_turn_radius) else {
                if dto.horizontal_turn_radius.is_none() {
                    missing("horizontal_turn_radius", "radii");
                }
                if dto.vertical_turn_radius.is_none() {
                    missing("vertical_turn_radius", "radii");
                }
                return None;
            };
            Vehicle::from_radii(rh, rv)
        }
    };
    result
        .map_err(|e| {
            let pointer = match &e {
                ModelError::Airspeed(_) => "/vehicle/airspeed",
                ModelError::LoadFactor(_) => "/vehicle/max_load_factor",
                ModelError::Gravity(_) => "/vehicle/gravity",
                // r_h must be positive; given that, it is r_v that fails to exceed it.
                ModelError::Radii { horizontal, .. } if !(horizontal.is_finite() && *horizontal > 0.0) => {
                    "/vehicle/horizontal_turn_radius"
                }
                ModelError::Radii { .. } => "/vehicle/vertical_turn_radius",
                _ => "/vehicle",
            };
            errors.push(FieldError { pointer: pointer.into(), detail: e.to_string() });
        })
        .ok()
}
