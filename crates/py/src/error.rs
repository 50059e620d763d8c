//! The Python exceptions of `sailform._native` and the one mapping from core errors to them.
//!
//! Each core error family becomes one exception subclassing the nearest built-in: bad input is a `ValueError`, a failed integration a `RuntimeError`. The message is
//! the core's, which names the field and the value.

use pyo3::exceptions::{PyKeyboardInterrupt, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::{PyErr, create_exception};
use sailform_core::body::BodyError as CoreBodyError;
use sailform_core::control::ControlError as CoreControlError;
use sailform_core::design::DesignError as CoreDesignError;
use sailform_core::dynamics::PropagationError;
use sailform_core::dynamics::batch::BatchError;
use sailform_core::elements::ElementsError as CoreElementsError;
use sailform_core::formation::FormationError;
use sailform_core::integrators::IntegrationError as CoreIntegrationError;
use sailform_core::io::maps::MapError;
use sailform_core::requirement::RequirementError;
use sailform_core::scenario::ScenarioError as CoreScenarioError;
use sailform_core::sweep::SweepError;

create_exception!(
    sailform,
    ScenarioError,
    PyValueError,
    "A scenario is malformed or has a value out of range; the message names the field."
);
create_exception!(
    sailform,
    ElementsError,
    PyValueError,
    "Orbital elements or a Cartesian state cannot be represented (non-finite, p <= 0, e >= 1, \
     equatorial, ...); the message names the element."
);
create_exception!(
    sailform,
    DesignError,
    PyValueError,
    "The design cannot be run or flown for these inputs (mixed inclination representations, \
     an infeasible design kept over a simulation, ...)."
);
create_exception!(
    sailform,
    InfeasibleError,
    DesignError,
    "The design at t = 0 cannot work (the Sun in the orbit plane, a sail too small, ...) and a \
     strategy would fly it: the input is valid, the formation cannot be held this way."
);
create_exception!(
    sailform,
    BodyError,
    PyValueError,
    "The central body's constants are out of range; the message names the constant."
);
create_exception!(
    sailform,
    ControlError,
    PyRuntimeError,
    "A sail controller could not decide: the closed loop's mean-element estimate or its \
     planner failed."
);
create_exception!(
    sailform,
    IntegrationError,
    PyRuntimeError,
    "The numerical integration failed (step budget exhausted, step size too small, \
     non-finite state)."
);

create_exception!(
    sailform,
    InternalError,
    PyRuntimeError,
    "A bug in sailform-core was caught at the binding boundary (a Rust panic); the message \
     names what was being done. Please report the input."
);

/// Every core error the bindings can meet.
pub enum CoreError {
    /// A scenario error.
    Scenario(CoreScenarioError),
    /// An elements error.
    Elements(CoreElementsError),
    /// A design error.
    Design(CoreDesignError),
    /// A body error.
    Body(CoreBodyError),
    /// A simulation error.
    Formation(FormationError),
    /// A single-satellite propagation error.
    Propagation(PropagationError),
    /// A sweep that could not start.
    Sweep(SweepError),
    /// A requirement with bad input or a failed LP.
    Requirement(RequirementError),
    /// A map with a bad scenario, or a failed requirement.
    Map(MapError),
    /// A batch propagation.
    Batch(BatchError),
}

impl From<CoreScenarioError> for CoreError {
    fn from(e: CoreScenarioError) -> Self {
        CoreError::Scenario(e)
    }
}
impl From<CoreElementsError> for CoreError {
    fn from(e: CoreElementsError) -> Self {
        CoreError::Elements(e)
    }
}
impl From<CoreDesignError> for CoreError {
    fn from(e: CoreDesignError) -> Self {
        CoreError::Design(e)
    }
}
impl From<CoreBodyError> for CoreError {
    fn from(e: CoreBodyError) -> Self {
        CoreError::Body(e)
    }
}
impl From<FormationError> for CoreError {
    fn from(e: FormationError) -> Self {
        CoreError::Formation(e)
    }
}
impl From<PropagationError> for CoreError {
    fn from(e: PropagationError) -> Self {
        CoreError::Propagation(e)
    }
}
impl From<RequirementError> for CoreError {
    fn from(e: RequirementError) -> Self {
        CoreError::Requirement(e)
    }
}
impl From<MapError> for CoreError {
    fn from(e: MapError) -> Self {
        CoreError::Map(e)
    }
}
impl From<BatchError> for CoreError {
    fn from(e: BatchError) -> Self {
        CoreError::Batch(e)
    }
}
impl From<SweepError> for CoreError {
    fn from(e: SweepError) -> Self {
        CoreError::Sweep(e)
    }
}

/// The one mapping from core errors to Python exceptions.
///
/// Wrapped errors are unwrapped to their family: an elements error inside a design or
/// formation error is an [`ElementsError`], an integrator failure inside a propagation is an
/// [`IntegrationError`]. [`FormationError::Interrupted`] without a stashed Python exception
/// (see `lib.rs`) becomes `KeyboardInterrupt`.
pub fn to_py_err(err: impl Into<CoreError>) -> PyErr {
    use CoreError as C;
    use FormationError as F;
    let err = err.into();
    match err {
        C::Map(MapError::Requirement(e)) => return to_py_err(e),
        C::Batch(BatchError::Propagation(e)) => return to_py_err(e),
        _ => {}
    }
    let msg = match &err {
        C::Scenario(e) => e.to_string(),
        C::Elements(e) => e.to_string(),
        C::Design(e) => e.to_string(),
        C::Body(e) => e.to_string(),
        C::Formation(e) => e.to_string(),
        C::Propagation(e) => e.to_string(),
        C::Sweep(e) => e.to_string(),
        C::Requirement(e) => e.to_string(),
        C::Map(e) => e.to_string(),
        C::Batch(e) => e.to_string(),
    };
    match err {
        C::Scenario(e) => scenario_err(&e, msg),
        C::Elements(_)
        | C::Design(CoreDesignError::Elements(_))
        | C::Formation(F::Elements(_))
        | C::Formation(F::Design(CoreDesignError::Elements(_)))
        | C::Formation(F::Propagation(PropagationError::Elements(_)))
        | C::Propagation(PropagationError::Elements(_)) => ElementsError::new_err(msg),
        C::Formation(F::Control(CoreControlError::Design(CoreDesignError::Elements(_)))) => {
            ElementsError::new_err(msg)
        }
        C::Formation(F::Control(CoreControlError::Infeasible { .. })) => {
            InfeasibleError::new_err(msg)
        }
        C::Design(_)
        | C::Formation(F::Design(_))
        | C::Formation(F::Control(CoreControlError::Design(_))) => DesignError::new_err(msg),
        C::Body(_) => BodyError::new_err(msg),
        C::Formation(F::Integration(CoreIntegrationError::InvalidSettings { .. }))
        | C::Propagation(PropagationError::Integration(CoreIntegrationError::InvalidSettings {
            ..
        })) => ScenarioError::new_err(msg),
        C::Formation(F::Integration(_))
        | C::Formation(F::Propagation(
            PropagationError::Integration(_) | PropagationError::EventNotFound { .. },
        )) => IntegrationError::new_err(msg),
        C::Formation(F::Invalid { .. }) => ScenarioError::new_err(msg),
        C::Formation(F::Control(CoreControlError::Invalid { .. })) => ScenarioError::new_err(msg),
        C::Formation(F::Control(CoreControlError::Mean(_) | CoreControlError::Plan(_))) => {
            ControlError::new_err(msg)
        }
        C::Formation(F::Interrupted { .. }) => PyKeyboardInterrupt::new_err(msg),
        C::Propagation(_) => IntegrationError::new_err(msg),
        C::Sweep(SweepError::TimeLimit { .. } | SweepError::Limit { .. }) => {
            PyValueError::new_err(msg)
        }
        C::Sweep(_) => PyRuntimeError::new_err(msg),
        C::Requirement(RequirementError::Invalid { .. } | RequirementError::Planner(_)) => {
            PyValueError::new_err(msg)
        }
        C::Requirement(RequirementError::Elements { .. }) => ElementsError::new_err(msg),
        C::Map(MapError::Interrupted) => PyKeyboardInterrupt::new_err(msg),
        C::Map(_) => ScenarioError::new_err(msg),
        C::Batch(_) => PyValueError::new_err(msg),
        C::Requirement(
            RequirementError::Solver { .. }
            | RequirementError::LpSettings(_)
            | RequirementError::Setup(_),
        ) => PyRuntimeError::new_err(msg),
    }
}

/// A `ScenarioError` with the message and, as attributes, the `field` it names (the dotted
/// scenario path, or None), and for a value out of range the `value` and the `requirement`
/// (else None), so that a front end can report its own option for a field it set.
fn scenario_err(e: &CoreScenarioError, msg: String) -> PyErr {
    let err = ScenarioError::new_err(msg);
    let (value, requirement) = match e {
        CoreScenarioError::Invalid {
            value, requirement, ..
        } => (Some(value.clone()), Some(requirement.clone())),
        CoreScenarioError::Elements { value, source, .. } => {
            (Some(value.clone()), Some(source.to_string()))
        }
        _ => (None, None),
    };
    Python::attach(|py| {
        let v = err.value(py);
        let field = e.field().map(|f| f.as_str().to_owned());
        // Setting attributes on a fresh exception instance cannot fail.
        let _ = v.setattr("field", field);
        let _ = v.setattr("value", value);
        let _ = v.setattr("requirement", requirement);
    });
    err
}

/// Gives the `ScenarioError` class `field`, `value` and `requirement` attributes (None), so
/// that an instance raised from Python has them too.
pub fn init_scenario_error(py: Python<'_>) -> PyResult<()> {
    let class = py.get_type::<ScenarioError>();
    class.setattr("field", py.None())?;
    class.setattr("value", py.None())?;
    class.setattr("requirement", py.None())?;
    Ok(())
}
