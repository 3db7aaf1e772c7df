//! Local east-north-up metres <-> WGS-84 latitude, longitude and ellipsoidal height, through the
//! `map_3d` crate (the ellipsoid maths is not written here).
//!
//! The local frame is the tangent plane at the origin: x east, y north, z along the ellipsoid's
//! normal there. So `z` is not altitude: a point 10 km from the origin at `z = 0` is about 8 m
//! above the ellipsoid, because the ellipsoid curves away below the plane.

use map_3d::Ellipsoid;
use nalgebra::Vector3;

use crate::model::Origin;

/// WGS-84 coordinates: degrees, degrees, metres above the ellipsoid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geodetic {
    /// Latitude, degrees north.
    pub latitude: f64,
    /// Longitude, degrees east, in `[-180, 180]`.
    pub longitude: f64,
    /// Height above the WGS-84 ellipsoid, metres.
    pub altitude: f64,
}

/// The WGS-84 coordinates of local ENU `position` (metres) about `origin`.
pub fn to_geodetic(origin: &Origin, position: &Vector3<f64>) -> Geodetic {
    let (lat, lon, alt) = map_3d::enu2geodetic(
        position.x,
        position.y,
        position.z,
        origin.latitude().to_radians(),
        origin.longitude().to_radians(),
        origin.altitude(),
        Ellipsoid::WGS84,
    );
    Geodetic { latitude: lat.to_degrees(), longitude: lon.to_degrees(), altitude: alt }
}

/// The local ENU position (metres) of WGS-84 `point` about `origin`: the inverse of
/// [`to_geodetic`].
pub fn to_local(origin: &Origin, point: &Geodetic) -> Vector3<f64> {
    let (e, n, u) = map_3d::geodetic2enu(
        point.latitude.to_radians(),
        point.longitude.to_radians(),
        point.altitude,
        origin.latitude().to_radians(),
        origin.longitude().to_radians(),
        origin.altitude(),
        Ellipsoid::WGS84,
    );
    Vector3::new(e, n, u)
}
