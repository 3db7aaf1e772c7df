//! Wire types of the HTTP API (docs/api.md), with their OpenAPI schemas; those of the missions are
//! in [`missions`], those of flight conditions and flight data (limits, ranges, the origin) in
//! [`flight`].
//!
//! Request DTOs only describe JSON; they become domain types in [`super::validate`]. Response DTOs
//! are built from the solver's domain result and carry nothing the solver did not compute.

mod flight;
mod missions;

pub use crate::problem::{FieldError, ProblemDetails};
pub use flight::{
    AltitudeLimitsDto, AltitudeRangeDto, ClimbLimitsDto, ClimbRangeDto, DirectionFrameDto, OriginDto,
};
pub use missions::{
    LegDto, RouteRequest, RouteResponse, RouteSampleDto, TableRequest, TableResponse, TripEndDto,
    TripRequest, TripResponse, TripStartDto, WaypointDto,
};
use serde::{Deserialize, Serialize};
use utoipa::openapi::schema::{ArrayBuilder, ObjectBuilder, OneOfBuilder, Schema, Type};
use utoipa::openapi::{RefOr, schema::SchemaType};
use utoipa::{PartialSchema, ToSchema};

/// A vector `[x, y, z]` of exactly three finite numbers (z up).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Vec3(pub [f64; 3]);

impl PartialSchema for Vec3 {
    fn schema() -> RefOr<Schema> {
        ArrayBuilder::new()
            .items(ObjectBuilder::new().schema_type(SchemaType::new(Type::Number)))
            .min_items(Some(3))
            .max_items(Some(3))
            .description(Some("A vector [x, y, z] of exactly three finite numbers; z is up."))
            .build()
            .into()
    }
}

impl ToSchema for Vec3 {}

impl From<nalgebra::Vector3<f64>> for Vec3 {
    fn from(v: nalgebra::Vector3<f64>) -> Self {
        Self([v.x, v.y, v.z])
    }
}

/// A position and a flight direction.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Pose)]
pub struct PoseDto {
    /// Position in metres; every coordinate within +-1e9 m.
    pub position: Vec3,
    /// Flight direction: any finite vector with Euclidean norm at least 1e-9; it is normalised.
    pub direction: Vec3,
}

/// The vehicle, in one of two forms: performance (`airspeed`, `max_load_factor`, optional
/// `gravity`) or turn radii (`horizontal_turn_radius`, `vertical_turn_radius`). Giving both forms,
/// or neither, is an error.
///
/// Deserialised as one flat object so that the validator can say exactly which form is incomplete
/// or mixed; the schema documents the two forms as `oneOf`.
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct VehicleDto {
    pub airspeed: Option<f64>,
    pub max_load_factor: Option<f64>,
    pub gravity: Option<f64>,
    pub horizontal_turn_radius: Option<f64>,
    pub vertical_turn_radius: Option<f64>,
}

impl PartialSchema for VehicleDto {
    fn schema() -> RefOr<Schema> {
        let one_of = OneOfBuilder::new()
            .item(RefOr::Ref(utoipa::openapi::Ref::from_schema_name("VehiclePerformance")))
            .item(RefOr::Ref(utoipa::openapi::Ref::from_schema_name("VehicleRadii")))
            .description(Some(
                "The vehicle, either by performance (airspeed, max_load_factor, optional gravity) or by \
                 its horizontal and vertical minimum turn radii. Both forms at once, or neither, is a 422.",
            ))
            .build();
        RefOr::T(Schema::OneOf(one_of))
    }
}

impl ToSchema for VehicleDto {
    fn name() -> std::borrow::Cow<'static, str> {
        "Vehicle".into()
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("VehiclePerformance".into(), VehiclePerformance::schema()));
        schemas.push(("VehicleRadii".into(), VehicleRadii::schema()));
    }
}

/// A vehicle given by its performance.
#[allow(dead_code)] // documents a form of `VehicleDto`; never constructed
#[derive(Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(title = "VehiclePerformance")]
pub struct VehiclePerformance {
    /// Constant airspeed `va`, m/s, > 0.
    #[schema(exclusive_minimum = 0.0, example = 15.0)]
    pub airspeed: f64,
    /// Maximum load factor `eta` (lift over weight), dimensionless, > 1.
    #[schema(exclusive_minimum = 1.0, example = 1.2002)]
    pub max_load_factor: f64,
    /// Gravity `g`, m/s^2, > 0; defaults to 9.80665.
    #[schema(exclusive_minimum = 0.0, example = 9.81)]
    pub gravity: Option<f64>,
}

/// A vehicle given by its minimum turn radii, `0 < horizontal < vertical`, and optionally its
/// airspeed (for time along paths).
#[allow(dead_code)] // documents a form of `VehicleDto`; never constructed
#[derive(Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(title = "VehicleRadii")]
pub struct VehicleRadii {
    /// Airspeed, m/s, > 0: optional here; with it, samples carry `t` and candidates `duration`.
    #[schema(exclusive_minimum = 0.0, example = 15.0)]
    pub airspeed: Option<f64>,
    /// Minimum radius of a horizontal turn `r_h`, metres, > 0.
    #[schema(exclusive_minimum = 0.0, example = 34.558)]
    pub horizontal_turn_radius: f64,
    /// Minimum radius of a vertical loop `r_v`, metres, > `horizontal_turn_radius`.
    #[schema(exclusive_minimum = 0.0, example = 114.564)]
    pub vertical_turn_radius: f64,
}

/// A planning request: start and goal poses, the vehicle, and optional path sampling.
#[derive(Debug, Clone, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({
    "start": {"position": [0, 0, 0], "direction": [0, 1, 0]},
    "goal": {"position": [300, 400, 500], "direction": [0.8270, -0.3678, 0.4252]},
    "vehicle": {"airspeed": 15.0, "max_load_factor": 1.2002, "gravity": 9.81},
    "sample_step": 10.0
}))]
pub struct PlanRequest {
    /// Start pose `X0`, `v1`.
    pub start: PoseDto,
    /// Goal pose `Xf`, `v2`; `|Xf - X0|` must exceed `4 r_v`.
    pub goal: PoseDto,
    /// The vehicle.
    pub vehicle: VehicleDto,
    /// If given (metres, > 0), every found candidate carries `samples` spaced this far apart along
    /// the path. The total number of samples in a response is capped (see the service's
    /// `--max-samples`, default 20000); above it the request is a 422.
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 10.0)]
    pub sample_step: Option<f64>,
    /// If given, each found candidate carries `within_limits`, and `optimal` is the shortest found
    /// candidate whose climb angle stays within the limits everywhere (and its altitude within
    /// `altitude_limits`, when given).
    #[serde(default)]
    pub climb_angle_limits: Option<ClimbLimitsDto>,
    /// If given, each found candidate carries `within_limits`, and `optimal` is the shortest found
    /// candidate whose altitude (local `z`) stays within the limits everywhere (and its climb
    /// angle within `climb_angle_limits`, when given).
    #[serde(default)]
    pub altitude_limits: Option<AltitudeLimitsDto>,
    /// A uniform wind `[wx, wy, wz]`, m/s in the local frame: each candidate is then the
    /// minimum-time path of its type that reaches the goal over the ground (its geometry is the
    /// air path, `duration` its flight time, `virtual_goal` where it ends in the air mass), and
    /// `optimal` is the fastest. Needs the airspeed (the performance form, or `airspeed` with the
    /// radii), and `|wind|` below it. Absent or zero: still air, the response unchanged.
    #[serde(default)]
    pub wind: Option<Vec3>,
    /// How `start.direction` and `goal.direction` are given: `air` (default), the airframe's
    /// direction through the air, or `ground`, the direction of the velocity over the ground,
    /// which a wind makes differ (converted to the air direction whose ground velocity points
    /// along it).
    #[serde(default)]
    pub direction_frame: Option<DirectionFrameDto>,
    /// If given, the local frame is east-north-up at this WGS-84 point, samples carry `geodetic`,
    /// and the geodetic formats (`?format=geojson|kml|qgc|wpl`) are available.
    #[serde(default)]
    pub origin: Option<OriginDto>,
    /// For lines without `sample_step` and for mission files (`qgc`, `wpl`): the largest distance,
    /// metres, that a straight line between consecutive points may stray from an arc. Default 5.
    #[serde(default)]
    #[schema(exclusive_minimum = 0.0, example = 5.0)]
    pub chord_tolerance: Option<f64>,
    /// If true, each found candidate also carries `roots`: every distinct verified path of its type
    /// that the search found, shortest first (the first is the candidate's own path). One pose
    /// pair can have several tangent lines of one type; a client choosing among them by its own
    /// criteria (climb angle, clearance) wants them all. Default false.
    #[serde(default)]
    #[schema(default = false)]
    pub all_roots: bool,
}

/// `short` (turns by `theta <= pi`) or `long` (turns by `2 pi - theta`).
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[serde(rename_all = "lowercase")]
#[schema(as = ArcKind)]
pub enum ArcKindDto {
    /// Turns by `theta` in `[0, pi]`.
    Short,
    /// Turns by `2 pi - theta` in `[pi, 2 pi]`.
    Long,
}

/// The candidate type ids, in the fixed order of the response.
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
pub enum CandidateId {
    /// Short initial arc, short final arc.
    #[serde(rename = "CSC1")]
    Csc1,
    /// Short initial arc, long final arc.
    #[serde(rename = "CSC2")]
    Csc2,
    /// Long initial arc, short final arc.
    #[serde(rename = "CSC3")]
    Csc3,
    /// Long initial arc, long final arc.
    #[serde(rename = "CSC4")]
    Csc4,
}

/// A circular arc in one plane. Rotating `start` about `axis` through `center` by `angle` gives
/// `end`; the flight direction at a point `p` is `axis x (p - center) / radius`.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Arc)]
pub struct ArcDto {
    /// Centre of the circle, metres.
    pub center: Vec3,
    /// Radius, metres: the minimum turn radius of this arc's plane, `r(inclination)`.
    pub radius: f64,
    /// Unit right-hand rotation axis (the plane's normal).
    pub axis: Vec3,
    /// Turn angle, radians, in `[0, 2 pi]` (a full loop is `2 pi`).
    pub angle: f64,
    /// Inclination `psi` of the arc's plane to the horizontal, radians, in `[0, pi/2]`.
    pub inclination: f64,
    /// First point, metres.
    pub start: Vec3,
    /// Last point, metres.
    pub end: Vec3,
    /// `radius * angle`, metres.
    pub length: f64,
}

/// The straight segment between the arcs' tangent points.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Straight)]
pub struct StraightDto {
    /// Tangent point `P1`, metres.
    pub start: Vec3,
    /// Tangent point `P2`, metres.
    pub end: Vec3,
    /// Unit direction `x`.
    pub direction: Vec3,
    /// `|P2 - P1|`, metres (may be 0).
    pub length: f64,
}

/// A point of a sampled path.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Sample)]
pub struct SampleDto {
    /// Distance flown from the start, metres.
    pub s: f64,
    /// Only with a known airspeed: time from the start at constant airspeed, `s / airspeed`,
    /// seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub t: Option<f64>,
    /// Position, metres; in a wind, over the ground at time `t`.
    pub position: Vec3,
    /// Unit flight direction (in a wind, through the air).
    pub direction: Vec3,
    /// Only in a wind: the velocity over the ground, `airspeed * direction + wind`, m/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_velocity: Option<Vec3>,
    /// Climb angle of the direction, `asin(direction.z)`, radians.
    pub climb_angle: f64,
    /// Only with an `origin`: `[latitude, longitude, altitude]`, degrees, degrees, metres above
    /// the WGS-84 ellipsoid.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[schema(value_type = Option<Vec<f64>>, min_items = 3, max_items = 3)]
    pub geodetic: Option<[f64; 3]>,
}

/// What the service's independent geometric check of a path measured (all far below its
/// tolerances, or the path would not be reported).
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Verification)]
pub struct VerificationDto {
    /// Largest position mismatch (closure, tangent points, arc ends), metres.
    pub position_error: f64,
    /// Largest mismatch of unit directions (start, tangent points, goal).
    pub direction_error: f64,
    /// Largest difference between an arc's radius and the radius law of its plane, metres.
    pub radius_error: f64,
    /// Largest length mismatch (an arc's length against radius x angle, the three pieces against
    /// the total), metres.
    pub length_error: f64,
    /// Only in a wind: the distance of the path's ground end (its air end, moved by the wind over
    /// the flight time) from the goal, metres.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub ground_position_error: Option<f64>,
}

/// One of the four CSC candidates. A found candidate carries its geometry; one not found carries
/// a `reason` and no geometry.
///
/// One type on the wire (serialised in field order by the response writer); in the schema a
/// `oneOf` of [`FoundCandidate`] and [`MissingCandidate`] told apart by `found` (`true` or
/// `false`), so that generated clients get a found candidate whose geometry is not optional.
#[derive(Debug, Clone, Serialize)]
pub struct CandidateDto {
    /// `CSC1` .. `CSC4`.
    pub id: CandidateId,
    /// Kind of the initial arc.
    pub initial_arc: ArcKindDto,
    /// Kind of the final arc.
    pub final_arc: ArcKindDto,
    /// Whether a path of this type exists.
    pub found: bool,
    /// Total length, metres: the three pieces added up.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub length: Option<f64>,
    /// The lowest and highest climb angle along the path, exact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub climb_angle: Option<ClimbRangeDto>,
    /// The lowest and highest altitude (local `z`) along the path, exact.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub altitude: Option<AltitudeRangeDto>,
    /// Only with a known airspeed: time to fly the path, seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Only with `climb_angle_limits` or `altitude_limits`: whether the climb angle and the
    /// altitude stay within them everywhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub within_limits: Option<bool>,
    /// Only in a wind: where the air path ends in the air mass's frame (the ground frame at
    /// `t = 0`), `goal - wind * duration`; the geometry is the air path's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub virtual_goal: Option<Vec3>,
    /// The initial arc, from the start pose to `P1`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub initial_turn: Option<ArcDto>,
    /// The straight segment `P1 -> P2`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub straight: Option<StraightDto>,
    /// The final arc, from `P2` to the goal pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub final_turn: Option<ArcDto>,
    /// Only with `sample_step`: points every `sample_step` metres, first the start pose at `s = 0`,
    /// last exactly the goal pose.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub samples: Option<Vec<SampleDto>>,
    /// Addition to the v1 contract: what the independent geometric check measured.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub verification: Option<VerificationDto>,
    /// Only with `all_roots`: every distinct verified path of this type, shortest first.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roots: Option<Vec<RootDto>>,
    /// Only when not found: why, for humans.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
}

impl PartialSchema for CandidateDto {
    fn schema() -> RefOr<Schema> {
        let one_of = OneOfBuilder::new()
            .item(RefOr::Ref(utoipa::openapi::Ref::from_schema_name("FoundCandidate")))
            .item(RefOr::Ref(utoipa::openapi::Ref::from_schema_name("MissingCandidate")))
            .description(Some(
                "One of the four CSC candidates: a FoundCandidate (found: true) with its geometry, or a \
                 MissingCandidate (found: false) with the reason.",
            ))
            .build();
        RefOr::T(Schema::OneOf(one_of))
    }
}

impl ToSchema for CandidateDto {
    fn name() -> std::borrow::Cow<'static, str> {
        "Candidate".into()
    }

    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("FoundCandidate".into(), with_found(FoundCandidate::schema(), true)));
        schemas.push(("MissingCandidate".into(), with_found(MissingCandidate::schema(), false)));
        FoundCandidate::schemas(schemas);
        MissingCandidate::schemas(schemas);
    }
}

/// `schema` with its `found` property fixed to `value` (`enum: [value]`): what tells the two kinds
/// of candidate apart.
fn with_found(schema: RefOr<Schema>, value: bool) -> RefOr<Schema> {
    let RefOr::T(Schema::Object(mut object)) = schema else { return schema };
    if let Some(RefOr::T(Schema::Object(found))) = object.properties.get_mut("found") {
        found.enum_values = Some(vec![value.into()]);
    }
    RefOr::T(Schema::Object(object))
}

/// A candidate type that has a path: its geometry, flight data and verification.
#[allow(dead_code)] // documents the found form of `CandidateDto`; never constructed
#[derive(ToSchema)]
#[schema(title = "FoundCandidate")]
pub struct FoundCandidate {
    /// `CSC1` .. `CSC4`.
    pub id: CandidateId,
    /// Kind of the initial arc.
    pub initial_arc: ArcKindDto,
    /// Kind of the final arc.
    pub final_arc: ArcKindDto,
    /// Always `true`.
    pub found: bool,
    /// Total length, metres: the three pieces added up.
    pub length: f64,
    /// The lowest and highest climb angle along the path, exact.
    pub climb_angle: ClimbRangeDto,
    /// The lowest and highest altitude (local `z`) along the path, exact.
    pub altitude: AltitudeRangeDto,
    /// Only with a known airspeed: time to fly the path, seconds.
    pub duration: Option<f64>,
    /// Only with `climb_angle_limits` or `altitude_limits`: whether the climb angle and the
    /// altitude stay within them everywhere.
    pub within_limits: Option<bool>,
    /// Only in a wind: where the air path ends in the air mass's frame, `goal - wind * duration`.
    pub virtual_goal: Option<Vec3>,
    /// The initial arc, from the start pose to `P1`.
    pub initial_turn: ArcDto,
    /// The straight segment `P1 -> P2`.
    pub straight: StraightDto,
    /// The final arc, from `P2` to the goal pose.
    pub final_turn: ArcDto,
    /// Only with `sample_step`: points every `sample_step` metres, first the start pose at `s = 0`,
    /// last exactly the goal pose.
    pub samples: Option<Vec<SampleDto>>,
    /// What the independent geometric check measured.
    pub verification: VerificationDto,
    /// Only with `all_roots`: every distinct verified path of this type, shortest first; the
    /// first is this candidate's own path.
    pub roots: Option<Vec<RootDto>>,
}

/// One root of a type's closure equations (with `all_roots`): a verified path of that type, with
/// the same geometry, flight data and verification as a candidate's.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = Root)]
pub struct RootDto {
    /// Total length, metres: the three pieces added up.
    pub length: f64,
    /// The lowest and highest climb angle along the path, exact.
    pub climb_angle: ClimbRangeDto,
    /// The lowest and highest altitude (local `z`) along the path, exact.
    pub altitude: AltitudeRangeDto,
    /// Only with a known airspeed: time to fly the path, seconds.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duration: Option<f64>,
    /// Only with `climb_angle_limits` or `altitude_limits`: whether the climb angle and the
    /// altitude stay within them everywhere.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub within_limits: Option<bool>,
    /// The initial arc, from the start pose to `P1`.
    pub initial_turn: ArcDto,
    /// The straight segment `P1 -> P2`.
    pub straight: StraightDto,
    /// The final arc, from `P2` to the goal pose.
    pub final_turn: ArcDto,
    /// What the independent geometric check measured.
    pub verification: VerificationDto,
}

/// A candidate type without a path, and why.
#[allow(dead_code)] // documents the not-found form of `CandidateDto`; never constructed
#[derive(ToSchema)]
#[schema(title = "MissingCandidate")]
pub struct MissingCandidate {
    /// `CSC1` .. `CSC4`.
    pub id: CandidateId,
    /// Kind of the initial arc.
    pub initial_arc: ArcKindDto,
    /// Kind of the final arc.
    pub final_arc: ArcKindDto,
    /// Always `false`.
    pub found: bool,
    /// Why, for humans.
    pub reason: String,
}

impl CandidateDto {
    /// A candidate with its id and arc kinds and nothing else (not found, no reason yet).
    pub fn bare(id: CandidateId, initial_arc: ArcKindDto, final_arc: ArcKindDto) -> Self {
        Self {
            id,
            initial_arc,
            final_arc,
            found: false,
            length: None,
            climb_angle: None,
            altitude: None,
            duration: None,
            within_limits: None,
            virtual_goal: None,
            initial_turn: None,
            straight: None,
            final_turn: None,
            samples: None,
            verification: None,
            roots: None,
            reason: None,
        }
    }
}

/// Minimum turn radii of the vehicle.
#[derive(Debug, Clone, Serialize, ToSchema)]
#[schema(as = TurnRadius)]
pub struct TurnRadiusDto {
    /// `r_h = r(0)`, metres.
    pub horizontal: f64,
    /// `r_v = r(pi/2)`, metres.
    pub vertical: f64,
}

/// The four CSC candidates and the optimal one.
#[derive(Debug, Clone, Serialize, ToSchema)]
pub struct PlanResponse {
    /// Id of the shortest found candidate (within `climb_angle_limits` when given), or null when
    /// there is none.
    #[schema(required = true)]
    pub optimal: Option<CandidateId>,
    /// Only when `optimal` is null: why, for humans.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub reason: Option<String>,
    /// `|goal - start|`, metres.
    pub distance: f64,
    /// `4 r_v`, metres: the existence threshold the distance exceeds.
    pub min_distance: f64,
    /// The vehicle's minimum turn radii.
    pub turn_radius: TurnRadiusDto,
    /// Exactly four, in the order CSC1, CSC2, CSC3, CSC4.
    #[schema(min_items = 4, max_items = 4)]
    pub candidates: Vec<CandidateDto>,
}

/// Liveness.
#[derive(Debug, Clone, Serialize, Deserialize, ToSchema)]
pub struct Health {
    /// Always `ok`.
    #[schema(example = "ok")]
    pub status: String,
}

/// `?format=`: how a plan or route is written.
#[allow(dead_code)] // documents the query parameter; the handler parses it (crate::export::Format)
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
pub enum FormatParam {
    /// The JSON response (`application/json`), the default.
    Json,
    /// RFC 7946 GeoJSON (`application/geo+json`), `[longitude, latitude, altitude]`; needs `origin`.
    Geojson,
    /// KML 2.2 (`application/vnd.google-earth.kml+xml`), altitudes absolute; needs `origin`.
    Kml,
    /// A QGroundControl `.plan` (`application/json`): the optimal path or the route as NAV_WAYPOINT
    /// items at `chord_tolerance`, frame 3, the origin as home; needs `origin`.
    Qgc,
    /// A QGC WPL 110 waypoint file (`text/plain`), the same items, line 0 the origin; needs `origin`.
    Wpl,
    /// CSV (`text/csv`), one row per point: `candidate,s,t,x,y,z,dx,dy,dz,climb_angle` and
    /// `latitude,longitude,altitude` with an origin.
    Csv,
}

/// A QGroundControl `.plan` file, as `?format=qgc` writes it (the fields QGC reads; see
/// `src/export/qgc.rs`).
#[allow(dead_code, non_snake_case)] // documents the qgc export; written by crate::export::qgc
#[derive(ToSchema)]
#[schema(title = "QgcPlan")]
pub struct QgcPlan {
    /// Always `Plan`.
    #[schema(example = "Plan")]
    pub fileType: String,
    /// File format version, 1.
    pub version: u8,
    /// `csc3d`.
    pub groundStation: String,
    /// The mission: `plannedHomePosition` (the origin) and `items`, one `SimpleItem` of command 16
    /// (NAV_WAYPOINT) in frame 3 (altitude relative to home) per waypoint.
    #[schema(value_type = Object)]
    pub mission: serde_json::Value,
    /// Empty.
    #[schema(value_type = Object)]
    pub geoFence: serde_json::Value,
    /// Empty.
    #[schema(value_type = Object)]
    pub rallyPoints: serde_json::Value,
}

/// What `/v1/plan` answers as `application/json`: the plan, or with `?format=qgc` a QGroundControl
/// plan file.
#[allow(dead_code)] // documents the response body
pub struct PlanOrQgc;

impl PartialSchema for PlanOrQgc {
    fn schema() -> RefOr<Schema> {
        json_or_qgc("PlanResponse", "The plan (the default), or with ?format=qgc a QGroundControl plan file")
    }
}

impl ToSchema for PlanOrQgc {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("PlanResponse".into(), PlanResponse::schema()));
        PlanResponse::schemas(schemas);
        schemas.push(("QgcPlan".into(), QgcPlan::schema()));
    }
}

/// What `/v1/route` answers as `application/json`: the route, or a QGroundControl plan file.
#[allow(dead_code)] // documents the response body
pub struct RouteOrQgc;

impl PartialSchema for RouteOrQgc {
    fn schema() -> RefOr<Schema> {
        json_or_qgc(
            "RouteResponse",
            "The route (the default), or with ?format=qgc a QGroundControl plan file",
        )
    }
}

impl ToSchema for RouteOrQgc {
    fn schemas(schemas: &mut Vec<(String, RefOr<Schema>)>) {
        schemas.push(("RouteResponse".into(), RouteResponse::schema()));
        RouteResponse::schemas(schemas);
        schemas.push(("QgcPlan".into(), QgcPlan::schema()));
    }
}

fn json_or_qgc(response: &str, description: &str) -> RefOr<Schema> {
    let one_of = OneOfBuilder::new()
        .item(RefOr::Ref(utoipa::openapi::Ref::from_schema_name(response)))
        .item(RefOr::Ref(utoipa::openapi::Ref::from_schema_name("QgcPlan")))
        .description(Some(description))
        .build();
    RefOr::T(Schema::OneOf(one_of))
}
