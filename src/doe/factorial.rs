//! Two-level full and fractional factorial designs.

use super::factor::letters;
use super::{Design, DoeError};

/// The full 2^k factorial in standard (Yates) order: factor 1 alternates fastest.
pub fn full_factorial(k: usize) -> Result<Design, DoeError> {
    if k == 0 || k > 20 {
        return Err(DoeError::Design(format!(
            "a full factorial takes 1 to 20 factors, not {k}"
        )));
    }
    Ok(Design {
        runs: (0..1usize << k)
            .map(|i| {
                (0..k)
                    .map(|j| if (i >> j) & 1 == 1 { 1.0 } else { -1.0 })
                    .collect()
            })
            .collect(),
    })
}

/// A 2^(k−p) fractional factorial from generators such as `["D=ABC"]` or `["E=-ABD", "F=ACD"]`.
///
/// Factors are named by letter (A–H, J–Z; I is the identity). The first k − p letters are the base
/// factors of a full factorial in standard order; each generator defines one of the remaining p
/// letters, in order, as a signed product of base factors.
pub fn fractional_factorial(k: usize, generators: &[&str]) -> Result<Design, DoeError> {
    let p = generators.len();
    if p >= k {
        return Err(DoeError::Design(format!(
            "{p} generators for {k} factors leave no base factors"
        )));
    }
    let names: Vec<char> = letters().take(k).collect();
    if names.len() < k {
        return Err(DoeError::Design(format!(
            "at most {} factors can be named by letter",
            names.len()
        )));
    }
    let base = k - p;
    let mut design = full_factorial(base)?;
    let mut products = Vec::with_capacity(p);
    for (g, text) in generators.iter().enumerate() {
        products.push(parse_generator(text, names[base + g], &names[..base])?);
    }
    for run in &mut design.runs {
        let extra: Vec<f64> = products
            .iter()
            .map(|(sign, cols)| sign * cols.iter().map(|&c| run[c]).product::<f64>())
            .collect();
        run.extend(extra);
    }
    Ok(design)
}

/// Parse `"D=ABC"` (or `"D = -ABC"`) for the generated factor `lhs` over the base letters.
/// Returns the sign and the base columns of the product.
fn parse_generator(text: &str, lhs: char, base: &[char]) -> Result<(f64, Vec<usize>), DoeError> {
    let err = |reason: String| DoeError::Generator {
        text: text.to_string(),
        reason,
    };
    let compact: String = text.chars().filter(|c| !c.is_whitespace()).collect();
    let (left, right) = compact
        .split_once('=')
        .ok_or_else(|| err("expected the form D=ABC".into()))?;
    if left.len() != 1 || !left.eq_ignore_ascii_case(&lhs.to_string()) {
        return Err(err(format!("this generator must define factor {lhs}")));
    }
    let (sign, word) = match right.strip_prefix('-') {
        Some(rest) => (-1.0, rest),
        None => (1.0, right.strip_prefix('+').unwrap_or(right)),
    };
    let mut cols = Vec::new();
    for c in word.chars() {
        let c = c.to_ascii_uppercase();
        let col = base.iter().position(|&b| b == c).ok_or_else(|| {
            err(format!(
                "{c} is not a base factor ({})",
                base.iter().collect::<String>()
            ))
        })?;
        if cols.contains(&col) {
            return Err(err(format!("{c} appears twice")));
        }
        cols.push(col);
    }
    if cols.len() < 2 {
        return Err(err(
            "the product needs two or more base factors, or the design is aliased with a main effect"
                .into(),
        ));
    }
    Ok((sign, cols))
}
