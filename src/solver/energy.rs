//! Energy tracking: the energy the contacts dissipate, measured on its own (not as a balance).
//!
//! Every contact force splits into its elastic normal part, which has a potential (the Hertz
//! energy (8/15)E*√R* δn^{5/2}, counted as stored energy), and the rest — normal damping and
//! the whole tangential force (spring, damping, sliding) and rolling torques — whose power on
//! the contact's relative motion is the dissipation. In the velocity-Verlet step a force F(t)
//! changes the kinetic energy by exactly F(t)·v(t) Δt with v(t) the full-step velocity (the
//! mean of the two half-step velocities around it), so the power is taken with the
//! velocities after the closing kick: the passes sum each particle's non-conservative force
//! and torque, and the closing sum is −Σᵢ (vᵢ·Fᵢ + ωᵢ·Tᵢ) Δt plus the walls' share
//! Σ (F·v_wall + τ_roll·ω_wall) Δt (the wall moves at its own, given velocity).
//!
//! The tangential spring's reversible work is part of that sum; it telescopes (its energy,
//! ½St|δt|², is not counted as stored energy and is tiny next to what a flow dissipates). Bond
//! loads are not tracked.

use crate::boundary::BodyLoad;
use crate::particles::Particles;
use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Per-particle sums of the non-conservative contact loads and the running totals.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct EnergyMeter {
    /// Σ of the non-conservative contact forces on each particle, N.
    #[serde(skip)]
    pub nc_force: Vec<Vec3>,
    /// Σ of their torques about each particle's centre, and the rolling torques, N·m.
    #[serde(skip)]
    pub nc_torque: Vec<Vec3>,
    /// Energy dissipated since tracking started, J.
    pub dissipated: f64,
    /// Elastic energy of the normal overlaps at the last evaluation, J.
    pub elastic: f64,
}

/// Particles per chunk of the closing sum (fixed, so the sum is thread-count independent).
const CHUNK: usize = 4096;

impl EnergyMeter {
    /// Clears the per-particle sums for an evaluation of `n` particles.
    pub fn start(&mut self, n: usize) {
        self.nc_force.clear();
        self.nc_force.resize(n, Vec3::zeros());
        self.nc_torque.clear();
        self.nc_torque.resize(n, Vec3::zeros());
    }

    /// Closes an evaluation: `elastic` is the stored energy of the pairs' overlaps; with
    /// `kicked`, the particles hold their full-step velocities and the step's dissipation is
    /// added (an evaluation without a kick is the first, or a repeat of one).
    pub fn finish(
        &mut self,
        p: &Particles,
        loads: &[BodyLoad],
        elastic: f64,
        dt: f64,
        kicked: bool,
    ) {
        self.elastic = elastic + loads.iter().map(|l| l.elastic).sum::<f64>();
        if !kicked {
            return;
        }
        use rayon::prelude::*;
        let power: Vec<f64> = self
            .nc_force
            .par_chunks(CHUNK)
            .zip(self.nc_torque.par_chunks(CHUNK))
            .enumerate()
            .map(|(c, (f, t))| {
                let base = c * CHUNK;
                (0..f.len())
                    .map(|k| p.velocity[base + k].dot(&f[k]) + p.omega[base + k].dot(&t[k]))
                    .sum::<f64>()
            })
            .collect();
        let walls: f64 = loads.iter().map(|l| l.wall_work).sum();
        self.dissipated += walls - power.iter().sum::<f64>() * dt;
    }
}
