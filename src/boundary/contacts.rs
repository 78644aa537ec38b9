//! Particle–boundary contacts: found afresh every step for each particle, with the tangential
//! and rolling history of a contact carried from the previous step's contact on the same body
//! with the closest normal.

use super::{Body, BodyLoad, SurfaceContact};
use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::particles::Particles;
use crate::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particles per parallel work unit; fixed, so sums are thread-count independent.
const CHUNK: usize = 1024;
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

/// All particle–boundary contacts, in rows by particle.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct BoundaryContacts {
    /// Row offsets by particle (len n + 1, or empty before the first step).
    pub offsets: Vec<u32>,
    /// Contacts.
    pub list: Vec<BoundaryContact>,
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
}

struct ChunkResult {
    counts: Vec<u32>,
    contacts: Vec<BoundaryContact>,
    loads: Vec<BodyLoad>,
}

impl BoundaryContacts {
    /// Number of contacts.
    pub fn len(&self) -> usize {
        self.list.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.list.is_empty()
    }

    /// Makes room for particles appended to the store (they start without contacts).
    pub fn grow_to(&mut self, n: usize) {
        if self.offsets.is_empty() {
            return;
        }
        let last = *self.offsets.last().unwrap();
        while self.offsets.len() < n + 1 {
            self.offsets.push(last);
        }
    }

    fn row(&self, i: usize) -> &[BoundaryContact] {
        if i + 1 < self.offsets.len() {
            &self.list[self.offsets[i] as usize..self.offsets[i + 1] as usize]
        } else {
            &[]
        }
    }

    /// Evaluates every particle–boundary contact. Writes each particle's boundary force and
    /// torque into `force` and `torque` (overwriting them) and returns the reaction on each body.
    pub fn evaluate(
        &mut self,
        pass: &BoundaryPass,
        force: &mut [Vec3],
        torque: &mut [Vec3],
    ) -> Vec<BodyLoad> {
        let nb = pass.bodies.len();
        let old = &*self;
        let results: Vec<ChunkResult> = force
            .par_chunks_mut(CHUNK)
            .zip(torque.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (fc, tc))| {
                let mut res = ChunkResult {
                    counts: Vec::with_capacity(fc.len()),
                    contacts: Vec::new(),
                    loads: vec![BodyLoad::default(); nb],
                };
                let mut found: Vec<(u32, SurfaceContact)> = Vec::new();
                let mut surf: Vec<SurfaceContact> = Vec::new();
                for (k, (f, t)) in fc.iter_mut().zip(tc.iter_mut()).enumerate() {
                    let i = c * CHUNK + k;
                    *f = Vec3::zeros();
                    *t = Vec3::zeros();
                    found.clear();
                    let (x, r) = (pass.particles.position[i], pass.particles.radius[i]);
                    for (b, body) in pass.bodies.iter().enumerate() {
                        surf.clear();
                        body.surface.contacts(&x, r, &mut surf);
                        found.extend(surf.iter().map(|s| (b as u32, *s)));
                    }
                    let before = res.contacts.len();
                    let history = old.row(i);
                    let mut used = 0u64;
                    for (b, sc) in &found {
                        let (shear, roll) = take_history(history, *b, &sc.normal, &mut used);
                        let mut contact = BoundaryContact {
                            body: *b,
                            normal: sc.normal,
                            shear,
                            roll,
                        };
                        let body = &pass.bodies[*b as usize];
                        let (fi, ti, load) = contact_force(pass, i, body, sc, &mut contact);
                        *f += fi;
                        *t += ti;
                        res.loads[*b as usize].add(&load);
                        res.contacts.push(contact);
                    }
                    res.counts.push((res.contacts.len() - before) as u32);
                }
                res
            })
            .collect();

        let mut offsets = Vec::with_capacity(force.len() + 1);
        offsets.push(0u32);
        let mut list = Vec::with_capacity(results.iter().map(|r| r.contacts.len()).sum());
        let mut loads = vec![BodyLoad::default(); nb];
        for r in results {
            for c in r.counts {
                offsets.push(offsets.last().unwrap() + c);
            }
            list.extend(r.contacts);
            for (l, rl) in loads.iter_mut().zip(&r.loads) {
                l.add(rl);
            }
        }
        *self = BoundaryContacts { offsets, list };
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
) -> (Vec3, Vec3, BodyLoad) {
    let p = pass.particles;
    let coeffs = pass
        .table
        .pair(p.material[i] as usize, body.material as usize);
    if !coeffs.defined {
        return (Vec3::zeros(), Vec3::zeros(), BodyLoad::default());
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
    let load = BodyLoad {
        force: -cf.force,
        torque: (sc.point - body.reference).cross(&(-cf.force)) - t_roll,
        contacts: 1,
    };
    (cf.force, torque, load)
}
