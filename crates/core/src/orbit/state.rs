//! The one 6-vector of the crate.

use nalgebra::SVector;

/// A 6-component state: in ECI, position r [m] (components 0-2) then velocity v [m/s] (3-5);
/// in the Gauss forms, the five elements and the sixth variable (t or u). The same type serves
/// both, so that the integrators, the forms and the conversions share it.
pub type State = SVector<f64, 6>;
