//! A uniform wind: the air mass moves at a constant velocity, and the vehicle flies through it at
//! its airspeed. Validated on construction: finite, and slower than the airspeed (at `|w| >= V`
//! some goals can never be reached and the minimum-time search has no bracket).

use nalgebra::{Unit, Vector3};

use super::ModelError;

/// A constant, uniform wind and the airspeed flown through it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wind {
    velocity: Vector3<f64>,
    airspeed: f64,
}

impl Wind {
    /// The wind `velocity` (m/s, the local frame) for a vehicle flying at `airspeed` (m/s).
    ///
    /// # Errors
    /// [`ModelError::Wind`] unless every component is finite and `|velocity| < airspeed`;
    /// [`ModelError::Airspeed`] unless the airspeed is finite and positive.
    pub fn new(velocity: Vector3<f64>, airspeed: f64) -> Result<Self, ModelError> {
        if !(airspeed.is_finite() && airspeed > 0.0) {
            return Err(ModelError::Airspeed(airspeed));
        }
        let speed = velocity.norm();
        if velocity.iter().all(|c| c.is_finite()) && speed < airspeed {
            Ok(Self { velocity, airspeed })
        } else {
            Err(ModelError::Wind { speed, airspeed })
        }
    }

    /// The wind's velocity, m/s.
    pub fn velocity(&self) -> Vector3<f64> {
        self.velocity
    }

    /// The airspeed, m/s.
    pub fn airspeed(&self) -> f64 {
        self.airspeed
    }

    /// The air direction whose velocity over the ground, `V u + w`, points along the ground
    /// course `g`: `u = (s g - w) / V` with `s = g.w + sqrt((g.w)^2 + V^2 - |w|^2)`, the ground
    /// speed along `g` (real and positive since `|w| < V`).
    pub fn air_direction(&self, ground: &Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
        let (v, w) = (self.airspeed, self.velocity);
        let along = ground.dot(&w);
        let speed = along + (along * along + v * v - w.norm_squared()).max(0.0).sqrt();
        Unit::new_normalize(ground.into_inner() * speed - w)
    }

    /// The ground course flown with air direction `u`: the direction of `V u + w` (never zero,
    /// since `|w| < V`); [`Wind::air_direction`] undoes it.
    pub fn ground_direction(&self, air: &Unit<Vector3<f64>>) -> Unit<Vector3<f64>> {
        Unit::new_normalize(air.into_inner() * self.airspeed + self.velocity)
    }

    /// The velocity over the ground flying air direction `u` (a unit vector): `V u + w`.
    pub fn ground_velocity(&self, air: &Vector3<f64>) -> Vector3<f64> {
        air * self.airspeed + self.velocity
    }

    /// Where a point `s` metres along an air path is over the ground: its air-frame position moved
    /// by the wind over the `s / V` seconds it took.
    pub fn over_ground(&self, air_position: &Vector3<f64>, s: f64) -> Vector3<f64> {
        air_position + self.velocity * (s / self.airspeed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_air_direction_flies_its_ground_course() {
        let wind = Wind::new(Vector3::new(4.0, -3.0, 1.0), 15.0).unwrap();
        for course in [Vector3::x(), Vector3::new(-1.0, 2.0, 0.3), Vector3::new(0.0, 0.0, -1.0)] {
            let g = Unit::new_normalize(course);
            let u = wind.air_direction(&g);
            let ground = u.into_inner() * 15.0 + wind.velocity();
            assert!((ground.normalize() - g.into_inner()).norm() < 1e-14, "{course:?}: flies {ground:?}");
            assert!(ground.dot(&g) > 0.0);
            assert!((wind.ground_direction(&u).into_inner() - g.into_inner()).norm() < 1e-14);
        }
    }

    #[test]
    fn a_wind_as_fast_as_the_airspeed_or_not_finite_is_refused() {
        assert!(Wind::new(Vector3::new(15.0, 0.0, 0.0), 15.0).is_err());
        assert!(Wind::new(Vector3::new(f64::NAN, 0.0, 0.0), 15.0).is_err());
        assert!(Wind::new(Vector3::new(14.9, 0.0, 0.0), 15.0).is_ok());
    }
}
