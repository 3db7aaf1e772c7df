//! The request validator: DTOs become domain types here, and only here (parse, don't validate).
//!
//! Every problem with a request is reported with a JSON Pointer to the offending field; all field
//! problems are collected before the existence check `|Xf - X0| > 4 r_v`, which needs them all.

use nalgebra::Vector3;

use super::dto::{
    AltitudeLimitsDto, ClimbLimitsDto, DirectionFrameDto, FieldError, OriginDto, PlanRequest, PoseDto,
    RouteRequest, TableRequest, TripEndDto, TripRequest, TripStartDto, Vec3, VehicleDto, WaypointDto,
};
use super::error::ApiError;
use crate::mission::{Mission, TripShape, Waypoint};
use crate::model::{
    AltitudeLimits, ClimbLimits, End, FlightLimits, MAX_COORDINATE, ModelError, Origin, Pose, Problem,
    STANDARD_GRAVITY, Vehicle, Wind, out_of_range, unit_direction,
};

/// A validated planning request.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlanInput {
    /// The problem for the solver.
    pub problem: Problem,
    /// Sampling step in metres, if samples were asked for (finite, > 0).
    pub sample_step: Option<f64>,
    /// The airspeed when the request gave it (m/s), for time along paths.
    pub airspeed: Option<f64>,
    /// The climb-angle and altitude limits given (none set when the request gave none).
    pub limits: FlightLimits,
    /// What the request says about exports: origin and chord tolerance.
    pub export: ExportInput,
    /// Whether every distinct verified root of each type was asked for.
    pub all_roots: bool,
    /// The wind, when the request gave one that is not zero.
    pub wind: Option<Wind>,
}

/// Default `chord_tolerance`, metres.
pub const DEFAULT_CHORD_TOLERANCE: f64 = 5.0;

/// A request's export settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ExportInput {
    /// The WGS-84 origin of the local frame, if given.
    pub origin: Option<Origin>,
    /// Metres a straight line between exported points may stray from an arc.
    pub chord_tolerance: f64,
}

fn export_input(
    origin: Option<OriginDto>,
    tolerance: Option<f64>,
    errors: &mut Vec<FieldError>,
) -> ExportInput {
    let origin = origin.and_then(|o| {
        Origin::new(o.latitude, o.longitude, o.altitude)
            .map_err(|e| errors.push(FieldError { pointer: "/origin".into(), detail: e.to_string() }))
            .ok()
    });
    let chord_tolerance = match tolerance {
        None => DEFAULT_CHORD_TOLERANCE,
        Some(t) if t.is_finite() && t > 0.0 => t,
        Some(t) => {
            errors.push(FieldError {
                pointer: "/chord_tolerance".into(),
                detail: format!("chord_tolerance must be a finite number of metres > 0, got {t}"),
            });
            DEFAULT_CHORD_TOLERANCE
        }
    };
    ExportInput { origin, chord_tolerance }
}

impl TryFrom<PlanRequest> for PlanInput {
    type Error = ApiError;

    fn try_from(req: PlanRequest) -> Result<Self, ApiError> {
        let mut errors = Vec::new();
        let start = pose(&req.start, "/start", &mut errors);
        let goal = pose(&req.goal, "/goal", &mut errors);
        let vehicle = vehicle(&req.vehicle, &mut errors);
        let sample_step = sample_step(req.sample_step, &mut errors);
        let limits = flight_limits(req.climb_angle_limits, req.altitude_limits, &mut errors);
        let export = export_input(req.origin, req.chord_tolerance, &mut errors);
        let wind = wind(req.wind.as_ref(), known_airspeed(&req.vehicle), &mut errors);
        if wind.is_some_and(|w| w.is_some()) && req.all_roots {
            errors.push(FieldError {
                pointer: "/all_roots".into(),
                detail: "all_roots is not available in a wind".into(),
            });
        }
        let (Some(mut start), Some(mut goal), Some(vehicle), Some(limits), Some(wind)) =
            (start, goal, vehicle, limits, wind)
        else {
            return Err(ApiError::Invalid(errors));
        };
        if !errors.is_empty() {
            return Err(ApiError::Invalid(errors));
        }
        // Ground courses become the air directions that fly them.
        if let (true, Some(w)) = (ground_frame(req.direction_frame, wind), wind) {
            start.direction = w.air_direction(&start.direction);
            goal.direction = w.air_direction(&goal.direction);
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
        Ok(Self {
            problem,
            sample_step,
            airspeed: known_airspeed(&req.vehicle),
            limits,
            export,
            all_roots: req.all_roots,
            wind,
        })
    }
}

/// A validated route request.
#[derive(Debug, Clone, PartialEq)]
pub struct RouteInput {
    /// The waypoints and the vehicle, every leg feasible whatever its directions.
    pub mission: Mission,
    /// Sampling step in metres, if samples were asked for (finite, > 0).
    pub sample_step: Option<f64>,
    /// The airspeed when the request gave it (m/s), for time along the route.
    pub airspeed: Option<f64>,
    /// What the request says about exports.
    pub export: ExportInput,
    /// Whether the request's directions, and so the response's, are ground courses (in a wind).
    pub ground_directions: bool,
}

impl RouteInput {
    /// The wind the route is flown through.
    pub fn wind(&self) -> Option<Wind> {
        self.mission.wind()
    }
}

/// What routes and trips share: their points and their optional fields, taken from either
/// request.
struct MissionFields<'a> {
    /// The points, and where they are in the request (`/waypoints`, `/targets`).
    points: &'a [WaypointDto],
    at: &'static str,
    /// How a count error names them: "a route needs 2 to N waypoints".
    needs: &'static str,
    max: usize,
    vehicle: &'a VehicleDto,
    sample_step: Option<f64>,
    climb_angle_limits: Option<ClimbLimitsDto>,
    altitude_limits: Option<AltitudeLimitsDto>,
    origin: Option<OriginDto>,
    chord_tolerance: Option<f64>,
    wind: Option<&'a Vec3>,
    direction_frame: Option<DirectionFrameDto>,
}

/// [`MissionFields`] validated: the points with their directions in the air frame.
struct ParsedMission {
    points: Vec<Waypoint>,
    vehicle: Vehicle,
    limits: FlightLimits,
    wind: Option<Wind>,
    sample_step: Option<f64>,
    airspeed: Option<f64>,
    export: ExportInput,
    ground_directions: bool,
}

/// Validates the fields routes and trips share, collecting every field error.
fn parse_mission(f: MissionFields) -> Result<ParsedMission, ApiError> {
    let mut errors = Vec::new();
    let count = f.points.len();
    if !(2..=f.max).contains(&count) {
        errors.push(FieldError {
            pointer: f.at.into(),
            detail: format!("{} 2 to {}, got {count}", f.needs, f.max),
        });
    }
    let points: Vec<Option<Waypoint>> = f
        .points
        .iter()
        .enumerate()
        .map(|(i, w)| {
            let at = format!("{}/{i}", f.at);
            let position = position(&w.position, &at, &mut errors);
            let direction = match &w.direction {
                Some(d) => direction(d, &at, &mut errors).map(Some),
                None => Some(None),
            };
            Some(Waypoint { position: position?, direction: direction? })
        })
        .collect();
    let vehicle = vehicle(f.vehicle, &mut errors);
    let sample_step = sample_step(f.sample_step, &mut errors);
    let limits = flight_limits(f.climb_angle_limits, f.altitude_limits, &mut errors);
    let export = export_input(f.origin, f.chord_tolerance, &mut errors);
    let airspeed = known_airspeed(f.vehicle);
    let wind = wind(f.wind, airspeed, &mut errors);
    let (Some(mut points), Some(vehicle), Some(limits), Some(wind), true) =
        (points.into_iter().collect::<Option<Vec<_>>>(), vehicle, limits, wind, errors.is_empty())
    else {
        return Err(ApiError::Invalid(errors));
    };
    let ground_directions = ground_frame(f.direction_frame, wind);
    if let (true, Some(w)) = (ground_directions, wind) {
        for point in &mut points {
            point.direction = point.direction.map(|d| w.air_direction(&d));
        }
    }
    Ok(ParsedMission { points, vehicle, limits, wind, sample_step, airspeed, export, ground_directions })
}

/// Validates a route request with at most `max_waypoints` waypoints.
///
/// # Errors
/// [`ApiError::Invalid`] with every offending field: the waypoint count (`/waypoints`), each bad
/// position or direction, the vehicle, `sample_step`, and each consecutive pair no farther apart
/// than `4 r_v` (or beyond `1e7 r_v`) at the second waypoint's `position`.
pub fn route_input(req: RouteRequest, max_waypoints: usize) -> Result<RouteInput, ApiError> {
    let parsed = parse_mission(MissionFields {
        points: &req.waypoints,
        at: "/waypoints",
        needs: "a route needs",
        max: max_waypoints,
        vehicle: &req.vehicle,
        sample_step: req.sample_step,
        climb_angle_limits: req.climb_angle_limits,
        altitude_limits: req.altitude_limits,
        origin: req.origin,
        chord_tolerance: req.chord_tolerance,
        wind: req.wind.as_ref(),
        direction_frame: req.direction_frame,
    })?;
    let mission = Mission::new(parsed.points, parsed.vehicle).map_err(|legs| {
        ApiError::Invalid(
            legs.iter()
                .map(|e| FieldError {
                    pointer: format!("/waypoints/{}/position", e.waypoint()),
                    detail: format!("leg {} -> {}: {}", e.leg, e.leg + 1, e.error),
                })
                .collect(),
        )
    })?;
    Ok(RouteInput {
        mission: mission.with_limits(parsed.limits).with_wind(parsed.wind),
        sample_step: parsed.sample_step,
        airspeed: parsed.airspeed,
        export: parsed.export,
        ground_directions: parsed.ground_directions,
    })
}

/// A validated trip request.
#[derive(Debug, Clone, PartialEq)]
pub struct TripInput {
    /// The targets, directions in the air frame.
    pub targets: Vec<Waypoint>,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The limits every leg keeps to.
    pub limits: FlightLimits,
    /// The wind, when one was given that is not zero.
    pub wind: Option<Wind>,
    /// Where the trip starts and ends.
    pub shape: TripShape,
    /// Sampling step in metres, if samples were asked for.
    pub sample_step: Option<f64>,
    /// The airspeed when the request gave it (m/s).
    pub airspeed: Option<f64>,
    /// What the request says about exports.
    pub export: ExportInput,
    /// Whether directions are ground courses (in a wind).
    pub ground_directions: bool,
}

impl TripInput {
    /// The route request a trip's chosen order makes: its answer is that route's.
    pub fn route_input(&self, mission: Mission) -> RouteInput {
        RouteInput {
            mission,
            sample_step: self.sample_step,
            airspeed: self.airspeed,
            export: self.export,
            ground_directions: self.ground_directions,
        }
    }
}

/// Validates a trip request with at most `max_targets` targets. Targets within `4 r_v` of each
/// other are allowed: the search never flies them consecutively.
///
/// # Errors
/// [`ApiError::Invalid`] with every offending field, as for a route (at `/targets`).
pub fn trip_input(req: TripRequest, max_targets: usize) -> Result<TripInput, ApiError> {
    let parsed = parse_mission(MissionFields {
        points: &req.targets,
        at: "/targets",
        needs: "a trip needs",
        max: max_targets,
        vehicle: &req.vehicle,
        sample_step: req.sample_step,
        climb_angle_limits: req.climb_angle_limits,
        altitude_limits: req.altitude_limits,
        origin: req.origin,
        chord_tolerance: req.chord_tolerance,
        wind: req.wind.as_ref(),
        direction_frame: req.direction_frame,
    })?;
    let roundtrip = req.roundtrip.unwrap_or(true);
    let shape = TripShape {
        roundtrip,
        start_first: roundtrip || req.start.unwrap_or_default() == TripStartDto::First,
        end_last: !roundtrip && req.end.unwrap_or_default() == TripEndDto::Last,
    };
    Ok(TripInput {
        targets: parsed.points,
        vehicle: parsed.vehicle,
        limits: parsed.limits,
        wind: parsed.wind,
        shape,
        sample_step: parsed.sample_step,
        airspeed: parsed.airspeed,
        export: parsed.export,
        ground_directions: parsed.ground_directions,
    })
}

/// Whether directions are ground courses: `direction_frame: ground` in a wind (in still air the
/// two frames are one).
fn ground_frame(frame: Option<DirectionFrameDto>, wind: Option<Wind>) -> bool {
    matches!(frame, Some(DirectionFrameDto::Ground)) && wind.is_some()
}

/// A validated table request.
#[derive(Debug, Clone, PartialEq)]
pub struct TableInput {
    /// The poses.
    pub poses: Vec<Pose>,
    /// The rows: indices into `poses`, each in range.
    pub sources: Vec<usize>,
    /// The columns: indices into `poses`, each in range.
    pub destinations: Vec<usize>,
    /// The vehicle.
    pub vehicle: Vehicle,
    /// The airspeed when the request gave it (m/s): then `durations`.
    pub airspeed: Option<f64>,
    /// The wind every cell is flown through, when the request gave one that is not zero.
    pub wind: Option<Wind>,
}

/// Validates a table request of at most `max_cells` cells (`len(sources) x len(destinations)`).
///
/// # Errors
/// [`ApiError::Invalid`] with every offending field: no poses (`/poses`), an empty or too long
/// `sources` or `destinations` (too many cells are reported at `/sources`, or at `/poses` when
/// neither list is given), each index out of range (`/sources/k`, `/destinations/k`), each bad
/// position or direction, and the vehicle.
pub fn table_input(req: TableRequest, max_cells: usize) -> Result<TableInput, ApiError> {
    let mut errors = Vec::new();
    let n = req.poses.len();
    if n == 0 {
        errors
            .push(FieldError { pointer: "/poses".into(), detail: "a table needs at least one pose".into() });
    }
    let mut indices = |given: Option<Vec<usize>>, name: &str| -> Vec<usize> {
        let Some(list) = given else { return (0..n).collect() };
        if list.is_empty() {
            errors.push(FieldError {
                pointer: format!("/{name}"),
                detail: format!("{name} must list at least one pose index (leave it out for every pose)"),
            });
        }
        for (k, &i) in list.iter().enumerate().filter(|(_, i)| **i >= n) {
            errors.push(FieldError {
                pointer: format!("/{name}/{k}"),
                detail: format!(
                    "pose index {i} is out of range: there are {n} poses (indices 0 to {})",
                    n.saturating_sub(1)
                ),
            });
        }
        list
    };
    let given = req.sources.is_some() || req.destinations.is_some();
    let sources = indices(req.sources, "sources");
    let destinations = indices(req.destinations, "destinations");
    let cells = sources.len().saturating_mul(destinations.len());
    if cells > max_cells {
        let detail = if given {
            format!(
                "{} sources x {} destinations is {cells} cells; the service computes at most {max_cells} cells a \
                 request: split the sources over several requests",
                sources.len(),
                destinations.len()
            )
        } else {
            format!(
                "a table of {n} poses has {cells} cells; the service computes at most {max_cells} cells a request \
                 (at most {} poses), or give sources and destinations to compute part of it",
                max_cells.isqrt()
            )
        };
        errors.push(FieldError { pointer: if given { "/sources" } else { "/poses" }.into(), detail });
    }
    let poses: Vec<Option<Pose>> = req
        .poses
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let at = format!("/poses/{i}");
            let position = position(&p.position, &at, &mut errors);
            let direction = direction(&p.direction, &at, &mut errors);
            Some(Pose { position: position?, direction: direction? })
        })
        .collect();
    let vehicle = vehicle(&req.vehicle, &mut errors);
    let wind = wind(req.wind.as_ref(), known_airspeed(&req.vehicle), &mut errors);
    let (Some(mut poses), Some(vehicle), Some(wind), true) =
        (poses.into_iter().collect::<Option<Vec<_>>>(), vehicle, wind, errors.is_empty())
    else {
        return Err(ApiError::Invalid(errors));
    };
    if let (true, Some(w)) = (ground_frame(req.direction_frame, wind), wind) {
        for pose in &mut poses {
            pose.direction = w.air_direction(&pose.direction);
        }
    }
    Ok(TableInput { poses, sources, destinations, vehicle, airspeed: known_airspeed(&req.vehicle), wind })
}

/// A finite position within the coordinate bound, or a field error at `{at}/position`.
fn position(v: &Vec3, at: &str, errors: &mut Vec<FieldError>) -> Option<Vector3<f64>> {
    let position = Vector3::from(v.0);
    let detail = if !position.iter().all(|c| c.is_finite()) {
        "position must be three finite numbers (metres)".to_owned()
    } else if let Some(coordinate) = out_of_range(&position) {
        ModelError::OutOfRange { end: End::Start, coordinate, limit: MAX_COORDINATE }.to_string()
    } else {
        return Some(position);
    };
    errors.push(FieldError { pointer: format!("{at}/position"), detail });
    None
}

/// A direction normalised, or a field error at `{at}/direction`.
fn direction(v: &Vec3, at: &str, errors: &mut Vec<FieldError>) -> Option<nalgebra::Unit<Vector3<f64>>> {
    match unit_direction(Vector3::from(v.0)) {
        Ok(d) => Some(d),
        Err(e) => {
            errors.push(FieldError { pointer: format!("{at}/direction"), detail: direction_detail(&e) });
            None
        }
    }
}

fn direction_detail(e: &ModelError) -> String {
    match e {
        ModelError::Direction(norm) if norm.is_nan() => "direction must be three finite numbers".to_owned(),
        other => format!("{other} (any such vector is normalised)"),
    }
}

/// The airspeed a request gave (the performance form always does; the radii form may).
fn known_airspeed(dto: &VehicleDto) -> Option<f64> {
    dto.airspeed
}

/// The wind a request gave: `Some(None)` when absent or zero (still air), `Some(Some(wind))` when
/// valid, `None` and a field error otherwise (no airspeed to fly it at, at `/vehicle/airspeed`;
/// not below the airspeed, at `/wind`).
fn wind(dto: Option<&Vec3>, airspeed: Option<f64>, errors: &mut Vec<FieldError>) -> Option<Option<Wind>> {
    let Some(velocity) = dto.map(|w| Vector3::from(w.0)).filter(|w| *w != Vector3::zeros()) else {
        return Some(None);
    };
    let Some(airspeed) = airspeed else {
        errors.push(FieldError {
            pointer: "/vehicle/airspeed".into(),
            detail: "a wind needs the airspeed: give the performance form of the vehicle, or airspeed with the radii".into(),
        });
        return None;
    };
    match Wind::new(velocity, airspeed) {
        Ok(wind) => Some(Some(wind)),
        Err(e) => {
            errors.push(FieldError { pointer: "/wind".into(), detail: e.to_string() });
            None
        }
    }
}

/// The limits a request gave (none set for absent ones), or `None` and a field error for each
/// invalid one.
fn flight_limits(
    climb: Option<ClimbLimitsDto>,
    altitude: Option<AltitudeLimitsDto>,
    errors: &mut Vec<FieldError>,
) -> Option<FlightLimits> {
    let before = errors.len();
    let climb = climb.and_then(|dto| {
        ClimbLimits::new(dto.min, dto.max)
            .map_err(|e| {
                let pointer =
                    if (-std::f64::consts::FRAC_PI_2..=0.0).contains(&dto.min) { "max" } else { "min" };
                errors.push(FieldError {
                    pointer: format!("/climb_angle_limits/{pointer}"),
                    detail: e.to_string(),
                });
            })
            .ok()
    });
    let altitude = altitude.and_then(|dto| {
        AltitudeLimits::new(dto.min, dto.max)
            .map_err(|e| {
                let pointer = if dto.min.is_finite() { "max" } else { "min" };
                errors.push(FieldError {
                    pointer: format!("/altitude_limits/{pointer}"),
                    detail: e.to_string(),
                });
            })
            .ok()
    });
    (errors.len() == before).then_some(FlightLimits { climb, altitude })
}

/// `sample_step` if absent or a finite positive number of metres; otherwise a field error.
fn sample_step(step: Option<f64>, errors: &mut Vec<FieldError>) -> Option<f64> {
    match step {
        Some(step) if !(step.is_finite() && step > 0.0) => {
            errors.push(FieldError {
                pointer: "/sample_step".into(),
                detail: format!("sample_step must be a finite number of metres > 0, got {step}"),
            });
            None
        }
        step => step,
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
            errors.push(FieldError { pointer: format!("{at}/direction"), detail: direction_detail(&e) });
            None
        }
    }
}

fn vehicle(dto: &VehicleDto, errors: &mut Vec<FieldError>) -> Option<Vehicle> {
    // The radii form may carry an airspeed (for time); load factor and gravity are the performance
    // form's alone.
    let radii = dto.horizontal_turn_radius.is_some() || dto.vertical_turn_radius.is_some();
    let performance =
        dto.max_load_factor.is_some() || dto.gravity.is_some() || (dto.airspeed.is_some() && !radii);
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
            if let Some(va) = dto.airspeed.filter(|va| !(va.is_finite() && *va > 0.0)) {
                errors.push(FieldError {
                    pointer: "/vehicle/airspeed".into(),
                    detail: ModelError::Airspeed(va).to_string(),
                });
                return None;
            }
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
