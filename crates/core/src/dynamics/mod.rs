//! Equations of motion in three forms over the same force models:
//!
//! - [`Dynamics::gauss_u`]: the paper's Gauss equations (1) with u as the independent
//!   variable and the exact gamma, state (Omega, i, p, q, k, t);
//! - [`Dynamics::gauss_t`]: the same equations with t as the independent variable, state
//!   (Omega, i, p, q, k, u);
//! - [`Dynamics::cowell`]: Cartesian Cowell, point mass plus the ECI forces, state (r, v),
//!   the independent cross-check (docs/method.md, sec. 7).
//!
//! The propagators [`propagate_gauss_u`], [`propagate_gauss_t`] and [`propagate_cowell`]
//! split the integration at the sail's switching points, never stepping across one
//! (docs/method.md, sec. 6.7): in u directly; in t at the roots of u(t) - u_switch found on the
//! dense output.

pub mod batch;
pub mod trig;

use nalgebra::{Matrix3, SVector, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::environment::body::{ASTRONOMICAL_UNIT, Body, SOLAR_PRESSURE};
use crate::environment::shadow::ShadowModel;
use crate::environment::sun::{SunModel, SunWindow};
use crate::forces::attitude::{SailCommand, SailControl, Segment};
use crate::forces::{Context, Force, OscGeometry, Perturbation, j2_acceleration_osc_trig};
use crate::integrators::{DenseStep, IntegrationError, Settings, Solver, Stats, find_root};
use crate::orbit::elements::{ElementsError, OrbitElements, State, wrap_pi};
use crate::orbit::frames::{osc_matrix_of_state, osc_matrix_trig};

/// sin and cos of the inclination and of the argument of latitude ([`trig::sin_cos`]).
#[derive(Debug, Clone, Copy)]
struct Trig {
    inc: f64,
    si: f64,
    ci: f64,
    su: f64,
    cu: f64,
}

impl Trig {
    #[inline]
    fn new(inc: f64, u: f64) -> Self {
        let (si, ci) = trig::sin_cos(inc);
        let (su, cu) = trig::sin_cos(u);
        Trig {
            inc,
            si,
            ci,
            su,
            cu,
        }
    }
}

/// The former name of [`State`], the crate's one 6-vector, kept so that users' code still
/// compiles.
#[deprecated(note = "use `sailform_core::orbit::state::State`")]
pub type Vector6 = State;

/// The environment shared by all satellites: body, Sun, shadow, solar pressure.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// The central body.
    pub body: Body,
    /// The Sun model.
    pub sun: SunModel,
    /// The shadow model.
    pub shadow: ShadowModel,
    /// Solar radiation pressure at 1 AU [N/m²]; it is scaled by (1 AU / d)² with the Sun
    /// distance d of the Sun model (exactly 1 AU for the fixed and mean-motion models).
    pub solar_pressure: f64,
}

impl Environment {
    /// The paper's environment: default Earth, a fixed Sun longitude `th` [rad] with the
    /// paper's obliquity, no shadow, P = 4.56e-6 N/m².
    pub fn paper(th: f64) -> Self {
        Environment {
            body: Body::EARTH,
            sun: SunModel::paper(th),
            shadow: ShadowModel::None,
            solar_pressure: SOLAR_PRESSURE,
        }
    }
}

/// Errors of the propagators.
#[derive(Debug, Clone, Copy, PartialEq, thiserror::Error)]
pub enum PropagationError {
    /// The integrator failed.
    #[error(transparent)]
    Integration(#[from] IntegrationError),
    /// The initial or a derived state is not representable.
    #[error(transparent)]
    Elements(#[from] ElementsError),
    /// An event (sail switch) could not be located inside a step.
    #[error("could not locate the sail switch at u = {u} rad inside the step ending at t = {t} s")]
    EventNotFound {
        /// The switching value [rad].
        u: f64,
        /// End of the step [s].
        t: f64,
    },
}

/// Rates of the Gauss equations (1) with respect to u: d(Omega, i, p, q, k)/du and dt/du.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussRates {
    /// d(Omega, i, p, q, k)/du [rad/rad, rad/rad, m/rad, 1/rad, 1/rad].
    pub elements: SVector<f64, 5>,
    /// dt/du [s/rad].
    pub dt_du: f64,
}

/// The equations of motion of one satellite: environment, forces and sail control law.
pub struct Dynamics<'a, C: SailControl + ?Sized> {
    /// The environment.
    pub env: &'a Environment,
    /// The forces; J2 and the sail force, typically.
    pub forces: &'a [Force],
    /// The sail control law (ignored when there is no sail force).
    pub control: &'a C,
}

impl<C: SailControl + ?Sized> Dynamics<'_, C> {
    fn has_sail(&self) -> bool {
        self.forces.iter().any(|f| matches!(f, Force::Sail(_)))
    }

    /// Builds the force context at time `t` [s] for position `r` [m] and velocity `v` [m/s],
    /// with the Sun from `window` when given (else from the environment's model).
    #[inline]
    #[expect(
        clippy::too_many_arguments,
        reason = "the state, its frame and the Sun's source, in the hot loop"
    )]
    fn context(
        &self,
        seg: &Segment,
        t: f64,
        u: f64,
        r: Vector3<f64>,
        v: Vector3<f64>,
        osc: &Matrix3<f64>,
        window: Option<&SunWindow>,
    ) -> Context {
        let mut ctx = Context {
            t,
            r,
            v,
            sun_dir: Vector3::x(),
            pressure: 0.0,
            illumination: 1.0,
            sail: SailCommand::OFF,
        };
        if self.has_sail() {
            let sun = match window {
                Some(w) => w.position(t),
                None => self.env.sun.position(t),
            };
            let d = sun.norm();
            ctx.sun_dir = sun / d;
            let au_d = ASTRONOMICAL_UNIT / d;
            ctx.pressure = self.env.solar_pressure * au_d * au_d;
            ctx.sail = self.control.command(seg, t, u, &ctx.sun_dir, osc);
            if ctx.sail.area_to_mass > 0.0 {
                ctx.illumination = self.env.shadow.illumination(&r, &sun, self.env.body.radius);
            }
        }
        ctx
    }

    /// The perturbing acceleration's OSC components (F1, F2, F3) [m/s²] at elements
    /// (Omega, i, p, q, k, u) and time t, with its context.
    #[expect(
        clippy::too_many_arguments,
        reason = "the Gauss state's five elements and u unpacked, in the hot loop (no struct to build per call)"
    )]
    pub fn perturbation_osc(
        &self,
        seg: &Segment,
        t: f64,
        raan: f64,
        inc: f64,
        p: f64,
        q: f64,
        k: f64,
        u: f64,
    ) -> (Vector3<f64>, Context) {
        let trig = Trig::new(inc, u);
        let (f, ctx) = self.perturbation_osc_trig(seg, t, raan, &trig, p, q, k, u, true, None);
        (f, ctx.expect("the context is built on request"))
    }

    /// [`Dynamics::perturbation_osc`] with the trigonometry of i and u precomputed. The force
    /// context (position, velocity, Sun, shadow, sail command) is built only when a force
    /// needs it (the sail) or when `want_ctx` asks for it; J2 uses eq. (3) directly.
    #[inline]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Gauss state unpacked with its sines and cosines, in the hot loop"
    )]
    fn perturbation_osc_trig(
        &self,
        seg: &Segment,
        t: f64,
        raan: f64,
        trig: &Trig,
        p: f64,
        q: f64,
        k: f64,
        u: f64,
        want_ctx: bool,
        window: Option<&SunWindow>,
    ) -> (Vector3<f64>, Option<Context>) {
        let Trig { si, ci, su, cu, .. } = *trig;
        let w = 1.0 + q * cu + k * su;
        // As gauss_rates computes it (one reciprocal shared by both).
        let r = p * (1.0 / w);
        let mut f = Vector3::zeros();
        let mut ctx = None;
        let mut geo = None;
        for force in self.forces {
            match force {
                Force::J2(j2) => f += j2_acceleration_osc_trig(&j2.body, r, si, ci, su, cu),
                // An off sail adds zero: its geometry is not needed.
                Force::Sail(_) if self.control.off_throughout(seg) => {}
                other => {
                    if ctx.is_none() {
                        let (c, g) = self
                            .context_from_elements(seg, t, raan, trig, p, q, k, u, r, w, window);
                        ctx = Some(c);
                        geo = Some(g);
                    }
                    f += other.acceleration_osc(
                        ctx.as_ref().expect("built above"),
                        geo.as_ref().expect("built above"),
                    );
                }
            }
        }
        if want_ctx && ctx.is_none() {
            ctx = Some(
                self.context_from_elements(seg, t, raan, trig, p, q, k, u, r, w, window)
                    .0,
            );
        }
        (f, ctx)
    }

    // Out of line: inlined, LLVM hoists its sin and cos of Omega out of the loop over the
    // forces, so that a run without a sail computed them at every evaluation too.
    #[inline(never)]
    #[expect(
        clippy::too_many_arguments,
        reason = "the Gauss state unpacked with its sines and cosines, in the hot loop"
    )]
    fn context_from_elements(
        &self,
        seg: &Segment,
        t: f64,
        raan: f64,
        trig: &Trig,
        p: f64,
        q: f64,
        k: f64,
        u: f64,
        r: f64,
        w: f64,
        window: Option<&SunWindow>,
    ) -> (Context, OscGeometry) {
        let mu = self.env.body.mu;
        let (so, co) = trig::sin_cos(raan);
        let Trig { si, ci, su, cu, .. } = *trig;
        let osc = osc_matrix_trig(so, co, si, ci, su, cu);
        let x1 = Vector3::new(osc[(0, 0)], osc[(0, 1)], osc[(0, 2)]);
        let x3 = Vector3::new(osc[(2, 0)], osc[(2, 1)], osc[(2, 2)]);
        let pos = x3 * r;
        let vel = (x3 * (q * su - k * cu) + x1 * w) * (mu / p).sqrt();
        let ctx = self.context(seg, t, u, pos, vel, &osc, window);
        (
            ctx,
            OscGeometry {
                osc,
                r,
                inc: trig.inc,
                u,
            },
        )
    }

    /// The Gauss equations (1) in u with the exact gamma = 1 - r³/(mu p) F2 sin u cot i, at
    /// time `t` [s] for the osculating elements `el`.
    pub fn gauss_rates(&self, seg: &Segment, t: f64, el: &OrbitElements) -> GaussRates {
        self.gauss_rates_in(seg, t, el, None)
    }

    /// [`Dynamics::gauss_rates`] with the Sun's position from `window` (see [`SunWindow`])
    /// instead of the environment's model, when given.
    #[inline]
    fn gauss_rates_in(
        &self,
        seg: &Segment,
        t: f64,
        el: &OrbitElements,
        window: Option<&SunWindow>,
    ) -> GaussRates {
        let OrbitElements {
            raan,
            inc,
            p,
            q,
            k,
            u,
        } = *el;
        let mu = self.env.body.mu;
        let trig = Trig::new(inc, u);
        let (f, _) = self.perturbation_osc_trig(seg, t, raan, &trig, p, q, k, u, false, window);
        let (f1, f2, f3) = (f.x, f.y, f.z);
        let Trig { si, ci, su, cu, .. } = trig;
        // Four reciprocals, off each other's paths, in place of eight divisions in a chain:
        // r / p = 1 / w, so r^3 / (mu p) = (r^2 / mu) / w.
        let inv_w = 1.0 / (1.0 + q * cu + k * su);
        let inv_si = 1.0 / si;
        let inv_mu = 1.0 / mu;
        let cot = ci * inv_si;
        let r = p * inv_w;
        let r2_mu = r * r * inv_mu;
        let r3_mup = r2_mu * inv_w;
        let rp = inv_w;
        let gamma = 1.0 - r3_mup * f2 * su * cot;
        let g = 1.0 / gamma;
        let d_raan = g * r3_mup * su * inv_si * f2;
        let d_inc = g * r3_mup * f2 * cu;
        let d_p = g * 2.0 * r2_mu * r * f1;
        let d_q = g * r2_mu * (f3 * su + f1 * ((1.0 + rp) * cu + rp * q) + f2 * rp * k * su * cot);
        let d_k = g * r2_mu * (-f3 * cu + f1 * ((1.0 + rp) * su + rp * k) - f2 * rp * q * su * cot);
        let dt_du = g * r * r / (mu * p).sqrt();
        GaussRates {
            elements: SVector::<f64, 5>::new(d_raan, d_inc, d_p, d_q, d_k),
            dt_du,
        }
    }

    /// Eq. (1) in u: y = (Omega, i, p, q, k, t) -> dy/du.
    pub fn gauss_u(&self, seg: &Segment, u: f64, y: &State) -> State {
        let g = self.gauss_rates(seg, y[5], &OrbitElements::from_gauss(y, u));
        let e = g.elements;
        State::new(e[0], e[1], e[2], e[3], e[4], g.dt_du)
    }

    /// [`Dynamics::gauss_u`] with the Sun's position from `window`: its Chebyshev interpolant
    /// inside the window, the environment's model outside (the sail's force differs by the
    /// interpolant's error, round-off; see [`SunWindow`]).
    pub fn gauss_u_in(&self, seg: &Segment, u: f64, y: &State, window: &SunWindow) -> State {
        let g = self.gauss_rates_in(seg, y[5], &OrbitElements::from_gauss(y, u), Some(window));
        let e = g.elements;
        State::new(e[0], e[1], e[2], e[3], e[4], g.dt_du)
    }

    /// Eq. (1) in t: y = (Omega, i, p, q, k, u) -> dy/dt = (dy/du) / (dt/du).
    pub fn gauss_t(&self, seg: &Segment, t: f64, y: &State) -> State {
        let g = self.gauss_rates(seg, t, &OrbitElements::from_gauss(y, y[5]));
        let s = 1.0 / g.dt_du;
        let e = g.elements * s;
        State::new(e[0], e[1], e[2], e[3], e[4], s)
    }

    /// Cowell: y = (r, v) in ECI -> (v, -mu r / |r|³ + sum of the ECI forces).
    /// `flipped` says the control law's u is that of the negative-inclination representation
    /// (u + pi of the canonical one).
    pub fn cowell(&self, seg: &Segment, t: f64, y: &State, flipped: bool) -> State {
        let mu = self.env.body.mu;
        let r = Vector3::new(y[0], y[1], y[2]);
        let v = Vector3::new(y[3], y[4], y[5]);
        let rn2 = r.norm_squared();
        let mut a = r * (-mu / (rn2 * rn2.sqrt()));
        if self.has_sail() {
            let osc = osc_matrix_of_state(y);
            let u = unwrap_near(argument_of_latitude(y, flipped), seg.mid());
            let ctx = self.context(seg, t, u, r, v, &osc, None);
            for force in self.forces {
                a += force.acceleration(&ctx);
            }
        } else {
            let ctx = Context {
                t,
                r,
                v,
                sun_dir: Vector3::x(),
                pressure: 0.0,
                illumination: 1.0,
                sail: SailCommand::OFF,
            };
            for force in self.forces {
                a += force.acceleration(&ctx);
            }
        }
        State::new(v.x, v.y, v.z, a.x, a.y, a.z)
    }
}

/// The argument of latitude [rad, in (-pi, pi]] of a Cartesian state, in the canonical
/// representation (i in (0, pi)), or shifted by pi when `flipped`.
pub fn argument_of_latitude(y: &State, flipped: bool) -> f64 {
    let r = Vector3::new(y[0], y[1], y[2]);
    let v = Vector3::new(y[3], y[4], y[5]);
    let h = r.cross(&v);
    // Node direction n = z x h (unnormalised), m = h x n.
    let n = Vector3::new(-h.y, h.x, 0.0);
    let m = h.cross(&n);
    let u = (r.dot(&m) / h.norm()).atan2(r.dot(&n));
    if flipped { wrap_pi(u + PI) } else { u }
}

/// The value congruent to `u` modulo 2 pi that is nearest to `near`.
pub fn unwrap_near(u: f64, near: f64) -> f64 {
    near + wrap_pi(u - near)
}

pub use crate::orbit::elements::is_flipped;

/// Stops an integration at the shadow model's switching points (entry into and exit from the
/// shadow cylinder, or the outer and inner penumbra cones; see
/// [`ShadowModel::switching_functions`]) so that no step straddles them: the illumination
/// factor, which multiplies the sail force, is discontinuous or has unbounded slope there
/// (docs/method.md, sec. 6.7).
///
/// Usage: after each accepted step call [`ShadowStops::check`]; if it returns true the step
/// was undone and [`ShadowStops::stop`] is the root, to be reached with further steps (which
/// the caller processes as usual) and then restarted at with [`ShadowStops::reached`].
/// Two roots of the same function inside one step are not seen; steps are far shorter than
/// an eclipse.
#[derive(Debug, Clone, Copy)]
pub struct ShadowStops {
    model: ShadowModel,
    sun: SunModel,
    radius: f64,
    active: bool,
    last: [f64; 2],
    pending: Option<(f64, usize, f64)>,
}

impl ShadowStops {
    /// Watches the shadow of `env` when `active` (a sail is flown and a shadow model is set),
    /// starting at position `r` [m] and time `t` [s].
    pub fn new(env: &Environment, active: bool, r: &Vector3<f64>, t: f64) -> Self {
        let active = active && env.shadow != ShadowModel::None;
        let mut s = ShadowStops {
            model: env.shadow,
            sun: env.sun,
            radius: env.body.radius,
            active,
            last: [1.0, 1.0],
            pending: None,
        };
        if active {
            s.last = s.values(r, t);
        }
        s
    }

    fn values(&self, r: &Vector3<f64>, t: f64) -> [f64; 2] {
        self.model
            .switching_functions(r, &self.sun.position(t), self.radius)
    }

    /// The switching functions at the end of a step, for the sign test against `self.last`.
    /// When both were positive and the satellite is now certainly clear of the conical
    /// penumbra ([`crate::environment::shadow::clear_of_penumbra`]: c - (a + b) > 1e-6 rad,
    /// so both functions are positive), `[1, 1]` stands for them: the test only reads their
    /// signs, the root search and [`ShadowStops::reached`] compute them in full, and a
    /// crossing's value beyond the root is taken from a step whose signs differ.
    fn end_values(&self, r: &Vector3<f64>, t: f64) -> [f64; 2] {
        let sun = self.sun.position(t);
        if self.model == ShadowModel::Conical
            && self.last.iter().all(|&v| v > 0.0)
            && crate::environment::shadow::clear_of_penumbra(
                r,
                &sun,
                self.radius,
                crate::environment::body::SUN_RADIUS,
            )
        {
            return [1.0, 1.0];
        }
        self.model.switching_functions(r, &sun, self.radius)
    }

    /// Whether the stops are watched (a sail is flown and a shadow model is set).
    pub fn active(&self) -> bool {
        self.active
    }

    /// The pending stop, if a crossing was found.
    pub fn stop(&self) -> Option<f64> {
        self.pending.map(|p| p.0)
    }

    /// Checks an accepted step; `pos` maps (x, y) to (position [m], time [s]). Returns true
    /// if a switching function changes sign inside it: the solver has then been retreated and
    /// [`ShadowStops::stop`] holds the root.
    pub fn check<const N: usize, P>(
        &mut self,
        solver: &mut Solver<N>,
        step: &DenseStep<N>,
        pos: P,
    ) -> bool
    where
        P: Fn(f64, &crate::integrators::Vector<N>) -> (Vector3<f64>, f64),
    {
        self.check_until(solver, step, pos, step.x1)
    }

    /// [`ShadowStops::check`] over the part of the step from its start to `limit` only (for a
    /// step that another event cuts short at `limit`).
    pub fn check_until<const N: usize, P>(
        &mut self,
        solver: &mut Solver<N>,
        step: &DenseStep<N>,
        pos: P,
        limit: f64,
    ) -> bool
    where
        P: Fn(f64, &crate::integrators::Vector<N>) -> (Vector3<f64>, f64),
    {
        if !self.active || self.pending.is_some() {
            return false;
        }
        let y_lim = if limit == step.x1 {
            step.y1
        } else {
            step.eval(limit)
        };
        let (r1, t1) = pos(limit, &y_lim);
        let end = self.end_values(&r1, t1);
        self.locate(solver, step, pos, limit, end)
    }

    /// [`ShadowStops::check`] for a [`Solver::lazy_dense`] solver: `step` (the last one the
    /// solver returned, taken with the right-hand side `f`) gets its dense output only when a
    /// switching function changes sign inside it, where the root is searched on it. The
    /// outcome is that of [`ShadowStops::check`] on the eagerly densified step.
    ///
    /// # Errors
    /// As [`Solver::densify`].
    pub fn check_densifying<const N: usize, F, P>(
        &mut self,
        solver: &mut Solver<N>,
        step: &mut DenseStep<N>,
        f: &mut F,
        pos: P,
    ) -> Result<bool, IntegrationError>
    where
        F: FnMut(f64, &crate::integrators::Vector<N>) -> crate::integrators::Vector<N>,
        P: Fn(f64, &crate::integrators::Vector<N>) -> (Vector3<f64>, f64),
    {
        if !self.active || self.pending.is_some() {
            return Ok(false);
        }
        let (r1, t1) = pos(step.x1, &step.y1);
        let end = self.end_values(&r1, t1);
        let crossed = self
            .last
            .iter()
            .zip(end.iter())
            .any(|(&before, &after)| (before > 0.0) != (after > 0.0));
        if !crossed {
            self.last = end;
            return Ok(false);
        }
        solver.densify(f, step)?;
        let limit = step.x1;
        Ok(self.locate(solver, step, pos, limit, end))
    }

    /// The root search of [`ShadowStops::check_until`] on the (densified) `step` up to
    /// `limit`, with the switching functions `end` there.
    fn locate<const N: usize, P>(
        &mut self,
        solver: &mut Solver<N>,
        step: &DenseStep<N>,
        pos: P,
        limit: f64,
        end: [f64; 2],
    ) -> bool
    where
        P: Fn(f64, &crate::integrators::Vector<N>) -> (Vector3<f64>, f64),
    {
        let mut best: Option<(f64, usize)> = None;
        for (k, (&before, &after)) in self.last.iter().zip(end.iter()).enumerate() {
            if (before > 0.0) != (after > 0.0) {
                let g = |x: f64, y: &crate::integrators::Vector<N>| {
                    let (r, t) = pos(x, y);
                    self.values(&r, t)[k]
                };
                let tol = 1e-12 * step.x1.abs().max(1.0);
                if let Some(x) = find_root(step, g, step.x0, limit, tol)
                    && x != step.x0
                    && best.is_none_or(|b| (x - step.x0).abs() < (b.0 - step.x0).abs())
                {
                    best = Some((x, k));
                }
            }
        }
        match best {
            Some((x, k)) if x != limit && solver.retreat() => {
                self.pending = Some((x, k, end[k]));
                true
            }
            _ => {
                self.last = end;
                false
            }
        }
    }

    /// Call when the solver has reached the pending stop: restarts the solver there, and the
    /// crossed function takes its sign from beyond the root.
    pub fn reached<const N: usize, P>(&mut self, solver: &mut Solver<N>, pos: P)
    where
        P: Fn(f64, &crate::integrators::Vector<N>) -> (Vector3<f64>, f64),
    {
        if let Some((x, k, after)) = self.pending.take() {
            let y = *solver.y();
            solver.restart(x, y);
            let (r, t) = pos(x, &y);
            let mut v = self.values(&r, t);
            v[k] = after;
            self.last = v;
        }
    }
}

/// Position [m] and time [s] of a Gauss-in-u state y = (Omega, i, p, q, k, t) at u.
pub fn gauss_u_position(mu: f64, u: f64, y: &State) -> (Vector3<f64>, f64) {
    let s = OrbitElements::from_gauss(y, u).to_state(mu);
    (Vector3::new(s[0], s[1], s[2]), y[5])
}

/// The next segment end from `u` [rad]: the law's next switch, capped at `u_end` and at
/// `u + max_len`.
fn segment_from<C: SailControl + ?Sized>(control: &C, u: f64, u_end: f64, max_len: f64) -> Segment {
    let next = control.next_switch(u).min(u + max_len).min(u_end);
    Segment {
        u_start: u,
        u_end: next,
    }
}

/// The end of a propagation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropagationEnd {
    /// Final time [s].
    pub t: f64,
    /// Final elements in the representation of the initial ones (Gauss forms), or from the
    /// Cartesian state (Cowell, canonical).
    pub elements: OrbitElements,
    /// Final Cartesian ECI state.
    pub state: State,
    /// Integrator counters.
    pub stats: Stats,
}

/// Integrates the Gauss equations in u from `el0` (at time `t0` [s]) to `u_end` [rad],
/// restarting at every switch of the control law. `on_step` sees each accepted step (state
/// (Omega, i, p, q, k, t) against u).
///
/// # Errors
/// [`PropagationError`] from the initial elements or the integrator.
pub fn propagate_gauss_u<C: SailControl + ?Sized>(
    dynamics: &Dynamics<'_, C>,
    el0: &OrbitElements,
    t0: f64,
    u_end: f64,
    settings: &Settings,
    mut on_step: impl FnMut(&DenseStep<6>),
) -> Result<PropagationEnd, PropagationError> {
    el0.validate()?;
    let y0 = el0.to_gauss(t0);
    let mut solver = Solver::new(*settings, el0.u, y0)?;
    let mu = dynamics.env.body.mu;
    let pos = |u: f64, y: &State| gauss_u_position(mu, u, y);
    let (r0, _) = pos(el0.u, &y0);
    let mut shadow = ShadowStops::new(dynamics.env, dynamics.has_sail(), &r0, t0);
    while solver.x() < u_end {
        let seg = segment_from(dynamics.control, solver.x(), u_end, f64::INFINITY);
        let mut f = |u: f64, y: &State| dynamics.gauss_u(&seg, u, y);
        while solver.x() < seg.u_end {
            let stop = shadow.stop().unwrap_or(seg.u_end);
            let step = solver.step(&mut f, stop)?;
            if shadow.check(&mut solver, &step, pos) {
                continue;
            }
            on_step(&step);
            if shadow.stop() == Some(solver.x()) {
                shadow.reached(&mut solver, pos);
            }
        }
        let y = *solver.y();
        solver.restart(seg.u_end, y);
    }
    let y = *solver.y();
    let elements = OrbitElements::from_gauss(&y, solver.x());
    Ok(PropagationEnd {
        t: y[5],
        elements,
        state: elements.to_state(dynamics.env.body.mu),
        stats: solver.stats(),
    })
}

/// Integrates in t from `t0` to `t_end` [s] a state whose argument of latitude (unwrapped)
/// is `u_of(y)`, splitting at the control law's switches, which are located as roots of
/// u(t) - u_switch on the dense output and then reached exactly by re-stepping.
#[expect(
    clippy::too_many_arguments,
    reason = "the generic t-propagator takes the dynamics, the start and end, the settings, the right-hand side, the u of a state, the position and the callback"
)]
fn propagate_in_t<C, F, U, P>(
    control: &C,
    mut rhs: F,
    u_of: U,
    pos: P,
    mut shadow: ShadowStops,
    y0: State,
    u0: f64,
    t0: f64,
    t_end: f64,
    settings: &Settings,
    on_step: &mut dyn FnMut(&DenseStep<6>),
) -> Result<(State, Stats), PropagationError>
where
    C: SailControl + ?Sized,
    F: FnMut(&Segment, f64, &State) -> State,
    U: Fn(&State, &Segment) -> f64,
    P: Fn(f64, &State) -> (Vector3<f64>, f64),
{
    let mut settings = *settings;
    settings.dense = true;
    let mut solver = Solver::new(settings, t0, y0)?;
    let mut u_a = u0;
    while solver.x() < t_end {
        // Segments are at most pi long so that u - u_mid stays within (-pi, pi).
        let seg = segment_from(control, u_a, f64::INFINITY, PI);
        let mut f = |t: f64, y: &State| rhs(&seg, t, y);
        loop {
            let stop = shadow.stop().unwrap_or(t_end);
            let step = solver.step(&mut f, stop)?;
            let g = |_t: f64, y: &State| u_of(y, &seg) - seg.u_end;
            if g(step.x1, &step.y1) < 0.0 {
                if shadow.check(&mut solver, &step, &pos) {
                    continue;
                }
                on_step(&step);
                if shadow.stop() == Some(solver.x()) {
                    shadow.reached(&mut solver, &pos);
                }
                if solver.x() >= t_end {
                    return Ok((*solver.y(), solver.stats()));
                }
                continue;
            }
            let tol = 1e-13 * step.x1.abs().max(1.0);
            let t_root = find_root(&step, g, step.x0, step.x1, tol).ok_or(
                PropagationError::EventNotFound {
                    u: seg.u_end,
                    t: step.x1,
                },
            )?;
            if shadow.check_until(&mut solver, &step, &pos, t_root) {
                // A shadow switch comes first: the step was undone; reach the switch, then find
                // the switch in u again.
                continue;
            }
            solver.retreat();
            solver.advance_to(&mut f, t_root, &mut *on_step)?;
            let y = *solver.y();
            solver.restart(t_root, y);
            u_a = seg.u_end;
            break;
        }
    }
    Ok((*solver.y(), solver.stats()))
}

/// Integrates the Gauss equations in t from `el0` at `t0` to `t_end` [s].
///
/// # Errors
/// [`PropagationError`] from the initial elements, the integrator or event location.
pub fn propagate_gauss_t<C: SailControl + ?Sized>(
    dynamics: &Dynamics<'_, C>,
    el0: &OrbitElements,
    t0: f64,
    t_end: f64,
    settings: &Settings,
    mut on_step: impl FnMut(&DenseStep<6>),
) -> Result<PropagationEnd, PropagationError> {
    el0.validate()?;
    let y0 = el0.to_gauss(el0.u);
    let mu = dynamics.env.body.mu;
    let pos = |t: f64, y: &State| {
        let yu = State::new(y[0], y[1], y[2], y[3], y[4], t);
        gauss_u_position(mu, y[5], &yu)
    };
    let shadow = ShadowStops::new(dynamics.env, dynamics.has_sail(), &pos(t0, &y0).0, t0);
    let (y, stats) = propagate_in_t(
        dynamics.control,
        |seg, t, y| dynamics.gauss_t(seg, t, y),
        |y, _| y[5],
        pos,
        shadow,
        y0,
        el0.u,
        t0,
        t_end,
        settings,
        &mut on_step,
    )?;
    let elements = OrbitElements::from_gauss(&y, y[5]);
    Ok(PropagationEnd {
        t: t_end,
        elements,
        state: elements.to_state(dynamics.env.body.mu),
        stats,
    })
}

/// Integrates Cowell's equations from `el0` at `t0` to `t_end` [s]; the sail switches are
/// located from the Cartesian state's argument of latitude (in the representation of `el0`).
///
/// # Errors
/// [`PropagationError`] from the initial elements, the integrator or event location.
pub fn propagate_cowell<C: SailControl + ?Sized>(
    dynamics: &Dynamics<'_, C>,
    el0: &OrbitElements,
    t0: f64,
    t_end: f64,
    settings: &Settings,
    mut on_step: impl FnMut(&DenseStep<6>),
) -> Result<PropagationEnd, PropagationError> {
    el0.validate()?;
    let flipped = is_flipped(el0);
    let y0 = el0.to_state(dynamics.env.body.mu);
    let pos = |t: f64, y: &State| (Vector3::new(y[0], y[1], y[2]), t);
    let shadow = ShadowStops::new(dynamics.env, dynamics.has_sail(), &pos(t0, &y0).0, t0);
    let (y, stats) = propagate_in_t(
        dynamics.control,
        |seg, t, y| dynamics.cowell(seg, t, y, flipped),
        |y, seg| unwrap_near(argument_of_latitude(y, flipped), seg.mid()),
        pos,
        shadow,
        y0,
        el0.u,
        t0,
        t_end,
        settings,
        &mut on_step,
    )?;
    Ok(PropagationEnd {
        t: t_end,
        elements: OrbitElements::from_state(&y, dynamics.env.body.mu)?,
        state: y,
        stats,
    })
}

/// Point-mass plus J2 gravity of `body` at position `r` [m]: the acceleration [m/s²],
/// -mu r / |r|³ plus the J2 gradient of [`crate::forces::j2_acceleration_eci`] (Montenbruck & Gill
/// eq. 3.30 for n = 2, m = 0), with one square root and one division.
#[inline]
pub fn gravity_j2(body: &Body, j2: bool, r: &Vector3<f64>) -> Vector3<f64> {
    let r2 = r.x * r.x + r.y * r.y + r.z * r.z;
    let inv_r2 = 1.0 / r2;
    let inv_r3 = inv_r2 / r2.sqrt();
    let g = -body.mu * inv_r3;
    if !j2 {
        return r * g;
    }
    // -delta / r⁵ (1 - 5 z²/r²) on x, y and (3 - 5 z²/r²) on z, delta = (3/2) J2 mu R².
    let f = -body.delta() * inv_r3 * inv_r2;
    let z2 = 5.0 * r.z * r.z * inv_r2;
    let fxy = g + f * (1.0 - z2);
    Vector3::new(fxy * r.x, fxy * r.y, (g + f * (3.0 - z2)) * r.z)
}

/// Integrates Cartesian Cowell under point mass (and J2 when `j2`) of `body`, without a sail,
/// from `el0` at `t0` to `t_end` [s] with the Runge-Kutta-Nyström 12(10) pair
/// ([`Solver::nystrom`]); the acceleration of gravity does not depend on the velocity, which
/// the method requires. No switch splits the run. `on_step` sees each accepted step (Hermite
/// dense output).
///
/// # Errors
/// [`PropagationError`] from the initial elements or the integrator.
pub fn propagate_cowell_nystrom(
    body: &Body,
    j2: bool,
    el0: &OrbitElements,
    t0: f64,
    t_end: f64,
    settings: &Settings,
    mut on_step: impl FnMut(&DenseStep<6>),
) -> Result<PropagationEnd, PropagationError> {
    el0.validate()?;
    let y0 = el0.to_state(body.mu);
    let mut solver = Solver::nystrom(*settings, t0, y0)?;
    let mut f = |_t: f64, y: &State| {
        let a = gravity_j2(body, j2, &Vector3::new(y[0], y[1], y[2]));
        State::new(y[3], y[4], y[5], a.x, a.y, a.z)
    };
    while solver.x() < t_end {
        let step = solver.step(&mut f, t_end)?;
        on_step(&step);
    }
    let y = *solver.y();
    Ok(PropagationEnd {
        t: t_end,
        elements: OrbitElements::from_state(&y, body.mu)?,
        state: y,
        stats: solver.stats(),
    })
}
