//! Number labels for charts (and the tables of other modules).

/// `x` with `sig` significant digits; scientific notation when |x| < 1e-3 or ≥ 1e6.
pub fn sig_digits(x: f64, sig: usize) -> String {
    if !x.is_finite() {
        return x.to_string();
    }
    if x == 0.0 {
        return "0".to_string();
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-3..6).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), x);
    }
    let decimals = (sig as i32 - 1 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

/// `x` with `sig` significant digits and no trailing zeros (`26`, `2.5`, `1.25e-5`).
pub fn trimmed(x: f64, sig: usize) -> String {
    let s = sig_digits(x, sig);
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        None if s.contains('.') => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        _ => s,
    }
}
