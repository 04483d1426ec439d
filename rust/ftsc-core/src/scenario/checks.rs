//! The value rules every table's validation uses; each error names the field
//! path, the value and the rule.

use crate::error::{Error, Result};

pub(crate) fn finite(path: &str, v: f64) -> Result<()> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::config(path, v, "must be a finite number"))
    }
}

pub(crate) fn finite3(path: &str, v: &[f64; 3]) -> Result<()> {
    for (k, x) in v.iter().enumerate() {
        finite(&format!("{path}.{k}"), *x)?;
    }
    Ok(())
}

pub(crate) fn nonnegative(path: &str, v: f64) -> Result<()> {
    finite(path, v)?;
    if v >= 0.0 {
        Ok(())
    } else {
        Err(Error::config(path, v, "must be >= 0"))
    }
}

pub(crate) fn positive(path: &str, v: f64) -> Result<()> {
    finite(path, v)?;
    if v > 0.0 {
        Ok(())
    } else {
        Err(Error::config(path, v, "must be > 0"))
    }
}
