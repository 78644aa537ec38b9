//! Number formatting for tables and equations.

pub use crate::plot::{sig_digits as sig, trimmed};

/// A p-value as Design-Expert prints it: four decimals, `< 0.0001` below that.
pub fn p_value(p: f64) -> String {
    if p < 1e-4 {
        "< 0.0001".to_string()
    } else {
        format!("{p:.4}")
    }
}
