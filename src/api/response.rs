//! Domain result -> response DTO.

use super::dto::{
    AltitudeRangeDto, ArcDto, ArcKindDto, CandidateDto, CandidateId, ClimbRangeDto, FieldError, LegDto,
    PlanResponse, RootDto, RouteResponse, RouteSampleDto, SampleDto, StraightDto, TableResponse,
    TripResponse, TurnRadiusDto, Vec3, VerificationDto,
};
use super::error::ApiError;
use super::validate::{PlanInput, RouteInput};
use crate::export::to_geodetic;
use crate::mission::{Route, Table, Trip};
use crate::model::{FlightLimits, Origin, Vehicle, Wind};
use crate::path::{
    PathPose, altitude_range_drifting, climb_range, optimal_within_drifting, sample, within_drifting,
};
use crate::solver::wind::{Arrival, WindPlan};
use crate::solver::{Arc, ArcKind, Candidate, CscPath, CscType, Plan, Roots};
use nalgebra::Vector3;

impl From<CscType> for CandidateId {
    fn from(k: CscType) -> Self {
        match k {
            CscType::Csc1 => Self::Csc1,
            CscType::Csc2 => Self::Csc2,
            CscType::Csc3 => Self::Csc3,
            CscType::Csc4 => Self::Csc4,
        }
    }
}

impl From<ArcKind> for ArcKindDto {
    fn from(k: ArcKind) -> Self {
        match k {
            ArcKind::Short => Self::Short,
            ArcKind::Long => Self::Long,
        }
    }
}

impl From<&Arc> for ArcDto {
    fn from(a: &Arc) -> Self {
        Self {
            center: a.center.into(),
            radius: a.radius,
            axis: a.axis.into_inner().into(),
            angle: a.angle,
            inclination: a.inclination,
            start: a.start.into(),
            end: a.end.into(),
            length: a.length,
        }
    }
}

/// What a response adds to a path beyond its geometry.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Flight {
    /// The airspeed, when known (m/s): then time along paths.
    pub airspeed: Option<f64>,
    /// The limits given; with any, `within_limits`.
    pub limits: FlightLimits,
    /// The WGS-84 origin, when given: then samples carry `geodetic`.
    pub origin: Option<Origin>,
    /// In a wind, the metres it rises per metre flown (`w_z / V`): altitudes are over the ground.
    pub drift: f64,
}

impl Flight {
    /// `[latitude, longitude, altitude]` of a local position, with an origin.
    pub fn geodetic(&self, position: &nalgebra::Vector3<f64>) -> Option<[f64; 3]> {
        self.origin.map(|o| {
            let g = to_geodetic(&o, position);
            [g.latitude, g.longitude, g.altitude]
        })
    }

    /// Seconds to fly `s` metres, with a known airspeed.
    pub fn time(&self, s: f64) -> Option<f64> {
        self.airspeed.map(|va| s / va)
    }
}

/// Why a plan has no optimal candidate.
pub fn no_optimal_reason(plan: &Plan) -> &'static str {
    if plan.candidates.iter().any(|c| c.path().is_some()) {
        "no found candidate keeps its climb angle within climb_angle_limits and its altitude within altitude_limits"
    } else {
        "no candidate type has a path for these poses"
    }
}

/// The response for `plan` of `input`, with each found type's `roots` when given.
pub fn plan_response(input: &PlanInput, plan: &Plan, roots: Option<&Roots>) -> PlanResponse {
    response_of(input, plan, roots, None)
}

/// The response for a plan in a wind: [`plan_response`] of its air paths, and what the wind adds.
/// Each found candidate's geometry is its air path; it adds `virtual_goal` and
/// `verification.ground_position_error`, and its samples are over the ground: the air path's
/// point at `s`, moved by the wind over `t = s / airspeed`, with `ground_velocity`.
pub fn wind_plan_response(input: &PlanInput, in_wind: &WindPlan) -> PlanResponse {
    response_of(input, &in_wind.plan, None, Some(in_wind))
}

fn response_of(
    input: &PlanInput,
    plan: &Plan,
    roots: Option<&Roots>,
    in_wind: Option<&WindPlan>,
) -> PlanResponse {
    let problem = &input.problem;
    let drift = input.wind.map_or(0.0, |w| w.velocity().z / w.airspeed());
    let flight =
        Flight { airspeed: input.airspeed, limits: input.limits, origin: input.export.origin, drift };
    let candidates = plan
        .candidates
        .iter()
        .map(|c| {
            let kind = c.kind();
            match c {
                Candidate::Found(path) => {
                    let mut dto = found_candidate(path, &flight);
                    dto.roots = roots.map(|r| r.of(kind).iter().map(|p| root_dto(p, &flight)).collect());
                    let arrival = in_wind.and_then(|w| w.arrivals[kind.index()]);
                    if let Some(a) = &arrival {
                        add_arrival(&mut dto, a);
                    }
                    // The air path's own problem: to its virtual goal in a wind.
                    let air_problem = arrival.map(|a| a.air_problem(problem));
                    let wind = input.wind.filter(|_| arrival.is_some());
                    dto.samples = input.sample_step.map(|step| {
                        sample(path, air_problem.as_ref().unwrap_or(problem), step)
                            .into_iter()
                            .map(|p| {
                                let (position, ground_velocity) = flown(&p, wind.as_ref());
                                SampleDto {
                                    s: p.s,
                                    t: flight.time(p.s),
                                    position: position.into(),
                                    direction: p.direction.into(),
                                    ground_velocity,
                                    climb_angle: p.climb_angle(),
                                    geodetic: flight.geodetic(&position),
                                }
                            })
                            .collect()
                    });
                    dto
                }
                Candidate::NotFound(_, reason) => {
                    let mut dto =
                        CandidateDto::bare(kind.into(), kind.initial().into(), kind.final_().into());
                    dto.reason = Some(reason.to_string());
                    dto
                }
            }
        })
        .collect();
    let optimal = optimal_within_drifting(plan, &input.limits, drift);
    PlanResponse {
        optimal: optimal.map(Into::into),
        reason: optimal.is_none().then(|| no_optimal_reason(plan).to_owned()),
        distance: problem.distance(),
        min_distance: problem.min_distance(),
        turn_radius: turn_radius(problem.vehicle()),
        candidates,
    }
}

/// What a wind adds to a found candidate: where its air path ends, and how far its ground end is
/// from the goal.
fn add_arrival(dto: &mut CandidateDto, arrival: &Arrival) {
    dto.virtual_goal = Some(arrival.virtual_goal.into());
    if let Some(v) = dto.verification.as_mut() {
        v.ground_position_error = Some(arrival.ground_position_error);
    }
}

/// Where the point `p` of an air path is over the ground in `wind`, and its velocity over the
/// ground there (`p` itself, and no velocity, in still air).
fn flown(p: &PathPose, wind: Option<&Wind>) -> (Vector3<f64>, Option<Vec3>) {
    match wind {
        Some(w) => (w.over_ground(&p.position, p.s), Some(w.ground_velocity(&p.direction).into())),
        None => (p.position, None),
    }
}

/// A found candidate with its geometry, flight data and verification, without samples.
pub fn found_candidate(path: &CscPath, flight: &Flight) -> CandidateDto {
    let kind = path.kind;
    let mut dto = CandidateDto::bare(kind.into(), kind.initial().into(), kind.final_().into());
    dto.found = true;
    dto.length = Some(path.length);
    let climb = climb_range(path);
    dto.climb_angle = Some(ClimbRangeDto { min: climb.min, max: climb.max });
    let altitude = altitude_range_drifting(path, flight.drift);
    dto.altitude = Some(AltitudeRangeDto { min: altitude.min, max: altitude.max });
    dto.duration = flight.time(path.length);
    dto.within_limits = flight.limits.any().then(|| within_drifting(path, &flight.limits, flight.drift));
    dto.initial_turn = Some((&path.initial).into());
    dto.straight = Some(StraightDto {
        start: path.straight.start.into(),
        end: path.straight.end.into(),
        direction: path.straight.direction.into_inner().into(),
        length: path.straight.length,
    });
    dto.final_turn = Some((&path.final_arc).into());
    dto.verification = Some(VerificationDto {
        position_error: path.verification.position_error,
        direction_error: path.verification.direction_error,
        radius_error: path.verification.radius_error,
        length_error: path.verification.length_error,
        ground_position_error: None,
    });
    dto
}

/// One of a type's roots: the geometry, flight data and verification of [`found_candidate`].
fn root_dto(path: &CscPath, flight: &Flight) -> RootDto {
    let c = found_candidate(path, flight);
    let missing = "a found candidate has its geometry";
    RootDto {
        length: path.length,
        climb_angle: c.climb_angle.expect(missing),
        altitude: c.altitude.expect(missing),
        duration: c.duration,
        within_limits: c.within_limits,
        initial_turn: c.initial_turn.expect(missing),
        straight: c.straight.expect(missing),
        final_turn: c.final_turn.expect(missing),
        verification: c.verification.expect(missing),
    }
}

fn turn_radius(vehicle: &Vehicle) -> TurnRadiusDto {
    TurnRadiusDto { horizontal: vehicle.horizontal_radius(), vertical: vehicle.vertical_radius() }
}

/// The response for `route` of `input`. In a wind each leg is an air path (its candidate adds
/// `virtual_goal` and `ground_position_error`), the samples are over the ground, and with
/// `direction_frame: ground` the directions are ground courses.
pub fn route_response(input: &RouteInput, route: &Route) -> RouteResponse {
    let wind = input.wind();
    let flight = Flight {
        airspeed: input.airspeed,
        limits: input.mission.limits(),
        origin: input.export.origin,
        drift: wind.map_or(0.0, |w| w.velocity().z / w.airspeed()),
    };
    let legs: Vec<LegDto> = route
        .legs
        .iter()
        .enumerate()
        .map(|(i, leg)| {
            let path = leg.path();
            let mut candidate = found_candidate(path, &flight);
            if let Some(a) = leg.arrival() {
                add_arrival(&mut candidate, &a);
            }
            LegDto { from: i, to: i + 1, optimal: path.kind.into(), length: path.length, candidate }
        })
        .collect();
    let direction = |d: &nalgebra::Unit<Vector3<f64>>| match wind.filter(|_| input.ground_directions) {
        Some(w) => w.ground_direction(d).into_inner().into(),
        None => d.into_inner().into(),
    };
    RouteResponse {
        length: route.length,
        duration: legs.iter().map(|leg| leg.candidate.duration).sum(),
        directions: route.directions.iter().map(direction).collect(),
        legs,
        turn_radius: turn_radius(input.mission.vehicle()),
        samples: input.sample_step.map(|step| route_samples(route, step, &flight, wind.as_ref())),
    }
}

/// The response for `trip` of a trip request, whose route request is `input` (the targets in
/// visiting order): the route's response with target indices.
pub fn trip_response(input: &RouteInput, trip: &Trip) -> TripResponse {
    let route = route_response(input, &trip.route);
    let order = &trip.order;
    let target = |k: usize| order[k % order.len()];
    let mut directions = vec![Vec3([0.0; 3]); order.len()];
    for (k, d) in route.directions.into_iter().take(order.len()).enumerate() {
        directions[order[k]] = d;
    }
    let legs = route
        .legs
        .into_iter()
        .map(|leg| LegDto { from: target(leg.from), to: target(leg.to), ..leg })
        .collect();
    TripResponse {
        order: order.clone(),
        length: route.length,
        duration: route.duration,
        directions,
        legs,
        turn_radius: route.turn_radius,
        samples: route.samples,
        complete: trip.complete,
    }
}

/// Samples every `step` metres along each leg, from each leg's first waypoint; a waypoint between
/// two legs is the first sample of the second, and the route ends with its last waypoint exactly.
/// In a `wind`, over the ground.
fn route_samples(route: &Route, step: f64, flight: &Flight, wind: Option<&Wind>) -> Vec<RouteSampleDto> {
    let mut out = Vec::with_capacity(route_sample_count(route, step));
    let mut offset = 0.0;
    let last = route.legs.len() - 1;
    for (i, leg) in route.legs.iter().enumerate() {
        let path = leg.path();
        let samples = sample(path, &leg.air_problem(), step);
        let keep = if i == last { samples.len() } else { samples.len() - 1 };
        out.extend(samples[..keep].iter().map(|p| {
            let (position, ground_velocity) = flown(p, wind);
            RouteSampleDto {
                s: offset + p.s,
                t: flight.time(offset + p.s),
                leg: i,
                position: position.into(),
                direction: p.direction.into(),
                ground_velocity,
                climb_angle: p.climb_angle(),
                geodetic: flight.geodetic(&position),
            }
        }));
        offset += path.length;
    }
    out
}

/// How many samples [`route_response`] gives at `step` (saturating).
pub fn route_sample_count(route: &Route, step: f64) -> usize {
    let per_leg = route.legs.iter().map(|l| crate::path::sample_count(l.path().length, step));
    // Every leg but the last leaves its end waypoint to the next.
    per_leg.fold(0usize, usize::saturating_add).saturating_sub(route.legs.len() - 1)
}

/// The response for a table.
pub fn table_response(table: &Table, vehicle: &Vehicle, airspeed: Option<f64>) -> TableResponse {
    let lengths: Vec<Vec<Option<f64>>> =
        table.cells.iter().map(|row| row.iter().map(|c| c.map(|(l, _)| l)).collect()).collect();
    TableResponse {
        durations: airspeed
            .map(|va| lengths.iter().map(|row| row.iter().map(|l| l.map(|l| l / va)).collect()).collect()),
        lengths,
        optimal: table
            .cells
            .iter()
            .map(|row| row.iter().map(|c| c.map(|(_, k)| k.into())).collect())
            .collect(),
        turn_radius: turn_radius(vehicle),
    }
}

/// `Ok` when `total` samples (over paths of `length` metres in all, in `pieces` sampled pieces)
/// are within `limit`; otherwise the 422 naming the smallest step that fits. A saturated count is
/// over any limit, even one set to `usize::MAX` by a library user.
pub(super) fn check_samples(
    step: f64,
    total: usize,
    limit: usize,
    length: f64,
    pieces: usize,
) -> Result<(), ApiError> {
    if total <= limit && total < usize::MAX {
        return Ok(());
    }
    // sample_count(l, step) <= l / step + 2 for each piece, so this step always fits.
    let budget = limit.saturating_sub(2 * pieces).max(1) as f64;
    let smallest = length / budget;
    Err(ApiError::TooManySamples(FieldError {
        pointer: "/sample_step".into(),
        detail: format!(
            "sample_step {step} m would give {total} samples, more than the limit of {limit}; use sample_step >= \
             {smallest:.6} m"
        ),
    }))
}

/// Refuses a `sample_step` that would put more than `limit` samples in the response.
pub(super) fn check_sample_count(
    plan: &crate::solver::Plan,
    step: f64,
    limit: usize,
) -> Result<(), ApiError> {
    let lengths: Vec<f64> = plan.candidates.iter().filter_map(|c| c.path().map(|p| p.length)).collect();
    let total: usize =
        lengths.iter().map(|&l| crate::path::sample_count(l, step)).fold(0, usize::saturating_add);
    check_samples(step, total, limit, lengths.iter().sum(), lengths.len())
}
