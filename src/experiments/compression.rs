//! The virtual compression test (paper section 2.2.3, Figures 5–6): a pod between two steel
//! plates, the upper one moving down at a set speed; the force–displacement curve, the
//! critical load (the peak before the sharp drop) and the displacement at failure.
//!
//! The plates are analytic planes (exact flat plates, cheaper than meshes): the lower one
//! touches the pod's lowest sphere, the upper one starts just above its highest and moves at
//! the plate speed. Displacement is the upper plate's travel since it first touched the pod.

use crate::bonds::creation::new_bond;
use crate::boundary::{Body, Surface};
use crate::error::{Error, Result};
use crate::experiments::release::{kernel_release, KernelRelease};
use crate::field_check::{positive, within, zero_or_positive, Checked, Interval};
use crate::particles::{Layer, Particles, Sphere};
use crate::pod::template::{TemplateBond, TemplateSphere};
use crate::scenario::MaterialSet;
use crate::solver::timestep::{rayleigh_limit, DEFAULT_RAYLEIGH_FRACTION};
use crate::solver::Simulation;
use crate::walls::HalfSpace;
use crate::Vec3;
use serde::{Deserialize, Serialize};

/// A pod ready to be placed: spheres (with cluster, layer and part set) and bonds between
/// them (indices into `spheres`, strength factor).
#[derive(Clone, Debug, Default)]
pub struct PodInstance {
    /// The spheres, in the pod frame, m.
    pub spheres: Vec<Sphere>,
    /// Bonds: (i, j, strength factor).
    pub bonds: Vec<(u32, u32, f64)>,
}

impl PodInstance {
    /// The spheres and bonds of `spheres` (a template or an instance of it) with `bonds`,
    /// as pod `cluster`, shell and kernel spheres of materials `shell` and `kernel`.
    pub fn from_template(
        spheres: &[TemplateSphere],
        bonds: &[TemplateBond],
        shell: u16,
        kernel: u16,
        cluster: u32,
    ) -> Self {
        PodInstance {
            spheres: spheres
                .iter()
                .map(|t| {
                    let material = if t.layer == Layer::Shell {
                        shell
                    } else {
                        kernel
                    };
                    let mut s = Sphere::new(t.position, t.radius, material);
                    s.cluster = cluster;
                    s.layer = t.layer;
                    s.part = t.part;
                    s
                })
                .collect(),
            bonds: bonds
                .iter()
                .map(|b| (b.i, b.j, b.strength_factor))
                .collect(),
        }
    }
}

/// Settings of a compression test.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CompressionSpec {
    /// Upper plate speed, m/s.
    pub plate_speed: f64,
    /// Displacement at which the test stops, m.
    pub max_displacement: f64,
    /// Fraction of its peak the force must fall below to count as the sharp drop.
    pub drop_fraction: f64,
    /// Gap between the upper plate and the pod at the start, m.
    pub initial_gap: f64,
    /// Fraction of the bond limit used as the step.
    pub bond_step_fraction: f64,
    /// Records of the force–displacement curve per millimetre of travel.
    pub records_per_mm: f64,
    /// Stop this far past a detected failure, m (None: run to `max_displacement`). Studies
    /// use it to save time; the failure itself is found the same way.
    #[serde(default)]
    pub stop_after_failure: Option<f64>,
}

impl CompressionSpec {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        positive("plate_speed", self.plate_speed)?;
        positive("max_displacement", self.max_displacement)?;
        positive("records_per_mm", self.records_per_mm)?;
        positive("bond_step_fraction", self.bond_step_fraction)?;
        within(
            "drop_fraction",
            self.drop_fraction,
            Interval::Open(0.0, 1.0),
        )?;
        zero_or_positive("initial_gap", self.initial_gap)
    }
}

impl Default for CompressionSpec {
    fn default() -> Self {
        CompressionSpec {
            plate_speed: 0.05,
            max_displacement: 2.0e-3,
            drop_fraction: 0.3,
            initial_gap: 0.02e-3,
            bond_step_fraction: crate::bonds::limits::DEFAULT_BOND_FRACTION,
            records_per_mm: 400.0,
            stop_after_failure: None,
        }
    }
}

/// One point of the force–displacement curve.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Plate travel since first contact, m.
    pub displacement: f64,
    /// Force on the upper plate (compressive, positive), N.
    pub force: f64,
    /// Shell–shell bonds broken so far.
    pub broken_shell: usize,
    /// Kernel–kernel bonds broken so far.
    pub broken_kernel: usize,
}

/// What a compression test measured.
#[derive(Clone, Debug, PartialEq)]
pub struct CompressionResult {
    /// The curve.
    pub curve: Vec<CurvePoint>,
    /// Critical load: the peak before the first sharp drop, N (None: no failure).
    pub critical_load: Option<f64>,
    /// Displacement at that peak, m.
    pub failure_displacement: Option<f64>,
    /// The shelling criterion for each kernel at the end.
    pub kernels: Vec<KernelRelease>,
    /// Particles, bonds formed, steps, step (s).
    pub particles: usize,
    /// Bonds formed.
    pub bonds: usize,
    /// Steps taken.
    pub steps: u64,
    /// Time step, s.
    pub dt: f64,
}

/// Fraction of the curve's highest force a peak must reach to count as the failure peak (so
/// that the jitter of the first contacts is not taken for the shell's failure).
pub const FAILURE_PEAK_FRACTION: f64 = 0.5;

/// The failure point: the first peak of at least [`FAILURE_PEAK_FRACTION`] of the curve's
/// highest force that is followed by a drop below `(1 − drop) ×` that peak. Returns the index
/// of the peak, or `None` when the force never drops so (no failure).
pub fn critical_point(curve: &[CurvePoint], drop: f64) -> Option<usize> {
    let highest = curve.iter().map(|c| c.force).fold(0.0, f64::max);
    if highest <= 0.0 {
        return None;
    }
    let mut peak: Option<usize> = None;
    for (k, c) in curve.iter().enumerate() {
        match peak {
            Some(p) if c.force < (1.0 - drop) * curve[p].force => return Some(p),
            Some(p) if c.force > curve[p].force => peak = Some(k),
            None if c.force >= FAILURE_PEAK_FRACTION * highest => peak = Some(k),
            _ => {}
        }
    }
    None
}

/// Builds the simulation of a compression test: the pod (its longest axis along x, the
/// compression along z) between the plates.
pub fn build(
    pod: &PodInstance,
    materials: &MaterialSet,
    spec: &CompressionSpec,
) -> Result<(Simulation, usize, usize)> {
    let steel = materials
        .index("steel")
        .ok_or_else(|| Error::Run("the material set has no 'steel' for the plates".into()))?;
    let mut p = Particles::default();
    for s in &pod.spheres {
        p.push(s, materials.materials[s.material as usize].density);
    }
    let table = materials.table();
    let bottom = (0..p.len())
        .map(|i| p.position[i].z - p.radius[i])
        .fold(f64::INFINITY, f64::min);
    let top = (0..p.len())
        .map(|i| p.position[i].z + p.radius[i])
        .fold(f64::NEG_INFINITY, f64::max);
    let plate = |name: &str, z: f64, normal: f64, v: f64| Body {
        name: name.into(),
        material: steel,
        surface: Surface::Planes(vec![HalfSpace {
            point: Vec3::new(0.0, 0.0, z),
            normal: Vec3::new(0.0, 0.0, normal),
            velocity: Vec3::new(0.0, 0.0, v),
        }]),
        reference: Vec3::new(0.0, 0.0, z),
        velocity: Vec3::new(0.0, 0.0, v),
        omega: Vec3::zeros(),
    };
    let bodies = vec![
        plate("lower_plate", bottom, 1.0, 0.0),
        plate(
            "upper_plate",
            top + spec.initial_gap,
            -1.0,
            -spec.plate_speed,
        ),
    ];
    let bonds: Vec<_> = pod
        .bonds
        .iter()
        .filter_map(|&(i, j, f)| new_bond(&p, &table, i as usize, j as usize, 1.0, f))
        .collect();
    let rayleigh = rayleigh_limit(&p, &materials.materials);
    let bond = crate::bonds::limits::bond_limit(&bonds, &p, &materials.materials);
    let r = rayleigh.map_or(f64::INFINITY, |l| DEFAULT_RAYLEIGH_FRACTION * l.step);
    let b = bond.map_or(f64::INFINITY, |l| spec.bond_step_fraction * l.step);
    let dt = r.min(b);
    if !dt.is_finite() {
        return Err(Error::Run("empty pod".into()));
    }
    let nb = bonds.len();
    let n = p.len();
    let mut sim = Simulation::new(
        materials.materials.clone(),
        table,
        p,
        bodies,
        Vec3::new(0.0, 0.0, -9.81),
        dt,
        None,
    );
    sim.bonds.extend(bonds);
    Ok((sim, n, nb))
}

/// Runs a compression test; `on_record` sees each curve point as it is made (progress, VTK).
pub fn run(
    pod: &PodInstance,
    materials: &MaterialSet,
    spec: &CompressionSpec,
    mut on_record: impl FnMut(&Simulation, &CurvePoint),
) -> Result<CompressionResult> {
    let (mut sim, n, nb) = build(pod, materials, spec)?;
    let shell_pair = {
        let s = materials.index("shell");
        (s, s)
    };
    let gap = spec.initial_gap;
    let travel_to_contact = gap / spec.plate_speed;
    let record_every =
        ((1e-3 / spec.records_per_mm / spec.plate_speed / sim.dt).round() as u64).max(1);
    let end_time = travel_to_contact + spec.max_displacement / spec.plate_speed;
    let mut curve = Vec::new();
    while sim.time < end_time {
        sim.step();
        if sim.steps % record_every == 0 {
            let force = sim.body_loads()[1].force.z;
            let (mut bs, mut bk) = (0, 0);
            for r in &sim.bonds.broken {
                if Some(r.materials.0) == shell_pair.0 && Some(r.materials.1) == shell_pair.1 {
                    bs += 1;
                } else {
                    bk += 1;
                }
            }
            let pt = CurvePoint {
                displacement: (sim.time - travel_to_contact).max(0.0) * spec.plate_speed,
                force,
                broken_shell: bs,
                broken_kernel: bk,
            };
            on_record(&sim, &pt);
            curve.push(pt);
            if let Some(extra) = spec.stop_after_failure {
                if curve.len() % 64 == 0 {
                    if let Some(k) = critical_point(&curve, spec.drop_fraction) {
                        if pt.displacement > curve[k].displacement + extra {
                            break;
                        }
                    }
                }
            }
        }
    }
    let crit = critical_point(&curve, spec.drop_fraction);
    let pod_id = sim
        .particles
        .cluster
        .iter()
        .zip(&sim.particles.layer)
        .find(|(_, l)| **l == Layer::Kernel)
        .map(|(c, _)| *c);
    let kernels = pod_id.map_or(Vec::new(), |id| kernel_release(&sim, id));
    Ok(CompressionResult {
        critical_load: crit.map(|k| curve[k].force),
        failure_displacement: crit.map(|k| curve[k].displacement),
        curve,
        kernels,
        particles: n,
        bonds: nb,
        steps: sim.steps,
        dt: sim.dt,
    })
}
