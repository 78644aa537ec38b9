//! Particle–boundary contacts: found afresh every step for each particle, with the tangential
//! and rolling history of a contact carried from the previous step's contact on the same body
//! with the closest normal.
//!
//! A one-sided part (a mesh that particles touch from its front only, such as a check flap)
//! lets spheres through from its back: while a sphere's centre is behind it there is no
//! contact, and when the centre comes through, the contact that begins is about a radius deep.
//! Such a contact is recorded as passing and exerts no force for as long as the sphere keeps
//! touching the part; a sphere arriving at the front begins its contact at one step's
//! approach and is pushed back as by any wall.
//!
//! Contacts are stored per fixed chunk of particles (double-buffered), so a step allocates
//! nothing once the buffers have grown, and the per-body sums are thread-count independent.

use super::screen::Screen;
use super::{Body, BodyLoad, ClearanceView, Surface, SurfaceContact};
use crate::model::hertz_mindlin::{hertz_mindlin, ContactState};
use crate::model::rolling::{rolling_torque, RollingState};
use crate::model::InteractionTable;
use crate::neighbors::strips::SharedMut;
use crate::particles::{Fixity, Particles, NO_CLUSTER};
use crate::solver::kick::{faster, BodyForces, MassProperties};
use crate::Vec3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Particles per chunk; fixed, so sums are thread-count independent.
pub const CHUNK: usize = 1024;
/// A previous contact on the same body passes its history on if the normals agree this well.
const SAME_CONTACT_COS: f64 = 0.7;
/// The meshes in reach of a particle whose mesh queries cannot be skipped: every body's (see
/// [`ClearanceView::meshes_in_reach`]).
const ALL_MESHES: u64 = u64::MAX;
/// A contact with a one-sided part that begins deeper than this × the radius is a sphere
/// passing through from the back, not one arriving at the front: an arriving sphere's first
/// overlap is one step's approach (µm), a crossing sphere's is about its radius.
const CROSSING_DEPTH: f64 = 0.5;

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
    /// Overlap at the last step, m.
    #[serde(default)]
    pub overlap: f64,
    /// A sphere passing through a one-sided part from its back (module doc): no force.
    #[serde(default)]
    pub passing: bool,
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
    /// Empties the chunk for a new pass over `bodies` bodies.
    fn reset(&mut self, bodies: usize) {
        self.offsets.clear();
        self.list.clear();
        self.loads.clear();
        self.loads.resize(bodies, BodyLoad::default());
        self.offsets.push(0);
    }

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

/// Inputs of the boundary pass.
pub struct BoundaryPass<'a> {
    /// The boundary bodies, at the time the contacts are evaluated.
    pub bodies: &'a [Body],
    /// Interaction coefficients.
    pub table: &'a InteractionTable,
    /// Time step, s.
    pub dt: f64,
    /// Energy tracking: add each contact's non-conservative force and torque to the
    /// particle's sums, and its elastic energy and wall power to the body's load.
    pub track_energy: bool,
    /// The step's first half kick and drift, done to each particle just before its contacts
    /// are found (one pass over the particles instead of two); `None` evaluates in place.
    pub drift: Option<Drift<'a>>,
    /// Number of particle pairs each particle is in (shares the type A rolling cap with the
    /// particle contacts; empty: none).
    pub pair_degree: &'a [u32],
}

/// The first half of a velocity-Verlet step: v += F/m · h, ω += T/I · h, x += v Δt.
#[derive(Clone, Copy)]
pub struct Drift<'a> {
    /// The last step's closing half kick, when it was deferred to this pass (the forces then
    /// hold the contact loads only).
    pub close: Option<BodyForces>,
    /// Half step h, s.
    pub half_step: f64,
    /// Positions at the last neighbour rebuild, to measure how far each particle has moved
    /// (`None`: not measured).
    pub anchor: Option<&'a [Vec3]>,
    /// The particles' gaps to the meshes at the anchor: a particle skips the queries of the
    /// meshes it cannot have reached since (needs `anchor`).
    pub clearance: Option<ClearanceView<'a>>,
}

/// One particle as a boundary contact sees it.
#[derive(Clone, Copy)]
struct Sphere {
    x: Vec3,
    v: Vec3,
    w: Vec3,
    r: f64,
    m: f64,
    inertia: f64,
    material: u16,
    /// Rolling contacts that may act on it: its particle pairs and its boundary contacts at
    /// the last step (at least 1).
    sharing: f64,
    /// Whether it belongs to a pod (type A rolling friction is then capped).
    in_pod: bool,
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

    /// Number of boundary contacts of particle `i` at the last evaluation.
    #[inline]
    pub fn count_of(&self, i: usize) -> usize {
        self.chunks
            .get(i / CHUNK)
            .map_or(0, |c| c.row(i % CHUNK).len())
    }

    /// Every contact with the index of its particle.
    pub fn iter(&self) -> impl Iterator<Item = (usize, &BoundaryContact)> {
        self.chunks.iter().enumerate().flat_map(|(c, chunk)| {
            (0..chunk.offsets.len().saturating_sub(1))
                .flat_map(move |k| chunk.row(k).iter().map(move |x| (c * CHUNK + k, x)))
        })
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

    /// Evaluates every particle–boundary contact (after `pass.drift`, when given). Writes
    /// each particle's boundary force and torque into `p.force` and `p.torque` (overwriting
    /// them); with `pass.track_energy`, also adds each contact's non-conservative force and
    /// torque to `nc_force` and `nc_torque` (one per particle). Returns the reaction on each
    /// body, the largest squared displacement from the drift's anchor, m² (0 without one), and
    /// the largest squared speed after a deferred closing kick, m²/s² (NaN when a velocity is
    /// not finite; 0 without one).
    pub fn evaluate(
        &mut self,
        pass: &BoundaryPass,
        p: &mut Particles,
        nc_force: &mut [Vec3],
        nc_torque: &mut [Vec3],
    ) -> (Vec<BodyLoad>, f64, f64) {
        let n = p.len();
        let track = pass.track_energy && nc_force.len() == n;
        let nc_force = SharedMut::new(nc_force);
        let nc_torque = SharedMut::new(nc_torque);
        let nb = pass.bodies.len();
        let n_chunks = n.div_ceil(CHUNK);
        let mut next = std::mem::take(&mut self.spare);
        next.resize_with(n_chunks, ChunkContacts::default);
        let old = &self.chunks;
        let screen = Screen::new(pass.bodies);
        // The gaps to the meshes, where the drift measures the distances from the anchors.
        let clearance = pass
            .drift
            .as_ref()
            .filter(|d| d.anchor.is_some())
            .and_then(|d| d.clearance);
        let (radius, mass, inertia, material, fixity, cluster) = (
            &p.radius,
            &p.mass,
            &p.inertia,
            &p.material,
            &p.fixity,
            &p.cluster,
        );
        let (moved, speed2) = next
            .par_iter_mut()
            .zip(p.force.par_chunks_mut(CHUNK))
            .zip(p.torque.par_chunks_mut(CHUNK))
            .zip(p.position.par_chunks_mut(CHUNK))
            .zip(p.velocity.par_chunks_mut(CHUNK))
            .zip(p.omega.par_chunks_mut(CHUNK))
            .enumerate()
            .map(|(c, (((((new, fc), tc), xc), vc), wc))| {
                new.reset(nb);
                let empty = ChunkContacts::default();
                let old = old.get(c).unwrap_or(&empty);
                let first = c * CHUNK;
                // The drift of the whole chunk first, in a loop short enough for the core to
                // overlap many particles' chains of dependent steps; then the contacts.
                let mut moved2 = [0.0f64; CHUNK];
                let (moved, speed2) = match &pass.drift {
                    Some(d) => {
                        let body = (mass.as_slice(), inertia.as_slice(), fixity.as_slice());
                        let state = ((&mut *fc, &mut *tc), (&mut *xc, &mut *vc, &mut *wc));
                        d.advance(first, body, pass.dt, state, &mut moved2)
                    }
                    None => {
                        fc.fill(Vec3::zeros());
                        tc.fill(Vec3::zeros());
                        (0.0, 0.0)
                    }
                };
                // Then the screen, which most particles of a bed or a machine fail: the
                // particles that may touch a body, with the meshes in their reach.
                let n = fc.len();
                let (mut near, mut reach) = ([0u16; CHUNK], [0u64; CHUNK]);
                let mut count = 0;
                for k in 0..n {
                    let i = first + k;
                    let meshes = clearance.map_or(ALL_MESHES, |c| c.meshes_in_reach(i, moved2[k]));
                    (near[count], reach[count]) = (k as u16, meshes);
                    count += usize::from(screen.may_touch(&xc[k], radius[i], meshes != 0));
                }
                let mut done = 0;
                for (&k, &meshes) in near[..count].iter().zip(&reach[..count]) {
                    let k = usize::from(k);
                    // Particles `done..k` touch nothing.
                    let rows = std::iter::repeat_n(new.list.len() as u32, k - done);
                    new.offsets.extend(rows);
                    done = k + 1;
                    let i = first + k;
                    let (f, t) = (&mut fc[k], &mut tc[k]);
                    let (x, v, w) = (&xc[k], &vc[k], &wc[k]);
                    let r = radius[i];
                    let history = old.row(k);
                    let pairs = pass.pair_degree.get(i).copied().unwrap_or(0) as usize;
                    let sphere = Sphere {
                        x: *x,
                        v: *v,
                        w: *w,
                        r,
                        m: mass[i],
                        inertia: inertia[i],
                        material: material[i],
                        sharing: (pairs + history.len()).max(1) as f64,
                        in_pod: cluster[i] != NO_CLUSTER,
                    };
                    let nc = track.then_some((&nc_force, &nc_torque));
                    sphere_contacts(pass, &sphere, history, meshes, new, (f, t), nc, i);
                    new.offsets.push(new.list.len() as u32);
                }
                let rows = std::iter::repeat_n(new.list.len() as u32, n - done);
                new.offsets.extend(rows);
                (moved, speed2)
            })
            .reduce(
                || (0.0, 0.0),
                |(m1, s1), (m2, s2)| (m1.max(m2), faster(s1, s2)),
            );
        let loads = body_loads(&next, nb);
        self.spare = std::mem::replace(&mut self.chunks, next);
        (loads, moved, speed2)
    }
}

/// The reaction on each of `bodies` bodies, summed over the chunks in chunk order.
fn body_loads(chunks: &[ChunkContacts], bodies: usize) -> Vec<BodyLoad> {
    let mut loads = vec![BodyLoad::default(); bodies];
    for chunk in chunks {
        for (l, cl) in loads.iter_mut().zip(&chunk.loads) {
            l.add(cl);
        }
    }
    loads
}

/// One chunk's loads (force, torque) and motion (position, velocity, angular velocity).
type ChunkState<'c> = (
    (&'c mut [Vec3], &'c mut [Vec3]),
    (&'c mut [Vec3], &'c mut [Vec3], &'c mut [Vec3]),
);

impl Drift<'_> {
    /// A chunk's share of the drift, for the particles from `first` on whose loads and
    /// motion are `f`, `t`, `x`, `v` and `w` (every particle's mass, inertia and fixity in
    /// `body`): to each, the deferred closing kick of the last step, the opening half kick,
    /// and the move over `dt` (s); its loads are then cleared for the contacts. With the
    /// anchors, each particle's squared distance from its anchor goes to `moved2`, m².
    /// Returns the largest squared distance (0 without anchors) and the largest squared
    /// speed after the closing kick (NaN when a velocity is not finite; 0 without one).
    #[inline(always)]
    fn advance(
        &self,
        first: usize,
        (mass, inertia, fixity): (&[f64], &[f64], &[Fixity]),
        dt: f64,
        ((f, t), (x, v, w)): ChunkState,
        moved2: &mut [f64; CHUNK],
    ) -> (f64, f64) {
        let n = f.len();
        let rows = first..first + n;
        let (mass, inertia) = (&mass[rows.clone()], &inertia[rows.clone()]);
        let fixity = &fixity[rows.clone()];
        let anchor = self.anchor.map(|a| &a[rows]);
        let (t, x, v, w) = (&mut t[..n], &mut x[..n], &mut v[..n], &mut w[..n]);
        // The deferred kick is the last step's second half; as long as this one's, the two
        // kicks share their scale.
        let close = self.close.map(|c| (c, c.half_step == self.half_step));
        let mut speed2 = 0.0f64;
        for k in 0..n {
            let body = MassProperties {
                mass: mass[k],
                inertia: inertia[k],
                fixity: fixity[k],
            };
            let scale = body.kick_scale(self.half_step);
            let (f, t, v, w) = (&mut f[k], &mut t[k], &mut v[k], &mut w[k]);
            match close {
                Some((c, true)) => speed2 = faster(speed2, c.close_by(&body, &scale, f, t, v, w)),
                Some((c, false)) => speed2 = faster(speed2, c.close(&body, f, t, v, w)),
                None => {}
            }
            body.kick(&scale, f, t, v, w);
            if !body.fixity.rigid {
                x[k] += *v * dt;
            }
            *f = Vec3::zeros();
            *t = Vec3::zeros();
        }
        let mut moved = 0.0f64;
        if let Some(anchor) = anchor {
            for ((m2, x), a) in moved2.iter_mut().zip(x.iter()).zip(anchor) {
                *m2 = (x - a).norm_squared();
                moved = moved.max(*m2);
            }
        }
        (moved, speed2)
    }
}

/// The contacts of one sphere (particle `i`) with every body (meshes only those in `meshes`),
/// each taking its history from `history`: forces and torques added to `f` and `t`, the
/// non-conservative parts to `nc` when energy is tracked, the reactions and contacts to
/// the chunk's `new`.
#[inline(always)]
#[allow(clippy::too_many_arguments)] // the kernel's inputs, kept apart for the hot loop
fn sphere_contacts(
    pass: &BoundaryPass,
    sphere: &Sphere,
    history: &[BoundaryContact],
    meshes: u64,
    new: &mut ChunkContacts,
    (f, t): (&mut Vec3, &mut Vec3),
    nc: Option<(&SharedMut<'_, Vec3>, &SharedMut<'_, Vec3>)>,
    i: usize,
) {
    let r = sphere.r;
    let mut used = 0u64;
    for (b, body) in pass.bodies.iter().enumerate() {
        if ClearanceView::skips(meshes, b) && matches!(body.surface, Surface::Mesh(_)) {
            continue;
        }
        let one_sided = body.surface.one_sided();
        body.surface.for_each_contact(&sphere.x, r, |sc| {
            let earlier = take_history(history, b as u32, &sc.normal, &mut used);
            let passing = match earlier {
                Some(h) => h.passing,
                None => one_sided && sc.overlap > CROSSING_DEPTH * r,
            };
            let (shear, roll) =
                earlier.map_or((Vec3::zeros(), Vec3::zeros()), |h| (h.shear, h.roll));
            let mut contact = BoundaryContact {
                body: b as u32,
                normal: sc.normal,
                shear,
                roll,
                overlap: sc.overlap,
                passing,
            };
            if passing {
                new.list.push(contact);
                return;
            }
            let (fi, ti, load, nc_load) = contact_force(pass, sphere, body, &sc, &mut contact);
            *f += fi;
            *t += ti;
            if let Some((nc_force, nc_torque)) = nc {
                // SAFETY: chunks own disjoint particle ranges; i is in this one.
                unsafe {
                    *nc_force.get(i) += nc_load.0;
                    *nc_torque.get(i) += nc_load.1;
                }
            }
            new.loads[b].add(&load);
            new.list.push(contact);
        });
    }
}

/// The previous contact on body `b` whose normal is closest to `normal`, if any.
#[inline]
fn take_history<'a>(
    history: &'a [BoundaryContact],
    b: u32,
    normal: &Vec3,
    used: &mut u64,
) -> Option<&'a BoundaryContact> {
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
    best.map(|(k, _)| {
        *used |= 1 << k;
        &history[k]
    })
}

/// Force and torque on particle `i` from one boundary contact, and the reaction on the body.
#[inline]
fn contact_force(
    pass: &BoundaryPass,
    p: &Sphere,
    body: &Body,
    sc: &SurfaceContact,
    contact: &mut BoundaryContact,
) -> (Vec3, Vec3, BodyLoad, (Vec3, Vec3)) {
    let coeffs = pass.table.pair(p.material as usize, body.material as usize);
    if !coeffs.defined {
        return (
            Vec3::zeros(),
            Vec3::zeros(),
            BodyLoad::default(),
            (Vec3::zeros(), Vec3::zeros()),
        );
    }
    let lever = sc.point - p.x;
    let v_rel = p.v + p.w.cross(&lever) - body.velocity_at(&sc.point);
    let state = ContactState {
        overlap: sc.overlap,
        normal: sc.normal,
        r_eff: p.r,
        m_eff: p.m,
        v_rel,
    };
    let cf = hertz_mindlin(coeffs, &state, &mut contact.shear, pass.dt);
    let roll_state = RollingState {
        normal: sc.normal,
        omega_rel: p.w - body.omega,
        normal_force: cf.compressive(),
        normal_stiffness: cf.normal_stiffness,
        lever_i: lever.norm(),
        lever_j: 0.0,
        r_eff: p.r,
        inertia_i: p.inertia,
        inertia_j: f64::INFINITY,
        mass_i: p.m,
        mass_j: f64::INFINITY,
        sharing: p.sharing,
        in_pod: p.in_pod,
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
