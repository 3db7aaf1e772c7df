//! The vehicle, its inclination-dependent turn radius, and the validated planning problem.
//!
//! Everything here is pure: constructors check their inputs and return a typed error, so that a
//! [`Problem`] that exists is one the solver can always work on (finite, normalised directions,
//! a physically meaningful vehicle, start and goal far enough apart).

mod limits;
mod wind;

pub use limits::{AltitudeLimits, ClimbLimits, FlightLimits};
pub use wind::Wind;

use nalgebra::{Unit, Vector3};
use thiserror::Error;

/// Standard gravity (m/s^2), the default when a request gives none.
pub const STANDARD_GRAVITY: f64 = 9.80665;

/// Smallest Euclidean norm accepted for a direction vector before it is normalised.
///
/// A direction is only a direction; a vector shorter than this is far more likely to be a client
/// bug (a zero vector with rounding noise) than an intent, and normalising it would amplify noise.
pub const MIN_DIRECTION_NORM: f64 = 1e-9;

/// Largest accepted magnitude of a position coordinate, metres (a million kilometres).
///
/// The solver builds and verifies every path relative to the start pose, so where a problem sits
/// does not change its answer; but the path is returned in the caller's frame, where a coordinate
/// `x` carries a rounding error of about `|x| * 1.1e-16`. At this bound that is 0.1 micrometre,
/// far inside the verifier's tolerances; beyond it, the returned geometry would no longer be as
/// exact as the verification says. Any mission in a local frame is far inside it.
pub const MAX_COORDINATE: f64 = 1e9;

/// Largest rounding of the caller's frame, relative to the turn radius, that a problem may carry.
///
/// A path is verified relative to its start, then written in the caller's frame, where each
/// coordinate is rounded to an ulp of its magnitude: on an arc of radius `r_h` that turns the
/// directions read from the path by up to about `4 |x| eps / r_h`. Past this bound (a turn radius
/// of 2e-11 m at 1000 m, say, found by fuzzing) the numbers cannot hold the path, so the problem is
/// refused; the bound is [`coordinate_limit`].
pub const FRAME_ROUNDING: f64 = 1e-6;

/// The bound of a [`ModelError::OutOfRange`] as its message says it.
fn limit_text(limit: f64) -> String {
    if limit >= MAX_COORDINATE {
        format!("{MAX_COORDINATE:e} m")
    } else {
        format!(
            "{} m for this vehicle's turn radius (farther out, a coordinate's rounding is more than 1e-6 of the \
             radius: move the frame's origin nearer)",
            Metres(limit)
        )
    }
}

/// The largest coordinate magnitude accepted for `vehicle`: [`MAX_COORDINATE`], or less for a
/// vehicle whose turns are under a metre (see [`FRAME_ROUNDING`]).
pub fn coordinate_limit(vehicle: &Vehicle) -> f64 {
    MAX_COORDINATE.min(vehicle.horizontal_radius() * FRAME_ROUNDING / (4.0 * f64::EPSILON))
}

/// Largest accepted ratio of the start-goal distance to the vertical turn radius (for
/// `r_v = 20 m`, 200,000 km).
///
/// Beyond it the turns shrink towards the floating-point resolution of the straight segment and
/// the closure can no longer be verified reliably (measured: every type found and verified up to
/// 1e7 in 80 directions per decade; 2 of 80 missed at 1e8).
pub const MAX_DISTANCE_RATIO: f64 = 1e7;

/// The least distance, in `r_v`, of a virtual goal from the start ([`Problem::virtual_goal`]):
/// closer, the direction from the start to it, which the seeding's search region is centred on,
/// is lost to rounding (at zero it does not exist).
pub const COINCIDENT_DISTANCE: f64 = 1e-9;

/// Why a vehicle or a problem could not be built.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ModelError {
    /// Airspeed must be finite and positive.
    #[error("airspeed must be a finite number > 0 m/s, got {0}")]
    Airspeed(f64),
    /// Load factor must be finite and above one (a level turn needs lift above weight).
    #[error("max_load_factor must be a finite number > 1, got {0}")]
    LoadFactor(f64),
    /// Gravity must be finite and positive.
    #[error("gravity must be a finite number > 0 m/s^2, got {0}")]
    Gravity(f64),
    /// Radii must satisfy `0 < r_h < r_v`, both finite.
    #[error("turn radii must be finite with 0 < horizontal ({horizontal}) < vertical ({vertical}) m")]
    Radii {
        /// Given horizontal turn radius.
        horizontal: f64,
        /// Given vertical turn radius.
        vertical: f64,
    },
    /// The parameters are individually valid but the derived radii are not finite and positive.
    #[error("the vehicle's turn radii are not representable (r_h = {horizontal}, r_v = {vertical} m)")]
    Unrepresentable {
        /// Derived horizontal turn radius.
        horizontal: f64,
        /// Derived vertical turn radius.
        vertical: f64,
    },
    /// A position coordinate is not finite.
    #[error("position must have three finite coordinates")]
    Position,
    /// A position coordinate is beyond [`MAX_COORDINATE`] in magnitude, or beyond the smaller
    /// [`coordinate_limit`] of a vehicle with turns under a metre.
    #[error("position coordinate {} m is beyond the accepted range of +-{}", Metres(*.coordinate), limit_text(*.limit))]
    OutOfRange {
        /// Which pose.
        end: End,
        /// The offending coordinate, metres.
        coordinate: f64,
        /// The bound it is beyond, metres.
        limit: f64,
    },
    /// A direction is not finite or too short to normalise.
    #[error("direction must be finite with norm >= {MIN_DIRECTION_NORM:e}, got norm {0:e}")]
    Direction(f64),
    /// The origin must be a point on or near the ellipsoid.
    #[error(
        "origin must have latitude in [-90, 90] and longitude in [-180, 180] degrees and altitude within +-1e7 m, got \
         {latitude}, {longitude}, {altitude}"
    )]
    Origin {
        /// Given latitude, degrees.
        latitude: f64,
        /// Given longitude, degrees.
        longitude: f64,
        /// Given altitude, metres.
        altitude: f64,
    },
    /// Climb-angle limits must be finite with `-pi/2 <= min <= 0 <= max <= pi/2`.
    #[error(
        "climb_angle_limits must be finite radians with -pi/2 <= min <= 0 <= max <= pi/2, got min {min}, max {max}"
    )]
    ClimbLimits {
        /// Given steepest descent.
        min: f64,
        /// Given steepest climb.
        max: f64,
    },
    /// A wind must be finite and slower than the airspeed.
    #[error(
        "the wind's speed {speed} m/s must be below the airspeed {airspeed} m/s (some goals could never be reached)"
    )]
    Wind {
        /// `|w|`, m/s.
        speed: f64,
        /// The airspeed, m/s.
        airspeed: f64,
    },
    /// Altitude limits must be finite metres with `min <= max`.
    #[error("altitude_limits must be finite metres with min <= max, got min {min}, max {max}")]
    AltitudeLimits {
        /// Given floor.
        min: f64,
        /// Given ceiling.
        max: f64,
    },
    /// Start and goal fail the existence check `|Xf - X0| > 4 r_v`.
    #[error("distance {} m must exceed 4*r_v = {} m", Metres(*.distance), Metres(*.min_distance))]
    TooClose {
        /// `|Xf - X0|` in metres.
        distance: f64,
        /// `4 r_v` in metres.
        min_distance: f64,
    },
    /// Start and goal are too far apart for the turn radius (or their distance overflows).
    #[error(
        "distance {} m exceeds {MAX_DISTANCE_RATIO:e} * r_v = {} m; the turns would be below numerical resolution",
        Metres(*.distance),
        Metres(*.max_distance)
    )]
    TooFar {
        /// `|Xf - X0|` in metres.
        distance: f64,
        /// The largest distance accepted for this vehicle, in metres.
        max_distance: f64,
    },
}

/// One of a problem's two poses.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum End {
    /// The start pose.
    Start,
    /// The goal pose.
    Goal,
}

/// A length in metres, written for people: three decimals in the range where that is exact enough
/// to read (`458.257`), five significant digits in scientific notation outside it (`7.0000e-300`,
/// `1.1456e9`), so that a message never shows a tiny distance as `0.000` or a large one with
/// sixteen digits of noise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Metres(pub f64);

impl std::fmt::Display for Metres {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let magnitude = self.0.abs();
        if self.0 == 0.0 || !self.0.is_finite() || (1e-3..1e7).contains(&magnitude) {
            write!(f, "{:.3}", self.0)
        } else {
            write!(f, "{:.4e}", self.0)
        }
    }
}

/// The radius law `r(s) = c (s + sqrt(m + s^2))` of a plane with `sin(psi) = s`, with
/// `m = eta^2 - 1` and `c = va^2 / (g m)`.
///
/// This is MODEL.md's `r(psi) = va^2 / (g (-sin psi + sqrt(eta^2 + sin^2 psi - 1)))` multiplied
/// through by the conjugate `s + sqrt(m + s^2)`: the denominator becomes `m`, and the subtraction
/// that cancels for `eta` close to one is gone. It is the one definition of the law: the vehicle
/// evaluates it in metres, the solver in units of `r_v` ([`RadiusLaw::scaled`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadiusLaw {
    c: f64,
    m: f64,
}

impl RadiusLaw {
    /// `r(s)` for `s = sin(psi)` in `[0, 1]`.
    #[inline]
    pub fn radius(&self, s: f64) -> f64 {
        self.c * (s + (self.m + s * s).sqrt())
    }

    /// `r(s)` and its derivative `dr/ds = c (1 + s / sqrt(m + s^2))`.
    #[inline]
    pub fn radius_and_slope(&self, s: f64) -> (f64, f64) {
        let q = (self.m + s * s).sqrt();
        (self.c * (s + q), self.c * (1.0 + s / q))
    }

    /// `(c, m)` of `r(s) = c (s + sqrt(m + s^2))`, for code that evaluates the law itself (the
    /// seeding's vector kernel), in the same operations as [`RadiusLaw::radius`].
    pub(crate) fn coefficients(&self) -> (f64, f64) {
        (self.c, self.m)
    }

    /// The same law with lengths divided by `unit`.
    pub fn scaled(&self, unit: f64) -> Self {
        Self { c: self.c / unit, m: self.m }
    }
}

/// The Euclidean norm of `v` without overflow (components near `1e308`) or underflow (near
/// `1e-300`): where the plain norm's squares would leave the normal range it is computed after
/// dividing by the largest component. In between it is the plain norm, bit for bit.
pub fn scaled_norm(v: &Vector3<f64>) -> f64 {
    let plain = v.norm();
    if (1e-150..1e150).contains(&plain) {
        return plain;
    }
    let scale = v.amax();
    if scale > 0.0 && scale.is_finite() { scale * (v / scale).norm() } else { scale }
}

/// A fixed-wing vehicle flying at constant airspeed with a bounded load factor.
///
/// The minimum turn radius in a plane inclined by `psi` to the horizontal is
/// `r(psi) = va^2 / (g * (-sin psi + sqrt(eta^2 + sin^2 psi - 1)))` (MODEL.md), evaluated here in the
/// cancellation-free form `r = c * (s + sqrt(m + s^2))` with `s = sin psi`, `m = eta^2 - 1`,
/// `c = va^2 / (g m)`, which stays accurate when `eta` is close to one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Vehicle {
    airspeed: f64,
    load_factor: f64,
    gravity: f64,
    law: RadiusLaw,
    r_h: f64,
    r_v: f64,
}

impl Vehicle {
    /// A vehicle from airspeed (m/s), maximum load factor and gravity (m/s^2).
    ///
    /// # Errors
    /// [`ModelError::Airspeed`], [`ModelError::LoadFactor`], [`ModelError::Gravity`] for a
    /// non-finite or out-of-range parameter; [`ModelError::Unrepresentable`] when the derived radii
    /// overflow or underflow.
    pub fn from_performance(airspeed: f64, load_factor: f64, gravity: f64) -> Result<Self, ModelError> {
        if !(airspeed.is_finite() && airspeed > 0.0) {
            return Err(ModelError::Airspeed(airspeed));
        }
        if !(load_factor.is_finite() && load_factor > 1.0) {
            return Err(ModelError::LoadFactor(load_factor));
        }
        if !(gravity.is_finite() && gravity > 0.0) {
            return Err(ModelError::Gravity(gravity));
        }
        // eta^2 - 1 = (eta - 1)(eta + 1) keeps precision for eta just above one.
        let m = (load_factor - 1.0) * (load_factor + 1.0);
        let c = airspeed * airspeed / (gravity * m);
        Self::finish(airspeed, load_factor, gravity, m, c)
    }

    /// A vehicle from its horizontal and vertical minimum turn radii (m), `0 < r_h < r_v`.
    ///
    /// With `rho = r_v / r_h`: `eta = (rho^2 + 1) / (rho^2 - 1)` and `va^2 / g = r_v (eta - 1)`;
    /// the airspeed is reported for standard gravity.
    ///
    /// # Errors
    /// [`ModelError::Radii`] unless both radii are finite and `0 < r_h < r_v`;
    /// [`ModelError::Unrepresentable`] when the radii are so close that the load factor overflows.
    pub fn from_radii(horizontal: f64, vertical: f64) -> Result<Self, ModelError> {
        if !(horizontal.is_finite() && vertical.is_finite() && horizontal > 0.0 && horizontal < vertical) {
            return Err(ModelError::Radii { horizontal, vertical });
        }
        let rho = vertical / horizontal;
        let rho2m1 = (rho - 1.0) * (rho + 1.0);
        let load_factor = 1.0 + 2.0 / rho2m1;
        // m = eta^2 - 1 = 4 rho^2 / (rho^2 - 1)^2 and c = r_v (rho^2 - 1) / (2 rho^2), in closed form.
        let m = 4.0 * rho * rho / (rho2m1 * rho2m1);
        let c = vertical * rho2m1 / (2.0 * rho * rho);
        let va2_over_g = vertical * 2.0 / rho2m1;
        let airspeed = (va2_over_g * STANDARD_GRAVITY).sqrt();
        if !(load_factor.is_finite() && m.is_finite() && airspeed.is_finite()) {
            return Err(ModelError::Unrepresentable { horizontal, vertical });
        }
        // The radii are reported as given: recomputed from (c, m) they would come back an ulp off
        // (100 as 100.00000000000001). The law itself keeps (c, m), a relative ulp from them.
        Self::finish(airspeed, load_factor, STANDARD_GRAVITY, m, c).map(|v| Self {
            r_h: horizontal,
            r_v: vertical,
            ..v
        })
    }

    fn finish(airspeed: f64, load_factor: f64, gravity: f64, m: f64, c: f64) -> Result<Self, ModelError> {
        let r_h = c * m.sqrt();
        let r_v = c * (1.0 + (m + 1.0).sqrt());
        // Every factor is positive by construction, so what can go wrong is overflow (inf), underflow
        // (zero or subnormal) and inf * 0 (NaN): `is_normal` refuses all of them. A non-finite `m`
        // makes `c` zero or NaN, so it is refused through `c`.
        let ok = |r: f64| r.is_normal();
        if !(ok(r_h) && ok(r_v) && ok(c) && r_h < r_v) {
            return Err(ModelError::Unrepresentable { horizontal: r_h, vertical: r_v });
        }
        Ok(Self { airspeed, load_factor, gravity, law: RadiusLaw { c, m }, r_h, r_v })
    }

    /// Airspeed in m/s.
    pub fn airspeed(&self) -> f64 {
        self.airspeed
    }

    /// Maximum load factor (dimensionless, > 1).
    pub fn load_factor(&self) -> f64 {
        self.load_factor
    }

    /// Gravity in m/s^2.
    pub fn gravity(&self) -> f64 {
        self.gravity
    }

    /// Minimum turn radius of a horizontal turn, `r(0)`, in metres (the smallest of all planes).
    pub fn horizontal_radius(&self) -> f64 {
        self.r_h
    }

    /// Minimum turn radius of a vertical loop, `r(pi/2)`, in metres (the largest of all planes).
    pub fn vertical_radius(&self) -> f64 {
        self.r_v
    }

    /// Minimum turn radius (m) in a plane inclined by `inclination` radians to the horizontal.
    ///
    /// Only `|sin(inclination)|` matters: a plane tilted either way has the same radius.
    pub fn radius(&self, inclination: f64) -> f64 {
        self.radius_from_sin(inclination.sin().abs())
    }

    /// Minimum turn radius (m) for a plane with `sin(psi) = s`, `s` in `[0, 1]`.
    #[inline]
    pub fn radius_from_sin(&self, s: f64) -> f64 {
        self.law.radius(s)
    }

    /// The radius law in metres.
    pub fn law(&self) -> &RadiusLaw {
        &self.law
    }
}

/// A position and a unit flight direction.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pose {
    /// Position in metres.
    pub position: Vector3<f64>,
    /// Unit flight direction.
    pub direction: Unit<Vector3<f64>>,
}

impl Pose {
    /// A pose from a position and any finite direction of norm at least [`MIN_DIRECTION_NORM`].
    ///
    /// # Errors
    /// [`ModelError::Position`] for a non-finite coordinate, [`ModelError::Direction`] for a
    /// non-finite or too-short direction.
    pub fn new(position: Vector3<f64>, direction: Vector3<f64>) -> Result<Self, ModelError> {
        if !position.iter().all(|c| c.is_finite()) {
            return Err(ModelError::Position);
        }
        Ok(Self { position, direction: unit_direction(direction)? })
    }
}

/// Normalises a direction, refusing non-finite or too-short vectors.
///
/// The norm is [`scaled_norm`], so it neither overflows nor underflows.
pub fn unit_direction(v: Vector3<f64>) -> Result<Unit<Vector3<f64>>, ModelError> {
    if !v.iter().all(|c| c.is_finite()) {
        return Err(ModelError::Direction(f64::NAN));
    }
    let scale = v.amax();
    let norm = scaled_norm(&v);
    // The components are finite, so the norm is too: no NaN to slip through this comparison.
    if norm < MIN_DIRECTION_NORM {
        return Err(ModelError::Direction(norm));
    }
    Ok(Unit::new_normalize(v / scale))
}

/// The largest coordinate of `position` in magnitude if it is beyond [`MAX_COORDINATE`].
pub fn out_of_range(position: &Vector3<f64>) -> Option<f64> {
    beyond(position, MAX_COORDINATE)
}

/// The largest coordinate of `position` in magnitude if it is beyond `limit`.
fn beyond(position: &Vector3<f64>, limit: f64) -> Option<f64> {
    position.iter().copied().max_by(|a, b| a.abs().total_cmp(&b.abs())).filter(|c| c.abs() > limit)
}

/// The WGS-84 point at the local frame's origin: the frame is then east-north-up on the tangent
/// plane there (x east, y north, z up along the ellipsoid normal).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Origin {
    latitude: f64,
    longitude: f64,
    altitude: f64,
}

impl Origin {
    /// An origin from latitude and longitude in degrees and ellipsoidal height in metres.
    ///
    /// # Errors
    /// [`ModelError::Origin`] unless the latitude is in `[-90, 90]`, the longitude in
    /// `[-180, 180]` and the height finite within `+-1e7` m.
    pub fn new(latitude: f64, longitude: f64, altitude: f64) -> Result<Self, ModelError> {
        if (-90.0..=90.0).contains(&latitude)
            && (-180.0..=180.0).contains(&longitude)
            && (-1e7..=1e7).contains(&altitude)
        {
            Ok(Self { latitude, longitude, altitude })
        } else {
            Err(ModelError::Origin { latitude, longitude, altitude })
        }
    }

    /// Latitude, degrees.
    pub fn latitude(&self) -> f64 {
        self.latitude
    }

    /// Longitude, degrees.
    pub fn longitude(&self) -> f64 {
        self.longitude
    }

    /// Ellipsoidal height, metres.
    pub fn altitude(&self) -> f64 {
        self.altitude
    }
}

/// A validated planning problem: the only way into the solver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Problem {
    start: Pose,
    goal: Pose,
    vehicle: Vehicle,
}

impl Problem {
    /// Checks the existence condition `|Xf - X0| > 4 r_v` (MODEL.md) and the numerical range.
    ///
    /// The distance is a [`scaled_norm`], so `1e-300` m and `1e160` m are reported as what they
    /// are, not as `0` and `inf`.
    ///
    /// # Errors
    /// [`ModelError::TooFar`] when the distance is not finite or exceeds [`MAX_DISTANCE_RATIO`]
    /// vertical radii; [`ModelError::TooClose`] when the existence check fails;
    /// [`ModelError::OutOfRange`] for a coordinate beyond [`coordinate_limit`] (start first).
    pub fn new(start: Pose, goal: Pose, vehicle: Vehicle) -> Result<Self, ModelError> {
        Self::checked(start, goal, vehicle, 4.0 * vehicle.vertical_radius())
    }

    /// A problem whose goal is a virtual goal of the wind search ([`crate::solver::wind`]): the
    /// checks of [`Problem::new`] but the existence condition. `|Xf - X0| > 4 r_v` is what the
    /// poses a client sends must meet (under it the paper's construction promises every type a
    /// root); a virtual goal `goal - w T` may come closer, where some types still have roots and
    /// others none, and the solver's verifier decides which are returned. The goal must still be
    /// more than [`COINCIDENT_DISTANCE`] `r_v` from the start: the direction to it must exist.
    ///
    /// # Errors
    /// As [`Problem::new`], with [`ModelError::TooClose`] only at [`COINCIDENT_DISTANCE`] `r_v` or
    /// closer.
    pub fn virtual_goal(start: Pose, goal: Pose, vehicle: Vehicle) -> Result<Self, ModelError> {
        Self::checked(start, goal, vehicle, COINCIDENT_DISTANCE * vehicle.vertical_radius())
    }

    /// [`Problem::new`]'s checks with the existence threshold `min_distance`, metres.
    fn checked(start: Pose, goal: Pose, vehicle: Vehicle, min_distance: f64) -> Result<Self, ModelError> {
        let distance = scaled_norm(&(goal.position - start.position));
        let max_distance = MAX_DISTANCE_RATIO * vehicle.vertical_radius();
        if !distance.is_finite() || distance > max_distance {
            return Err(ModelError::TooFar { distance, max_distance });
        }
        if distance <= min_distance {
            return Err(ModelError::TooClose { distance, min_distance });
        }
        let limit = coordinate_limit(&vehicle);
        for (end, pose) in [(End::Start, &start), (End::Goal, &goal)] {
            if let Some(coordinate) = beyond(&pose.position, limit) {
                return Err(ModelError::OutOfRange { end, coordinate, limit });
            }
        }
        Ok(Self { start, goal, vehicle })
    }

    /// The same problem translated so that the start is at the origin: the frame in which the
    /// solver builds and verifies paths, so that where a problem sits cannot change its answer.
    pub fn relative_to_start(&self) -> Self {
        let at = |p: &Pose, position| Pose { position, direction: p.direction };
        Self {
            start: at(&self.start, Vector3::zeros()),
            goal: at(&self.goal, self.goal.position - self.start.position),
            vehicle: self.vehicle,
        }
    }

    /// Start pose.
    pub fn start(&self) -> &Pose {
        &self.start
    }

    /// Goal pose.
    pub fn goal(&self) -> &Pose {
        &self.goal
    }

    /// Vehicle.
    pub fn vehicle(&self) -> &Vehicle {
        &self.vehicle
    }

    /// `|Xf - X0|` in metres.
    pub fn distance(&self) -> f64 {
        scaled_norm(&(self.goal.position - self.start.position))
    }

    /// `4 r_v` in metres: the existence threshold.
    pub fn min_distance(&self) -> f64 {
        4.0 * self.vehicle.vertical_radius()
    }

    /// The same manoeuvre flown backwards: from the goal with `-v2` to the start with `-v1`.
    pub fn reversed(&self) -> Self {
        let flip = |p: &Pose| Pose { position: p.position, direction: -p.direction };
        Self { start: flip(&self.goal), goal: flip(&self.start), vehicle: self.vehicle }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    #[test]
    fn radius_law_matches_the_paper_example() {
        let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        assert_relative_eq!(v.horizontal_radius(), 34.5581, epsilon = 1e-3);
        assert_relative_eq!(v.vertical_radius(), 114.5643, epsilon = 1e-3);
        assert_relative_eq!(v.radius(0.0), v.horizontal_radius(), max_relative = 1e-14);
        assert_relative_eq!(v.radius(std::f64::consts::FRAC_PI_2), v.vertical_radius(), max_relative = 1e-14);
        // The textbook form, for an intermediate inclination.
        let psi: f64 = 0.7;
        let textbook =
            15.0f64.powi(2) / (9.81 * (-psi.sin() + (1.2002f64.powi(2) + psi.sin().powi(2) - 1.0).sqrt()));
        assert_relative_eq!(v.radius(psi), textbook, max_relative = 1e-12);
    }

    #[test]
    fn radii_are_reported_exactly_as_given() {
        for (rh, rv) in [(25.5, 100.0), (34.55814272915891, 114.56433474782102), (1e-3, 1.0 + 1e-12)] {
            let v = Vehicle::from_radii(rh, rv).unwrap();
            assert_eq!((v.horizontal_radius(), v.vertical_radius()), (rh, rv));
            assert_relative_eq!(v.radius(0.0), rh, max_relative = 1e-13);
            assert_relative_eq!(v.radius(std::f64::consts::FRAC_PI_2), rv, max_relative = 1e-13);
        }
    }

    #[test]
    fn both_vehicle_forms_agree() {
        let a = Vehicle::from_performance(21.0, 1.7, STANDARD_GRAVITY).unwrap();
        let b = Vehicle::from_radii(a.horizontal_radius(), a.vertical_radius()).unwrap();
        for psi in [0.0, 0.3, 1.0, 1.5] {
            assert_relative_eq!(a.radius(psi), b.radius(psi), max_relative = 1e-12);
        }
        assert_relative_eq!(b.load_factor(), 1.7, max_relative = 1e-12);
        assert_relative_eq!(b.airspeed(), 21.0, max_relative = 1e-12);
    }

    #[test]
    fn invalid_vehicles_are_typed_errors() {
        assert!(matches!(Vehicle::from_performance(0.0, 1.2, 9.81), Err(ModelError::Airspeed(_))));
        assert!(matches!(Vehicle::from_performance(f64::NAN, 1.2, 9.81), Err(ModelError::Airspeed(_))));
        assert!(matches!(Vehicle::from_performance(10.0, 1.0, 9.81), Err(ModelError::LoadFactor(_))));
        assert!(matches!(Vehicle::from_performance(10.0, 1.2, -1.0), Err(ModelError::Gravity(_))));
        assert!(matches!(
            Vehicle::from_performance(1e200, 1.2, 1e-200),
            Err(ModelError::Unrepresentable { .. })
        ));
        assert!(matches!(Vehicle::from_radii(10.0, 10.0), Err(ModelError::Radii { .. })));
        assert!(matches!(Vehicle::from_radii(0.0, 10.0), Err(ModelError::Radii { .. })));
        assert!(matches!(Vehicle::from_radii(20.0, 10.0), Err(ModelError::Radii { .. })));
    }

    #[test]
    fn vehicles_whose_numbers_leave_the_normal_range_are_unrepresentable() {
        let unrepresentable = |v: Result<Vehicle, ModelError>, what: &str| {
            assert!(matches!(v, Err(ModelError::Unrepresentable { .. })), "{what}: {v:?}");
        };
        // r_v = c (1 + sqrt(m + 1)) overflows while r_h = c sqrt(m) and c do not.
        unrepresentable(Vehicle::from_performance(2.1e146, 1.0 + f64::EPSILON, 1.0), "r_v overflows alone");
        // c is subnormal while both radii are normal.
        unrepresentable(Vehicle::from_performance(1e-145, 1e10, 1.0), "c is subnormal alone");
        // At eta = 1e100, 1 + sqrt(m + 1) rounds to sqrt(m): r_h and r_v are the same number.
        unrepresentable(Vehicle::from_performance(1.0, 1e100, 1.0), "r_h equals r_v by rounding");
        // Everything underflows.
        unrepresentable(Vehicle::from_performance(1e-155, 2.0, 1.0), "subnormal radii");
        // From radii: va^2 / g = 2 r_v / (rho^2 - 1) overflows when r_v is huge and rho close to one.
        let rv = 1e300;
        unrepresentable(Vehicle::from_radii(rv * (1.0 - f64::EPSILON), rv), "the airspeed overflows");
        // Just inside: a large but representable vehicle.
        assert!(Vehicle::from_performance(1e100, 1.5, 1.0).is_ok());
    }

    #[test]
    fn metres_read_as_people_write_them() {
        let shown = |x: f64| Metres(x).to_string();
        assert_eq!(shown(0.0), "0.000");
        assert_eq!(shown(458.2573389912841), "458.257");
        assert_eq!(shown(1e-3), "0.001");
        assert_eq!(shown(9.9e-4), "9.9000e-4");
        assert_eq!(shown(-1e7), "-1.0000e7");
        assert_eq!(shown(9_999_999.0), "9999999.000");
        assert_eq!(shown(1e-300), "1.0000e-300");
        assert_eq!(shown(f64::INFINITY), "inf");
        assert_eq!(shown(f64::NAN), "NaN");
    }

    #[test]
    fn directions_are_normalised_or_refused() {
        let d = unit_direction(Vector3::new(1e300, 1e300, 0.0)).unwrap();
        assert_relative_eq!(d.x, std::f64::consts::FRAC_1_SQRT_2, epsilon = 1e-15);
        assert!(unit_direction(Vector3::zeros()).is_err());
        assert!(unit_direction(Vector3::new(1e-10, 0.0, 0.0)).is_err());
        assert!(unit_direction(Vector3::new(f64::INFINITY, 0.0, 0.0)).is_err());
        assert!(unit_direction(Vector3::new(1e-9, 0.0, 0.0)).is_ok());
    }

    #[test]
    fn the_existence_check_states_both_numbers() {
        let v = Vehicle::from_performance(15.0, 1.2002, 9.81).unwrap();
        let s = Pose::new(Vector3::zeros(), Vector3::y()).unwrap();
        let g = Pose::new(Vector3::new(300.0, 0.0, 0.0), Vector3::y()).unwrap();
        let err = Problem::new(s, g, v).unwrap_err();
        assert!(err.to_string().contains("300.000") && err.to_string().contains("458.2"), "{err}");
    }
}
