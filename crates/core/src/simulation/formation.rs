//! The formation simulation: the chief and the deputy propagated with the Gauss equations in
//! u, synchronised in time, compared in both views.
//!
//! - **Equal time** (`rel_equal_time`): the deputy at the chief's time, the physical
//!   separation.
//! - **Equal u** (`rel_equal_u`): the deputy when its own u equals the chief's, which is what
//!   the paper plots (docs/method.md, sec. 6.5).
//!
//! Both are resolved in the chief's OSC frame (X1 along-track, X2 cross-track, X3 radial),
//! as straight-line coordinates, at every sample of a fixed grid in the chief's u (so the
//! chief's node passages u = 2 pi n are samples).
//!
//! How it runs: the chief (no sail) is integrated first and sampled on the grid. The deputy is
//! then integrated revolution by revolution of its own u, its sail switching exactly at the
//! control law's switches; each of its dense steps serves the equal-u samples whose u it
//! covers and the equal-time samples whose chief time it covers (the time is located on the
//! dense output). At each of the deputy's node passages the strategy's
//! [`crate::control::Policy`] gives the next revolution's profile; this module names no design,
//! planner or observer.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

pub use crate::control::policy::{DesignEvent, Strategy};
pub use crate::forces::SailSpec;

use super::attitude::AttitudeHistory;
use super::states::{STATE_COLUMN_UNITS, STATE_COLUMNS};
use crate::control::design::{DesignError, DesignInput, DesignReport, design};
use crate::control::maintain::PlanEvent;
use crate::control::policy::{ControlError, Flight, NodeState, Profile, Setup};
use crate::dynamics::{Dynamics, Environment, PropagationError, ShadowStops, gauss_u_position};
use crate::environment::shadow::ShadowModel;
use crate::environment::sun::SunWindow;
use crate::forces::attitude::{
    Arc, ArcSchedule, NoSail, PreparedAttitude, SailCommand, SailControl, Segment, SlewedSchedule,
};
use crate::forces::{Force, J2, Perturbation, Sail};
use crate::integrators::{DenseStep, IntegrationError, Settings, Solver, Stats, find_root};
use crate::orbit::elements::{ElementsError, OrbitElements, State, wrap_pi};
use crate::orbit::frames::relative_position;
use crate::theory::averaged::ElementDrift;

/// A formation to simulate. SI units and radians.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Formation {
    /// Body, Sun, shadow, pressure.
    pub env: Environment,
    /// The chief's osculating elements at t = 0 (passive: J2 only).
    pub chief: OrbitElements,
    /// The deputy's osculating elements at t = 0, in the chief's representation.
    pub deputy: OrbitElements,
    /// The deputy's sail.
    pub sail: SailSpec,
    /// Whether J2 acts (it always does in the paper).
    pub j2: bool,
    /// Duration [s].
    pub duration: f64,
    /// Samples per revolution of the chief's u (>= 4).
    pub samples_per_rev: usize,
    /// Integrator settings (`dense` is forced on).
    pub integrator: Settings,
}

/// Names of the columns of [`Trajectory::data`], in order, with units. The last 19 are
/// [`crate::simulation::states::STATE_COLUMNS`]: the absolute epoch, both satellites' ECI states and the
/// deputy's RTN state relative to the chief, at equal time.
pub const COLUMNS: [&str; 40] = concat_columns(&FORMATION_COLUMNS, &STATE_COLUMNS);

/// Units of [`COLUMNS`].
pub const COLUMN_UNITS: [&str; 40] = concat_columns(&FORMATION_COLUMN_UNITS, &STATE_COLUMN_UNITS);

/// The first 21 columns, those the formation computes itself (the rest are the states').
const FORMATION_COLUMNS: [&str; 21] = [
    "t",
    "u_chief",
    "rel_equal_time_x1",
    "rel_equal_time_x2",
    "rel_equal_time_x3",
    "rel_equal_u_x1",
    "rel_equal_u_x2",
    "rel_equal_u_x3",
    "t_deputy_equal_u",
    "sail_accel_x1",
    "sail_accel_x2",
    "sail_accel_x3",
    "sail_accel_norm",
    "sail_accel_along_sun",
    "illumination",
    "sun_normal_angle",
    "d_raan",
    "d_inc",
    "d_p",
    "d_q",
    "d_k",
];

/// Units of [`FORMATION_COLUMNS`].
const FORMATION_COLUMN_UNITS: [&str; 21] = [
    "s", "rad", "m", "m", "m", "m", "m", "m", "s", "m/s^2", "m/s^2", "m/s^2", "m/s^2", "m/s^2",
    "-", "rad", "rad", "rad", "m", "-", "-",
];

/// `a` followed by `b`, at compile time (a length mismatch fails the build).
const fn concat_columns<const A: usize, const B: usize, const C: usize>(
    a: &[&'static str; A],
    b: &[&'static str; B],
) -> [&'static str; C] {
    assert!(A + B == C, "column count mismatch");
    let mut out = [""; C];
    let mut i = 0;
    while i < A {
        out[i] = a[i];
        i += 1;
    }
    while i < C {
        out[i] = b[i - A];
        i += 1;
    }
    out
}

/// Column indices of [`COLUMNS`].
#[allow(missing_docs)]
pub mod col {
    pub const T: usize = 0;
    pub const U_CHIEF: usize = 1;
    pub const REL_ET: usize = 2;
    pub const REL_EU: usize = 5;
    pub const T_DEP_EU: usize = 8;
    pub const SAIL: usize = 9;
    pub const SAIL_NORM: usize = 12;
    pub const SAIL_ALONG_SUN: usize = 13;
    pub const ILLUM: usize = 14;
    pub const SUN_NORMAL: usize = 15;
    pub const D_EL: usize = 16;
    /// The first of [`crate::simulation::states::STATE_COLUMNS`].
    pub const STATES: usize = 21;
    pub const JD_TT: usize = 21;
    pub const CHIEF_STATE: usize = 22;
    pub const DEPUTY_STATE: usize = 28;
    pub const REL_RTN: usize = 34;
}

/// The sampled time series, row-major: `data[row * COLUMNS.len() + col]`.
///
/// Columns ([`COLUMNS`], units in [`COLUMN_UNITS`]): chief time t; chief u; the deputy's
/// relative position in the chief's OSC frame at equal time and at equal u; the deputy's time
/// at equal u; the sail acceleration (deputy OSC components at equal time, its magnitude, and
/// its component along S, negative = away from the Sun, as in the paper's Fig. 7); the
/// deputy's illumination factor; the angle between S and the deputy's orbit normal; the
/// deputy-minus-chief osculating elements at equal u (Omega, i, p, q, k); then, at equal
/// time, the Julian date (TT) of the sample (NaN when the scenario has no absolute epoch), the
/// chief's and the deputy's ECI states (x, y, z [m], vx, vy, vz [m/s]) and the deputy's RTN
/// position and rotating-frame velocity relative to the chief ([`crate::simulation::states`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Trajectory {
    /// Number of rows.
    pub n_rows: usize,
    /// Row-major values.
    pub data: Vec<f64>,
}

impl Trajectory {
    /// One column as a vector.
    pub fn column(&self, c: usize) -> Vec<f64> {
        (0..self.n_rows)
            .map(|r| self.data[r * COLUMNS.len() + c])
            .collect()
    }

    /// Value at (row, col).
    pub fn get(&self, row: usize, c: usize) -> f64 {
        self.data[row * COLUMNS.len() + c]
    }

    fn vec3(&self, row: usize, c: usize) -> Vector3<f64> {
        Vector3::new(self.get(row, c), self.get(row, c + 1), self.get(row, c + 2))
    }
}

/// Drift metrics of one view.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct ViewMetrics {
    /// Relative position (X1, X2, X3) at each of the chief's node passages [m].
    pub node_positions: Vec<[f64; 3]>,
    /// Its change over each period [m].
    pub change_per_period: Vec<[f64; 3]>,
    /// Mean change per period, (last - first) / periods [m/rev].
    pub mean_change_per_period: [f64; 3],
    /// Max minus min of each component over the run [m].
    pub range: [f64; 3],
    /// Largest separation |rel| [m].
    pub max_separation: f64,
    /// Largest deviation from the first revolution's relative orbit, |rel(u) - rel(u - 2 pi n)|
    /// [m].
    pub max_deviation: f64,
    /// The envelope of that deviation, revolution by revolution (from the second): the
    /// largest |component| of rel(u) - rel(u - 2 pi n) in (X1 along-track, X2 cross-track,
    /// X3 radial) over each revolution of the chief [m].
    pub deviation_envelope: Vec<[f64; 3]>,
}

/// Metrics of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Metrics {
    /// Equal-time view.
    pub equal_time: ViewMetrics,
    /// Equal-u view.
    pub equal_u: ViewMetrics,
    /// Deputy-minus-chief osculating (Omega, i, p, q, k) at each chief node passage, equal u.
    pub element_diffs_at_nodes: Vec<[f64; 5]>,
    /// Mean change per revolution of those differences.
    pub element_diff_change_per_rev: [f64; 5],
    /// Integrated differential node drift per revolution [rad/rev].
    pub raan_drift_per_rev: f64,
    /// The averaged theory's prediction of it for the design in force at t = 0 [rad/rev]
    /// (J2 alone for no sail).
    pub raan_drift_predicted_per_rev: f64,
    /// First sampled time the deputy (at equal time) is in Earth's shadow, from the conical
    /// model whatever the force model uses [s].
    pub first_eclipse: Option<f64>,
    /// Fraction of samples in shadow (conical model).
    pub eclipse_fraction: f64,
    /// Number of complete chief revolutions sampled.
    pub revolutions: usize,
    /// Chief integrator counters.
    pub chief_stats: Stats,
    /// Deputy integrator counters.
    pub deputy_stats: Stats,
}

/// One simulated strategy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Run {
    /// The strategy's label.
    pub strategy: String,
    /// The design at t = 0 (None without a sail).
    pub design: Option<DesignReport>,
    /// Every design re-run (kept: one; retargeted: one per revolution).
    pub design_events: Vec<DesignEvent>,
    /// The metrics.
    pub metrics: Metrics,
    /// Every re-plan of the closed loop ([`Strategy::Maintain`]).
    pub plan_events: Vec<PlanEvent>,
    /// The time series, if kept.
    pub trajectory: Option<Trajectory>,
    /// The sail normal's history, kept with the trajectory when the deputy flies a sail.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub attitude: Option<AttitudeHistory>,
    /// Wall time of the run [s] (filled by callers that measure it; 0 otherwise).
    pub wall_time: f64,
}

/// Errors of the simulation.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FormationError {
    /// Bad elements.
    #[error(transparent)]
    Elements(#[from] ElementsError),
    /// The design could not be run.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The integration failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// A propagation failed.
    #[error(transparent)]
    Propagation(#[from] PropagationError),
    /// A setting is out of range.
    #[error("formation setting `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// A controller could not decide (its design, estimate or plan failed, or it lacks a
    /// setting).
    #[error(transparent)]
    Control(#[from] ControlError),
    /// The progress callback asked to stop.
    #[error("interrupted at t = {t} s")]
    Interrupted {
        /// Time reached [s].
        t: f64,
    },
}

/// Progress callback: receives the fraction done in [0, 1]; returns false to stop. It is
/// called at every node passage and every [`WORK_PER_CHECK`] integration steps or samples.
pub type Progress<'a> = &'a mut dyn FnMut(f64) -> bool;

/// Integration steps plus samples served between two calls of the progress callback (a few
/// milliseconds of work), so that a stop request is honoured promptly however long a
/// revolution takes.
pub const WORK_PER_CHECK: usize = 2048;

/// Hard ceiling on a run's sampled rows, whatever the limits.
const MAX_ROWS: f64 = 4_294_967_296.0;

impl Formation {
    /// Checks the settings.
    ///
    /// # Errors
    /// [`FormationError`] naming the field.
    pub fn validate(&self) -> Result<(), FormationError> {
        self.chief.validate()?;
        self.deputy.validate()?;
        if (wrap_pi(self.chief.inc) < 0.0) != (wrap_pi(self.deputy.inc) < 0.0) {
            return Err(DesignError::MixedRepresentation {
                chief_inc: self.chief.inc,
                deputy_inc: self.deputy.inc,
            }
            .into());
        }
        let bad = |field, value, requirement| {
            Err(FormationError::Invalid {
                field,
                value,
                requirement,
            })
        };
        if !(self.duration.is_finite() && self.duration > 0.0) {
            return bad("duration", self.duration, "must be finite and > 0 s");
        }
        // A hard ceiling on the rows a run could push (the documented, user-settable bounds
        // are checked where scenarios are resolved, see crate::environment::limits).
        let rows =
            self.duration / self.env.body.period(self.chief.a()) * self.samples_per_rev as f64;
        if !(rows.is_finite() && rows <= MAX_ROWS) {
            return bad(
                "duration",
                self.duration,
                "asks for more than 2^32 samples (duration / period x samples_per_rev)",
            );
        }
        if self.samples_per_rev < 4 || self.samples_per_rev > 100_000 {
            return bad(
                "samples_per_rev",
                self.samples_per_rev as f64,
                "must be in [4, 100000]",
            );
        }
        if !(0.0..=1.0).contains(&self.sail.reflectivity) {
            return bad(
                "sail.reflectivity",
                self.sail.reflectivity,
                "must be in [0, 1]",
            );
        }
        if let Some(am) = self.sail.area_to_mass
            && !(am.is_finite() && am >= 0.0)
        {
            return bad("sail.area_to_mass", am, "must be finite and >= 0 m^2/kg");
        }
        if !(self.env.solar_pressure.is_finite() && self.env.solar_pressure > 0.0) {
            return bad(
                "solar_pressure",
                self.env.solar_pressure,
                "must be finite and > 0 N/m^2",
            );
        }
        Ok(())
    }

    fn forces(&self, sail: bool) -> Vec<Force> {
        let mut f = Vec::with_capacity(2);
        if self.j2 {
            f.push(Force::J2(J2 {
                body: self.env.body,
            }));
        }
        if sail {
            f.push(Force::Sail(Sail {
                reflectivity: self.sail.reflectivity,
            }));
        }
        f
    }

    /// The design input at time `t` [s] for the given osculating elements.
    pub fn design_input(
        &self,
        t: f64,
        chief: &OrbitElements,
        deputy: &OrbitElements,
    ) -> DesignInput {
        DesignInput::at(&self.env, &self.sail, t, chief, deputy)
    }

    /// The design report at t = 0.
    ///
    /// # Errors
    /// As [`design`].
    pub fn design(&self) -> Result<DesignReport, FormationError> {
        self.validate()?;
        Ok(design(&self.design_input(0.0, &self.chief, &self.deputy))?)
    }
}

/// The chief sampled on the grid: (Omega, i, p, q, k, t) at each u.
struct ChiefSamples {
    u: Vec<f64>,
    y: Vec<State>,
    /// Cartesian states at the samples.
    state: Vec<State>,
    stats: Stats,
}

fn grid_start(u0: f64, du: f64) -> f64 {
    let base = (u0 / TAU).floor() * TAU;
    base + ((u0 - base) / du - 1e-9).ceil().max(0.0) * du
}

/// Whether a grid point u [rad] is a node passage (a multiple of 2 pi, to the grid's rounding).
fn is_node(u: f64) -> bool {
    let x = u / TAU;
    (x - x.round()).abs() < 1e-9
}

fn sample_chief(
    f: &Formation,
    sampling: Sampling,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<ChiefSamples, FormationError> {
    let nodes = sampling == Sampling::Nodes;
    let forces = f.forces(false);
    let dynamics = Dynamics {
        env: &f.env,
        forces: &forces,
        control: &NoSail,
    };
    let el = f.chief;
    let du = TAU / f.samples_per_rev as f64;
    let u_first = grid_start(el.u, du);
    let mut settings = f.integrator;
    settings.dense = true;
    let y0 = el.to_gauss(0.0);
    let mut solver = Solver::new(settings, el.u, y0)?;
    if nodes {
        // A node sample falls in one step of about fifteen a revolution.
        solver = solver.lazy_dense();
    }
    let period = f.env.body.period(el.a());
    let cap = crate::environment::limits::reserve_rows(f.duration, period, f.samples_per_rev);
    let mut out = ChiefSamples {
        u: Vec::with_capacity(cap),
        y: Vec::with_capacity(cap),
        state: Vec::new(),
        stats: Stats::default(),
    };
    let seg = Segment {
        u_start: f64::NEG_INFINITY,
        u_end: f64::INFINITY,
    };
    let mut rhs = |u: f64, y: &State| dynamics.gauss_u(&seg, u, y);
    let mut j = 0usize;
    let mut rev_end = (u_first / TAU).floor() * TAU + TAU;
    if el.u == u_first {
        if !nodes || is_node(el.u) {
            out.u.push(el.u);
            out.y.push(y0);
        }
        j = 1;
    }
    let mu = f.env.body.mu;
    let finish = |mut out: ChiefSamples, stats: Stats| {
        out.stats = stats;
        out.state = out
            .u
            .iter()
            .zip(&out.y)
            .map(|(&u, y)| OrbitElements::from_gauss(y, u).to_state(mu))
            .collect();
        out
    };
    let mut work = 0usize;
    loop {
        let mut step: DenseStep<6> = solver.step(&mut rhs, rev_end)?;
        work += 1;
        if work >= WORK_PER_CHECK {
            work = 0;
            if !progress((step.y1[5] / f.duration).clamp(0.0, 1.0) * 0.3) {
                return Err(FormationError::Interrupted { t: step.y1[5] });
            }
        }
        loop {
            let uj = u_first + j as f64 * du;
            if uj > step.x1 + 1e-12 * uj.abs().max(1.0) {
                break;
            }
            if nodes && !is_node(uj) {
                j += 1;
                continue;
            }
            solver.densify(&mut rhs, &mut step)?;
            let y = step.eval(uj);
            if y[5] > f.duration * (1.0 + 1e-12) {
                return Ok(finish(out, solver.stats()));
            }
            out.u.push(uj);
            work += 1;
            out.y.push(y);
            j += 1;
        }
        // The next grid point (and so the next node) is past this step, where t(u) has
        // passed the duration: the grid would stop there too, with the same nodes.
        if nodes && step.y1[5] > f.duration * (1.0 + 1e-12) {
            return Ok(finish(out, solver.stats()));
        }
        if solver.x() >= rev_end {
            rev_end += TAU;
            let y = *solver.y();
            if !progress((y[5] / f.duration).min(1.0) * 0.3) {
                return Err(FormationError::Interrupted { t: y[5] });
            }
        }
    }
}

/// The u in a Gauss-in-u dense step at which the time component equals `tc` (within the
/// step): secant iterations from the linear guess (t(u) is nearly linear, so 2-4 suffice),
/// falling back to the bracketing Illinois root finder.
fn time_to_u(step: &DenseStep<6>, tc: f64) -> f64 {
    let (t0, t1) = (step.y0[5], step.y1[5]);
    if tc == t1 {
        return step.x1;
    }
    if tc == t0 {
        return step.x0;
    }
    let tol = 1e-15 * step.x1.abs().max(1.0);
    let (mut ua, mut ta) = (step.x0, t0 - tc);
    let (mut ub, mut tb) = (step.x1, t1 - tc);
    for _ in 0..8 {
        if tb == ta {
            break;
        }
        let un = ub - tb * (ub - ua) / (tb - ta);
        if !(un >= step.x0.min(step.x1) && un <= step.x0.max(step.x1)) {
            break;
        }
        let tn = step.eval(un)[5] - tc;
        if (un - ub).abs() <= tol || tn == 0.0 {
            return un;
        }
        (ua, ta, ub, tb) = (ub, tb, un, tn);
    }
    find_root(step, |_, y| y[5] - tc, step.x0, step.x1, tol).unwrap_or(step.x1)
}

/// Which samples a run computes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    /// Both views at every point of the grid of [`Formation::samples_per_rev`] samples per
    /// revolution of the chief's u: every metric, and the trajectory if kept.
    #[default]
    Grid,
    /// Both views at the chief's node passages only (the grid's points at u = 2 pi n, the same
    /// values as [`Sampling::Grid`] computes there, bit for bit): the per-period metrics
    /// (node positions, their change per period and its mean, the element differences at the
    /// nodes and their drift) and nothing that needs the samples in between. [`ViewMetrics`]'s
    /// `range`, `max_separation` and `max_deviation` are NaN, its `deviation_envelope` is
    /// empty, [`Metrics::first_eclipse`] is None and `eclipse_fraction` NaN, no trajectory is
    /// kept, and the integrations end at the last node (so the counters differ).
    Nodes,
}

/// Simulates one strategy.
///
/// # Errors
/// [`FormationError`] for invalid settings, an infeasible design with [`Strategy::Kept`], an
/// integrator failure, or an interruption by `progress`.
pub fn simulate(
    f: &Formation,
    strategy: &Strategy,
    keep_trajectory: bool,
    progress: Progress<'_>,
) -> Result<Run, FormationError> {
    f.validate()?;
    let chief = sample_chief(f, Sampling::Grid, progress)?;
    simulate_with_chief(
        f,
        strategy,
        keep_trajectory,
        Sampling::Grid,
        &chief,
        progress,
    )
}

/// Simulates several strategies sharing one chief propagation, and fills the comparisons.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_all(
    f: &Formation,
    strategies: &[Strategy],
    keep_trajectory: bool,
    progress: Progress<'_>,
) -> Result<Vec<Run>, FormationError> {
    simulate_all_sampled(f, strategies, Sampling::Grid, keep_trajectory, progress)
}

/// Like [`simulate_all`] with the samples of `sampling`: [`Sampling::Nodes`] computes only
/// what per-period metrics need (a sweep's row) and keeps no trajectory.
///
/// # Errors
/// As [`simulate`].
pub fn simulate_all_sampled(
    f: &Formation,
    strategies: &[Strategy],
    sampling: Sampling,
    keep_trajectory: bool,
    progress: Progress<'_>,
) -> Result<Vec<Run>, FormationError> {
    let specs: Vec<RunSpec> = strategies
        .iter()
        .map(|s| RunSpec {
            label: s.label().to_string(),
            strategy: s.clone(),
            sail: f.sail,
        })
        .collect();
    simulate_runs_sampled(f, &specs, sampling, keep_trajectory, progress)
}

/// One run of a comparison: a strategy, the sail it flies and its label in the results. It
/// lets one comparison fly the closed loop with a black and with a reflective sail.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunSpec {
    /// The run's label ([`Run::strategy`]), e.g. `maintain_black`.
    pub label: String,
    /// The strategy.
    pub strategy: Strategy,
    /// The deputy's sail for this run (replaces the formation's).
    pub sail: SailSpec,
}

/// Like [`simulate_all`], but each run flies its own sail and carries its own label; the
/// chief is propagated once (its motion does not depend on the deputy's sail).
///
/// # Errors
/// As [`simulate`].
pub fn simulate_runs(
    f: &Formation,
    runs: &[RunSpec],
    keep_trajectory: bool,
    progress: Progress<'_>,
) -> Result<Vec<Run>, FormationError> {
    simulate_runs_sampled(f, runs, Sampling::Grid, keep_trajectory, progress)
}

/// [`simulate_runs`] with the samples of `sampling` (no trajectory with [`Sampling::Nodes`]).
///
/// # Errors
/// As [`simulate`].
pub fn simulate_runs_sampled(
    f: &Formation,
    runs: &[RunSpec],
    sampling: Sampling,
    keep_trajectory: bool,
    progress: Progress<'_>,
) -> Result<Vec<Run>, FormationError> {
    f.validate()?;
    let keep_trajectory = keep_trajectory && sampling == Sampling::Grid;
    let n = runs.len().max(1) as f64;
    let mut done = 0.0;
    let chief = {
        let mut p = |x: f64| progress(x / n);
        sample_chief(f, sampling, &mut p)?
    };
    let mut out = Vec::with_capacity(runs.len());
    for spec in runs {
        let fs = Formation {
            sail: spec.sail,
            ..f.clone()
        };
        fs.validate()?;
        let started = std::time::Instant::now();
        let mut p = |x: f64| progress((done + x) / n);
        let mut run = simulate_with_chief(
            &fs,
            &spec.strategy,
            keep_trajectory,
            sampling,
            &chief,
            &mut p,
        )?;
        run.wall_time = started.elapsed().as_secs_f64();
        run.strategy.clone_from(&spec.label);
        out.push(run);
        done += 1.0;
    }
    Ok(out)
}

/// The deputy's half of a run: the sample rows both views fill, and what fills them.
struct DeputyPass<'a> {
    f: &'a Formation,
    chief: &'a ChiefSamples,
    keep_trajectory: bool,
    has_sail: bool,
    sail_force: Sail,
    /// The Sun's position when the model holds it fixed
    /// ([`crate::environment::sun::SunModel::constant_position`]).
    sun_fixed: Option<Vector3<f64>>,
    /// Row-major samples, [`COLUMNS`] wide.
    data: Vec<f64>,
    /// Next equal-u sample.
    ju: usize,
    /// Next equal-time sample.
    jt: usize,
}

impl DeputyPass<'_> {
    fn done(&self) -> bool {
        let n = self.chief.u.len();
        self.ju >= n && self.jt >= n
    }

    /// Whether the step serves a sample of either view.
    fn wants(&self, step: &DenseStep<6>) -> bool {
        let chief = self.chief;
        (self.ju < chief.u.len() && chief.u[self.ju] <= step.x1)
            || (self.jt < chief.u.len() && chief.y[self.jt][5] <= step.y1[5])
    }

    /// Fills the equal-u samples whose chief u the step covers.
    fn serve_equal_u(&mut self, step: &DenseStep<6>) {
        let (chief, mu, nc) = (self.chief, self.f.env.body.mu, COLUMNS.len());
        while self.ju < chief.u.len() && chief.u[self.ju] <= step.x1 {
            let ju = self.ju;
            let yd = step.eval(chief.u[ju]);
            let dep = OrbitElements::from_gauss(&yd, chief.u[ju]);
            let c_el = OrbitElements::from_gauss(&chief.y[ju], chief.u[ju]);
            let rel = relative_position(&chief.state[ju], &dep.to_state(mu));
            let row = &mut self.data[ju * nc..(ju + 1) * nc];
            row[col::REL_EU..col::REL_EU + 3].copy_from_slice(rel.as_slice());
            row[col::T_DEP_EU] = yd[5];
            row[col::D_EL] = wrap_pi(dep.raan - c_el.raan);
            row[col::D_EL + 1] = dep.inc - c_el.inc;
            row[col::D_EL + 2] = dep.p - c_el.p;
            row[col::D_EL + 3] = dep.q - c_el.q;
            row[col::D_EL + 4] = dep.k - c_el.k;
            self.ju += 1;
        }
    }

    /// Fills the equal-time samples whose chief time the step covers, with the sail sampled
    /// when the trajectory is kept.
    fn serve_equal_time<C: SailControl + ?Sized>(
        &mut self,
        step: &DenseStep<6>,
        dynamics: &Dynamics<'_, C>,
        seg: &Segment,
    ) {
        let (chief, mu, nc) = (self.chief, self.f.env.body.mu, COLUMNS.len());
        while self.jt < chief.u.len() && chief.y[self.jt][5] <= step.y1[5] {
            let jt = self.jt;
            let tc = chief.y[jt][5];
            let row = &mut self.data[jt * nc..(jt + 1) * nc];
            row[col::T] = tc;
            row[col::U_CHIEF] = chief.u[jt];
            if tc >= step.y0[5] {
                let us = time_to_u(step, tc);
                let yd = step.eval(us);
                let dep = OrbitElements::from_gauss(&yd, us);
                let ds = dep.to_state(mu);
                let rel = relative_position(&chief.state[jt], &ds);
                row[col::REL_ET..col::REL_ET + 3].copy_from_slice(rel.as_slice());
                let epoch = super::states::epoch_jd(&self.f.env.sun);
                super::states::write_states(
                    &mut row[col::STATES..],
                    epoch,
                    tc,
                    &chief.state[jt],
                    &ds,
                );
                let (acc_osc, along, illum, angle) = if self.keep_trajectory {
                    let sample = SailSample {
                        f: self.f,
                        sail: &self.sail_force,
                        has_sail: self.has_sail,
                        sun_fixed: self.sun_fixed,
                    };
                    sample.at(dynamics, seg, tc, &dep, &ds)
                } else {
                    (Vector3::repeat(f64::NAN), f64::NAN, f64::NAN, f64::NAN)
                };
                row[col::SAIL..col::SAIL + 3].copy_from_slice(acc_osc.as_slice());
                row[col::SAIL_NORM] = acc_osc.norm();
                row[col::SAIL_ALONG_SUN] = along;
                row[col::ILLUM] = illum;
                row[col::SUN_NORMAL] = angle;
            }
            self.jt += 1;
        }
    }
}

/// The deputy's integration: the solver, the shadow stops, and the dynamics' parts that do not
/// change from one revolution to the next.
struct DeputyFlight<'a> {
    env: Environment,
    forces: Vec<Force>,
    solver: Solver<6>,
    shadow: ShadowStops,
    t_end: f64,
    pass: DeputyPass<'a>,
    /// Steps and samples since the last progress call.
    work: usize,
    /// The sail normal's history (None: not recorded).
    attitude: Option<AttitudeHistory>,
    /// The deputy's Keplerian period at t = 0 [s] (sets the Sun's interpolation window).
    period: f64,
}

/// The longest window of a revolution's Sun interpolant [s] (two periods of a 7400 km orbit
/// are 1.27e4 s; the error bound of [`SunWindow`] grows as the window's sixth power and is
/// 2e-20 relative at this length).
const SUN_WINDOW_MAX: f64 = 2.6e4;

impl DeputyFlight<'_> {
    /// Integrates up to `rev_end` [rad of u] with the sail flying `control`, serving both views
    /// on the way; returns whether every sample is served (or the run is over).
    ///
    /// Every [`WORK_PER_CHECK`] steps or samples served it calls `progress` with the fraction
    /// of `duration` [s] done, and stops with [`FormationError::Interrupted`] when it says so.
    fn revolution<C: Flown>(
        &mut self,
        control: &C,
        rev_end: f64,
        duration: f64,
        progress: &mut dyn FnMut(f64) -> bool,
    ) -> Result<bool, FormationError> {
        let mu = self.env.body.mu;
        let shadow_pos = |u: f64, y: &State| gauss_u_position(mu, u, y);
        // The Sun over this revolution from its interpolant (round-off of the model's value;
        // see SunWindow), on a window of two periods capped at 2.6e4 s, which covers the
        // revolution (later times fall back on the model); without a sail nothing asks for
        // the Sun, and the empty window is the model.
        let t_rev = self.solver.y()[5];
        let t_window = if self.pass.has_sail {
            t_rev + (2.0 * self.period).min(SUN_WINDOW_MAX)
        } else {
            t_rev
        };
        let sun = SunWindow::new(&self.env.sun, t_rev, t_window);
        while self.solver.x() < rev_end {
            let seg = Segment {
                u_start: self.solver.x(),
                u_end: control.next_switch(self.solver.x()).min(rev_end),
            };
            let held = control.held(&seg);
            let dynamics = Dynamics {
                env: &self.env,
                forces: &self.forces,
                control: &held,
            };
            let mut rhs = |u: f64, y: &State| dynamics.gauss_u_in(&seg, u, y, &sun);
            let y_start = *self.solver.y();
            while self.solver.x() < seg.u_end {
                let stop = self.shadow.stop().unwrap_or(seg.u_end);
                let mut step = self.solver.step(&mut rhs, stop)?;
                // The solver is lazy: the dense output (3 evaluations) goes only to the steps
                // that serve a sample or in which the shadow stops search a root.
                if self.pass.wants(&step) {
                    self.solver.densify(&mut rhs, &mut step)?;
                }
                if self.shadow.check_densifying(
                    &mut self.solver,
                    &mut step,
                    &mut rhs,
                    shadow_pos,
                )? {
                    continue;
                }
                let served = self.pass.ju + self.pass.jt;
                self.pass.serve_equal_u(&step);
                self.pass.serve_equal_time(&step, &dynamics, &seg);
                // Interruptions are checked every few milliseconds of work (steps and
                // samples served), not only at node passages.
                self.work += 1 + (self.pass.ju + self.pass.jt - served);
                if self.work >= WORK_PER_CHECK {
                    self.work = 0;
                    let t = step.y1[5];
                    if !progress(0.3 + 0.7 * (t / duration).clamp(0.0, 1.0)) {
                        return Err(FormationError::Interrupted { t });
                    }
                }
                if self.shadow.stop() == Some(self.solver.x()) {
                    self.shadow.reached(&mut self.solver, shadow_pos);
                }
                if self.pass.done() || step.y1[5] > self.t_end {
                    return Ok(true);
                }
            }
            let y = *self.solver.y();
            if let Some(h) = &mut self.attitude {
                h.record(&self.env, control, &seg, &y_start, &y);
            }
            self.solver.restart(seg.u_end, y);
        }
        Ok(false)
    }

    /// What the policy sees at the deputy's node passage that starts the revolution at
    /// `rev_start` [rad]: the chief at its nearest node sample.
    fn node_state(&self, rev_start: f64) -> NodeState {
        let chief = self.pass.chief;
        let jn = nearest_node_sample(chief, rev_start);
        NodeState {
            t: self.solver.y()[5],
            deputy: OrbitElements::from_gauss(self.solver.y(), self.solver.x()),
            chief: OrbitElements::from_gauss(&chief.y[jn], chief.u[jn]),
            t_chief: chief.y[jn][5],
        }
    }
}

/// A profile as the deputy flies it, one segment (between two consecutive switches) at a
/// time: [`Flown::held`] is the law on that segment, with whatever does not change along it
/// worked out once instead of at every evaluation of the right-hand side.
trait Flown: SailControl {
    /// The law on one segment.
    type Held<'a>: SailControl
    where
        Self: 'a;

    /// The law on `seg`, which must lie between two consecutive switches.
    fn held(&self, seg: &Segment) -> Self::Held<'_>;
}

/// An [`ArcSchedule`] on one segment: the arc of the segment's midpoint, looked up once, with
/// its attitude prepared once ([`Attitude::prepared`]: sin beta and the azimuth's sine and
/// cosine), None when the sail is off. Its commands are the schedule's own
/// ([`ArcSchedule`]'s `command` and `off_throughout` take the arc of the segment's midpoint
/// too), which the tests check bit for bit.
#[derive(Debug, Clone, Copy, PartialEq)]
struct HeldArc(Option<(f64, PreparedAttitude)>);

impl HeldArc {
    fn of(arc: Option<&Arc>) -> Self {
        HeldArc(
            arc.filter(|a| a.area_to_mass > 0.0)
                .map(|a| (a.area_to_mass, a.attitude.prepared())),
        )
    }
}

impl SailControl for HeldArc {
    fn next_switch(&self, _u: f64) -> f64 {
        f64::INFINITY
    }

    fn command(
        &self,
        _segment: &Segment,
        _t: f64,
        _u: f64,
        sun_dir: &Vector3<f64>,
        osc: &Matrix3<f64>,
    ) -> SailCommand {
        match &self.0 {
            Some((area_to_mass, attitude)) => SailCommand {
                area_to_mass: *area_to_mass,
                normal: attitude.normal(sun_dir, osc),
            },
            None => SailCommand::OFF,
        }
    }

    fn off_throughout(&self, _segment: &Segment) -> bool {
        self.0.is_none()
    }
}

impl Flown for ArcSchedule {
    type Held<'a> = HeldArc;

    fn held(&self, seg: &Segment) -> HeldArc {
        HeldArc::of(self.arc_at(seg.mid()))
    }
}

/// A law flown as it is on every segment.
struct AsIs<'a, C>(&'a C);

impl<C: SailControl> SailControl for AsIs<'_, C> {
    fn next_switch(&self, u: f64) -> f64 {
        self.0.next_switch(u)
    }

    fn command(
        &self,
        segment: &Segment,
        t: f64,
        u: f64,
        sun_dir: &Vector3<f64>,
        osc: &Matrix3<f64>,
    ) -> SailCommand {
        self.0.command(segment, t, u, sun_dir, osc)
    }

    fn off_throughout(&self, segment: &Segment) -> bool {
        self.0.off_throughout(segment)
    }
}

impl Flown for SlewedSchedule {
    type Held<'a> = AsIs<'a, SlewedSchedule>;

    fn held(&self, _seg: &Segment) -> AsIs<'_, SlewedSchedule> {
        AsIs(self)
    }
}

fn simulate_with_chief(
    f: &Formation,
    strategy: &Strategy,
    keep_trajectory: bool,
    sampling: Sampling,
    chief: &ChiefSamples,
    progress: &mut dyn FnMut(f64) -> bool,
) -> Result<Run, FormationError> {
    let n = chief.u.len();
    let has_sail = strategy.has_sail();
    let setup = Setup {
        env: f.env,
        sail: f.sail,
        chief: f.chief,
        deputy: f.deputy,
    };
    let Flight {
        mut policy,
        deputy: el,
        design,
        design_event,
        raan_drift_predicted_per_rev,
    } = strategy.flight(&setup)?;
    // S computed once for a fixed Sun.
    let env = Environment {
        sun: f.env.sun.prepared(),
        ..f.env
    };
    let mut settings = f.integrator;
    settings.dense = true;
    let y0 = el.to_gauss(0.0);
    // Dense output on request only, for the steps that need it (the same steps and, where
    // computed, the same coefficients bit for bit as an eager solver's).
    let solver = Solver::new(settings, el.u, y0)?.lazy_dense();
    let r0 = gauss_u_position(env.body.mu, el.u, &y0).0;
    let mut pass = DeputyPass {
        f,
        chief,
        keep_trajectory,
        has_sail,
        sail_force: Sail {
            reflectivity: f.sail.reflectivity,
        },
        sun_fixed: f.env.sun.constant_position(),
        data: vec![f64::NAN; n * COLUMNS.len()],
        ju: 0,
        jt: 0,
    };
    // Skip equal-u samples before the deputy's start.
    while pass.ju < n && chief.u[pass.ju] < el.u - 1e-12 {
        pass.ju += 1;
    }
    let t_last = chief.y.last().map_or(0.0, |y| y[5]);
    let mut flight = DeputyFlight {
        env,
        forces: f.forces(has_sail),
        solver,
        shadow: ShadowStops::new(&env, has_sail, &r0, 0.0),
        t_end: t_last + f.duration + 1e6,
        pass,
        work: 0,
        attitude: (keep_trajectory && has_sail).then(AttitudeHistory::default),
        period: env.body.period(el.a()),
    };
    let mut rev_start = (el.u / TAU).floor() * TAU;
    loop {
        let node = flight.node_state(rev_start);
        let done = match policy.at_node_profile(&node)? {
            Profile::Arcs(s) => flight.revolution(s, rev_start + TAU, f.duration, progress)?,
            // At a finite rate, the revolution ends where the profile's last piece does
            // (SlewedSchedule::node_after), not a rounding error before or after it.
            Profile::Slewed(s) => {
                flight.revolution(s, s.node_after(rev_start), f.duration, progress)?
            }
        };
        if done {
            break;
        }
        rev_start += TAU;
        let t = flight.solver.y()[5];
        if !progress(0.3 + 0.7 * (t / f.duration).min(1.0)) {
            return Err(FormationError::Interrupted { t });
        }
    }
    let events = policy.take_events();
    let traj = Trajectory {
        n_rows: n,
        data: flight.pass.data,
    };
    let mut metrics = match sampling {
        Sampling::Grid => compute_metrics(f, chief, &traj),
        Sampling::Nodes => node_metrics(chief, &traj),
    };
    metrics.chief_stats = chief.stats;
    metrics.deputy_stats = flight.solver.stats();
    metrics.raan_drift_predicted_per_rev = raan_drift_predicted_per_rev;
    Ok(Run {
        strategy: strategy.label().to_string(),
        design,
        design_events: design_event.into_iter().chain(events.design).collect(),
        plan_events: events.plan,
        metrics,
        trajectory: keep_trajectory.then_some(traj),
        attitude: flight.attitude,
        wall_time: 0.0,
    })
}

/// The chief's sample nearest to `u_node` [rad]: the grid has one at every node, but after
/// thousands of revolutions its u carries rounding of order 1e-8 rad, so "the first sample
/// at or after u_node" could be the one after the node (a year-long run measured the
/// along-track state a 24th of a revolution off and the closed loop fired on it).
fn nearest_node_sample(chief: &ChiefSamples, u_node: f64) -> usize {
    let j = chief.u.partition_point(|&u| u < u_node);
    let last = chief.u.len().saturating_sub(1);
    if j == 0 {
        return 0;
    }
    if j > last {
        return last;
    }
    if (chief.u[j] - u_node).abs() < (u_node - chief.u[j - 1]).abs() {
        j
    } else {
        j - 1
    }
}

/// The sail as the samples see it: the run's formation and the force model flown.
struct SailSample<'a> {
    f: &'a Formation,
    sail: &'a Sail,
    has_sail: bool,
    sun_fixed: Option<Vector3<f64>>,
}

impl SailSample<'_> {
    /// The sail acceleration in the deputy's OSC frame, its component along S, the
    /// illumination factor (of the force model) and the Sun-normal angle at the deputy's state.
    fn at<C: SailControl + ?Sized>(
        &self,
        dynamics: &Dynamics<'_, C>,
        seg: &Segment,
        t: f64,
        dep: &OrbitElements,
        ds: &State,
    ) -> (Vector3<f64>, f64, f64, f64) {
        let f = self.f;
        let sun = self.sun_fixed.unwrap_or_else(|| f.env.sun.position(t));
        let s = sun / sun.norm();
        let r = Vector3::new(ds[0], ds[1], ds[2]);
        let illum = f.env.shadow.illumination(&r, &sun, f.env.body.radius);
        let n = Vector3::new(
            dep.raan.sin() * dep.inc.sin(),
            -dep.raan.cos() * dep.inc.sin(),
            dep.inc.cos(),
        );
        let angle = n.dot(&s).clamp(-1.0, 1.0).acos();
        if !self.has_sail {
            return (Vector3::zeros(), 0.0, illum, angle);
        }
        let (_, ctx) =
            dynamics.perturbation_osc(seg, t, dep.raan, dep.inc, dep.p, dep.q, dep.k, dep.u);
        let a = self.sail.acceleration(&ctx);
        let m = crate::orbit::frames::osc_matrix(dep.raan, dep.inc, dep.u);
        (m * a, a.dot(&ctx.sun_dir), illum, angle)
    }
}

fn view_metrics(traj: &Trajectory, c: usize, node_rows: &[usize], spr: usize) -> ViewMetrics {
    let mut m = ViewMetrics::default();
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for row in 0..traj.n_rows {
        let v = traj.vec3(row, c);
        if !v.iter().all(|x| x.is_finite()) {
            continue;
        }
        for k in 0..3 {
            lo[k] = lo[k].min(v[k]);
            hi[k] = hi[k].max(v[k]);
        }
        m.max_separation = m.max_separation.max(v.norm());
        if row >= spr {
            let r0 = traj.vec3(row % spr, c);
            if r0.iter().all(|x| x.is_finite()) {
                let d = v - r0;
                m.max_deviation = m.max_deviation.max(d.norm());
                let rev = row / spr - 1;
                if m.deviation_envelope.len() <= rev {
                    m.deviation_envelope.resize(rev + 1, [0.0; 3]);
                }
                let env = &mut m.deviation_envelope[rev];
                for k in 0..3 {
                    env[k] = env[k].max(d[k].abs());
                }
            }
        }
    }
    for k in 0..3 {
        m.range[k] = if hi[k] >= lo[k] {
            hi[k] - lo[k]
        } else {
            f64::NAN
        };
    }
    node_part(&mut m, traj, c, node_rows);
    m
}

/// The node-based part of [`ViewMetrics`]: positions at `node_rows`, their change per period
/// and its mean.
fn node_part(m: &mut ViewMetrics, traj: &Trajectory, c: usize, node_rows: &[usize]) {
    m.node_positions = node_rows.iter().map(|&r| traj.vec3(r, c).into()).collect();
    m.change_per_period = m
        .node_positions
        .windows(2)
        .map(|w| [w[1][0] - w[0][0], w[1][1] - w[0][1], w[1][2] - w[0][2]])
        .collect();
    if m.node_positions.len() >= 2 {
        let (a, b) = (
            m.node_positions[0],
            *m.node_positions.last().expect("non-empty"),
        );
        let per = (m.node_positions.len() - 1) as f64;
        m.mean_change_per_period = [
            (b[0] - a[0]) / per,
            (b[1] - a[1]) / per,
            (b[2] - a[2]) / per,
        ];
    }
}

/// The element differences at `node_rows` and their drift per revolution.
fn element_part(m: &mut Metrics, traj: &Trajectory, node_rows: &[usize]) {
    m.element_diffs_at_nodes = node_rows
        .iter()
        .map(|&r| {
            let mut d = [0.0; 5];
            for (k, x) in d.iter_mut().enumerate() {
                *x = traj.get(r, col::D_EL + k);
            }
            d
        })
        .collect();
    if m.element_diffs_at_nodes.len() >= 2 {
        let a = m.element_diffs_at_nodes[0];
        let b = *m.element_diffs_at_nodes.last().expect("non-empty");
        let per = (m.element_diffs_at_nodes.len() - 1) as f64;
        for k in 0..5 {
            m.element_diff_change_per_rev[k] = (b[k] - a[k]) / per;
        }
        m.raan_drift_per_rev = m.element_diff_change_per_rev[0];
    }
    m.revolutions = node_rows.len().saturating_sub(1);
}

/// The metrics of a [`Sampling::Nodes`] run, whose rows are the node passages only.
fn node_metrics(chief: &ChiefSamples, traj: &Trajectory) -> Metrics {
    let node_rows: Vec<usize> = (0..traj.n_rows).filter(|&r| is_node(chief.u[r])).collect();
    let view = |c: usize| {
        let mut v = ViewMetrics {
            range: [f64::NAN; 3],
            max_separation: f64::NAN,
            max_deviation: f64::NAN,
            ..ViewMetrics::default()
        };
        node_part(&mut v, traj, c, &node_rows);
        v
    };
    let mut m = Metrics {
        equal_time: view(col::REL_ET),
        equal_u: view(col::REL_EU),
        eclipse_fraction: f64::NAN,
        ..Metrics::default()
    };
    element_part(&mut m, traj, &node_rows);
    m
}

fn compute_metrics(f: &Formation, chief: &ChiefSamples, traj: &Trajectory) -> Metrics {
    let spr = f.samples_per_rev;
    // Chief node passages: grid points with u a multiple of 2 pi.
    let node_rows: Vec<usize> = (0..traj.n_rows).filter(|&r| is_node(chief.u[r])).collect();
    let mut m = Metrics {
        equal_time: view_metrics(traj, col::REL_ET, &node_rows, spr),
        equal_u: view_metrics(traj, col::REL_EU, &node_rows, spr),
        ..Metrics::default()
    };
    element_part(&mut m, traj, &node_rows);
    // Eclipses (conical model, geometric).
    let mut in_shadow = 0usize;
    let mut counted = 0usize;
    let sun_fixed = f.env.sun.constant_position();
    for row in 0..traj.n_rows {
        let t = traj.get(row, col::T);
        let rel = traj.vec3(row, col::REL_ET);
        if !(t.is_finite() && rel.iter().all(|x| x.is_finite())) {
            continue;
        }
        let cs = chief.state[row];
        let m_c = crate::orbit::frames::osc_matrix_of_state(&cs);
        let r_dep = Vector3::new(cs[0], cs[1], cs[2]) + m_c.transpose() * rel;
        let sun = sun_fixed.unwrap_or_else(|| f.env.sun.position(t));
        // On the sunward side of the terminator plane a satellite above the surface sees the
        // whole Sun; only the far side needs the conical model.
        let nu = if r_dep.dot(&sun) >= 0.0 && r_dep.norm() > f.env.body.radius {
            1.0
        } else {
            ShadowModel::Conical.illumination(&r_dep, &sun, f.env.body.radius)
        };
        counted += 1;
        if nu < 1.0 {
            in_shadow += 1;
            if m.first_eclipse.is_none() {
                m.first_eclipse = Some(t);
            }
        }
    }
    m.eclipse_fraction = if counted > 0 {
        in_shadow as f64 / counted as f64
    } else {
        0.0
    };
    m
}

/// Comparison of runs that share a chief (same sample grid).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
pub struct Comparison {
    /// For each sail run (by strategy label): the first time [s] at which, over a whole
    /// revolution, its largest equal-time deviation from the first revolution's relative orbit
    /// exceeds the no-sail run's, or None if never.
    pub first_worse_than_no_sail: Vec<(String, Option<f64>)>,
    /// Integrated / averaged differential node drift without the sail (within O(J2) of 1).
    pub j2_raan_ratio: Option<f64>,
    /// For each sail run: (its node drift - the no-sail node drift) / the averaged sail drift.
    pub sail_raan_ratio: Vec<(String, Option<f64>)>,
}

/// Compares runs with the same sample grid, from their trajectories (which must be kept).
pub fn compare(runs: &[Run], samples_per_rev: usize) -> Comparison {
    let mut out = Comparison::default();
    let none = runs.iter().find(|r| r.strategy == "no_sail");
    if let Some(nr) = none
        && nr.metrics.raan_drift_predicted_per_rev != 0.0
    {
        out.j2_raan_ratio =
            Some(nr.metrics.raan_drift_per_rev / nr.metrics.raan_drift_predicted_per_rev);
    }
    for r in runs.iter().filter(|r| r.strategy != "no_sail") {
        let Some(nr) = none else { continue };
        let worse = match (&r.trajectory, &nr.trajectory) {
            (Some(a), Some(b)) => first_worse(a, b, samples_per_rev),
            _ => None,
        };
        out.first_worse_than_no_sail
            .push((r.strategy.clone(), worse));
        let ratio = r.design.as_ref().and_then(|d| {
            let s = d.drift_sail.raan;
            (s != 0.0).then(|| (r.metrics.raan_drift_per_rev - nr.metrics.raan_drift_per_rev) / s)
        });
        out.sail_raan_ratio.push((r.strategy.clone(), ratio));
    }
    out
}

fn first_worse(a: &Trajectory, b: &Trajectory, spr: usize) -> Option<f64> {
    let n = a.n_rows.min(b.n_rows);
    let dev = |t: &Trajectory, row: usize| {
        (t.vec3(row, col::REL_ET) - t.vec3(row % spr, col::REL_ET)).norm()
    };
    let mut rev = 1;
    while (rev + 1) * spr <= n {
        let rows = rev * spr..(rev + 1) * spr;
        let ma = rows.clone().map(|r| dev(a, r)).fold(0.0, f64::max);
        let mb = rows.map(|r| dev(b, r)).fold(0.0, f64::max);
        if ma > mb {
            return Some(a.get(rev * spr, col::T));
        }
        rev += 1;
    }
    None
}

/// Drift per revolution used by reports (re-exported for convenience).
pub type Drift = ElementDrift;

#[cfg(test)]
mod tests {
    use super::*;
    use crate::forces::attitude::Attitude;
    use crate::orbit::frames::osc_matrix;

    /// The reference is the schedule itself: on every segment between two of its switches
    /// (over three revolutions, so that arcs running past 2 pi are met in both halves), the
    /// held arc must give the schedule's command bit for bit, for several Sun directions and
    /// frames, and the same answer to `off_throughout`.
    #[test]
    fn a_held_arc_commands_what_its_schedule_commands() {
        let arc = |u_start: f64, u_end: f64, area_to_mass: f64, attitude: Attitude| Arc {
            u_start,
            u_end,
            area_to_mass,
            attitude,
        };
        let schedule = ArcSchedule::new(vec![
            arc(0.6, 0.7, 7.0, Attitude::SunTilt { cos_beta: 0.9 }),
            arc(
                0.7,
                1.04,
                7.0,
                Attitude::SunCone {
                    cos_beta: 0.98,
                    azimuth: 4.7,
                },
            ),
            arc(1.2, 1.3, 0.0, Attitude::SunTilt { cos_beta: 1.0 }),
            arc(
                2.0,
                2.5,
                3.0,
                Attitude::Osc {
                    normal: Vector3::new(0.2, 0.9, 0.1),
                },
            ),
            arc(
                6.0,
                6.85,
                5.0,
                Attitude::SunCone {
                    cos_beta: 0.7,
                    azimuth: 1.1,
                },
            ),
        ])
        .unwrap();
        let suns = [
            Vector3::new(1.0, 0.0, 0.0),
            Vector3::new(0.3, -0.8, 0.52).normalize(),
            Vector3::new(-0.1, 0.2, 0.97).normalize(),
        ];
        let mut u = -0.1;
        let mut segments = 0;
        let mut on = 0;
        while u < 3.0 * TAU {
            let seg = Segment {
                u_start: u,
                u_end: schedule.next_switch(u),
            };
            let held = schedule.held(&seg);
            assert_eq!(held.off_throughout(&seg), schedule.off_throughout(&seg));
            for (k, s) in suns.iter().enumerate() {
                for f in [0.0, 0.3, 0.99] {
                    let x = seg.u_start + f * (seg.u_end - seg.u_start);
                    let osc = osc_matrix(0.4 + 0.1 * k as f64, 1.7, x);
                    let t = 100.0 * x;
                    assert_eq!(
                        held.command(&seg, t, x, s, &osc),
                        schedule.command(&seg, t, x, s, &osc),
                        "{seg:?}"
                    );
                }
            }
            segments += 1;
            on += usize::from(!held.off_throughout(&seg));
            u = seg.u_end;
        }
        // Both the on and the off segments were met, in every revolution.
        assert!(segments >= 3 * 9 && on >= 3 * 4, "{segments} {on}");
    }
}
