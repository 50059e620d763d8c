//! Runge-Kutta integrators, generic over the state size `N`, allocation-free per step.
//!
//! - [`Method::Rk4`]: classical fixed-step RK4.
//! - [`Method::Dopri5`]: Dormand-Prince 5(4) with adaptive steps and 4th-order dense output
//!   (Hairer, Nørsett & Wanner, *Solving ODEs I*, sec. II.4-II.6; Montenbruck & Gill sec. 4.1).
//! - [`Method::Dop853`]: Dormand-Prince 8(5,3) with adaptive steps and 7th-order dense output
//!   (Hairer's `DOP853`, same reference).
//! - [`Solver::nystrom`]: the Runge-Kutta-Nyström 12(10) pair of Dormand, El-Mikkawy & Prince
//!   (1987) for second-order equations whose acceleration does not depend on the velocity
//!   (Cartesian motion under gravity), with cubic Hermite dense output.
//!
//! The resumable [`Solver`] advances one accepted step at a time and never passes a given stop
//! value of the independent variable `x`: discontinuities (sail switching at u = k pi) are
//! handled by integrating up to them and calling [`Solver::restart`] there, so that no step
//! straddles them (docs/method.md, sec. 6.7). Roots of a switching function inside a step are found
//! on the dense output with [`find_root`]; [`Solver::retreat`] undoes the last step so the
//! caller can integrate exactly up to the root.
//!
//! The error norm is Hairer's RMS norm with `sc_i = atol + rtol * max(|y0_i|, |y1_i|)`.

mod dop853;
mod dopri5;
mod rk4;
mod rkn1210;

use nalgebra::SVector;
use serde::{Deserialize, Serialize};

/// A state vector of `N` components.
pub type Vector<const N: usize> = SVector<f64, N>;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Method {
    /// Classical 4th-order Runge-Kutta with the fixed step [`Settings::h_init`].
    Rk4,
    /// Dormand-Prince 5(4), adaptive, with dense output.
    Dopri5,
    /// Dormand-Prince 8(5,3), adaptive, with dense output.
    #[default]
    Dop853,
}

/// Integrator settings. Units of `h_*` are those of the independent variable.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// The method.
    pub method: Method,
    /// Relative tolerance [-].
    pub rtol: f64,
    /// Absolute tolerance, in the units of each state component.
    pub atol: f64,
    /// Maximum number of attempted steps over the solver's life; exceeding it is
    /// [`IntegrationError::MaxSteps`]. Counting stops at `u64::MAX`.
    pub max_steps: u64,
    /// Initial step (adaptive methods; 0 = chosen automatically, Hairer's `hinit`) and the fixed
    /// step of RK4 (must then be > 0).
    pub h_init: f64,
    /// Largest step magnitude allowed (0 = unlimited).
    pub h_max: f64,
    /// Compute dense output for every accepted step (DOP853 then costs 3 extra evaluations a
    /// step). Without it, [`DenseStep::eval`] falls back to cubic Hermite interpolation.
    pub dense: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            method: Method::Dop853,
            rtol: 1e-12,
            atol: 1e-12,
            max_steps: 10_000_000,
            h_init: 0.0,
            h_max: 0.0,
            dense: true,
        }
    }
}

/// Why an integration stopped early. `Copy`, no heap data: it is produced inside step loops.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum IntegrationError {
    /// The step budget ran out.
    #[error(
        "integrator exceeded max_steps = {max_steps} at x = {x}; raise max_steps or loosen the tolerances"
    )]
    MaxSteps {
        /// The budget.
        max_steps: u64,
        /// Independent variable where it ran out.
        x: f64,
    },
    /// The adaptive step became negligible relative to x.
    #[error("step size {h} became too small at x = {x}: the problem is stiff or singular there")]
    StepTooSmall {
        /// Independent variable where it happened.
        x: f64,
        /// The step size.
        h: f64,
    },
    /// The right-hand side or the state became NaN or infinite.
    #[error("the state became non-finite at x = {x}")]
    NonFinite {
        /// Independent variable where it happened.
        x: f64,
    },
    /// Settings are unusable (tolerances <= 0 or non-finite, RK4 without a step).
    #[error("invalid integrator setting `{field}` = {value}")]
    InvalidSettings {
        /// The setting's name.
        field: &'static str,
        /// Its value.
        value: f64,
    },
}

/// One accepted step [x0, x1] with its continuous extension.
///
/// `Copy` and stack-only: the dense coefficients are a fixed array.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DenseStep<const N: usize> {
    /// Start of the step.
    pub x0: f64,
    /// End of the step.
    pub x1: f64,
    /// State at `x0`.
    pub y0: Vector<N>,
    /// State at `x1`.
    pub y1: Vector<N>,
    /// Derivative at `x0`.
    pub f0: Vector<N>,
    /// Derivative at `x1`.
    pub f1: Vector<N>,
    /// Dense-output coefficients (method specific; unused entries are zero).
    pub coeffs: [Vector<N>; 8],
    /// Which interpolant `coeffs` holds.
    pub kind: DenseKind,
}

/// The interpolant held by a [`DenseStep`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DenseKind {
    /// Cubic Hermite from (y0, f0, y1, f1).
    Hermite,
    /// Dormand-Prince 5(4) 4th-order continuous extension.
    Dopri5,
    /// DOP853 7th-order continuous extension.
    Dop853,
}

impl<const N: usize> DenseStep<N> {
    /// The interpolated state at `x` (within [x0, x1]; mild extrapolation is allowed).
    ///
    /// Works for either integration direction (x1 < x0 included). At `x == x0` and `x == x1`
    /// it returns `y0` and `y1` exactly. With the normalised abscissa `s = (x - x0) / h`,
    /// `h = x1 - x0`, the interpolants are those of Hairer's codes (Hairer, Nørsett & Wanner,
    /// *Solving ODEs I*, sec. II.6):
    /// - [`DenseKind::Hermite`]: `y0 + s (dy + (1 - s) (b + s (dy - h f1 - b)))`, `dy = y1 - y0`,
    ///   `b = h f0 - dy` (the cubic Hermite interpolant, 3rd order);
    /// - [`DenseKind::Dopri5`] (`contd5`): `c0 + s (c1 + (1 - s) (c2 + s (c3 + (1 - s) c4)))`;
    /// - [`DenseKind::Dop853`] (`contd8`): the same nesting with
    ///   `c4 + s (c5 + (1 - s) (c6 + s c7))` in place of `c4`.
    pub fn eval(&self, x: f64) -> Vector<N> {
        if x == self.x0 {
            return self.y0;
        }
        if x == self.x1 {
            return self.y1;
        }
        let h = self.x1 - self.x0;
        if h == 0.0 {
            return self.y0;
        }
        let s = (x - self.x0) / h;
        let s1 = 1.0 - s;
        let c = &self.coeffs;
        match self.kind {
            DenseKind::Hermite => {
                let ydiff = self.y1 - self.y0;
                let bspl = self.f0 * h - ydiff;
                let c3 = ydiff - self.f1 * h - bspl;
                self.y0 + (ydiff + (bspl + c3 * s) * s1) * s
            }
            DenseKind::Dopri5 => c[0] + (c[1] + (c[2] + (c[3] + c[4] * s1) * s) * s1) * s,
            DenseKind::Dop853 => {
                let conpar = c[4] + (c[5] + (c[6] + c[7] * s) * s1) * s;
                c[0] + (c[1] + (c[2] + (c[3] + conpar * s1) * s) * s1) * s
            }
        }
    }
}

/// Counters of a [`Solver`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub struct Stats {
    /// Right-hand-side evaluations.
    pub n_evals: u64,
    /// Accepted steps.
    pub n_accepted: u64,
    /// Rejected steps.
    pub n_rejected: u64,
}

/// A resumable integrator for dy/dx = f(x, y), one accepted step at a time.
#[derive(Debug, Clone)]
pub struct Solver<const N: usize> {
    settings: Settings,
    x: f64,
    y: Vector<N>,
    f: Vector<N>,
    f_valid: bool,
    h: f64,
    last: Option<(f64, Vector<N>, Vector<N>)>,
    stats: Stats,
    /// Previous accepted error (Lund stabilisation, Hairer's `facold`).
    facold: f64,
    /// Whether the previous attempt was rejected (Hairer's `reject`).
    reject: bool,
    /// Whether the solver integrates with the Runge-Kutta-Nyström pair ([`Solver::nystrom`]).
    nystrom: bool,
    /// Whether DOP853's dense output is computed on request only ([`Solver::lazy_dense`]).
    lazy: bool,
    /// DOP853's stages of the last attempt; with `lazy`, those of the last accepted step.
    stages: dop853::Stages<N>,
    /// With `lazy`: (x0, x1, h) of the last accepted step, whose stages `stages` holds.
    lazy_step: Option<(f64, f64, f64)>,
}

impl<const N: usize> Solver<N> {
    /// A solver at (x0, y0).
    ///
    /// # Errors
    /// [`IntegrationError::InvalidSettings`] for non-positive or non-finite tolerances, or RK4
    /// without `h_init > 0`; [`IntegrationError::NonFinite`] for a non-finite `x0` or `y0`.
    pub fn new(settings: Settings, x0: f64, y0: Vector<N>) -> Result<Self, IntegrationError> {
        settings.validate()?;
        if !x0.is_finite() || !all_finite(&y0) {
            return Err(IntegrationError::NonFinite { x: x0 });
        }
        Ok(Solver {
            settings,
            x: x0,
            y: y0,
            f: Vector::<N>::zeros(),
            f_valid: false,
            h: settings.h_init,
            last: None,
            stats: Stats::default(),
            facold: 1e-4,
            reject: false,
            nystrom: false,
            lazy: false,
            stages: [Vector::<N>::zeros(); 16],
            lazy_step: None,
        })
    }

    /// The same solver with DOP853's dense output computed only on request: each step
    /// comes back with the cubic Hermite interpolant, and [`Solver::densify`] turns the last
    /// accepted step into the 7th-order one, the same coefficients bit for bit as with
    /// `settings.dense` (they are computed by the same code from the same stages), at the same
    /// cost of 3 evaluations. The steps themselves are those of `settings.dense` either way.
    /// For a caller that needs the interpolant on a few steps only (samples at the node
    /// passages). Other methods ignore it.
    #[must_use]
    pub fn lazy_dense(mut self) -> Self {
        if self.settings.method == Method::Dop853 && !self.nystrom {
            self.lazy = true;
            self.settings.dense = false;
        }
        self
    }

    /// Gives `step`, the last step [`Solver::step`] returned, the DOP853 dense output of a
    /// [`Solver::lazy_dense`] solver (3 evaluations of `f`, the right-hand side the step was
    /// taken with). A step that already has its dense output is left as it is, and so is
    /// every step of a solver that is not lazy (its steps carry the only dense output its
    /// method has: DOP853's or DOPRI5's when `settings.dense`, else the cubic Hermite one,
    /// as RK4's always).
    ///
    /// # Errors
    /// [`IntegrationError::InvalidSettings`] with field `densify` when `step` is not the last
    /// accepted step of a lazy solver; [`IntegrationError::NonFinite`] when the extra stages
    /// are not finite (the eager path rejects such a step instead).
    pub fn densify<F>(&mut self, f: &mut F, step: &mut DenseStep<N>) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        if step.kind != DenseKind::Hermite || step.x0 == step.x1 || !self.lazy {
            return Ok(());
        }
        let h = match self.lazy_step {
            Some((x0, x1, h)) if self.lazy && x0 == step.x0 && x1 == step.x1 => h,
            _ => {
                return Err(IntegrationError::InvalidSettings {
                    field: "densify",
                    value: step.x1,
                });
            }
        };
        let c = dop853::dense(f, step.x0, &step.y0, &step.y1, h, &mut self.stages);
        self.stats.n_evals = self.stats.n_evals.saturating_add(dop853::EVALS_PER_DENSE);
        if !c.iter().all(all_finite) {
            return Err(IntegrationError::NonFinite { x: step.x0 });
        }
        step.coeffs = c;
        step.kind = DenseKind::Dop853;
        Ok(())
    }

    /// A solver at (x0, y0 = (r, v)) for a second-order equation with the Runge-Kutta-Nyström
    /// 12(10) pair of Dormand, El-Mikkawy & Prince (1987): y has N = 2M components (M
    /// positions, then their velocities), the right-hand side returns (v, a) and only its
    /// acceleration a is read; a must not depend on the velocity (the stages pass the step's
    /// initial velocity). `settings.method` is ignored; the tolerances, `h_init`, `h_max`
    /// and `max_steps` apply as for the other methods; dense output is cubic Hermite.
    ///
    /// # Errors
    /// As [`Solver::new`]; [`IntegrationError::InvalidSettings`] with field `N` for an odd
    /// state size.
    pub fn nystrom(settings: Settings, x0: f64, y0: Vector<N>) -> Result<Self, IntegrationError> {
        if !N.is_multiple_of(2) {
            return Err(IntegrationError::InvalidSettings {
                field: "N",
                value: N as f64,
            });
        }
        let settings = Settings {
            method: Method::Dop853,
            ..settings
        };
        let mut s = Self::new(settings, x0, y0)?;
        s.nystrom = true;
        Ok(s)
    }

    /// Advances by one accepted step towards `x_stop` (either direction), landing exactly on
    /// `x_stop` when it is reached. Returns the step with its dense output.
    ///
    /// Adaptive methods use the step-size control of Hairer, Nørsett & Wanner, *Solving ODEs I*,
    /// sec. II.4 (safety factor 0.9, growth limited to [1/5, 10] for DOPRI5 with Lund
    /// stabilisation beta = 0.04, to [1/3, 6] for DOP853; no growth right after a rejection) and
    /// Hairer's `hinit` for the first step when `h_init == 0`. A step is shortened to land on
    /// `x_stop` (exactly: the new `x` is `x_stop` itself) when `x + 1.01 h` would pass it; the
    /// step size then proposed for the next step is not reduced by that truncation. A step
    /// whose stages or result are not finite is rejected and retried with a smaller step.
    /// RK4 uses the fixed step `h_init` (capped by `h_max`), shortened only to land on `x_stop`.
    ///
    /// If `x_stop == x()` nothing is integrated and a zero-length step (x0 = x1) is returned.
    ///
    /// # Errors
    /// [`IntegrationError`] on a step budget overrun, a vanishing step or a non-finite state;
    /// a non-finite `x_stop` is [`IntegrationError::InvalidSettings`] with field `x_stop`.
    pub fn step<F>(&mut self, f: &mut F, x_stop: f64) -> Result<DenseStep<N>, IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        if !x_stop.is_finite() {
            return Err(IntegrationError::InvalidSettings {
                field: "x_stop",
                value: x_stop,
            });
        }
        if !all_finite(&self.y) || !self.x.is_finite() {
            return Err(IntegrationError::NonFinite { x: self.x });
        }
        if !self.f_valid {
            let f0 = f(self.x, &self.y);
            self.stats.n_evals = self.stats.n_evals.saturating_add(1);
            if !all_finite(&f0) {
                return Err(IntegrationError::NonFinite { x: self.x });
            }
            self.f = f0;
            self.f_valid = true;
        }
        if x_stop == self.x {
            return Ok(DenseStep {
                x0: self.x,
                x1: self.x,
                y0: self.y,
                y1: self.y,
                f0: self.f,
                f1: self.f,
                coeffs: [Vector::<N>::zeros(); 8],
                kind: DenseKind::Hermite,
            });
        }
        if self.nystrom {
            return self.step_rkn1210(f, x_stop);
        }
        match self.settings.method {
            Method::Rk4 => self.step_rk4(f, x_stop),
            Method::Dopri5 => self.step_dopri5(f, x_stop),
            Method::Dop853 => self.step_dop853(f, x_stop),
        }
    }

    /// Integrates up to exactly `x_stop`, calling `on_step` after each accepted step.
    ///
    /// # Errors
    /// As [`Solver::step`].
    pub fn advance_to<F, O>(
        &mut self,
        f: &mut F,
        x_stop: f64,
        mut on_step: O,
    ) -> Result<(), IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
        O: FnMut(&DenseStep<N>),
    {
        while self.x != x_stop {
            let s = self.step(f, x_stop)?;
            on_step(&s);
        }
        Ok(())
    }

    /// Restarts at (x, y) after a discontinuity of f: the cached derivative is dropped, the
    /// step-size history is kept.
    pub fn restart(&mut self, x: f64, y: Vector<N>) {
        self.x = x;
        self.y = y;
        self.f_valid = false;
        self.last = None;
    }

    /// Undoes the last accepted step (for example to integrate exactly up to an event root
    /// inside it). Returns false if there is no step to undo.
    pub fn retreat(&mut self) -> bool {
        match self.last.take() {
            Some((x, y, f)) => {
                self.x = x;
                self.y = y;
                self.f = f;
                self.f_valid = true;
                true
            }
            None => false,
        }
    }

    /// Current independent variable.
    pub fn x(&self) -> f64 {
        self.x
    }

    /// Current state.
    pub fn y(&self) -> &Vector<N> {
        &self.y
    }

    /// The step size the controller proposes next.
    pub fn h(&self) -> f64 {
        self.h
    }

    /// The settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// Counters so far.
    pub fn stats(&self) -> Stats {
        self.stats
    }
}

/// Finds a root of `g(x, y(x))` in [x_a, x_b] of a dense step, given that g changes sign there,
/// by the Illinois (modified regula falsi) method to |dx| <= `x_tol`.
/// Returns `None` if g has the same sign at both ends.
pub fn find_root<const N: usize, G>(
    step: &DenseStep<N>,
    mut g: G,
    x_a: f64,
    x_b: f64,
    x_tol: f64,
) -> Option<f64>
where
    G: FnMut(f64, &Vector<N>) -> f64,
{
    let eval = |g: &mut G, x: f64| g(x, &step.eval(x));
    let (mut a, mut b) = (x_a, x_b);
    let mut ga = eval(&mut g, a);
    let mut gb = eval(&mut g, b);
    if ga == 0.0 {
        return Some(a);
    }
    if gb == 0.0 {
        return Some(b);
    }
    if ga.is_nan() || gb.is_nan() || (ga > 0.0) == (gb > 0.0) {
        return None;
    }
    // Illinois: regula falsi, halving the retained end's value when the same end is kept twice
    // (Dowell & Jarratt 1971; Hairer, Nørsett & Wanner, sec. II.6 for its use on dense output).
    let mut side = 0i8;
    let mut c = b;
    for _ in 0..ROOT_MAX_ITER {
        if (b - a).abs() <= x_tol {
            break;
        }
        c = (a * gb - b * ga) / (gb - ga);
        let (lo, hi) = if a < b { (a, b) } else { (b, a) };
        if !(c > lo && c < hi) {
            // Round-off put the secant point outside the open bracket: bisect.
            c = 0.5 * (a + b);
            if !(c > lo && c < hi) {
                // The bracket is two adjacent floats.
                break;
            }
        }
        let gc = eval(&mut g, c);
        if gc == 0.0 {
            return Some(c);
        }
        if gc.is_nan() {
            return None;
        }
        if (gc > 0.0) == (gb > 0.0) {
            // The root is in [a, c]: c replaces b.
            b = c;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            // The root is in [c, b]: c replaces a.
            a = c;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    // The last point computed (one end of a bracket of width <= x_tol on convergence).
    Some(c)
}

/// Iteration cap of [`find_root`] (Illinois converges superlinearly; this only bounds the
/// pathological cases).
const ROOT_MAX_ITER: usize = 200;

/// Step-size controller constants for an adaptive method (Hairer's `safe`, `fac1`, `fac2`,
/// `beta` and the exponent `expo1`).
struct Controller {
    safe: f64,
    fac_min: f64,
    fac_max: f64,
    beta: f64,
    expo: f64,
}

/// DOPRI5's defaults in Hairer's code.
const CTRL_DOPRI5: Controller = Controller {
    safe: 0.9,
    fac_min: 0.2,
    fac_max: 10.0,
    beta: 0.04,
    expo: 0.2 - 0.04 * 0.75,
};

/// DOP853's defaults in Hairer's code.
const CTRL_DOP853: Controller = Controller {
    safe: 0.9,
    fac_min: 0.333,
    fac_max: 6.0,
    beta: 0.0,
    expo: 1.0 / 8.0,
};

/// The Runge-Kutta-Nyström 12(10) pair: the error estimate is O(h^11), hence the exponent
/// 1/11; safety and growth limits as DOP853's.
const CTRL_RKN1210: Controller = Controller {
    safe: 0.9,
    fac_min: 0.333,
    fac_max: 6.0,
    beta: 0.0,
    expo: 1.0 / 11.0,
};

/// Relative size below which an adaptive step is "too small" (Hairer uses 10 uround).
const H_MIN_REL: f64 = 1e-14;
/// Absolute floor of the step magnitude.
const H_MIN_ABS: f64 = 1e-300;

/// Smallest relative tolerance, 10 x the unit round-off (Hairer's DOP853 refuses less).
pub const MIN_RTOL: f64 = 10.0 * f64::EPSILON;

/// `y + h * sum_j a_j k_j`, skipping zero coefficients (allocation-free).
#[inline(always)]
pub(crate) fn lincomb<const N: usize>(
    y: &Vector<N>,
    h: f64,
    a: &[f64],
    k: &[Vector<N>],
) -> Vector<N> {
    let mut acc = Vector::<N>::zeros();
    for (aj, kj) in a.iter().zip(k) {
        if *aj != 0.0 {
            acc.axpy(*aj, kj, 1.0);
        }
    }
    y + acc * h
}

/// Whether every component is finite.
#[inline]
pub(crate) fn all_finite<const N: usize>(v: &Vector<N>) -> bool {
    v.iter().all(|c| c.is_finite())
}

impl Settings {
    /// Checks the settings as [`Solver::new`] does.
    ///
    /// # Errors
    /// [`IntegrationError::InvalidSettings`] naming the first offending field: `rtol` not
    /// finite and >= [`MIN_RTOL`], `max_steps` = 0, `atol` not finite and > 0, `h_max`
    /// negative or NaN, `h_init` negative or not finite, or
    /// `h_init` not > 0 with [`Method::Rk4`].
    pub fn validate(&self) -> Result<(), IntegrationError> {
        let bad = |field: &'static str, value: f64| {
            Err(IntegrationError::InvalidSettings { field, value })
        };
        // Hairer's DOP853 refuses rtol <= 10 uround: below it the error test compares
        // round-off with round-off and the step shrinks to nothing.
        if !(self.rtol >= MIN_RTOL && self.rtol.is_finite()) {
            return bad("rtol", self.rtol);
        }
        if self.max_steps == 0 {
            return bad("max_steps", 0.0);
        }
        if !(self.atol > 0.0 && self.atol.is_finite()) {
            return bad("atol", self.atol);
        }
        if self.h_max.is_nan() || self.h_max < 0.0 {
            return bad("h_max", self.h_max);
        }
        if !(self.h_init >= 0.0 && self.h_init.is_finite()) {
            return bad("h_init", self.h_init);
        }
        if self.method == Method::Rk4 && self.h_init <= 0.0 {
            return bad("h_init", self.h_init);
        }
        Ok(())
    }
}

/// An accepted adaptive attempt: `(y1, f1, err, dense coefficients)`.
type Accepted<const N: usize> = (Vector<N>, Vector<N>, f64, [Vector<N>; 8]);

/// Outcome of an adaptive attempt that could not be used.
enum Failure {
    /// The error estimate exceeded the tolerance.
    Error(f64),
    /// Some stage, the result or its derivative was not finite.
    NonFinite,
}

impl<const N: usize> Solver<N> {
    /// Counts one attempted step against `max_steps`.
    #[inline]
    fn count_attempt(&self) -> Result<(), IntegrationError> {
        let attempted = self.stats.n_accepted.saturating_add(self.stats.n_rejected);
        if attempted >= self.settings.max_steps {
            Err(IntegrationError::MaxSteps {
                max_steps: self.settings.max_steps,
                x: self.x,
            })
        } else {
            Ok(())
        }
    }

    /// The step magnitude cap (`h_max`, or infinity when 0).
    #[inline]
    fn h_cap(&self) -> f64 {
        if self.settings.h_max > 0.0 {
            self.settings.h_max
        } else {
            f64::INFINITY
        }
    }

    /// Accepts a step ending at `x1` (exactly `x_stop` when it was truncated to it).
    #[inline]
    fn accept(&mut self, x1: f64, y1: Vector<N>, f1: Vector<N>) {
        self.last = Some((self.x, self.y, self.f));
        self.x = x1;
        self.y = y1;
        self.f = f1;
        self.f_valid = true;
        self.stats.n_accepted = self.stats.n_accepted.saturating_add(1);
    }

    /// Hairer's `hinit` (*Solving ODEs I*, sec. II.4, "Starting step size"): an initial step
    /// magnitude for a method of order `order`, using `self.f` = f(x, y) and one more
    /// evaluation (an explicit Euler step).
    fn hinit<F>(&mut self, f: &mut F, dir: f64, hmax: f64, order: i32) -> f64
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        let (rtol, atol) = (self.settings.rtol, self.settings.atol);
        let mut dnf = 0.0;
        let mut dny = 0.0;
        for i in 0..N {
            let sk = atol + rtol * self.y[i].abs();
            dnf += (self.f[i] / sk) * (self.f[i] / sk);
            dny += (self.y[i] / sk) * (self.y[i] / sk);
        }
        let mut h = if dnf <= 1e-10 || dny <= 1e-10 {
            1e-6
        } else {
            (dny / dnf).sqrt() * 0.01
        };
        h = h.min(hmax);
        let y1 = self.y + self.f * (dir * h);
        let f1 = f(self.x + dir * h, &y1);
        self.stats.n_evals = self.stats.n_evals.saturating_add(1);
        let mut der2 = 0.0;
        for i in 0..N {
            let sk = atol + rtol * self.y[i].abs();
            let d = (f1[i] - self.f[i]) / sk;
            der2 += d * d;
        }
        let der2 = der2.sqrt() / h;
        if !der2.is_finite() {
            // The Euler probe left the domain of f: start small and let the controller work.
            return (h * 1e-3).max(H_MIN_ABS);
        }
        let der12 = der2.abs().max(dnf.sqrt());
        let h1 = if der12 <= 1e-15 {
            (h * 1e-3).max(1e-6)
        } else {
            (0.01 / der12).powf(1.0 / f64::from(order))
        };
        (100.0 * h).min(h1).min(hmax)
    }

    /// The step magnitude to attempt first in an adaptive step towards `x_stop`.
    fn initial_habs<F>(&mut self, f: &mut F, x_stop: f64, order: i32) -> f64
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        let dir = if x_stop > self.x { 1.0 } else { -1.0 };
        let cap = self.h_cap();
        if self.h == 0.0 {
            let hmax = cap.min((x_stop - self.x).abs());
            self.h = dir * self.hinit(f, dir, hmax, order);
        }
        self.h.abs().min(cap)
    }

    /// The new step magnitude after an accepted attempt of size `habs_step` with scaled error
    /// `err` (Hairer's formula with Lund stabilisation, growth limited to [fac_min, fac_max]).
    #[inline]
    fn propose(&self, ctrl: &Controller, habs_step: f64, err: f64) -> f64 {
        let fac11 = err.powf(ctrl.expo);
        let fac = fac11 / self.facold.powf(ctrl.beta) / ctrl.safe;
        habs_step / fac.clamp(1.0 / ctrl.fac_max, 1.0 / ctrl.fac_min)
    }

    /// The shared adaptive loop: `try_step(solver, f, h, x1)` runs one attempt of signed size
    /// `h` ending at `x1` and returns the accepted `(y1, f1, err, coeffs)` or why it failed.
    fn adaptive<F, T>(
        &mut self,
        f: &mut F,
        x_stop: f64,
        ctrl: &Controller,
        order: i32,
        kind: DenseKind,
        mut try_step: T,
    ) -> Result<DenseStep<N>, IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
        T: FnMut(&mut Self, &mut F, f64, f64) -> Result<Accepted<N>, Failure>,
    {
        let dir = if x_stop > self.x { 1.0 } else { -1.0 };
        let mut habs = self.initial_habs(f, x_stop, order);
        let mut last_nonfinite = false;
        loop {
            self.count_attempt()?;
            if !(habs >= H_MIN_REL * self.x.abs() && habs >= H_MIN_ABS) {
                return Err(if last_nonfinite {
                    IntegrationError::NonFinite { x: self.x }
                } else {
                    IntegrationError::StepTooSmall {
                        x: self.x,
                        h: dir * habs,
                    }
                });
            }
            let remaining = x_stop - self.x;
            let truncated = 1.01 * habs >= remaining.abs();
            let h = if truncated { remaining } else { dir * habs };
            let x1 = if truncated { x_stop } else { self.x + h };
            match try_step(self, f, h, x1) {
                Ok((y1, f1, err, coeffs)) => {
                    let mut hnew = self.propose(ctrl, h.abs(), err);
                    if self.reject {
                        hnew = hnew.min(h.abs());
                    }
                    if truncated && h.abs() < habs {
                        // A step shortened to hit x_stop says little about the step size (its
                        // error may be round-off): keep the proposal it was shortened from.
                        hnew = hnew.max(habs);
                    }
                    hnew = hnew.min(self.h_cap());
                    self.facold = err.max(1e-4);
                    self.reject = false;
                    self.h = dir * hnew;
                    let (x0, y0, f0) = (self.x, self.y, self.f);
                    self.accept(x1, y1, f1);
                    return Ok(DenseStep {
                        x0,
                        x1,
                        y0,
                        y1,
                        f0,
                        f1,
                        coeffs,
                        kind,
                    });
                }
                Err(Failure::Error(err)) => {
                    let fac11 = err.powf(ctrl.expo);
                    habs = h.abs() / (1.0 / ctrl.fac_min).min(fac11 / ctrl.safe);
                    self.reject = true;
                    last_nonfinite = false;
                    self.stats.n_rejected = self.stats.n_rejected.saturating_add(1);
                }
                Err(Failure::NonFinite) => {
                    habs = h.abs() * ctrl.fac_min;
                    self.reject = true;
                    last_nonfinite = true;
                    self.stats.n_rejected = self.stats.n_rejected.saturating_add(1);
                }
            }
            self.h = dir * habs;
        }
    }

    /// One DOPRI5 step (see [`Solver::step`]).
    fn step_dopri5<F>(&mut self, f: &mut F, x_stop: f64) -> Result<DenseStep<N>, IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        let kind = if self.settings.dense {
            DenseKind::Dopri5
        } else {
            DenseKind::Hermite
        };
        self.adaptive(
            f,
            x_stop,
            &CTRL_DOPRI5,
            dopri5::ORDER,
            kind,
            |s, f, h, x1| {
                let mut k = [Vector::<N>::zeros(); 7];
                k[0] = s.f;
                let y1 = dopri5::attempt(f, s.x, x1, &s.y, h, &mut k);
                s.stats.n_evals = s.stats.n_evals.saturating_add(dopri5::EVALS_PER_ATTEMPT);
                let err = dopri5::error_norm(&s.y, &y1, h, &k, s.settings.rtol, s.settings.atol);
                if !err.is_finite() || !all_finite(&y1) || !all_finite(&k[6]) {
                    return Err(Failure::NonFinite);
                }
                if err > 1.0 {
                    return Err(Failure::Error(err));
                }
                let coeffs = if s.settings.dense {
                    dopri5::dense(&s.y, &y1, h, &k)
                } else {
                    [Vector::<N>::zeros(); 8]
                };
                Ok((y1, k[6], err, coeffs))
            },
        )
    }

    /// One DOP853 step (see [`Solver::step`]).
    fn step_dop853<F>(&mut self, f: &mut F, x_stop: f64) -> Result<DenseStep<N>, IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        let kind = if self.settings.dense {
            DenseKind::Dop853
        } else {
            DenseKind::Hermite
        };
        self.adaptive(
            f,
            x_stop,
            &CTRL_DOP853,
            dop853::ORDER,
            kind,
            |s, f, h, x1| {
                // This attempt overwrites the stages of the last accepted step.
                s.lazy_step = None;
                let k = &mut s.stages;
                k[0] = s.f;
                let (y1, bsum) = dop853::attempt(f, s.x, x1, &s.y, h, k);
                s.stats.n_evals = s.stats.n_evals.saturating_add(dop853::EVALS_PER_ATTEMPT);
                let (rtol, atol) = (s.settings.rtol, s.settings.atol);
                let err = dop853::error_norm(&s.y, &y1, h, k, &bsum, rtol, atol);
                if !err.is_finite() || !all_finite(&y1) {
                    return Err(Failure::NonFinite);
                }
                if err > 1.0 {
                    return Err(Failure::Error(err));
                }
                // FSAL: the derivative at the new point starts the next step.
                k[12] = f(x1, &y1);
                s.stats.n_evals = s.stats.n_evals.saturating_add(1);
                if !all_finite(&k[12]) {
                    return Err(Failure::NonFinite);
                }
                let coeffs = if s.settings.dense {
                    let c = dop853::dense(f, s.x, &s.y, &y1, h, k);
                    s.stats.n_evals = s.stats.n_evals.saturating_add(dop853::EVALS_PER_DENSE);
                    if !c.iter().all(all_finite) {
                        return Err(Failure::NonFinite);
                    }
                    c
                } else {
                    if s.lazy {
                        s.lazy_step = Some((s.x, x1, h));
                    }
                    [Vector::<N>::zeros(); 8]
                };
                Ok((y1, k[12], err, coeffs))
            },
        )
    }

    /// One Runge-Kutta-Nyström 12(10) step (see [`Solver::step`] and [`Solver::nystrom`]).
    fn step_rkn1210<F>(&mut self, f: &mut F, x_stop: f64) -> Result<DenseStep<N>, IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        self.adaptive(
            f,
            x_stop,
            &CTRL_RKN1210,
            rkn1210::ORDER,
            DenseKind::Hermite,
            |s, f, h, x1| {
                let (rtol, atol) = (s.settings.rtol, s.settings.atol);
                let (y1, err) = rkn1210::attempt(f, s.x, &s.y, &s.f, h, rtol, atol);
                s.stats.n_evals = s.stats.n_evals.saturating_add(rkn1210::EVALS_PER_ATTEMPT);
                if !err.is_finite() || !all_finite(&y1) {
                    return Err(Failure::NonFinite);
                }
                if err > 1.0 {
                    return Err(Failure::Error(err));
                }
                // The derivative at the step's end: the Hermite interpolant's and the next
                // step's first stage.
                let f1 = f(x1, &y1);
                s.stats.n_evals = s.stats.n_evals.saturating_add(1);
                if !all_finite(&f1) {
                    return Err(Failure::NonFinite);
                }
                Ok((y1, f1, err, [Vector::<N>::zeros(); 8]))
            },
        )
    }

    /// One fixed RK4 step (see [`Solver::step`]).
    fn step_rk4<F>(&mut self, f: &mut F, x_stop: f64) -> Result<DenseStep<N>, IntegrationError>
    where
        F: FnMut(f64, &Vector<N>) -> Vector<N>,
    {
        self.count_attempt()?;
        let dir = if x_stop > self.x { 1.0 } else { -1.0 };
        let habs = self.settings.h_init.min(self.h_cap());
        let remaining = x_stop - self.x;
        let truncated = 1.01 * habs >= remaining.abs();
        let h = if truncated { remaining } else { dir * habs };
        let x1 = if truncated { x_stop } else { self.x + h };
        let mut k = [Vector::<N>::zeros(); 4];
        k[0] = self.f;
        let y1 = rk4::attempt(f, self.x, x1, &self.y, h, &mut k);
        self.stats.n_evals = self.stats.n_evals.saturating_add(rk4::EVALS_PER_ATTEMPT);
        if !all_finite(&y1) {
            self.stats.n_rejected = self.stats.n_rejected.saturating_add(1);
            return Err(IntegrationError::NonFinite { x: self.x });
        }
        let f1 = f(x1, &y1);
        self.stats.n_evals = self.stats.n_evals.saturating_add(1);
        if !all_finite(&f1) {
            self.stats.n_rejected = self.stats.n_rejected.saturating_add(1);
            return Err(IntegrationError::NonFinite { x: x1 });
        }
        let (x0, y0, f0) = (self.x, self.y, self.f);
        self.h = dir * habs;
        self.accept(x1, y1, f1);
        Ok(DenseStep {
            x0,
            x1,
            y0,
            y1,
            f0,
            f1,
            coeffs: [Vector::<N>::zeros(); 8],
            kind: DenseKind::Hermite,
        })
    }
}

#[cfg(test)]
mod tests;
