//! Per-part outputs: force, torque about the axis (or the reference point), speed and power,
//! sampled every step; running work; mean and RMS over a time window.

use crate::Vec3;
use serde::{Deserialize, Serialize};

/// One step's reading of a part.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartSample {
    /// Force of the particles on the part, N.
    pub force: Vec3,
    /// Torque of the particles on the part about its reference point (axis centre), N·m.
    pub torque: Vec3,
    /// Torque about the part's axis (turning drives; 0 otherwise), N·m.
    pub axis_torque: f64,
    /// Angular speed about the axis (turning drives), rad/s.
    pub axis_speed: f64,
    /// Power of the particles' loads on the part, τ·ω + F·v, W (negative when the part
    /// drives the particles).
    pub power: f64,
    /// Torque the motor applied about the axis over the last step (motor drive), N·m.
    pub motor_torque: f64,
}

/// Columns of a part's sample, by name (CSV header suffixes and summary rows).
pub const COLUMNS: [&str; 10] = [
    "fx",
    "fy",
    "fz",
    "tx",
    "ty",
    "tz",
    "torque",
    "speed",
    "power",
    "motor_torque",
];

impl PartSample {
    /// The sample as the values of [`COLUMNS`].
    pub fn values(&self) -> [f64; 10] {
        [
            self.force.x,
            self.force.y,
            self.force.z,
            self.torque.x,
            self.torque.y,
            self.torque.z,
            self.axis_torque,
            self.axis_speed,
            self.power,
            self.motor_torque,
        ]
    }
}

/// Running sums of one part's samples inside the window.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowStats {
    /// Steps counted.
    pub steps: u64,
    /// Time counted, s (steps the step control shortened weigh less).
    #[serde(default)]
    pub duration: f64,
    /// Σ value·Δt per column.
    pub sum: [f64; 10],
    /// Σ value²·Δt per column.
    pub sum_sq: [f64; 10],
}

impl WindowStats {
    /// Adds a sample that holds for `dt` (s).
    pub fn add(&mut self, s: &PartSample, dt: f64) {
        self.steps += 1;
        self.duration += dt;
        for (k, v) in s.values().iter().enumerate() {
            self.sum[k] += v * dt;
            self.sum_sq[k] += v * v * dt;
        }
    }

    /// Time mean of each column (NaN without samples).
    pub fn mean(&self) -> [f64; 10] {
        self.sum.map(|s| s / self.duration)
    }

    /// Root mean square over time of each column (NaN without samples).
    pub fn rms(&self) -> [f64; 10] {
        self.sum_sq.map(|s| (s / self.duration).sqrt())
    }
}

/// Everything metered on one part.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PartMeter {
    /// The last step's sample.
    pub last: PartSample,
    /// Work of the particles' loads on the part since t = 0, J (Σ power · Δt).
    pub work: f64,
    /// Work of the motor on the part since t = 0, J (motor drive): Σ J ω̄, with J the motor's
    /// angular impulse over a step and ω̄ the mean of the speeds before and after it.
    pub motor_work: f64,
    /// Mean and RMS accumulators over the window.
    pub window: WindowStats,
}
