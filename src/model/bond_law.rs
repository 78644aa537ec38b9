//! The bond law: EDEM Bonding V2 / Potyondy & Cundall parallel bond (docs/physics.md §3).
//!
//! Forces and moments start at zero when the bond forms and are integrated incrementally:
//! ΔFn = −kn A vn Δt, ΔFt = −kt A vt Δt, ΔMn = −kt J ωn Δt (twist), ΔMt = −kn I ωt Δt (bending).
//! The stored shear force and bending moment are carried in a frame that turns with the bond:
//! each step they are rotated by the rotation that takes the previous bond normal onto the
//! current one, then about the normal by the pair's mean spin.

use crate::field_check::{positive, within, Checked, Interval, Nested};
use crate::Vec3;
use serde::{Deserialize, Serialize};

/// Bond parameters of one material pair, as EDEM's Bonding V2 takes them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondParams {
    /// Normal stiffness per unit area kn, N/m³.
    pub normal_stiffness: f64,
    /// Shear stiffness per unit area kt, N/m³.
    pub shear_stiffness: f64,
    /// Critical normal (tensile) stress σc, Pa.
    pub normal_strength: f64,
    /// Critical shear stress τc, Pa.
    pub shear_strength: f64,
    /// Bonded disk scale λ: bond radius R_B = λ·min(Ri, Rj). EDEM's default is 1.
    #[serde(default = "one")]
    pub disk_scale: f64,
    /// Seeded uniform scatter of stiffness and strength, as fractions (0.1 = ±10 %).
    #[serde(default)]
    pub scatter: Option<BondScatter>,
}

fn one() -> f64 {
    1.0
}

/// Uniform relative scatter of bond properties, drawn once per bond from the run's seed.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BondScatter {
    /// Half-width of the stiffness scatter, fraction of the mean, in [0, 1).
    #[serde(default)]
    pub stiffness: f64,
    /// Half-width of the strength scatter, fraction of the mean, in [0, 1).
    #[serde(default)]
    pub strength: f64,
}

impl BondParams {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        positive("normal_stiffness", self.normal_stiffness)?;
        positive("shear_stiffness", self.shear_stiffness)?;
        positive("normal_strength", self.normal_strength)?;
        positive("shear_strength", self.shear_strength)?;
        positive("disk_scale", self.disk_scale)?;
        if let Some(s) = &self.scatter {
            let half_width = Interval::ClosedOpen(0.0, 1.0);
            within("stiffness", s.stiffness, half_width).under("scatter")?;
            within("strength", s.strength, half_width).under("scatter")?;
        }
        Ok(())
    }
}

/// How a bond failed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum BreakMode {
    /// σ = −Fn/A + |Mt|R_B/I exceeded σc.
    Tension,
    /// τ = |Ft|/A + |Mn|R_B/J exceeded τc.
    Shear,
}

/// Number of values in a [`BondSection`].
pub const SECTION_WORDS: usize = 9;

/// Section properties and the per-bond constants, fixed when the bond forms.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct BondSection {
    /// Bond radius R_B, m.
    pub radius: f64,
    /// kn·A, N/m.
    pub kn_a: f64,
    /// kt·A, N/m.
    pub kt_a: f64,
    /// kt·J, N·m/rad.
    pub kt_j: f64,
    /// kn·I, N·m/rad.
    pub kn_i: f64,
    /// Critical normal stress of this bond (scatter and strength factor applied), Pa.
    pub sigma_c: f64,
    /// Critical shear stress of this bond, Pa.
    pub tau_c: f64,
    /// 1 / A, 1/m².
    pub inv_area: f64,
    /// R_B / I, 1/m³ (bending stress per unit moment; R_B / J is half of it).
    pub radius_over_i: f64,
}

impl BondSection {
    /// Section of a bond between radii `ri`, `rj` (m), with stiffness and strength factors.
    pub fn new(p: &BondParams, ri: f64, rj: f64, stiffness_factor: f64, strength: f64) -> Self {
        let r = p.disk_scale * ri.min(rj);
        let a = std::f64::consts::PI * r * r;
        let i = a * r * r / 4.0;
        let j = 2.0 * i;
        let kn = p.normal_stiffness * stiffness_factor;
        let kt = p.shear_stiffness * stiffness_factor;
        BondSection {
            radius: r,
            kn_a: kn * a,
            kt_a: kt * a,
            kt_j: kt * j,
            kn_i: kn * i,
            sigma_c: p.normal_strength * strength,
            tau_c: p.shear_strength * strength,
            inv_area: 1.0 / a,
            radius_over_i: r / i,
        }
    }

    /// The section's values as bits (equal bits, equal section), for sharing one section
    /// among the bonds that have it.
    pub fn bits(&self) -> [u64; SECTION_WORDS] {
        [
            self.radius,
            self.kn_a,
            self.kt_a,
            self.kt_j,
            self.kn_i,
            self.sigma_c,
            self.tau_c,
            self.inv_area,
            self.radius_over_i,
        ]
        .map(f64::to_bits)
    }

    /// Area A = πR_B², m².
    pub fn area(&self) -> f64 {
        std::f64::consts::PI * self.radius * self.radius
    }

    /// Second moment of area I = πR_B⁴/4, m⁴.
    pub fn inertia(&self) -> f64 {
        self.area() * self.radius * self.radius / 4.0
    }
}

/// The stored, incrementally integrated loads of an intact bond (on particle i).
#[derive(Clone, Copy, Debug, Default, Serialize, Deserialize)]
pub struct BondLoad {
    /// Normal force along the bond normal (j → i), N; negative in tension.
    pub normal_force: f64,
    /// Shear force, N (in the tangent plane).
    pub shear_force: Vec3,
    /// Twisting moment about the normal, N·m.
    pub twist: f64,
    /// Bending moment, N·m (in the tangent plane).
    pub bending: Vec3,
    /// Bond normal at the previous step (unit, j → i).
    pub normal: Vec3,
}

/// Kinematics of the bonded pair this step.
#[derive(Clone, Copy, Debug)]
pub struct BondKinematics {
    /// Current unit normal from j to i.
    pub normal: Vec3,
    /// Relative velocity of i with respect to j at the bond centre, m/s.
    pub v_rel: Vec3,
    /// Relative angular velocity ωi − ωj, rad/s.
    pub omega_rel: Vec3,
    /// Mean angular velocity (ωi + ωj)/2, rad/s.
    pub omega_mean: Vec3,
}

/// The rotation that takes unit vector `from` onto unit vector `to`, applied to several vectors
/// at the cost of one. Rodrigues' formula with the unnormalised axis a = from × to (|a| = sin θ)
/// and c = cos θ: v' = v c + a × v + a (a·v) / (1 + c) — exact, with no square root and no
/// division by a small sine.
struct TurnBetween {
    axis: Vec3,
    cos: f64,
    inv_one_plus_cos: f64,
}

impl TurnBetween {
    #[inline]
    fn new(from: &Vec3, to: &Vec3) -> Self {
        let cos = from.dot(to);
        TurnBetween {
            axis: from.cross(to),
            cos,
            inv_one_plus_cos: 1.0 / (1.0 + cos),
        }
    }

    #[inline]
    fn apply(&self, v: &Vec3) -> Vec3 {
        let a = &self.axis;
        v * self.cos + a.cross(v) + a * (a.dot(v) * self.inv_one_plus_cos)
    }
}

/// Spins below this (rad per step) take the series of [`series_sin_cos`].
pub const SERIES_LIMIT: f64 = 1e-3;

/// sin θ and cos θ by their Taylor series, with an error below 1e-17 for |θ| <
/// [`SERIES_LIMIT`] (the small spins of one step); branch-free, so that it runs on SIMD lanes.
#[inline(always)]
pub fn series_sin_cos(theta: f64) -> (f64, f64) {
    let t2 = theta * theta;
    (
        theta * (1.0 - t2 * (1.0 / 6.0) * (1.0 - t2 * (1.0 / 20.0))),
        1.0 - t2 * 0.5 * (1.0 - t2 * (1.0 / 12.0)),
    )
}

/// sin θ and cos θ: the series for small spins, the library call otherwise.
#[inline]
fn small_sin_cos(theta: f64) -> (f64, f64) {
    if theta.abs() < SERIES_LIMIT {
        series_sin_cos(theta)
    } else {
        theta.sin_cos()
    }
}

impl BondLoad {
    /// Advances the stored loads by one step of length `dt` (s).
    #[inline]
    pub fn advance(&mut self, sec: &BondSection, k: &BondKinematics, dt: f64) {
        *self = self.advanced(sec, k, dt, small_sin_cos).0;
    }

    /// The loads one step of `dt` (s) on, and the spin about the normal in that step (rad),
    /// with `sin_cos` for the turn by that spin. Branch-free apart from `sin_cos`.
    #[inline(always)]
    pub fn advanced(
        &self,
        sec: &BondSection,
        k: &BondKinematics,
        dt: f64,
        sin_cos: impl Fn(f64) -> (f64, f64),
    ) -> (BondLoad, f64) {
        let n = k.normal;
        // Turn the stored tangential vectors with the bond: onto the new normal, then about
        // it by the pair's mean spin (for vectors in the tangent plane, v cos θ + (n × v) sin θ).
        let turn = TurnBetween::new(&self.normal, &n);
        let mut ft = turn.apply(&self.shear_force);
        let mut mt = turn.apply(&self.bending);
        let spin = k.omega_mean.dot(&n) * dt;
        let (s, c) = sin_cos(spin);
        ft = ft * c + n.cross(&ft) * s;
        mt = mt * c + n.cross(&mt) * s;
        // Remove what round-off left along the normal.
        ft -= n * ft.dot(&n);
        mt -= n * mt.dot(&n);

        let vn = k.v_rel.dot(&n);
        let vt = k.v_rel - n * vn;
        let wn = k.omega_rel.dot(&n);
        let wt = k.omega_rel - n * wn;
        let next = BondLoad {
            normal_force: self.normal_force - sec.kn_a * vn * dt,
            shear_force: ft - vt * (sec.kt_a * dt),
            twist: self.twist - sec.kt_j * wn * dt,
            bending: mt - wt * (sec.kn_i * dt),
            normal: n,
        };
        (next, spin)
    }

    /// Tensile stress σ = −Fn/A + |Mt|R_B/I and shear stress τ = |Ft|/A + |Mn|R_B/J, Pa.
    #[inline]
    pub fn stresses(&self, sec: &BondSection) -> (f64, f64) {
        let sigma = -self.normal_force * sec.inv_area + self.bending.norm() * sec.radius_over_i;
        let tau =
            self.shear_force.norm() * sec.inv_area + self.twist.abs() * 0.5 * sec.radius_over_i;
        (sigma, tau)
    }

    /// Whether the bond is surely below its strengths, decided on squared magnitudes with no
    /// square root (most bonds are far from their strength): σ ≤ σc ⇔ |Mt|R_B/I ≤ σc + Fn/A,
    /// and τ ≤ τc ⇔ |Ft|/A ≤ τc − |Mn|R_B/J. Branch-free; `false` leaves it to [`Self::failure`].
    #[inline(always)]
    pub fn surely_intact(&self, sec: &BondSection) -> bool {
        let tension_room = sec.sigma_c + self.normal_force * sec.inv_area;
        let shear_room = sec.tau_c - self.twist.abs() * 0.5 * sec.radius_over_i;
        (tension_room >= 0.0)
            & (shear_room >= 0.0)
            & (self.bending.norm_squared() * (sec.radius_over_i * sec.radius_over_i)
                <= tension_room * tension_room)
            & (self.shear_force.norm_squared() * (sec.inv_area * sec.inv_area)
                <= shear_room * shear_room)
    }

    /// The failure mode if the bond's stresses exceed its strengths.
    #[inline]
    pub fn failure(&self, sec: &BondSection) -> Option<BreakMode> {
        if self.surely_intact(sec) {
            return None;
        }
        let (sigma, tau) = self.stresses(sec);
        if sigma <= sec.sigma_c && tau <= sec.tau_c {
            return None;
        }
        let (rs, rt) = (sigma / sec.sigma_c, tau / sec.tau_c);
        if rs >= rt {
            Some(BreakMode::Tension)
        } else {
            Some(BreakMode::Shear)
        }
    }

    /// Elastic energy stored in the bond, J.
    pub fn energy(&self, sec: &BondSection) -> f64 {
        self.normal_force.powi(2) / (2.0 * sec.kn_a)
            + self.shear_force.norm_squared() / (2.0 * sec.kt_a)
            + self.twist.powi(2) / (2.0 * sec.kt_j)
            + self.bending.norm_squared() / (2.0 * sec.kn_i)
    }
}
