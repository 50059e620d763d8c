//! Batch propagation of many single satellites, and the crate's one helper for a rayon pool of
//! a given size.
//!
//! [`propagate_many`] integrates each of many satellites (J2, optionally the paper's half-orbit
//! black sail facing a fixed Sun) in one of the three forms, in parallel, with results in input
//! order and bit-identical for any thread count (each propagation is independent).

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::dynamics::{
    Dynamics, Environment, PropagationError, propagate_cowell, propagate_cowell_nystrom,
    propagate_gauss_t, propagate_gauss_u,
};
use crate::environment::body::Body;
use crate::environment::shadow::ShadowModel;
use crate::environment::sun::SunModel;
use crate::forces::attitude::{ArcSchedule, NoSail, ScheduleError};
use crate::forces::{Force, J2, Sail};
use crate::integrators::Settings;
use crate::orbit::elements::OrbitElements;

/// Runs `f` on a rayon pool of `threads` threads (0: one per core), the one way the crate
/// sizes its parallelism.
///
/// # Errors
/// [`PoolError`] if the pool cannot be started.
pub fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> Result<R, PoolError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.min(crate::environment::limits::MAX_THREADS))
        .build()
        .map_err(|_| PoolError { threads })?;
    Ok(pool.install(f))
}

/// A thread pool could not be started.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
#[error("could not start a pool of {threads} threads: use fewer threads (0: one per core)")]
pub struct PoolError {
    /// The threads asked for.
    pub threads: usize,
}

/// Which equations [`propagate_many`] integrates.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Form {
    /// The Gauss equations (1) in u; the end is an argument of latitude [rad].
    GaussU,
    /// The Gauss equations in t; the end is a time [s].
    GaussT,
    /// Cartesian Cowell; the end is a time [s].
    Cowell,
    /// Cartesian Cowell with the Runge-Kutta-Nyström 12(10) pair, J2 only (no sail: the method
    /// needs an acceleration that does not depend on the velocity); the end is a time [s].
    CowellRkn,
}

/// An unknown name for a [`Form`].
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("form {name:?} is unknown: use \"gauss_u\", \"gauss_t\", \"cowell\" or \"cowell_rkn\"")]
pub struct FormError {
    /// The name given.
    pub name: String,
}

impl std::str::FromStr for Form {
    type Err = FormError;
    fn from_str(name: &str) -> Result<Self, FormError> {
        match name {
            "gauss_u" => Ok(Form::GaussU),
            "gauss_t" => Ok(Form::GaussT),
            "cowell" => Ok(Form::Cowell),
            "cowell_rkn" => Ok(Form::CowellRkn),
            other => Err(FormError {
                name: other.to_string(),
            }),
        }
    }
}

/// The paper's black sail on one half of each orbit: on for u in [u_on, u_on + pi) with
/// A cos(beta) / m0 [m²/kg], facing a fixed Sun.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HalfOrbitSail {
    /// Start of the on-arc [rad].
    pub u_on: f64,
    /// A cos(beta) / m0 [m²/kg].
    pub area_to_mass: f64,
    /// Sun ecliptic longitude [rad].
    pub sun_longitude: f64,
    /// Obliquity [rad].
    pub obliquity: f64,
    /// Solar radiation pressure [N/m²].
    pub pressure: f64,
}

/// What [`propagate_many`] propagates: the forms, the end, the integrator, the body and the
/// sail.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Batch {
    /// The equations.
    pub form: Form,
    /// The end: u [rad] for [`Form::GaussU`], t [s] otherwise.
    pub end: f64,
    /// Integrator settings.
    pub settings: Settings,
    /// The central body.
    pub body: Body,
    /// The sail, if any (J2 alone without).
    pub sail: Option<HalfOrbitSail>,
    /// Threads (0: one per core).
    pub threads: usize,
}

/// One propagation's end.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct End {
    /// Final ECI state (r [m], v [m/s]).
    pub state: [f64; 6],
    /// Final time [s].
    pub t: f64,
    /// Right-hand-side evaluations.
    pub n_evals: u64,
    /// Accepted steps.
    pub n_accepted: u64,
}

/// Errors of [`propagate_many`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum BatchError {
    /// The sail's arc is invalid.
    #[error(transparent)]
    Sail(#[from] ScheduleError),
    /// A propagation failed.
    #[error(transparent)]
    Propagation(#[from] PropagationError),
    /// The pool could not be started.
    #[error(transparent)]
    Pool(#[from] PoolError),
    /// A sail was asked for with [`Form::CowellRkn`].
    #[error(
        "form \"cowell_rkn\" propagates J2 only (its Nystrom method needs an acceleration that does not depend on the velocity): use \"cowell\" or a Gauss form with a sail"
    )]
    NystromWithSail,
}

fn propagate_one(
    el: &OrbitElements,
    batch: &Batch,
    env: &Environment,
    sail: Option<&ArcSchedule>,
) -> Result<End, PropagationError> {
    let j2 = Force::J2(J2 { body: env.body });
    let with_sail = [j2, Force::Sail(Sail { reflectivity: 0.0 })];
    let only_j2 = [j2];
    let forces: &[Force] = if sail.is_some() { &with_sail } else { &only_j2 };
    let (end, settings) = (batch.end, &batch.settings);
    macro_rules! go {
        ($control:expr) => {{
            let dynamics = Dynamics {
                env,
                forces,
                control: $control,
            };
            match batch.form {
                Form::GaussU => propagate_gauss_u(&dynamics, el, 0.0, end, settings, |_| {}),
                Form::GaussT => propagate_gauss_t(&dynamics, el, 0.0, end, settings, |_| {}),
                Form::Cowell => propagate_cowell(&dynamics, el, 0.0, end, settings, |_| {}),
                Form::CowellRkn => {
                    propagate_cowell_nystrom(&env.body, true, el, 0.0, end, settings, |_| {})
                }
            }
        }};
    }
    let out = match sail {
        Some(schedule) => go!(schedule)?,
        None => go!(&NoSail)?,
    };
    let mut state = [0.0; 6];
    state.copy_from_slice(out.state.as_slice());
    Ok(End {
        state,
        t: out.t,
        n_evals: out.stats.n_evals,
        n_accepted: out.stats.n_accepted,
    })
}

/// Propagates each of `elements` as `batch` says, in parallel on `batch.threads` threads.
/// Results are in input order and do not depend on the thread count.
///
/// # Errors
/// [`BatchError`]: a bad sail arc, the first failed propagation in input order, or a pool
/// that cannot start.
pub fn propagate_many(elements: &[OrbitElements], batch: &Batch) -> Result<Vec<End>, BatchError> {
    if batch.form == Form::CowellRkn && batch.sail.is_some() {
        return Err(BatchError::NystromWithSail);
    }
    let (env, schedule) = match batch.sail {
        Some(s) => {
            let schedule = ArcSchedule::half_orbit(s.u_on, s.area_to_mass)?;
            let env = Environment {
                body: batch.body,
                // S computed once, as the formation does for a fixed Sun.
                sun: SunModel::Fixed {
                    longitude: s.sun_longitude,
                    obliquity: s.obliquity,
                }
                .prepared(),
                shadow: ShadowModel::None,
                solar_pressure: s.pressure,
            };
            (env, Some(schedule))
        }
        None => (
            Environment {
                body: batch.body,
                ..Environment::paper(0.0)
            },
            None,
        ),
    };
    if batch.threads == 1 || elements.len() == 1 {
        // One thread: no pool to start (starting one costs more than a short propagation).
        return Ok(elements
            .iter()
            .map(|el| propagate_one(el, batch, &env, schedule.as_ref()))
            .collect::<Result<Vec<_>, _>>()?);
    }
    let results: Vec<Result<End, PropagationError>> = in_pool(batch.threads, || {
        elements
            .par_iter()
            .map(|el| propagate_one(el, batch, &env, schedule.as_ref()))
            .collect()
    })?;
    Ok(results.into_iter().collect::<Result<Vec<_>, _>>()?)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn forms_parse_from_their_names() {
        assert_eq!("gauss_u".parse::<Form>(), Ok(Form::GaussU));
        assert_eq!("cowell".parse::<Form>(), Ok(Form::Cowell));
        assert_eq!(
            "euler".parse::<Form>(),
            Err(FormError {
                name: "euler".into()
            })
        );
    }

    #[test]
    fn a_batch_is_the_same_on_one_and_two_threads_and_matches_single_runs() {
        let els: Vec<OrbitElements> = (0..5)
            .map(|k| {
                OrbitElements::circular(0.1 * f64::from(k), 1.2, 7.0e6 + 1e4 * f64::from(k), 0.0)
                    .unwrap()
            })
            .collect();
        let batch = |threads| Batch {
            form: Form::GaussU,
            end: 2.0 * PI,
            settings: Settings::default(),
            body: Body::EARTH,
            sail: Some(HalfOrbitSail {
                u_on: 0.0,
                area_to_mass: 5.0,
                sun_longitude: 1.0,
                obliquity: 0.4,
                pressure: 4.56e-6,
            }),
            threads,
        };
        let one = propagate_many(&els, &batch(1)).unwrap();
        let two = propagate_many(&els, &batch(2)).unwrap();
        assert_eq!(one, two);
        for (el, end) in els.iter().zip(&one) {
            assert_eq!(propagate_many(&[*el], &batch(1)).unwrap()[0], *end);
        }
    }
}
