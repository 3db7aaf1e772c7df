//! The limits a path must keep to anywhere along it: its climb angle and its altitude. Validated
//! on construction, like every domain type; whether a path keeps to them is `crate::path::within`.

use super::ModelError;

/// Bounds on the climb angle (the angle of the flight direction above the horizontal, radians) that
/// a path may reach anywhere along it: `-pi/2 <= min <= 0 <= max <= pi/2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClimbLimits {
    min: f64,
    max: f64,
}

impl ClimbLimits {
    /// Limits from a steepest descent `min <= 0` and a steepest climb `max >= 0`, radians.
    ///
    /// # Errors
    /// [`ModelError::ClimbLimits`] unless both are finite with `-pi/2 <= min <= 0 <= max <= pi/2`.
    pub fn new(min: f64, max: f64) -> Result<Self, ModelError> {
        let quarter = std::f64::consts::FRAC_PI_2;
        if (-quarter..=0.0).contains(&min) && (0.0..=quarter).contains(&max) {
            Ok(Self { min, max })
        } else {
            Err(ModelError::ClimbLimits { min, max })
        }
    }

    /// Whether climb angles from `lowest` to `highest` stay within the limits (inclusive).
    /// Whether the limits allow a path exactly when they allow it flown backwards (its climb
    /// angles negated): a descent limit as steep as the climb limit.
    pub fn symmetric(&self) -> bool {
        self.min == -self.max
    }

    pub fn allow(&self, lowest: f64, highest: f64) -> bool {
        lowest >= self.min && highest <= self.max
    }
}

/// Bounds on the altitude (local `z`, metres) that a path may reach anywhere along it: a floor
/// and a ceiling, `min <= max`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AltitudeLimits {
    min: f64,
    max: f64,
}

impl AltitudeLimits {
    /// Limits from a floor `min` and a ceiling `max`, metres of local `z`.
    ///
    /// # Errors
    /// [`ModelError::AltitudeLimits`] unless both are finite with `min <= max`.
    pub fn new(min: f64, max: f64) -> Result<Self, ModelError> {
        if min.is_finite() && max.is_finite() && min <= max {
            Ok(Self { min, max })
        } else {
            Err(ModelError::AltitudeLimits { min, max })
        }
    }

    /// Whether altitudes from `lowest` to `highest` stay within the limits (inclusive).
    pub fn allow(&self, lowest: f64, highest: f64) -> bool {
        lowest >= self.min && highest <= self.max
    }
}

/// Every limit a path must keep to, each optional: the climb angle's and the altitude's. With
/// none (the default), every path is within them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct FlightLimits {
    /// Bounds on the climb angle.
    pub climb: Option<ClimbLimits>,
    /// Bounds on the altitude.
    pub altitude: Option<AltitudeLimits>,
}

impl FlightLimits {
    /// Whether any limit is set.
    pub fn any(&self) -> bool {
        self.climb.is_some() || self.altitude.is_some()
    }
}
