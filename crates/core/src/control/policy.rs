//! Controllers as policies: the simulation integrates one revolution of the deputy at a time and,
//! at each node passage, asks a [`Policy`] for the next revolution's sail profile. The policy
//! owns whatever it needs to decide (a design, an observer, an along-track history, a planner's
//! settings); the simulation knows only the trait.
//!
//! | Strategy | Policy | What it does at a node passage |
//! |---|---|---|
//! | `no_sail` | [`NoSailPolicy`] | nothing: the empty profile |
//! | `schedule` | [`FixedSchedule`] | the given arcs, every revolution |
//! | `kept` | [`KeptDesign`] | the paper's design at t = 0 (eqs. 8-13), every revolution |
//! | `retargeted` | [`RetargetedDesign`] | the paper's design re-run from the current elements and Sun |
//! | `maintain` | [`ClosedLoop`] | measure, observe, target and plan (docs/method.md, sec. 8.2) |

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

use crate::control::design::{
    DesignError, DesignInput, DesignReport, Severity, WarningCode, design,
};
use crate::control::maintain::{
    DiffState, MaintainSettings, Observer, PlanEvent, along_track_at_node, j2_mean_drift, measure,
    osculating_schedule, target,
};
use crate::control::planner::{OrbitPath, PlanError, PlanWarm, SailLimits, SunPath};
use crate::dynamics::Environment;
use crate::environment::sun::SunModel;
use crate::forces::SailSpec;
use crate::forces::attitude::{ArcSchedule, SlewedSchedule};
use crate::orbit::elements::{OrbitElements, wrap_pi};
use crate::orbit::mean::{EccentricityTarget, MeanError, MeanRates, match_along_track_rate};
use crate::theory::averaged::{differential_j2_drift, sail_drift};

/// What the deputy's sail does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Strategy {
    /// No sail.
    NoSail,
    /// The paper's design made at t = 0 and kept.
    Kept,
    /// The paper's design re-run at every node passage of the deputy from the current
    /// elements and Sun direction.
    Retargeted,
    /// A given schedule of arcs, kept.
    Schedule(ArcSchedule),
    /// The closed loop ([`ClosedLoop`]): mean elements estimated and the next revolution
    /// planned at every node passage of the deputy.
    Maintain(MaintainSettings),
}

impl Strategy {
    /// A short label: `no_sail`, `kept`, `retargeted`, `schedule`, `maintain`.
    pub fn label(&self) -> &'static str {
        match self {
            Strategy::NoSail => "no_sail",
            Strategy::Kept => "kept",
            Strategy::Retargeted => "retargeted",
            Strategy::Schedule(_) => "schedule",
            Strategy::Maintain(_) => "maintain",
        }
    }

    /// Whether the deputy flies a sail at all.
    pub fn has_sail(&self) -> bool {
        !matches!(self, Strategy::NoSail)
    }

    /// The policy that flies this strategy from `setup`, with what it decided at t = 0.
    ///
    /// # Errors
    /// [`ControlError`]: the design cannot be run, the kept design is infeasible, the closed
    /// loop has no sail area, or the along-track initialisation fails.
    pub fn flight(&self, setup: &Setup) -> Result<Flight, ControlError> {
        let design0 = if self.has_sail() {
            Some(design(&setup.design_input(
                0.0,
                &setup.chief,
                &setup.deputy,
            ))?)
        } else {
            None
        };
        let j2_only = differential_j2_drift(&setup.env.body, &setup.chief, &setup.deputy).raan;
        let mut raan_drift_predicted_per_rev = match (&design0, self) {
            (Some(d), Strategy::Kept | Strategy::Retargeted) if d.feasible => {
                d.drift_with_sail.raan
            }
            _ => j2_only,
        };
        let mut deputy = setup.deputy;
        let policy: Box<dyn Policy> = match self {
            Strategy::NoSail => Box::new(NoSailPolicy::default()),
            Strategy::Schedule(s) => {
                let inp = setup.design_input(0.0, &setup.chief, &setup.deputy);
                let sd = sail_drift(
                    setup.env.body.mu,
                    &setup.deputy,
                    &inp.sun_dir,
                    inp.pressure,
                    setup.sail.reflectivity,
                    s,
                );
                raan_drift_predicted_per_rev += sd.raan;
                Box::new(FixedSchedule::new(s.clone()))
            }
            Strategy::Kept => {
                let d = design0
                    .as_ref()
                    .expect("a design exists when there is a sail");
                Box::new(KeptDesign::new(d)?)
            }
            Strategy::Retargeted => {
                let d = design0
                    .as_ref()
                    .expect("a design exists when there is a sail");
                Box::new(RetargetedDesign::new(setup, d))
            }
            Strategy::Maintain(ms) => {
                let lp = ClosedLoop::new(setup, ms)?;
                deputy = lp.start;
                Box::new(lp)
            }
        };
        Ok(Flight {
            design_event: design0.as_ref().map(|d| DesignEvent::of(0.0, d)),
            design: design0,
            policy,
            deputy,
            raan_drift_predicted_per_rev,
        })
    }
}

/// What a policy is built from: the environment, the deputy's sail, and both satellites'
/// osculating elements at t = 0.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Body, Sun, shadow, pressure (the formation's, unprepared).
    pub env: Environment,
    /// The deputy's sail.
    pub sail: SailSpec,
    /// The chief at t = 0.
    pub chief: OrbitElements,
    /// The deputy at t = 0.
    pub deputy: OrbitElements,
}

impl Setup {
    /// The design input at time `t` [s] for the given osculating elements: the Sun's direction
    /// then, and the pressure scaled by (1 AU / d)² with the Sun's distance d.
    pub fn design_input(
        &self,
        t: f64,
        chief: &OrbitElements,
        deputy: &OrbitElements,
    ) -> DesignInput {
        DesignInput::at(&self.env, &self.sail, t, chief, deputy)
    }
}

/// What the simulation flies: the policy, the deputy's initial elements (the closed loop may
/// re-initialise its semi-major axis), and the design and prediction at t = 0.
pub struct Flight {
    /// The policy to ask at each node passage.
    pub policy: Box<dyn Policy>,
    /// The deputy's osculating elements at t = 0 as flown.
    pub deputy: OrbitElements,
    /// The paper's design at t = 0 (None without a sail).
    pub design: Option<DesignReport>,
    /// The design at t = 0 as a [`DesignEvent`].
    pub design_event: Option<DesignEvent>,
    /// The averaged theory's differential node drift per revolution for the profile flown at
    /// t = 0 [rad/rev] (J2 alone without a sail, for the closed loop, or for an infeasible
    /// design).
    pub raan_drift_predicted_per_rev: f64,
}

/// What a policy sees at a node passage of the deputy.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NodeState {
    /// The deputy's time [s].
    pub t: f64,
    /// The deputy's osculating elements now (u is its unwrapped argument of latitude [rad]).
    pub deputy: OrbitElements,
    /// The chief's osculating elements at its node passage nearest the deputy's.
    pub chief: OrbitElements,
    /// The chief's time at that passage [s].
    pub t_chief: f64,
}

/// A controller: asked at each node passage of the deputy (the first time at t = 0) for the
/// profile to fly over the next revolution, in the deputy's osculating u from its node.
pub trait Policy {
    /// The next revolution's profile.
    ///
    /// # Errors
    /// [`ControlError`] when the policy cannot decide (its design, estimate or plan failed).
    fn at_node(&mut self, node: &NodeState) -> Result<&ArcSchedule, ControlError>;

    /// The events recorded so far (taken out): design re-runs and closed-loop plans.
    fn take_events(&mut self) -> Events {
        Events::default()
    }

    /// The next revolution's profile as flown: [`Policy::at_node`]'s arcs, switched
    /// instantly at their edges, unless the policy flies its turns at a finite rate.
    ///
    /// # Errors
    /// As [`Policy::at_node`].
    fn at_node_profile(&mut self, node: &NodeState) -> Result<Profile<'_>, ControlError> {
        self.at_node(node).map(Profile::Arcs)
    }
}

/// The attitude profile the simulation flies over one revolution.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Profile<'a> {
    /// Arcs whose normal jumps at their edges (instantaneous slews).
    Arcs(&'a ArcSchedule),
    /// A profile whose normal turns at a finite rate between held pointings.
    Slewed(&'a SlewedSchedule),
}

/// What a policy recorded over a run.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Events {
    /// Every design re-run after t = 0.
    pub design: Vec<DesignEvent>,
    /// Every plan of the closed loop.
    pub plan: Vec<PlanEvent>,
}

/// One run of the design during a run (at t = 0, and at every deputy node passage when
/// retargeting).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DesignEvent {
    /// Time [s].
    pub t: f64,
    /// Whether the design was feasible (else the sail stayed off that revolution).
    pub feasible: bool,
    /// Required A cos(beta) / m0 [m²/kg].
    pub required_area_to_mass: f64,
    /// Start of the on-arc in the deputy's u [rad].
    pub on_arc_start: f64,
    /// Sun-normal angle [rad].
    pub sun_normal_angle: f64,
}

impl DesignEvent {
    /// The event of design report `d` made at time `t` [s].
    pub fn of(t: f64, d: &DesignReport) -> Self {
        DesignEvent {
            t,
            feasible: d.feasible,
            required_area_to_mass: d.required_area_to_mass,
            on_arc_start: d.on_arc[0],
            sun_normal_angle: d.conditions.sun_normal_angle,
        }
    }
}

/// Errors of the controllers.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ControlError {
    /// The paper's design could not be run.
    #[error(transparent)]
    Design(#[from] DesignError),
    /// The design at t = 0 is infeasible, so the kept design cannot be flown.
    #[error("the design at t = 0 is infeasible ({code}); see the design report's warnings")]
    Infeasible {
        /// The first fatal warning's code.
        code: WarningCode,
    },
    /// A setting the policy needs is missing or out of range.
    #[error("controller setting `{field}` = {value} is invalid: {requirement}")]
    Invalid {
        /// The field.
        field: &'static str,
        /// The value.
        value: f64,
        /// What it must satisfy.
        requirement: &'static str,
    },
    /// The mean-element map refused the elements (closed loop).
    #[error("the closed loop's mean elements: {0}")]
    Mean(#[from] MeanError),
    /// The planner failed (closed loop).
    #[error("the closed loop's planner: {0}")]
    Plan(#[from] PlanError),
}

/// No sail: the empty profile at every node passage.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct NoSailPolicy {
    schedule: ArcSchedule,
}

impl Policy for NoSailPolicy {
    fn at_node(&mut self, _: &NodeState) -> Result<&ArcSchedule, ControlError> {
        Ok(&self.schedule)
    }
}

/// A given profile, the same every revolution.
#[derive(Debug, Clone, PartialEq)]
pub struct FixedSchedule {
    schedule: ArcSchedule,
}

impl FixedSchedule {
    /// Flies `schedule` every revolution.
    pub fn new(schedule: ArcSchedule) -> Self {
        FixedSchedule { schedule }
    }
}

impl Policy for FixedSchedule {
    fn at_node(&mut self, _: &NodeState) -> Result<&ArcSchedule, ControlError> {
        Ok(&self.schedule)
    }
}

/// The paper's design made at t = 0 and kept: its half-orbit every revolution.
#[derive(Debug, Clone, PartialEq)]
pub struct KeptDesign {
    schedule: ArcSchedule,
}

impl KeptDesign {
    /// Keeps the design `d`.
    ///
    /// # Errors
    /// [`ControlError::Infeasible`] with the first fatal warning's code when `d` is infeasible.
    pub fn new(d: &DesignReport) -> Result<Self, ControlError> {
        if !d.feasible {
            let code = d
                .warnings
                .iter()
                .find(|w| w.severity == Severity::Fatal)
                .map_or(WarningCode::Infeasible, |w| w.code);
            return Err(ControlError::Infeasible { code });
        }
        Ok(KeptDesign {
            schedule: d.schedule().unwrap_or_default(),
        })
    }
}

impl Policy for KeptDesign {
    fn at_node(&mut self, _: &NodeState) -> Result<&ArcSchedule, ControlError> {
        Ok(&self.schedule)
    }
}

/// The paper's design re-run at every node passage after the first, from the current
/// osculating elements of both satellites and the current Sun (docs/method.md, sec. 6.6). An
/// infeasible design leaves the sail off for that revolution.
#[derive(Debug, Clone, PartialEq)]
pub struct RetargetedDesign {
    setup: Setup,
    schedule: ArcSchedule,
    started: bool,
    events: Vec<DesignEvent>,
}

impl RetargetedDesign {
    /// Starts from the design `d0` at t = 0.
    pub fn new(setup: &Setup, d0: &DesignReport) -> Self {
        RetargetedDesign {
            setup: *setup,
            schedule: d0.schedule().unwrap_or_default(),
            started: false,
            events: Vec::new(),
        }
    }
}

impl Policy for RetargetedDesign {
    fn at_node(&mut self, node: &NodeState) -> Result<&ArcSchedule, ControlError> {
        if self.started {
            let rep = design(&self.setup.design_input(node.t, &node.chief, &node.deputy))?;
            self.schedule = rep.schedule().unwrap_or_default();
            self.events.push(DesignEvent::of(node.t, &rep));
        }
        self.started = true;
        Ok(&self.schedule)
    }

    fn take_events(&mut self) -> Events {
        Events {
            design: std::mem::take(&mut self.events),
            plan: Vec::new(),
        }
    }
}

/// The closed loop (docs/method.md, sec. 8.2): at every node passage it measures the
/// differential mean state, updates its observer, sets the next revolution's target from the
/// J2 drift, the error against the state at its first node passage and the along-track drift
/// measured since the last passage, and plans the profile on the deputy's osculating orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct ClosedLoop {
    setup: Setup,
    settings: MaintainSettings,
    /// The Sun as the integration sees it (a fixed Sun's direction computed once).
    sun: SunModel,
    limits: SailLimits,
    /// The deputy's initial elements as flown.
    start: OrbitElements,
    /// The differential mean state at the first node passage: what the loop holds.
    design_state: Option<DiffState>,
    /// The along-track separation at the last node passage [m].
    last_along: Option<f64>,
    /// The last plan's along-track displacement within its revolution [m]
    /// ([`crate::control::maintain::along_track_in_revolution`]).
    last_in_revolution: f64,
    observer: Observer,
    schedule: ArcSchedule,
    /// The profile flown at the finite slew rate (None at rate 0).
    slewed: Option<SlewedSchedule>,
    /// The last plan's solver state, where the next plan's solvers start.
    warm: PlanWarm,
    events: Vec<PlanEvent>,
}

impl ClosedLoop {
    /// The deputy the loop starts from: the scenario's or, with
    /// `settings.match_along_track`, the same with its mean semi-major axis re-initialised so
    /// that the mean along-track rates match (the chief's eccentricity the target).
    ///
    /// # Errors
    /// [`ControlError::Mean`] if the mean-element map fails.
    pub(crate) fn start_deputy(
        setup: &Setup,
        settings: &MaintainSettings,
    ) -> Result<OrbitElements, ControlError> {
        Ok(if settings.match_along_track {
            match_along_track_rate(
                &setup.env.body,
                &setup.chief,
                &setup.deputy,
                EccentricityTarget::MatchChief,
            )?
            .deputy
        } else {
            setup.deputy
        })
    }

    /// The loop for `setup` with `settings`; with `settings.match_along_track` the deputy's
    /// mean semi-major axis is re-initialised so that the mean along-track rates match.
    ///
    /// # Errors
    /// [`ControlError::Invalid`] without the sail's actual A/m0; [`ControlError::Mean`] if the
    /// initialisation's mean-element map fails.
    pub fn new(setup: &Setup, settings: &MaintainSettings) -> Result<Self, ControlError> {
        let Some(area_to_mass) = setup.sail.area_to_mass else {
            return Err(ControlError::Invalid {
                field: "sail.area_to_mass",
                value: f64::NAN,
                requirement: "the maintain strategy needs the sail's actual A/m0 [m^2/kg]",
            });
        };
        let start = Self::start_deputy(setup, settings)?;
        Ok(ClosedLoop {
            setup: *setup,
            settings: *settings,
            sun: setup.env.sun.prepared(),
            limits: SailLimits {
                area_to_mass,
                reflectivity: setup.sail.reflectivity,
            },
            start,
            design_state: None,
            last_along: None,
            last_in_revolution: 0.0,
            observer: Observer::default(),
            schedule: ArcSchedule::default(),
            slewed: None,
            warm: PlanWarm::default(),
            events: Vec::new(),
        })
    }

    /// The deputy's initial elements as flown.
    pub fn start(&self) -> OrbitElements {
        self.start
    }
}

impl Policy for ClosedLoop {
    fn at_node(&mut self, node: &NodeState) -> Result<&ArcSchedule, ControlError> {
        let body = self.setup.env.body;
        let ms = &self.settings;
        let (t, c_el, d_el) = (node.t, node.chief, node.deputy);
        let (now, c_mean, d_mean) = measure(&body, &c_el, node.t_chief, &d_el, t)?;
        let design_state = *self.design_state.get_or_insert(now);
        let period = body.period(c_mean.a());
        let j2 = j2_mean_drift(&body, &c_mean, &d_mean, period);
        let s_raw = along_track_at_node(
            body.mu,
            &c_el,
            t - node.t_chief,
            wrap_pi(d_el.raan - c_el.raan),
        );
        let rate = self.last_along.map(|p| s_raw - p);
        self.last_along = Some(s_raw);
        self.observer.measure(ms.observer_gain, &now.elements);
        let mut goal = target(ms, &j2, &now, &design_state, rate);
        // The planner's a row counts the plan's along-track displacement within its own
        // revolution, D, as w D / (3 pi) of a (its drift recurs while the profile does): the
        // change of the along-track rate the loop asks for is then -3 pi da + w (D - D_last),
        // the last plan's D being part of the rate just measured.
        let weight = if ms.max_slew_rate > 0.0 {
            0.0
        } else {
            ms.along_track_weight
        };
        if rate.is_some() {
            goal[2] -= weight * self.last_in_revolution / (3.0 * PI);
        }
        for (g, d) in goal.iter_mut().zip(self.observer.estimate) {
            *g -= d;
        }
        let inp = self.setup.design_input(t, &c_el, &d_el);
        let rates = MeanRates::of(&body, &d_mean);
        let orbit = OrbitPath {
            mean: d_mean,
            raan_rate: rates.raan / rates.arg_lat,
            body: Some(&body),
            along_track_weight: weight,
            short_period: None,
        }
        // The map along the revolution fitted once (the planner evaluates it at some
        // hundreds of points).
        .with_fit();
        let sun_path = SunPath {
            start: inp.sun_dir,
            end: self.sun.direction(t + period),
        };
        let p = crate::control::slew::plan_revolution(
            &body,
            ms.max_slew_rate,
            rates.arg_lat,
            &mut self.slewed,
            &orbit,
            &sun_path,
            inp.pressure,
            self.setup.env.shadow,
            &self.limits,
            &goal,
            &ms.planner,
            &mut self.warm,
        )?;
        let in_rev = crate::control::maintain::along_track_in_revolution(
            body.mu,
            &orbit,
            &sun_path,
            inp.pressure,
            self.limits.reflectivity,
            &p.schedule,
        );
        self.last_in_revolution = in_rev;
        // What the plan does to the mean a itself (its a row less the along-track term).
        let mut achieved = p.achieved;
        achieved[2] += weight * in_rev / (3.0 * PI);
        self.observer.predict(&now.elements, &j2, &achieved);
        let normal = Vector3::new(
            d_el.raan.sin() * d_el.inc.sin(),
            -d_el.raan.cos() * d_el.inc.sin(),
            d_el.inc.cos(),
        );
        let mut error = now;
        for (x, d) in error.elements.iter_mut().zip(design_state.elements) {
            *x -= d;
        }
        error.along_track -= design_state.along_track;
        // Arc edges from the planner's mean u to the osculating u the integration switches on
        // (this revolution starts at the osculating node, u = 0).
        self.schedule = osculating_schedule(&body, &d_mean, &p.schedule);
        self.events.push(PlanEvent {
            t,
            error,
            target: goal,
            achieved: p.achieved,
            residual_m: p.residual_m,
            duty: p.duty,
            mean_effective_area_to_mass: p.mean_effective_area_to_mass,
            required_area_to_mass: p.required_area_to_mass,
            shadow_fraction: p.shadow_fraction,
            slew: p.slew,
            sun_normal_angle: normal.dot(&inp.sun_dir).clamp(-1.0, 1.0).acos(),
            limits: p.limits,
            arcs: self.schedule.arcs().to_vec(),
            along_track_in_revolution: in_rev,
            observer_estimate: self.observer.estimate,
        });
        Ok(&self.schedule)
    }

    fn take_events(&mut self) -> Events {
        Events {
            design: Vec::new(),
            plan: std::mem::take(&mut self.events),
        }
    }

    fn at_node_profile(&mut self, node: &NodeState) -> Result<Profile<'_>, ControlError> {
        self.at_node(node)?;
        Ok(match &self.slewed {
            Some(p) => Profile::Slewed(p),
            None => Profile::Arcs(&self.schedule),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::design::{inc_from_13b, raan_from_13a};
    use crate::environment::body::OBLIQUITY_PAPER;
    use crate::environment::sun::{MEAN_SOLAR_RATE, direction_from_longitude};
    use std::f64::consts::PI;

    const DEG: f64 = PI / 180.0;

    /// A deputy plane meeting (13a-b) for the Sun at ecliptic longitude 60 deg (S along its
    /// normal), radius 7400 km, and a chief 0.1 deg less inclined, both at their nodes; the
    /// paper's black sail sized by the design.
    fn setup(sun: SunModel) -> Setup {
        let th = 60.0 * DEG;
        let raan = raan_from_13a(th, OBLIQUITY_PAPER)[0];
        let inc = inc_from_13b(th, OBLIQUITY_PAPER, raan);
        let mut env = Environment::paper(th);
        env.sun = sun;
        Setup {
            env,
            sail: SailSpec::default(),
            chief: OrbitElements::circular(raan, inc - 0.1 * DEG, 7.4e6, 0.0).unwrap(),
            deputy: OrbitElements::circular(raan, inc, 7.4e6, 0.0).unwrap(),
        }
    }

    fn fixed_sun() -> SunModel {
        SunModel::paper(60.0 * DEG)
    }

    fn node(s: &Setup, t: f64, u: f64) -> NodeState {
        NodeState {
            t,
            deputy: OrbitElements { u, ..s.deputy },
            chief: OrbitElements { u, ..s.chief },
            t_chief: t,
        }
    }

    /// The paper's design at t = 0 (eqs. 8-13).
    fn design0(s: &Setup) -> DesignReport {
        design(&s.design_input(0.0, &s.chief, &s.deputy)).unwrap()
    }

    #[test]
    fn no_sail_flies_nothing() {
        let s = setup(fixed_sun());
        let mut p = NoSailPolicy::default();
        assert!(p.at_node(&node(&s, 0.0, 0.0)).unwrap().arcs().is_empty());
        assert!(
            p.at_node(&node(&s, 1e5, 2.0 * PI))
                .unwrap()
                .arcs()
                .is_empty()
        );
    }

    #[test]
    fn a_fixed_schedule_is_flown_unchanged() {
        let s = setup(fixed_sun());
        let given = ArcSchedule::half_orbit(1.0, 3.0).unwrap();
        let mut p = FixedSchedule::new(given.clone());
        for k in 0..3 {
            let t = f64::from(k) * 6000.0;
            assert_eq!(
                p.at_node(&node(&s, t, 2.0 * PI * f64::from(k))).unwrap(),
                &given
            );
        }
    }

    #[test]
    fn a_kept_design_returns_the_same_half_orbit_at_every_node() {
        let s = setup(fixed_sun());
        let d = design0(&s);
        let mut p = KeptDesign::new(&d).unwrap();
        for k in 0..4 {
            let t = f64::from(k) * 6300.0;
            let sched = p
                .at_node(&node(&s, t, 2.0 * PI * f64::from(k)))
                .unwrap()
                .clone();
            let arcs = sched.arcs();
            // The paper's sign rule puts the sail on a half-orbit, [0, pi] or [pi, 2 pi].
            assert_eq!(arcs.len(), 1);
            assert!((arcs[0].u_end - arcs[0].u_start - PI).abs() < 1e-12);
            assert!(arcs[0].u_start == 0.0 || arcs[0].u_start == PI);
            assert_eq!(arcs[0].area_to_mass, d.required_area_to_mass);
        }
    }

    #[test]
    fn a_kept_design_refuses_an_infeasible_design_with_its_code() {
        // A sail half the required size cannot fly the design.
        let mut s = setup(fixed_sun());
        s.sail.area_to_mass = Some(0.5 * design0(&s).required_area_to_mass);
        let err = KeptDesign::new(&design0(&s)).unwrap_err();
        assert_eq!(
            err,
            ControlError::Infeasible {
                code: WarningCode::SailTooSmall
            }
        );
    }

    #[test]
    fn retargeting_follows_a_moving_sun() {
        let s = setup(SunModel::MeanMotion {
            longitude0: 60.0 * DEG,
            rate: MEAN_SOLAR_RATE,
            obliquity: OBLIQUITY_PAPER,
        });
        let d0 = design0(&s);
        let mut p = RetargetedDesign::new(&s, &d0);
        // The first node passage (t = 0) flies the design at t = 0 without re-running it.
        let first = p.at_node(&node(&s, 0.0, 0.0)).unwrap().clone();
        assert_eq!(Some(first), d0.schedule());
        assert!(p.take_events().design.is_empty());
        // Ten days on, with the same planes, the Sun has moved by ten days of its mean rate:
        // the re-run sees it off the normal by that angle (the plane's normal is fixed, S turns
        // in the ecliptic), and sizes the sail for the new geometry.
        let t = 10.0 * 86_400.0;
        p.at_node(&node(&s, t, 2.0 * PI)).unwrap();
        let events = p.take_events().design;
        assert_eq!(events.len(), 1);
        let n = Vector3::new(
            s.deputy.raan.sin() * s.deputy.inc.sin(),
            -s.deputy.raan.cos() * s.deputy.inc.sin(),
            s.deputy.inc.cos(),
        );
        let sun_then = direction_from_longitude(60.0 * DEG + MEAN_SOLAR_RATE * t, OBLIQUITY_PAPER);
        let expected = n.dot(&sun_then).clamp(-1.0, 1.0).acos();
        assert!((events[0].t - t).abs() == 0.0);
        assert!((events[0].sun_normal_angle - expected).abs() < 1e-12);
        assert!(
            events[0]
                .sun_normal_angle
                .min(PI - events[0].sun_normal_angle)
                > 5.0 * DEG
        );
        // A smaller normal component of S needs a larger sail (A cos(beta) ~ 1 / D, sec. 5).
        let d_now = n.dot(&sun_then).abs();
        let d_then = n
            .dot(&direction_from_longitude(60.0 * DEG, OBLIQUITY_PAPER))
            .abs();
        let ratio = events[0].required_area_to_mass / d0.required_area_to_mass;
        assert!((ratio - d_then / d_now).abs() < 1e-9 * ratio, "{ratio}");
    }

    #[test]
    fn the_closed_loop_needs_the_sail_s_size() {
        let s = setup(fixed_sun());
        let err = ClosedLoop::new(&s, &MaintainSettings::default()).unwrap_err();
        assert!(matches!(
            err,
            ControlError::Invalid {
                field: "sail.area_to_mass",
                ..
            }
        ));
    }

    #[test]
    fn the_closed_loop_s_first_plan_at_the_paper_s_instant_is_the_half_orbit() {
        // With S along the deputy's normal and a sail of exactly the design's size, the only
        // profile that cancels the differential node drift is the design's half-orbit (sec. 5).
        // The design is the averaged model's, so the planner's a row is the averaged change of
        // a here (weight 0): counting the half-orbit's along-track displacement within the
        // revolution as well, the loop trades 0.3% of the first bin of this exactly sized
        // sail for it.
        let mut s = setup(fixed_sun());
        let d0 = design0(&s);
        s.sail.area_to_mass = Some(d0.required_area_to_mass);
        let settings = MaintainSettings {
            match_along_track: false,
            along_track_weight: 0.0,
            ..MaintainSettings::default()
        };
        let mut p = ClosedLoop::new(&s, &settings).unwrap();
        assert_eq!(p.start(), s.deputy);
        let sched = p.at_node(&node(&s, 0.0, 0.0)).unwrap().clone();
        let mut arcs = sched.arcs().to_vec();
        arcs.sort_by(|a, b| (b.u_end - b.u_start).total_cmp(&(a.u_end - a.u_start)));
        // The edges move from mean to osculating u by J2 short-period terms (~1e-3 rad), and
        // the target is the mean elements' drift, not the osculating one the design matches:
        // the longest arc is the half-orbit, and whatever else the plan flies is a sliver.
        assert!((arcs[0].u_start - d0.on_arc[0]).abs() < 0.02, "{arcs:?}");
        assert!((arcs[0].u_end - d0.on_arc[1]).abs() < 0.02, "{arcs:?}");
        let rest: f64 = arcs[1..].iter().map(|a| a.u_end - a.u_start).sum();
        assert!(rest < 0.01, "{arcs:?}");
        let events = p.take_events().plan;
        assert_eq!(events.len(), 1);
        assert!((events[0].duty - 0.5).abs() < 0.01, "{}", events[0].duty);
        assert!(
            events[0]
                .sun_normal_angle
                .min(PI - events[0].sun_normal_angle)
                < 1e-9
        );
    }
}
