//! Wire types of flight conditions and flight data: the WGS-84 origin, the climb-angle and altitude
//! limits a request may set and the ranges a path reports, and the frame of directions in a wind.

// ClimbLimitsDto's schema bounds are pi/2 written out (utoipa's attributes take literals, and the
// lint cannot be allowed on the derive's generated impl alone).
#![allow(clippy::approx_constant)]

use serde::{Deserialize, Serialize};
use utoipa::ToSchema;

/// A WGS-84 point: the origin of the local east-north-up frame. `up` is the ellipsoid's normal at
/// the origin, not altitude: 10 km away, the plane z = 0 is about 8 m above the ellipsoid.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = Origin)]
pub struct OriginDto {
    /// Latitude, degrees north, in `[-90, 90]`.
    #[schema(minimum = -90.0, maximum = 90.0, example = 47.397742)]
    pub latitude: f64,
    /// Longitude, degrees east, in `[-180, 180]`.
    #[schema(minimum = -180.0, maximum = 180.0, example = 8.545594)]
    pub longitude: f64,
    /// Height above the WGS-84 ellipsoid, metres, within +-1e7.
    #[schema(minimum = -10000000.0, maximum = 10000000.0, example = 488.0)]
    pub altitude: f64,
}

/// Bounds on the climb angle (radians above the horizontal) anywhere along a path.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = ClimbAngleLimits)]
pub struct ClimbLimitsDto {
    /// Steepest descent allowed, radians, in `[-pi/2, 0]`.
    #[schema(minimum = -1.5707963267948966, maximum = 0.0, example = -0.35)]
    pub min: f64,
    /// Steepest climb allowed, radians, in `[0, pi/2]`.
    #[schema(minimum = 0.0, maximum = 1.5707963267948966, example = 0.35)]
    pub max: f64,
}

/// The frame of a request's directions in a wind.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, ToSchema)]
#[serde(rename_all = "lowercase")]
#[schema(as = DirectionFrame)]
pub enum DirectionFrameDto {
    /// The airframe's direction through the air mass.
    Air,
    /// The direction of the velocity over the ground.
    Ground,
}

/// Bounds on the altitude (local `z`, metres; above the tangent plane with an `origin`) anywhere
/// along a path: a floor and a ceiling.
#[derive(Debug, Clone, Copy, Deserialize, ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(as = AltitudeLimits)]
pub struct AltitudeLimitsDto {
    /// Floor, metres of local `z`; at most `max`.
    #[schema(example = 0.0)]
    pub min: f64,
    /// Ceiling, metres of local `z`.
    #[schema(example = 120.0)]
    pub max: f64,
}

/// The lowest and highest altitude (local `z`) along a path, exact (not sampled).
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[schema(as = AltitudeRange)]
pub struct AltitudeRangeDto {
    /// Lowest point, metres of local `z`.
    pub min: f64,
    /// Highest point, metres of local `z`.
    pub max: f64,
}

/// The lowest and highest climb angle along a path, exact (not sampled).
#[derive(Debug, Clone, Copy, Serialize, ToSchema)]
#[schema(as = ClimbAngleRange)]
pub struct ClimbRangeDto {
    /// Lowest climb angle (steepest descent), radians.
    pub min: f64,
    /// Highest climb angle (steepest climb), radians.
    pub max: f64,
}
