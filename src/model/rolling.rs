//! Rolling resistance: EDEM's type A (constant directional torque, Sakaguchi 1993) and the
//! elastic–plastic spring–dashpot of Ai et al. (2011, Powder Technology 206, model C).

use crate::field_check::{within, Checked, Interval};
use crate::simd::select;
use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Which rolling resistance law an interaction uses.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub enum RollingModel {
    /// Type A: τ = −μr max(Fn, 0) R ω̂ (ω̂ the unit relative angular velocity). Between loose
    /// spheres and walls, the full torque whenever the relative spin is not zero, as EDEM
    /// defines it; where a sphere of a pod takes part, with the cap of
    /// [`Self::ConstantTorqueCapped`]: uncapped, such a sphere chatters by μr Fn R Δt / I per
    /// step against its bonds (10⁵ rad/s for a kernel sphere pressed by deep overlaps at the
    /// sheller's step), which made the 0.2 mm compression rate-dependent and a crushed kernel
    /// run away (docs/physics.md, "Rolling resistance").
    #[default]
    ConstantTorque,
    /// Type A exactly as EDEM defines it, between every pair (for comparisons with EDEM). It
    /// cannot hold a static pile still and chatters at rest, within one step's change of spin.
    ConstantTorqueUncapped,
    /// Type A capped so that it does not reverse the relative spin within one step: a sphere
    /// with z contacts shares the cap z ways (each contact may undo only 1/z of the spin, as in
    /// the constraint averaging of position-based dynamics; capped one by one, three walls or
    /// five equal neighbours together reverse the spin more than once over, and it grows every
    /// step). It stops a lone sphere's spin cleanly, but below the speed at which it acts the
    /// torque is viscous, and in a dense turning bed that makes rolling friction lower the
    /// drum's torque instead of raising it (docs/physics.md, "Rolling resistance").
    ConstantTorqueCapped,
    /// Type C (elastic–plastic spring–dashpot): spring kr = 2.25 Sn μr² R*², limited to
    /// μr R* max(Fn, 0), with viscous damping of ratio `damping` (Ai et al. recommend 0.3)
    /// while the spring is below its limit.
    ElasticPlastic {
        /// Rolling damping ratio ηr, in [0, 1].
        damping: f64,
    },
}

impl RollingModel {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        match *self {
            RollingModel::ElasticPlastic { damping } => {
                within("damping", damping, Interval::Closed(0.0, 1.0))
            }
            _ => Ok(()),
        }
    }

    /// Whether the model keeps a rolling spring as contact history.
    pub fn has_history(&self) -> bool {
        matches!(self, RollingModel::ElasticPlastic { .. })
    }

    /// Whether type A is capped for a contact in which a sphere of a pod takes part or not
    /// (`in_pod`).
    #[inline]
    pub fn caps(&self, in_pod: bool) -> bool {
        match self {
            RollingModel::ConstantTorqueCapped => true,
            RollingModel::ConstantTorque => in_pod,
            _ => false,
        }
    }
}

/// The two sides of a contact as the rolling law sees them.
#[derive(Clone, Copy, Debug)]
pub struct RollingState {
    /// Unit normal from j to i.
    pub normal: Vec3,
    /// Relative angular velocity ωi − ωj, rad/s.
    pub omega_rel: Vec3,
    /// Compressive normal force max(Fn, 0), N.
    pub normal_force: f64,
    /// Normal contact stiffness Sn, N/m.
    pub normal_stiffness: f64,
    /// Lever of particle i (centre to contact point), m.
    pub lever_i: f64,
    /// Lever of particle j, m (0 for geometry).
    pub lever_j: f64,
    /// Effective radius R*, m.
    pub r_eff: f64,
    /// Rotational inertia of i, kg·m².
    pub inertia_i: f64,
    /// Rotational inertia of j, kg·m² (∞ for geometry).
    pub inertia_j: f64,
    /// Mass of i, kg.
    pub mass_i: f64,
    /// Mass of j, kg (∞ for geometry).
    pub mass_j: f64,
    /// Rolling contacts that may act on the busier of i and j this step (≥ 1; an upper
    /// bound is safe): the type A cap is shared between them.
    pub sharing: f64,
    /// Whether i or j belongs to a pod (bonded or once bonded).
    pub in_pod: bool,
}

/// Type A rolling torques on i and on j (N·m), `capped` or not (see [`RollingModel`]). Every
/// choice is a select, not a branch, so that it runs on SIMD lanes with the same bits.
#[inline(always)]
pub fn constant_torque(mu_r: f64, capped: bool, s: &RollingState, dt: f64) -> (Vec3, Vec3) {
    let w = s.omega_rel.norm();
    let m = mu_r * s.normal_force;
    // Change of |ω_rel| this torque pair would make in one step, times the contacts sharing
    // the spin; capped, together they undo at most |ω_rel|.
    let spin_down = m * (s.lever_i / s.inertia_i + s.lever_j / s.inertia_j) * dt * s.sharing;
    let cap = if capped & (spin_down > w) {
        w / spin_down
    } else {
        1.0
    };
    let dir = s.omega_rel / w;
    let spinning = w != 0.0;
    (
        select(spinning, dir * (-m * s.lever_i * cap), Vec3::zeros()),
        select(spinning, dir * (m * s.lever_j * cap), Vec3::zeros()),
    )
}

/// Rolling torques on i and on j, N·m. `spring` is the type C rolling spring (history).
#[inline(always)]
pub fn rolling_torque(
    model: RollingModel,
    mu_r: f64,
    s: &RollingState,
    spring: &mut Vec3,
    dt: f64,
) -> (Vec3, Vec3) {
    if mu_r == 0.0 {
        return (Vec3::zeros(), Vec3::zeros());
    }
    match model {
        RollingModel::ConstantTorque
        | RollingModel::ConstantTorqueCapped
        | RollingModel::ConstantTorqueUncapped => {
            constant_torque(mu_r, model.caps(s.in_pod), s, dt)
        }
        RollingModel::ElasticPlastic { damping } => {
            let n = s.normal;
            let w_roll = s.omega_rel - n * s.omega_rel.dot(&n);
            // Keep the stored spring in the tangent plane, with its length.
            let old_len2 = spring.norm_squared();
            if old_len2 > 0.0 {
                let p = *spring - n * spring.dot(&n);
                let l2 = p.norm_squared();
                *spring = if l2 > 0.0 {
                    p * (old_len2 / l2).sqrt()
                } else {
                    Vec3::zeros()
                };
            }
            let kr = 2.25 * s.normal_stiffness * mu_r * mu_r * s.r_eff * s.r_eff;
            *spring -= w_roll * (kr * dt);
            let limit = mu_r * s.r_eff * s.normal_force;
            let len = spring.norm();
            let torque = if len > limit {
                *spring *= limit / len;
                *spring
            } else {
                let ir_i = s.inertia_i + s.mass_i * s.lever_i * s.lever_i;
                // Geometry (infinite inertia) leaves only particle i's rolling inertia.
                let ir_j = if s.inertia_j.is_finite() {
                    s.inertia_j + s.mass_j * s.lever_j * s.lever_j
                } else {
                    f64::INFINITY
                };
                let ir = 1.0 / (1.0 / ir_i + 1.0 / ir_j);
                let cr = damping * 2.0 * (ir * kr).sqrt();
                *spring - w_roll * cr
            };
            (torque, -torque)
        }
    }
}
