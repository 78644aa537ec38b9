//! The chain's factors: the four bond parameters of a bonded material pair (a factor group,
//! e.g. shell–shell), each addressed by the pair's name in the material file
//! (`materials.interactions[shell,shell].bond.normal_stiffness`), named as in the paper's
//! Table 3 (A1 … D1 for the shell, A2 … D2 for the kernel) and varied on a log scale (bond
//! parameters span decades).

use crate::experiments::study::StudyFactor;

/// One bond parameter (in the paper's order: its discriminant indexes [`BondField::ALL`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum BondField {
    /// Normal stiffness per unit area, N/m³ (the paper's A).
    NormalStiffness,
    /// Shear stiffness per unit area, N/m³ (B).
    ShearStiffness,
    /// Critical normal stress, Pa (C).
    NormalStrength,
    /// Critical shear stress, Pa (D).
    ShearStrength,
}

impl BondField {
    /// The four, in the paper's order.
    pub const ALL: [BondField; 4] = [
        BondField::NormalStiffness,
        BondField::ShearStiffness,
        BondField::NormalStrength,
        BondField::ShearStrength,
    ];

    /// The field's name in a material file's `bond`.
    pub fn key(self) -> &'static str {
        match self {
            BondField::NormalStiffness => "normal_stiffness",
            BondField::ShearStiffness => "shear_stiffness",
            BondField::NormalStrength => "normal_strength",
            BondField::ShearStrength => "shear_strength",
        }
    }

    /// The paper's letter.
    pub fn letter(self) -> char {
        match self {
            BondField::NormalStiffness => 'A',
            BondField::ShearStiffness => 'B',
            BondField::NormalStrength => 'C',
            BondField::ShearStrength => 'D',
        }
    }

    /// The critical stress that limits a bond together with this one (tension or shear,
    /// whichever is reached first); none for a stiffness.
    pub fn partner(self) -> Option<BondField> {
        match self {
            BondField::NormalStrength => Some(BondField::ShearStrength),
            BondField::ShearStrength => Some(BondField::NormalStrength),
            _ => None,
        }
    }
}

/// A bonded material pair whose bond parameters are calibrated together.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct BondGroup {
    /// The pair's materials, as the material file names them.
    pub pair: (&'static str, &'static str),
    /// The group's number in factor names (1: A1 … D1).
    pub number: usize,
}

/// The shell–shell bonds (factors A1 … D1).
pub const SHELL: BondGroup = BondGroup {
    pair: ("shell", "shell"),
    number: 1,
};

/// The kernel–kernel bonds (factors A2 … D2).
pub const KERNEL: BondGroup = BondGroup {
    pair: ("kernel", "kernel"),
    number: 2,
};

impl BondGroup {
    /// The override path of one of the group's bond parameters.
    pub fn path(self, field: BondField) -> String {
        let (a, b) = self.pair;
        format!("materials.interactions[{a},{b}].bond.{}", field.key())
    }

    /// The override `path=value` of one of the group's bond parameters.
    pub fn set(self, field: BondField, value: f64) -> String {
        format!("{}={value:e}", self.path(field))
    }
}

/// One factor of the chain: a bond parameter of a group, between two levels.
#[derive(Clone, Debug, PartialEq)]
pub struct BondFactor {
    /// The material pair.
    pub group: BondGroup,
    /// The parameter.
    pub field: BondField,
    /// Level at coded −1 (the field's unit).
    pub low: f64,
    /// Level at coded +1.
    pub high: f64,
}

impl BondFactor {
    /// The factor's name, e.g. "C1".
    pub fn name(&self) -> String {
        format!("{}{}", self.field.letter(), self.group.number)
    }

    /// The factor as a study factor (log scale).
    pub fn study_factor(&self) -> StudyFactor {
        StudyFactor {
            name: self.name(),
            path: self.group.path(self.field),
            low: self.low,
            high: self.high,
            log: true,
        }
    }
}

/// The index in `factors` of the factor that limits a bond together with factor `j` (its
/// group's other critical stress), if any.
pub fn partner(factors: &[BondFactor], j: usize) -> Option<usize> {
    let f = &factors[j];
    let other = f.field.partner()?;
    factors
        .iter()
        .position(|g| g.group == f.group && g.field == other)
}
