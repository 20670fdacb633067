//! The library's one error type.

use std::path::PathBuf;

/// Everything that can go wrong in the library.
///
/// "No plan found" is not an error: planners return `None` or a plan marked as failed.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A configuration value is out of range, non-finite or inconsistent.
    #[error("invalid configuration: `{field}` {reason}")]
    InvalidConfig {
        /// Dotted path of the offending field, e.g. `robot.foot_length`.
        field: String,
        /// What is wrong with it.
        reason: String,
    },
    /// An input value (pose, obstacle, action, query) is unusable.
    #[error("invalid input: {0}")]
    InvalidInput(String),
    /// A file could not be read or written.
    #[error("{}: {error}", path.display())]
    Io {
        /// The file concerned.
        path: PathBuf,
        /// The underlying error (in the message; not a `source()`, so that a chain of
        /// causes does not print it twice).
        error: std::io::Error,
    },
    /// A file was read but its contents are malformed.
    #[error("{}: {reason}", path.display())]
    Format {
        /// The file concerned.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// A model file is corrupt, truncated or does not match what it is used for.
    #[error("model: {0}")]
    Model(String),
    /// A training checkpoint is unusable.
    #[error("checkpoint: {0}")]
    Checkpoint(String),
}

/// The library's result type.
pub type Result<T, E = Error> = std::result::Result<T, E>;

impl Error {
    /// The message without the "invalid input: " of an [`Error::InvalidInput`], for
    /// wrapping it in a message of its own (`"polygon 2: not convex"`); any other error's
    /// whole message.
    #[must_use]
    pub fn detail(&self) -> String {
        match self {
            Error::InvalidInput(m) => m.clone(),
            e => e.to_string(),
        }
    }

    /// Shorthand for [`Error::InvalidConfig`].
    pub fn config(field: impl Into<String>, reason: impl Into<String>) -> Self {
        Error::InvalidConfig {
            field: field.into(),
            reason: reason.into(),
        }
    }

    /// Shorthand for [`Error::Io`].
    pub fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            error: source,
        }
    }
}

/// `x` for a message: plain up to six digits before the point (trailing zeros dropped),
/// in scientific notation beyond (no 300-digit numbers for `1e308`).
#[must_use]
pub fn short_number(x: f64) -> String {
    if x.is_finite() && (x == 0.0 || (1e-4..1e6).contains(&x.abs())) {
        let s = format!("{x:.6}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else if x.is_finite() {
        format!("{x:.3e}")
    } else {
        format!("{x}")
    }
}

/// Checks that `value` is finite and strictly positive, naming `field` otherwise.
pub(crate) fn check_positive(field: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::config(
            field,
            format!("must be finite, got {}", short_number(value)),
        ));
    }
    if value <= 0.0 {
        return Err(Error::config(
            field,
            format!("must be > 0, got {}", short_number(value)),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite and non-negative, naming `field` otherwise.
pub(crate) fn check_non_negative(field: &str, value: f64) -> Result<()> {
    if !value.is_finite() {
        return Err(Error::config(
            field,
            format!("must be finite, got {}", short_number(value)),
        ));
    }
    if value < 0.0 {
        return Err(Error::config(
            field,
            format!("must be >= 0, got {}", short_number(value)),
        ));
    }
    Ok(())
}

/// Checks that `value` is finite, naming `field` otherwise.
pub(crate) fn check_finite(field: &str, value: f64) -> Result<()> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(Error::config(
            field,
            format!("must be finite, got {}", short_number(value)),
        ))
    }
}

/// Writes `bytes` to `path` atomically: a temporary file in the same folder, fsync, rename.
///
/// A run killed at any point leaves either the old file or the new one, never a mix.
///
/// # Errors
/// [`Error::Io`] when the folder is not writable or the disk is full.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    use std::io::Write;
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or_else(|| std::path::Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| Error::InvalidInput(format!("{} is not a file path", path.display())))?;
    let tmp = dir.join(format!(
        ".{}.{}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)?;
        if let Ok(d) = std::fs::File::open(dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    result.map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Error::io(path, e)
    })
}
