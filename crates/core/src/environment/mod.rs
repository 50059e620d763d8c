//! The environment every satellite shares, at the bottom of the crate: the central body and
//! its constants, the Sun's direction and distance, and Earth's shadow, and the documented
//! bounds on the work one input may ask for ([`limits`]). Nothing here knows an orbit's
//! elements or a force. [`shared_error::Shared`] keeps other libraries' errors typed inside
//! the crate's own errors.

pub mod body;
pub mod limits;
pub mod shadow;
pub mod shared_error;
pub mod sun;
