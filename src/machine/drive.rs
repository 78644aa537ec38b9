//! Drives: how a machine part moves. Prescribed drives give the part's pose at any time (rapier
//! moves a kinematic body along it); the motor drive turns a dynamic body on a revolute joint.

use crate::field_check::{
    direction, finite, finite_vector, increasing, not_empty, positive, zero_or_positive, Checked,
    FieldError,
};
use crate::Vec3;
use nalgebra::{Unit, UnitQuaternion};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How a part moves, as the machine file gives it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub enum Drive {
    /// The part does not move.
    Fixed,
    /// Prescribed rotation at `rpm` about `axis` through `centre`, starting at `start` and
    /// reaching full speed linearly over `ramp` seconds (0: at once).
    Rotation {
        /// Speed, revolutions per minute (the sign turns the other way).
        rpm: f64,
        /// Axis direction (right-hand rule; normalised on use).
        axis: Vec3,
        /// A point on the axis, m (the reference point of the reported torque).
        #[serde(default = "zero")]
        centre: Vec3,
        /// Ramp-up time to full speed, s (≥ 0).
        #[serde(default)]
        ramp: f64,
        /// Time at which the rotation starts, s (≥ 0); the part is at rest before.
        #[serde(default)]
        start: f64,
    },
    /// Prescribed translation at constant `velocity`.
    Translation {
        /// Velocity, m/s.
        velocity: Vec3,
    },
    /// Prescribed translation along a position profile: displacement at given times, linear in
    /// between, held before the first and after the last point (the compression plate).
    Profile {
        /// (time s, displacement m) points, times strictly increasing.
        points: Vec<(f64, Vec3)>,
    },
    /// Sinusoidal oscillation: displacement = direction · amplitude · sin(2π f t + phase)
    /// (the vibrating screen).
    Oscillation {
        /// Direction of the motion (normalised on use).
        direction: Vec3,
        /// Amplitude, m.
        amplitude: f64,
        /// Frequency, Hz.
        frequency: f64,
        /// Phase at t = 0, rad.
        #[serde(default)]
        phase: f64,
    },
    /// A dynamic body on a revolute joint about `axis` through `centre`, turned by a motor that
    /// drives it towards `rpm` with at most `torque_limit`, or at most the torque the
    /// torque–speed `curve` gives at the current speed; the particles' reaction torque slows it.
    Motor {
        /// Target (no-load) speed, rpm.
        rpm: f64,
        /// Axis direction (normalised on use).
        axis: Vec3,
        /// A point on the axis, m.
        #[serde(default = "zero")]
        centre: Vec3,
        /// Moment of inertia of the rotor about the axis, kg·m² (> 0).
        inertia: f64,
        /// Mass of the rotor, kg (> 0; it only loads the joint).
        #[serde(default = "one")]
        mass: f64,
        /// Largest torque the motor delivers, N·m.
        #[serde(default)]
        torque_limit: Option<f64>,
        /// Torque–speed curve: (speed rpm, largest torque N·m) points, speeds increasing,
        /// linear in between and held beyond the ends.
        #[serde(default)]
        curve: Option<Vec<(f64, f64)>>,
        /// Speed at t = 0, rpm.
        #[serde(default)]
        initial_rpm: f64,
    },
}

fn zero() -> Vec3 {
    Vec3::zeros()
}

fn one() -> f64 {
    1.0
}

/// rpm → rad/s.
pub fn rpm_to_rad(rpm: f64) -> f64 {
    rpm * 2.0 * PI / 60.0
}

/// The speed, axis and centre of a turning drive.
fn check_turning(rpm: f64, axis: &Vec3, centre: &Vec3) -> Checked {
    finite("rpm", rpm)?;
    direction("axis", axis)?;
    finite_vector("centre", centre)
}

/// A position profile: at least one point, finite, times strictly increasing.
fn check_profile(points: &[(f64, Vec3)]) -> Checked {
    not_empty("points", points, "point")?;
    for (k, (t, d)) in points.iter().enumerate() {
        let field = format!("points.{k}");
        finite(&field, *t).map_err(|e| e.context("time"))?;
        finite_vector(&field, d).map_err(|e| e.context("displacement"))?;
        if k > 0 {
            increasing(&field, "times", points[k - 1].0, *t)?;
        }
    }
    Ok(())
}

/// A motor's torque: a limit ≥ 0 or a torque–speed curve (speeds strictly increasing,
/// torques ≥ 0), not both.
fn check_motor_torque(torque_limit: Option<f64>, curve: Option<&[(f64, f64)]>) -> Checked {
    match (torque_limit, curve) {
        (None, None) => Err(FieldError::new(
            "torque_limit",
            "a motor needs a `torque_limit` or a torque–speed `curve`",
        )),
        (Some(_), Some(_)) => Err(FieldError::new(
            "curve",
            "give either `torque_limit` or `curve`, not both",
        )),
        (Some(t), None) => zero_or_positive("torque_limit", t),
        (None, Some(c)) => {
            not_empty("curve", c, "(rpm, torque) point")?;
            for (k, (w, t)) in c.iter().enumerate() {
                let at = format!("curve.{k}");
                finite(&at, *w).map_err(|e| e.context("speed"))?;
                zero_or_positive(&at, *t).map_err(|e| e.context("torque"))?;
                if k > 0 {
                    increasing(&at, "speeds", c[k - 1].0, *w)?;
                }
            }
            Ok(())
        }
    }
}

impl Drive {
    /// The drive's kind, for messages.
    pub fn kind(&self) -> &'static str {
        match self {
            Drive::Fixed => "Fixed",
            Drive::Rotation { .. } => "Rotation",
            Drive::Translation { .. } => "Translation",
            Drive::Profile { .. } => "Profile",
            Drive::Oscillation { .. } => "Oscillation",
            Drive::Motor { .. } => "Motor",
        }
    }

    /// The axis and the centre on it (m) of a turning drive (`Rotation` or `Motor`).
    pub fn turning_axis(&self) -> Option<(Vec3, Vec3)> {
        match self {
            Drive::Rotation { axis, centre, .. } | Drive::Motor { axis, centre, .. } => {
                Some((*axis, *centre))
            }
            _ => None,
        }
    }

    /// This turning drive set to `rpm` (> 0) as if through another belt: its speed becomes
    /// `rpm` (its sign, the sense of turning, kept) and with k = `rpm` / |its speed|, a
    /// motor's curve speeds and initial speed are multiplied by k and its torques (curve,
    /// limit) divided by k, so the motor keeps its power. None for a drive that does not turn
    /// or stands still.
    pub fn scaled_to(&self, rpm: f64) -> Option<Drive> {
        let mut d = self.clone();
        match &mut d {
            Drive::Rotation { rpm: r, .. } if *r != 0.0 => *r = rpm.copysign(*r),
            Drive::Motor {
                rpm: r,
                torque_limit,
                curve,
                initial_rpm,
                ..
            } if *r != 0.0 => {
                let k = rpm / r.abs();
                *r = rpm.copysign(*r);
                *initial_rpm *= k;
                if let Some(t) = torque_limit {
                    *t /= k;
                }
                for (w, t) in curve.iter_mut().flatten() {
                    *w *= k;
                    *t /= k;
                }
            }
            _ => return None,
        }
        Some(d)
    }

    /// Checks the values; paths are relative to the drive.
    pub fn validate(&self) -> Checked {
        match self {
            Drive::Fixed => Ok(()),
            Drive::Rotation {
                rpm,
                axis,
                centre,
                ramp,
                start,
            } => {
                check_turning(*rpm, axis, centre)?;
                zero_or_positive("ramp", *ramp)?;
                zero_or_positive("start", *start)
            }
            Drive::Translation { velocity } => finite_vector("velocity", velocity),
            Drive::Profile { points } => check_profile(points),
            Drive::Oscillation {
                direction: d,
                amplitude,
                frequency,
                phase,
            } => {
                direction("direction", d)?;
                zero_or_positive("amplitude", *amplitude)?;
                zero_or_positive("frequency", *frequency)?;
                finite("phase", *phase)
            }
            Drive::Motor {
                rpm,
                axis,
                centre,
                inertia,
                mass,
                torque_limit,
                curve,
                initial_rpm,
            } => {
                check_turning(*rpm, axis, centre)?;
                positive("inertia", *inertia)?;
                positive("mass", *mass)?;
                finite("initial_rpm", *initial_rpm)?;
                check_motor_torque(*torque_limit, curve.as_deref())
            }
        }
    }

    /// The point about which the part turns or its torque is reported, when the drive names one.
    pub fn centre(&self) -> Option<Vec3> {
        match self {
            Drive::Rotation { centre, .. } | Drive::Motor { centre, .. } => Some(*centre),
            _ => None,
        }
    }

    /// The unit rotation axis of a turning drive.
    pub fn axis(&self) -> Option<Vec3> {
        match self {
            Drive::Rotation { axis, .. } | Drive::Motor { axis, .. } => Some(axis.normalize()),
            _ => None,
        }
    }

    /// Whether rapier integrates the part (motor) rather than following a prescribed pose.
    pub fn is_dynamic(&self) -> bool {
        matches!(self, Drive::Motor { .. })
    }

    /// Prescribed pose at time `t` relative to the part's initial pose: rotation about the
    /// reference point and displacement of the reference point. Dynamic drives return the
    /// identity (rapier integrates them).
    pub fn pose(&self, t: f64) -> (UnitQuaternion<f64>, Vec3) {
        match self {
            Drive::Rotation {
                rpm,
                axis,
                ramp,
                start,
                ..
            } => {
                let angle = rotation_angle(rpm_to_rad(*rpm), *ramp, *start, t);
                (
                    UnitQuaternion::from_axis_angle(&Unit::new_normalize(*axis), angle),
                    Vec3::zeros(),
                )
            }
            Drive::Translation { velocity } => (UnitQuaternion::identity(), velocity * t),
            Drive::Profile { points } => (UnitQuaternion::identity(), interpolate(points, t)),
            Drive::Oscillation {
                direction,
                amplitude,
                frequency,
                phase,
            } => (
                UnitQuaternion::identity(),
                direction.normalize() * (amplitude * (2.0 * PI * frequency * t + phase).sin()),
            ),
            Drive::Fixed | Drive::Motor { .. } => (UnitQuaternion::identity(), Vec3::zeros()),
        }
    }

    /// Prescribed velocity at time `t`: of the reference point (m/s) and angular (rad/s).
    pub fn velocity(&self, t: f64) -> (Vec3, Vec3) {
        match self {
            Drive::Rotation {
                rpm,
                axis,
                ramp,
                start,
                ..
            } => {
                let s = t - start;
                let w = rpm_to_rad(*rpm);
                let w = if s <= 0.0 {
                    0.0
                } else if s < *ramp {
                    w * s / ramp
                } else {
                    w
                };
                (Vec3::zeros(), axis.normalize() * w)
            }
            Drive::Translation { velocity } => (*velocity, Vec3::zeros()),
            Drive::Profile { points } => {
                let k = points.partition_point(|(pt, _)| *pt <= t);
                if k == 0 || k == points.len() {
                    (Vec3::zeros(), Vec3::zeros())
                } else {
                    let (t0, d0) = points[k - 1];
                    let (t1, d1) = points[k];
                    ((d1 - d0) / (t1 - t0), Vec3::zeros())
                }
            }
            Drive::Oscillation {
                direction,
                amplitude,
                frequency,
                phase,
            } => {
                let w = 2.0 * PI * frequency;
                (
                    direction.normalize() * (amplitude * w * (w * t + phase).cos()),
                    Vec3::zeros(),
                )
            }
            Drive::Motor {
                axis, initial_rpm, ..
            } => (Vec3::zeros(), axis.normalize() * rpm_to_rad(*initial_rpm)),
            Drive::Fixed => (Vec3::zeros(), Vec3::zeros()),
        }
    }

    /// Largest motor torque at angular speed `omega` (rad/s about the axis), N·m.
    pub fn motor_torque_limit(&self, omega: f64) -> f64 {
        match self {
            Drive::Motor {
                torque_limit: Some(t),
                ..
            } => *t,
            Drive::Motor { curve: Some(c), .. } => {
                let rpm = omega * 60.0 / (2.0 * PI);
                interpolate(c, rpm)
            }
            _ => 0.0,
        }
    }
}

/// Angle turned by time `t` at full speed `omega` (rad/s), starting at `start` and ramping up
/// linearly over `ramp`, rad.
pub fn rotation_angle(omega: f64, ramp: f64, start: f64, t: f64) -> f64 {
    let s = t - start;
    if s <= 0.0 {
        0.0
    } else if s < ramp {
        0.5 * omega * s * s / ramp
    } else {
        omega * (s - 0.5 * ramp)
    }
}

/// The piecewise-linear function through `points` (sorted by their first element) at `x`,
/// held at the end values outside them.
fn interpolate<T>(points: &[(f64, T)], x: f64) -> T
where
    T: Copy
        + std::ops::Add<Output = T>
        + std::ops::Sub<Output = T>
        + std::ops::Mul<f64, Output = T>,
{
    let k = points.partition_point(|(px, _)| *px <= x);
    if k == 0 {
        points[0].1
    } else if k == points.len() {
        points[k - 1].1
    } else {
        let (x0, y0) = points[k - 1];
        let (x1, y1) = points[k];
        y0 + (y1 - y0) * ((x - x0) / (x1 - x0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_angle_is_continuous_and_linear_after_the_ramp() {
        let (w, ramp, start) = (2.0, 0.5, 1.0);
        assert_eq!(rotation_angle(w, ramp, start, 0.9), 0.0);
        let a = rotation_angle(w, ramp, start, 1.5 - 1e-12);
        let b = rotation_angle(w, ramp, start, 1.5 + 1e-12);
        assert!((a - b).abs() < 1e-10);
        assert!((rotation_angle(w, ramp, start, 2.5) - w * 1.25).abs() < 1e-12);
        assert!((rotation_angle(w, 0.0, start, 2.0) - w).abs() < 1e-12);
    }

    #[test]
    fn profile_interpolates_and_holds() {
        let pts = vec![(0.0, Vec3::zeros()), (1.0, Vec3::new(0.0, 0.0, -1e-3))];
        assert_eq!(interpolate(&pts, -1.0), Vec3::zeros());
        assert!((interpolate(&pts, 0.25).z + 0.25e-3).abs() < 1e-15);
        assert_eq!(interpolate(&pts, 3.0).z, -1e-3);
    }
}
