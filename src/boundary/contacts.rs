//! Particle–boundary contacts: found afresh every step for each particle, with the tangential
//! and rolling history of a contact carried from the previous step's contact on the same body
//! with the closest normal.
//!
//! Contacts are stored per fixed chunk of particles (double-buffered), so a step allocates
//! nothing once the buffers have grown, and the per-body sums are thread-count independent.

use super::{Body, BodyLoad, SurfaceContact};
use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::particles::Particles;
use crate::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particles per chunk; fixed, so sums are thread-count independent.
pub const CHUNK: usize = 1024;
/// A previous contact on the same body passes its history on if the normals agree this well.
const SAME_CONTACT_COS: f64 = 0.7;

/// One particle–boundary contact and its history.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct BoundaryContact {
    /// Body index.
    pub body: u32,
    /// Contact normal (surface → particle) at the last step.
    pub normal: Vec3,
    /// Tangential spring, m.
    pub shear: Vec3,
    /// Rolling spring (type C), N·m.
    pub roll: Vec3,
}

/// The contacts of one chunk of particles.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct ChunkContacts {
    /// Row offsets by particle within the chunk (len = particles + 1).
    pub offsets: Vec<u32>,
    /// Contacts.
    pub list: Vec<BoundaryContact>,
    /// Reaction on each body from this chunk's contacts.
    #[serde(skip)]
    pub loads: Vec<BodyLoad>,
}

impl ChunkContacts {
    fn row(&self, k: usize) -> &[BoundaryContact] {
        if k + 1 < self.offsets.len() {
            &self.list[self.offsets[k] as usize..self.offsets[k + 1] as usize]
        } else {
            &[]
        }
    }
}

/// All particle–boundary contacts.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BoundaryContacts {
    /// Current contacts by chunk.
    pub chunks: Vec<ChunkContacts>,
    #[serde(skip)]
    spare: Vec<ChunkContacts>,
}

/// Read-only inputs of the boundary pass.
pub struct BoundaryPass<'a> {
    /// The particles.
    pub particles: &'a Particles,
    /// The boundary bodies.
    pub bodies: &'a [Body],
    /// Interaction coefficients.
    pub table: &'a InteractionTable,
    /// Time step, s.
    pub dt: f64,
    /// Energy tracking: add each contact's non-conservative force and torque to the
    /// particle's sums, and its elastic energy and wall power to the body's load.
    pub track_energy: bool,
}

impl BoundaryContacts {
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.chunks.iter().map(|c| c.list.len()).sum()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Bytes held.
    pub fn memory_bytes(&self) -> usize {
        self.chunks
            .iter()
            .chain(&self.spare)
            .map(|c| {
                c.offsets.capacity() * 4
                    + c.list.capacity() * std::mem::size_of::<BoundaryContact>()
            })
            .sum()
    }

    /// Evaluates every particle–boundary contact. Writes each particle's boundary force and
    /// torque into `force` and `torque` (overwriting them) and returns the reaction on each body.
    pub fn evaluate(
        &mut self,
        pass: &BoundaryPass,
        force: &mut [Vec3],
        torque: &mut [Vec3],
    ) -> Vec<BodyLoad> {
        self.evaluate_tracked(pass, force, torque, &mut [], &mut [])
    }

    /// [`BoundaryContacts::evaluate`]; with `pass.track_energy`, also adds each contact's
    /// non-conservative force and torque to `nc_force` and `nc_torque` (one per particle).
    pub fn evaluate_tracked(
        &mut self,
        pass: &BoundaryPass,
        force: &mut [Vec3],
        torque: &mut [Vec3],
        nc_force: &mut [Vec3],
        nc_torque: &mut [Vec3],
    ) -> Vec<BodyLoad> {
        let track = pass.track_energy && nc_force.len() == force.len();
        let nc_force = crate::neighbors::strips::SharedMut::new(nc_force);
        let nc_torque = crate::neighbors::strips::SharedMut::new(nc_torque);
        let nb = pass.bodies.len();
        let n_chunks = force.len().div_ceil(CHUNK);
        let mut next = std::mem::take(&mut self.spare);
        next.resize_with(n_chunks, ChunkContacts::default);
        let old = &self.chunks;
        next.par_iter_mut()
            .zip(force.par_chunks_mut(CHUNK))
            .zip(torque.par_chunks_mut(CHUNK))
            .enumerate()
            .for_each(|(c, ((new, fc), tc))| {
                new.offsets.clear();
                new.list.clear();
                new.loads.clear();
                new.loads.resize(nb, BodyLoad::default());
                new.offsets.push(0);
                let empty = ChunkContacts::default();
                let old = old.get(c).unwrap_or(&empty);
                for (k, (f, t)) in fc.iter_mut().zip(tc.iter_mut()).enumerate() {
                    let i = c * CHUNK + k;
                    *f = Vec3::zeros();
                    *t = Vec3::zeros();
                    let (x, r) = (pass.particles.position[i], pass.particles.radius[i]);
                    let history = old.row(k);
                    let mut used = 0u64;
                    for (b, body) in pass.bodies.iter().enumerate() {
                        body.surface.for_each_contact(&x, r, |sc| {
                            let (shear, roll) =
                                take_history(history, b as u32, &sc.normal, &mut used);
                            let mut contact = BoundaryContact {
                                body: b as u32,
                                normal: sc.normal,
                                shear,
                                roll,
                            };
                            let (fi, ti, load, nc) =
                                contact_force(pass, i, body, &sc, &mut contact);
                            *f += fi;
                            *t += ti;
                            if track {
                                // SAFETY: chunks own disjoint particle ranges; i is in this one.
                                unsafe {
                                    *nc_force.get(i) += nc.0;
                                    *nc_torque.get(i) += nc.1;
                                }
                            }
                            new.loads[b].add(&load);
                            new.list.push(contact);
                        });
                    }
                    new.offsets.push(new.list.len() as u32);
                }
            });
        let mut loads = vec![BodyLoad::default(); nb];
        for chunk in &next {
            for (l, cl) in loads.iter_mut().zip(&chunk.loads) {
                l.add(cl);
            }
        }
        self.spare = std::mem::replace(&mut self.chunks, next);
        loads
    }
}

/// History of the previous contact on body `b` whose normal is closest to `normal`.
#[inline]
fn take_history(
    history: &[BoundaryContact],
    b: u32,
    normal: &Vec3,
    used: &mut u64,
) -> (Vec3, Vec3) {
    let mut best: Option<(usize, f64)> = None;
    for (k, h) in history.iter().enumerate().take(64) {
        if h.body != b || *used & (1 << k) != 0 {
            continue;
        }
        let cos = h.normal.dot(normal);
        if cos > SAME_CONTACT_COS && best.is_none_or(|(_, c)| cos > c) {
            best = Some((k, cos));
        }
    }
    match best {
        Some((k, _)) => {
            *used |= 1 << k;
            (history[k].shear, history[k].roll)
        }
        None => (Vec3::zeros(), Vec3::zeros()),
    }
}

/// Force and torque on particle `i` from one boundary contact, and the reaction on the body.
#[inline]
fn contact_force(
    pass: &BoundaryPass,
    i: usize,
    body: &Body,
    sc: &SurfaceContact,
    contact: &mut BoundaryContact,
) -> (Vec3, Vec3, BodyLoad, (Vec3, Vec3)) {
    let p = pass.particles;
    let coeffs = pass
        .table
        .pair(p.material[i] as usize, body.material as usize);
    if !coeffs.defined {
        return (
            Vec3::zeros(),
            Vec3::zeros(),
            BodyLoad::default(),
            (Vec3::zeros(), Vec3::zeros()),
        );
    }
    let x = p.position[i];
    let lever = sc.point - x;
    let v_rel = p.velocity[i] + p.omega[i].cross(&lever) - body.velocity_at(&sc.point);
    let state = ContactState {
        overlap: sc.overlap,
        normal: sc.normal,
        r_eff: p.radius[i],
        m_eff: p.mass[i],
        v_rel,
    };
    let cf = hertz_mindlin(coeffs, &state, &mut contact.shear, pass.dt);
    let roll_state = RollingState {
        normal: sc.normal,
        omega_rel: p.omega[i] - body.omega,
        normal_force: cf.normal_force.abs(),
        normal_stiffness: cf.normal_stiffness,
        lever_i: lever.norm(),
        lever_j: 0.0,
        r_eff: p.radius[i],
        inertia_i: p.inertia[i],
        inertia_j: f64::INFINITY,
        mass_i: p.mass[i],
        mass_j: f64::INFINITY,
    };
    let (t_roll, _) = rolling_torque(
        coeffs.rolling,
        coeffs.rolling_friction,
        &roll_state,
        &mut contact.roll,
        pass.dt,
    );
    let torque = lever.cross(&cf.force) + t_roll;
    let mut load = BodyLoad {
        force: -cf.force,
        torque: (sc.point - body.reference).cross(&(-cf.force)) - t_roll,
        contacts: 1,
        ..Default::default()
    };
    let mut nc = (Vec3::zeros(), Vec3::zeros());
    if pass.track_energy {
        let f = cf.non_conservative(&sc.normal);
        nc = (f, lever.cross(&f) + t_roll);
        // The wall's share of the non-conservative power, at the wall's velocity now.
        load.wall_work = (f.dot(&body.velocity_at(&sc.point)) + t_roll.dot(&body.omega)) * pass.dt;
        load.elastic = cf.normal_energy(sc.overlap);
    }
    (cf.force, torque, load, nc)
}
