//! [`Shared`]: an error of another library (serde_json, toml, Clarabel) kept as it is, typed,
//! inside the crate's own error enums, which are `Clone` and `PartialEq` while those errors
//! are not.

use std::fmt;
use std::sync::Arc;

/// An error of another library, behind an [`Arc`] so that it can be cloned. Its `Display` and
/// `source` are the wrapped error's; two are equal when they are the same error (the wrapped
/// types have no equality of their own, and their messages are not data).
#[derive(Debug)]
pub struct Shared<E>(Arc<E>);

impl<E> Shared<E> {
    /// Wraps `error`.
    pub fn new(error: E) -> Self {
        Shared(Arc::new(error))
    }

    /// The wrapped error.
    pub fn get(&self) -> &E {
        &self.0
    }
}

impl<E> Clone for Shared<E> {
    fn clone(&self) -> Self {
        Shared(Arc::clone(&self.0))
    }
}

impl<E> PartialEq for Shared<E> {
    fn eq(&self, other: &Self) -> bool {
        Arc::ptr_eq(&self.0, &other.0)
    }
}

impl<E> From<E> for Shared<E> {
    fn from(error: E) -> Self {
        Shared::new(error)
    }
}

impl<E: fmt::Display> fmt::Display for Shared<E> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.0.fmt(f)
    }
}

impl<E: std::error::Error> std::error::Error for Shared<E> {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        self.0.source()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clones_are_equal_and_keep_the_message() {
        let e: Shared<std::fmt::Error> = Shared::new(std::fmt::Error);
        let c = e.clone();
        assert_eq!(e, c);
        assert_ne!(e, Shared::new(std::fmt::Error));
        assert_eq!(c.to_string(), std::fmt::Error.to_string());
    }
}
