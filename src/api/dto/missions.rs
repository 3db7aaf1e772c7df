//! Wire types of the mission endpoints, `/v1/route` and `/v1/table`: their requests (waypoints,
//! poses) and responses (legs made of plan candidates, tables of lengths).

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

use super::{
    AltitudeLimitsDto, CandidateDto, CandidateId, ClimbLimitsDto, DirectionFrameDto, OriginDto, PoseDto,
    TurnRadiusDto, Vec3, VehicleDto,
};

/// A waypoint of a route: a position, and optionally the flight direction through it.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Waypoint)]
pub struct WaypointDto {
    /// Position in metres; every coordinate within +-1e9 m.
    pub position: Vec3,
    /// Flight direction through the waypoint (any finite vector with norm at least 1e-9; it is
    /// normalised). Leave it out to let the service choose the direction that makes the route
    /// shortest.
    #[serde(default)]
    pub direction: Option<Vec3>,
}

/// A route request: waypoints in the order they are flown, the vehicle, optional sampling.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "waypoints": [
        {"position": [0, 0, 0], "direction": [1, 0, 0]},
        {"position": [600, 300, 50]},
        {"position": [1200, -200, 100]},
        {"position": [1800, 400, 120], "direction": [0, 1, 0]}
    ],
    "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}
}))]
pub struct RouteRequest {
    /// At least 2 waypoints and at most the service's `--max-waypoints` (default 100); consecutive
    /// ones more than `4 r_v` apart.
    pub waypoints: Vec<WaypointDto>,
    /// The vehicle.
    pub vehicle: VehicleDto,
    /// If given (metres, > 0), the response carries `samples` along the whole route. The number of
    /// samples is capped (the service's `--max-samples`, default 20000).
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 25.0)]
    pub sample_step: Option<f64>,
    /// If given, every leg flies the shortest candidate within the limits, and free directions
    /// are chosen within them.
    #[serde(default)]
    pub climb_angle_limits: Option<ClimbLimitsDto>,
    /// If given, every leg flies the shortest candidate whose altitude stays within the limits
    /// everywhere, and free directions are chosen within them.
    #[serde(default)]
    pub altitude_limits: Option<AltitudeLimitsDto>,
    /// A uniform wind `[wx, wy, wz]`, m/s in the local frame: every leg is then the minimum-time
    /// path of `/v1/plan` in that wind, free directions are chosen for the least total time, and
    /// `length` is the air length (airspeed times `duration`). Needs the airspeed. Absent or zero:
    /// still air, the response unchanged.
    #[serde(default)]
    pub wind: Option<Vec3>,
    /// How the given directions are meant, as for `/v1/plan` (`air`, the default, or `ground`);
    /// the response's `directions` are then in the same frame.
    #[serde(default)]
    pub direction_frame: Option<DirectionFrameDto>,
    /// As for `/v1/plan`: the WGS-84 origin of the local frame.
    #[serde(default)]
    pub origin: Option<OriginDto>,
    /// As for `/v1/plan`: metres a line between consecutive points may stray from an arc. Default 5.
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 5.0)]
    pub chord_tolerance: Option<f64>,
}

/// One leg of a route: the optimal candidate of `/v1/plan` from waypoint `from` to `to`.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Leg)]
pub struct LegDto {
    /// Index of the leg's first waypoint.
    pub from: usize,
    /// Index of its last waypoint, `from + 1`.
    pub to: usize,
    /// Which candidate type the leg flies.
    pub optimal: CandidateId,
    /// The leg's length, metres.
    pub length: f64,
    /// The leg's path, with the same fields and verified geometry as a found `/v1/plan` candidate
    /// (no `samples`: the route's samples cover every leg).
    pub candidate: CandidateDto,
}

/// A point of a sampled route.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = RouteSample)]
pub struct RouteSampleDto {
    /// Distance flown from the route's first waypoint, metres.
    pub s: f64,
    /// Only with a known airspeed: time from the first waypoint, seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// Index of the leg the point is on (a waypoint starts the leg after it).
    pub leg: usize,
    /// Position, metres; in a wind, over the ground at time `t`.
    pub position: Vec3,
    /// Unit flight direction (in a wind, through the air).
    pub direction: Vec3,
    /// Only in a wind: the velocity over the ground, `airspeed * direction + wind`, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_velocity: Option<Vec3>,
    /// Climb angle of the direction, radians.
    pub climb_angle: f64,
    /// Only with an `origin`: `[latitude, longitude, altitude]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<f64>>, min_items = 3, max_items = 3)]
    pub geodetic: Option<[f64; 3]>,
}

/// The shortest route found through the waypoints.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct RouteResponse {
    /// Total length, metres: the legs' lengths added up.
    pub length: f64,
    /// Only with a known airspeed: total time, seconds, the legs' durations added up.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// One unit direction per waypoint: the one given, or the one chosen (in a wind with
    /// `direction_frame: ground`, the direction of the velocity over the ground).
    pub directions: Vec<Vec3>,
    /// One per consecutive pair of waypoints, in order.
    pub legs: Vec<LegDto>,
    /// The vehicle's minimum turn radii.
    pub turn_radius: TurnRadiusDto,
    /// Only with `sample_step`: points every `sample_step` metres along each leg, from the first
    /// waypoint (`s = 0`) to exactly the last; every waypoint is a sample.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<Vec<RouteSampleDto>>,
}

/// A table request: poses, and the vehicle.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "poses": [
        {"position": [0, 0, 0], "direction": [1, 0, 0]},
        {"position": [800, 0, 0], "direction": [0, 1, 0]},
        {"position": [0, 900, 100], "direction": [-1, 0, 0]}
    ],
    "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81}
}))]
pub struct TableRequest {
    /// At least one pose.
    pub poses: Vec<PoseDto>,
    /// The vehicle.
    pub vehicle: VehicleDto,
    /// The rows: indices into `poses` (repeats allowed), in the order the table lists them.
    /// Default: every pose. `len(sources) x len(destinations)` must not exceed the service's
    /// `--max-table-cells` (default 10000). Rows, like OSRM's `sources`, are what a client splits
    /// a large table by.
    #[serde(default)]
    #[schema(min_items = 1, example = json!([0, 2]))]
    pub sources: Option<Vec<usize>>,
    /// The columns: indices into `poses` (repeats allowed). Default: every pose.
    #[serde(default)]
    #[schema(min_items = 1, example = json!([1]))]
    pub destinations: Option<Vec<usize>>,
    /// A uniform wind `[wx, wy, wz]`, m/s: each cell is then the fastest candidate of `/v1/plan`
    /// in that wind (`lengths` its air length, `durations` its flight time). Needs the airspeed.
    /// Absent or zero: still air, the response unchanged.
    #[serde(default)]
    pub wind: Option<Vec3>,
    /// How the poses' directions are meant, as for `/v1/plan` (`air`, the default, or `ground`).
    #[serde(default)]
    pub direction_frame: Option<DirectionFrameDto>,
}

/// Optimal lengths between every ordered pair of poses.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TableResponse {
    /// `lengths[a][b]`: the optimal length `/v1/plan` gives from pose `sources[a]` to pose
    /// `destinations[b]` (from pose `a` to pose `b` without them), metres; null from a pose to
    /// itself, for pairs no farther apart than `4 r_v` (or farther than `1e7 r_v`), and where no
    /// candidate type exists.
    pub lengths: Vec<Vec<Option<f64>>>,
    /// Only with a known airspeed: `durations[a][b]`, the time to fly that path, seconds; null
    /// exactly where `lengths[a][b]` is.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub durations: Option<Vec<Vec<Option<f64>>>>,
    /// `optimal[a][b]`: the type of that path; null exactly where `lengths[a][b]` is.
    pub optimal: Vec<Vec<Option<CandidateId>>>,
    /// The vehicle's minimum turn radii.
    pub turn_radius: TurnRadiusDto,
}

/// Where an open trip may start: at the first target (`first`, the default) or at any.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
#[schema(as = TripStart)]
pub enum TripStartDto {
    /// At target 0.
    #[default]
    First,
    /// At whichever target makes the trip shortest.
    Any,
}

/// Where an open trip may end: at the last target (`last`) or at any (`any`, the default).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
#[schema(as = TripEnd)]
pub enum TripEndDto {
    /// At the last target of the request.
    Last,
    /// At whichever target makes the trip shortest.
    #[default]
    Any,
}

/// A trip request: targets in any order; the service chooses the order and the free directions.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "targets": [
        {"position": [0, 0, 0], "direction": [1, 0, 0]},
        {"position": [1200, -200, 100]},
        {"position": [600, 300, 50]},
        {"position": [1800, 400, 120]}
    ],
    "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81},
    "roundtrip": false
}))]
pub struct TripRequest {
    /// 2 to the service's `--max-trip-targets` (default 100) targets, each a position and an
    /// optional direction. Targets within `4 r_v` of each other are never flown consecutively.
    pub targets: Vec<WaypointDto>,
    /// The vehicle.
    pub vehicle: VehicleDto,
    /// Whether the trip returns to its first target, with the same direction (default true).
    #[serde(default)]
    pub roundtrip: Option<bool>,
    /// Where the trip starts: `first` (target 0, the default) or `any`. A roundtrip's start does
    /// not change its length: it starts at target 0.
    #[serde(default)]
    pub start: Option<TripStartDto>,
    /// Where an open trip ends: `any` (the default) or `last` (the last target). Ignored for a
    /// roundtrip.
    #[serde(default)]
    pub end: Option<TripEndDto>,
    /// As for `/v1/route`: samples along the whole trip.
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 25.0)]
    pub sample_step: Option<f64>,
    /// As for `/v1/route`.
    #[serde(default)]
    pub climb_angle_limits: Option<ClimbLimitsDto>,
    /// As for `/v1/route`.
    #[serde(default)]
    pub altitude_limits: Option<AltitudeLimitsDto>,
    /// As for `/v1/route`: the order and the free directions are then chosen for the least total
    /// time.
    #[serde(default)]
    pub wind: Option<Vec3>,
    /// As for `/v1/route`.
    #[serde(default)]
    pub direction_frame: Option<DirectionFrameDto>,
    /// As for `/v1/route`.
    #[serde(default)]
    pub origin: Option<OriginDto>,
    /// As for `/v1/route`.
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 5.0)]
    pub chord_tolerance: Option<f64>,
}

/// The trip found: the targets' order and the route through them in that order.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct TripResponse {
    /// Target indices in visiting order; `order[0]` is the target flown from. A roundtrip's
    /// return to `order[0]` is not repeated.
    pub order: Vec<usize>,
    /// Total length, metres (in a wind, the air length: airspeed times `duration`).
    pub length: f64,
    /// Only with a known airspeed: total time, seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// One unit direction per target, in the request's order: given, or chosen.
    pub directions: Vec<Vec3>,
    /// The legs in visiting order; `from` and `to` are target indices (a roundtrip's last leg
    /// goes back to `order[0]`).
    pub legs: Vec<LegDto>,
    /// The vehicle's minimum turn radii.
    pub turn_radius: TurnRadiusDto,
    /// Only with `sample_step`: samples along the whole trip, as on `/v1/route` (`leg` indexes
    /// `legs`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<Vec<RouteSampleDto>>,
    /// Whether the search ran to its end; `false` when the request's deadline cut it short and
    /// this is the best trip found by then.
    pub complete: bool,
}
