//! Errors of the core. Every error names the field or quantity at fault and
//! the reason, so that a user can fix the input without reading the code.

/// The error type of the xjoint core.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    /// A robot description could not be read (TOML syntax, wrong type, unknown key).
    #[error("could not read robot description{}: {message}", origin_suffix(.origin))]
    Parse {
        /// The file (or text) read, as the caller named it; empty when unnamed.
        origin: String,
        /// What the TOML reader or the file system reported.
        message: String,
    },

    /// A robot description was read but one of its values is not acceptable.
    #[error("invalid robot description: {field}: {reason}")]
    Invalid {
        /// The field as written in a file, e.g. `geometry.pulley_radius` or `friction.f_s[2]`.
        field: String,
        /// Why the value is not acceptable.
        reason: String,
    },

    /// A run-time input (joint angles, tensions, ...) has the wrong size or value.
    #[error("bad input: {quantity}: {reason}")]
    Input {
        /// The input at fault, e.g. `alpha` or `tensions[3]`.
        quantity: String,
        /// What is wrong with it (size, value).
        reason: String,
    },

    /// A computation produced a non-finite number or met a singular matrix.
    #[error("numerical failure: {quantity}: {reason}")]
    Numerical {
        /// The quantity being computed, e.g. `mass matrix`.
        quantity: String,
        /// What went wrong.
        reason: String,
    },

    /// No tensions satisfy the equations and the bounds.
    #[error("infeasible tensions: {reason}")]
    Infeasible {
        /// Why no tensions exist: the bound or the equation that cannot be met.
        reason: String,
    },

    /// A long computation was stopped by its caller ([`crate::Interrupt`]).
    #[error("interrupted: {what}")]
    Interrupted {
        /// The computation that stopped, e.g. `simulation`.
        what: String,
    },

    /// No preset of that name is built in.
    #[error("unknown preset '{name}'; the presets are: {known}")]
    UnknownPreset {
        /// The name asked for.
        name: String,
        /// The built-in presets' names, comma-separated.
        known: String,
    },
}

fn origin_suffix(origin: &str) -> String {
    if origin.is_empty() {
        String::new()
    } else {
        format!(" '{origin}'")
    }
}

impl Error {
    pub(crate) fn invalid(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Invalid { field: field.into(), reason: reason.into() }
    }

    pub(crate) fn input(quantity: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Input { quantity: quantity.into(), reason: reason.into() }
    }

    pub(crate) fn numerical(quantity: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::Numerical { quantity: quantity.into(), reason: reason.into() }
    }

    /// The field of the description or the quantity at fault (the origin of an
    /// unreadable description, "preset" for an unknown preset, "tensions" for
    /// an infeasible distribution).
    pub fn field(&self) -> &str {
        match self {
            Error::Parse { origin, .. } => origin,
            Error::Invalid { field, .. } => field,
            Error::Input { quantity, .. } | Error::Numerical { quantity, .. } => quantity,
            Error::Infeasible { .. } => "tensions",
            Error::Interrupted { what } => what,
            Error::UnknownPreset { .. } => "preset",
        }
    }

    /// Why the field or quantity is at fault.
    pub fn reason(&self) -> String {
        match self {
            Error::Parse { message, .. } => message.clone(),
            Error::Invalid { reason, .. }
            | Error::Input { reason, .. }
            | Error::Numerical { reason, .. }
            | Error::Infeasible { reason } => reason.clone(),
            Error::UnknownPreset { name, known } => format!("unknown preset '{name}'; the presets are: {known}"),
            Error::Interrupted { .. } => "interrupted by the caller".to_string(),
        }
    }
}

/// Result type of the xjoint core.
pub type Result<T> = std::result::Result<T, Error>;

/// Checks that a slice has the expected length and only finite values. The
/// passing case is inlined (with a length known at the call, the test unrolls);
/// the error is built out of line.
#[inline(always)]
pub fn check_vector(quantity: &str, values: &[f64], expected_len: usize) -> Result<()> {
    if values.len() == expected_len && all_finite(values) {
        return Ok(());
    }
    vector_error(quantity, values, expected_len)
}

/// Cable tensions: `check_vector` and every value >= 0 (a cable can only pull).
pub fn check_tensions(quantity: &str, tensions: &[f64], expected_len: usize) -> Result<()> {
    check_vector(quantity, tensions, expected_len)?;
    match tensions.iter().position(|f| *f < 0.0) {
        Some(j) => Err(Error::input(format!("{quantity}[{j}]"), format!("a cable can only pull: must be >= 0 N, got {}", tensions[j]))),
        None => Ok(()),
    }
}

/// The error of a failed [`check_vector`].
#[cold]
#[inline(never)]
fn vector_error(quantity: &str, values: &[f64], expected_len: usize) -> Result<()> {
    if values.len() != expected_len {
        return Err(Error::input(quantity, format!("expected {expected_len} values, got {}", values.len())));
    }
    match values.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        Some((i, v)) => Err(Error::input(format!("{quantity}[{i}]"), format!("must be finite, got {v}"))),
        None => Ok(()),
    }
}

/// True when every entry is finite (x * 0 is NaN exactly for infinite or NaN x;
/// a sum without branches, for the checks that run in every model evaluation).
#[inline(always)] // also into the AVX2 copy of the evaluation (model/evaluate.rs)
pub(crate) fn all_finite(values: &[f64]) -> bool {
    values.iter().fold(0.0, |acc, x| acc + x * 0.0) == 0.0
}

#[cfg(test)]
mod tests {
    use super::all_finite;

    #[test]
    fn all_finite_agrees_with_is_finite() {
        let finite = [0.0, -0.0, 1.0, -3.5e300, f64::MAX, f64::MIN, f64::MIN_POSITIVE, 5e-324, -5e-324];
        assert!(all_finite(&finite) && all_finite(&[]));
        for bad in [f64::INFINITY, f64::NEG_INFINITY, f64::NAN, -f64::NAN] {
            for at in 0..finite.len() {
                let mut v = finite.to_vec();
                v.insert(at, bad);
                assert!(!all_finite(&v), "{bad} at {at}");
            }
        }
    }
}
