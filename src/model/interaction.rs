//! Interactions: what happens when two materials meet (restitution, friction, rolling
//! friction and, optionally, bond parameters), and the precomputed per-pair table the
//! solver reads in its hot loop.

use super::bond_law::BondParams;
use super::material::Material;
use super::rolling::RollingModel;
use crate::field_check::{within, zero_or_positive, Checked, Interval, Nested};
use serde::{Deserialize, Serialize};

/// The contact (and bond) parameters of one unordered pair of materials.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Interaction {
    /// The two material names; order does not matter.
    pub materials: (String, String),
    /// Coefficient of restitution e, in (0, 1].
    pub restitution: f64,
    /// Coefficient of static friction μs, ≥ 0.
    pub friction: f64,
    /// Coefficient of rolling friction μr, ≥ 0 (dimensionless, EDEM's definition).
    #[serde(default)]
    pub rolling_friction: f64,
    /// Rolling resistance model; EDEM's type A (constant directional torque) by default.
    #[serde(default)]
    pub rolling: RollingModel,
    /// Bond parameters, when particles of these materials are bonded (pods).
    #[serde(default)]
    pub bond: Option<BondParams>,
}

/// Checks a pair's contact values: restitution in (0, 1], frictions ≥ 0 (field names
/// `restitution`, `friction`, `rolling_friction`).
pub fn check_contact_values(restitution: f64, friction: f64, rolling_friction: f64) -> Checked {
    within("restitution", restitution, Interval::OpenClosed(0.0, 1.0))?;
    zero_or_positive("friction", friction)?;
    zero_or_positive("rolling_friction", rolling_friction)
}

impl Interaction {
    /// Checks the values a user gave.
    pub fn validate(&self) -> Checked {
        check_contact_values(self.restitution, self.friction, self.rolling_friction)?;
        self.rolling.validate().under("rolling")?;
        match &self.bond {
            Some(b) => b.validate().under("bond"),
            None => Ok(()),
        }
    }
}

/// Precomputed contact coefficients of a material pair (the hot-loop view of an [`Interaction`]).
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
pub struct PairCoefficients {
    /// Effective Young's modulus E*, Pa.
    pub e_star: f64,
    /// Effective shear modulus G*, Pa.
    pub g_star: f64,
    /// Damping ratio β = ln e / √(ln²e + π²), ≤ 0.
    pub beta: f64,
    /// Static friction μs.
    pub friction: f64,
    /// Rolling friction μr.
    pub rolling_friction: f64,
    /// Rolling model.
    pub rolling: RollingModel,
    /// Whether an interaction was defined for this pair at all.
    pub defined: bool,
}

impl PairCoefficients {
    const UNDEFINED: PairCoefficients = PairCoefficients {
        e_star: 0.0,
        g_star: 0.0,
        beta: 0.0,
        friction: 0.0,
        rolling_friction: 0.0,
        rolling: RollingModel::ConstantTorque,
        defined: false,
    };

    /// Combines two materials with the pair's interaction (docs/physics.md §2).
    pub fn new(a: &Material, b: &Material, it: &Interaction) -> Self {
        let (ea, eb) = (a.young(), b.young());
        let (na, nb) = (a.poisson, b.poisson);
        let e_star = 1.0 / ((1.0 - na * na) / ea + (1.0 - nb * nb) / eb);
        let g_star =
            1.0 / (2.0 * (2.0 - na) * (1.0 + na) / ea + 2.0 * (2.0 - nb) * (1.0 + nb) / eb);
        let ln_e = it.restitution.ln();
        let beta = ln_e / (ln_e * ln_e + std::f64::consts::PI.powi(2)).sqrt();
        PairCoefficients {
            e_star,
            g_star,
            beta,
            friction: it.friction,
            rolling_friction: it.rolling_friction,
            rolling: it.rolling,
            defined: true,
        }
    }
}

/// The symmetric table of pair coefficients and bond parameters, indexed by material index.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct InteractionTable {
    n: usize,
    pairs: Vec<PairCoefficients>,
    bonds: Vec<Option<BondParams>>,
}

impl InteractionTable {
    /// Builds the table; `interactions` must name materials by index already (resolved pairs).
    pub fn new(materials: &[Material], interactions: &[((usize, usize), &Interaction)]) -> Self {
        let n = materials.len();
        let mut pairs = vec![PairCoefficients::UNDEFINED; n * n];
        let mut bonds = vec![None; n * n];
        for &((a, b), it) in interactions {
            let c = PairCoefficients::new(&materials[a], &materials[b], it);
            pairs[a * n + b] = c;
            pairs[b * n + a] = c;
            bonds[a * n + b] = it.bond.clone();
            bonds[b * n + a] = it.bond.clone();
        }
        InteractionTable { n, pairs, bonds }
    }

    /// Coefficients of the pair (a, b).
    #[inline]
    pub fn pair(&self, a: usize, b: usize) -> &PairCoefficients {
        &self.pairs[a * self.n + b]
    }

    /// Bond parameters of the pair (a, b), if they bond.
    #[inline]
    pub fn bond(&self, a: usize, b: usize) -> Option<&BondParams> {
        self.bonds[a * self.n + b].as_ref()
    }

    /// Number of materials.
    pub fn len(&self) -> usize {
        self.n
    }

    /// Whether the table has no materials.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }
}
