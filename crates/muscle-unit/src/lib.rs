//! One musculotendon unit as the FMUs advance it: the inputs with their hold within a
//! communication step, the state (muscle length LM with the elastic tendon, and the
//! activation a with first-order activation dynamics), one step of the stiff solver,
//! and the outputs. The HillMuscle FMU is one unit; the muscle-set FMU is many. No FMI
//! here: the FMUs bind their variables to these fields in their tables.
//!
//! Input hold (docs/model.md §3): during a step from t_k, `L(t) = totalLength +
//! totalLengthRate (t - t_k)`, the activation input (mode none) or the excitation
//! (mode firstOrder) is constant; after the step `totalLength` reads back as the
//! extrapolated `L(t_k + h)` until the master sets it again.
#![forbid(unsafe_code)]

// The generated binding names the unit's enumerations as `muscle_unit::...`.
extern crate self as muscle_unit;

use fmu_export::{Causality, VariableInfo};
use hill_physics::{
    check_param, clutch_force_cubic, equilibrium_muscle_length, force_length, rigid_regions_at,
    rigid_state_at, tendon_force, tendon_length_at_force, tendon_stiffness, Evolution, Kernel,
    MuscleState, ParamError, Params, Regions, LENGTH_LIMIT, PARAM_NAMES,
};
use stiff_ode::Integration;
use stiff_ode::{integrate, OdeSystem, Options, SolverError, SolverState, Stats};

mod activation;
pub mod batch;
mod exchange;
/// The unit's variable table (crates/muscle-unit/unit.toml), generated: local value
/// references (`table::vr`), the rows (`table::VARIABLES`) and `UnitBinding for Unit`.
pub mod table {
    use crate::Unit;
    include!(concat!(env!("OUT_DIR"), "/unit_binding.rs"));
}
mod ode;

pub use activation::{activation_rate, activation_rate_du, ActivationParams};
pub use exchange::{Known, Unknown};
pub use hill_physics::ForceVelocityLaw;
use ode::{ActivationOde, ElasticActivationOde, ElasticOde, Fibre, LengthRamp, Scalar};

/// Declares an FMI enumeration of the unit: the enum (items with their FMI values, the
/// first item the default), `from_i64` and `value`.
macro_rules! fmi_enum {
    (
        $(#[$meta:meta])*
        $t:ident {
            $(#[$dmeta:meta])* $default:ident = $dv:literal,
            $($(#[$imeta:meta])* $item:ident = $v:literal,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
        pub enum $t {
            $(#[$dmeta])*
            #[default]
            $default = $dv,
            $($(#[$imeta])* $item = $v,)*
        }

        impl $t {
            /// The item of an FMI value, if it is one.
            pub const fn from_i64(v: i64) -> Option<Self> {
                match v {
                    $dv => Some(Self::$default),
                    $($v => Some(Self::$item),)*
                    _ => None,
                }
            }
            /// The FMI value of the item.
            pub const fn value(self) -> i64 {
                self as i64
            }
        }
    };
}

fmi_enum! {
    /// Which tendon law is in force (`tendonModel`).
    Tendon {
        /// LM follows the evolution law (3.38).
        Elastic = 1,
        /// LT = LTs, dLT/dt = 0 (the classical assumption).
        Rigid = 2,
    }
}

fmi_enum! {
    /// Where the activation comes from (`activationDynamics`).
    ActivationDynamics {
        /// The `activation` input is the activation.
        None = 1,
        /// da/dt from the `excitation` input (Thelen 2003 / Winters 1995).
        FirstOrder = 2,
    }
}

fmi_enum! {
    /// How the initial state is found (`initialization`).
    Initialization {
        /// LM from the static equilibrium of the inputs (dLM/dt = 0).
        StaticEquilibrium = 1,
        /// LM = L - LT(FT) for the given `initialTendonForce` (the thesis' curl runs).
        TendonForce = 2,
    }
}

fmi_enum! {
    /// The length of the rigid tendon (`rigidTendonLength`, rigid mode only).
    RigidTendonLength {
        /// LT = LTs, the classical assumption.
        Slack = 1,
        /// LT = the tendon length at initialisation (loaded), held from then on.
        InitialLoaded = 2,
    }
}

fmi_enum! {
    /// The clutch force law (`clutchLaw`), thesis (3.26) or (3.27); the evolution law is
    /// the same for both (docs/clutch-law.md), only FM and FD differ.
    ClutchLaw {
        /// FM = kappa (dLM/dt + vmax) (3.26).
        Linear = 1,
        /// FM = kappa (dLM/dt + vmax)^3 (3.27).
        Cubic = 2,
    }
}

/// Why a step could not be taken (the unit is then unchanged).
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The length input would leave |L| <= LENGTH_LIMIT within the step.
    Length { l_end: f64 },
    /// The integrator failed.
    Integration(SolverError),
    /// The path became shorter than the fibre's projection (the tendon would have a
    /// negative length): docs/force-velocity.md, "Geometry".
    Geometry(String),
}

/// One step's integration from `t` to `t + h` from `y`: the statistics and the new state.
fn solve<const N: usize, S: OdeSystem<N>>(
    sys: &mut S,
    solver: &mut SolverState,
    opts: &Options<N>,
    t: f64,
    h: f64,
    mut y: [f64; N],
) -> Result<(Stats, [f64; N]), StepError> {
    let s = integrate(sys, solver, opts, t, t + h, &mut y).map_err(StepError::Integration)?;
    Ok((s, y))
}

/// The inputs' hold over one step: L(t) = l_start + l_dot (t - t0), ending at l_end.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct StepPlan {
    pub l_start: f64,
    pub l_dot: f64,
    pub l_end: f64,
}

/// One musculotendon unit: plain data, so `Clone` is a snapshot.
#[derive(Debug, Clone, Default)]
pub struct Unit {
    pub params: Params,
    /// Precomputed constants of `params` ([`Unit::refresh`] after a change).
    pub kernel: Kernel,
    pub tendon: Tendon,
    pub activation: ActivationParams,
    pub init: Initialization,
    /// `initialTendonForce` [N] (used when `init` is TendonForce).
    pub initial_ft: f64,
    pub rigid_length: RigidTendonLength,
    pub clutch: ClutchLaw,
    /// The rigid tendon's length (rigid mode): LTs, or the loaded length at
    /// initialisation ([`RigidTendonLength`]).
    pub lt_rigid: f64,
    /// Inputs at the current communication point.
    pub l: f64,
    pub l_dot: f64,
    /// The `activation` input (used when `activation.mode` is None).
    pub a_input: f64,
    /// The `excitation` input (used when `activation.mode` is FirstOrder).
    pub u: f64,
    /// Where dL/dt comes from (docs/model.md §1 "Rigid-tendon mode"): `totalLengthRate`
    /// or an FMI 2 input derivative was set (true), or the master only ever set
    /// `totalLength` (false): then rigid mode takes the backward difference of
    /// `totalLength` between communication points and elastic mode holds L constant
    /// within a step (zero-order hold).
    pub rate_given: bool,
    /// L at the start of the last step and that step's length (for the backward
    /// difference when `rate_given` is false); h_last = 0 before the first step, < 0
    /// (minus the step's length) after a step until the master sets `totalLength` again
    /// ([`Unit::length_set`]): then there is no new value to difference.
    pub l_step_start: f64,
    pub h_last: f64,
    /// Muscle length state (elastic tendon).
    pub lm: f64,
    /// Activation state (first-order activation dynamics).
    pub act: f64,
    pub initialized: bool,
    pub integration: Integration,
    /// Outputs and locals (recomputed by [`Unit::update_outputs`]).
    pub out: MuscleState,
    /// The activation in force (`muscleActivation`).
    pub out_activation: f64,
    /// da/dt of the activation state (`activationRate`; 0 without activation dynamics).
    pub out_activation_rate: f64,
    /// Used through Model Exchange (docs/model-exchange.md): the inputs are as set
    /// (no hold, dL/dt is `l_dot`), and with the rigid tendon LM is a state too,
    /// moving at dL/dt. Not part of the FMU state: the FMU layer sets it.
    pub me: bool,
    /// `minimumFiberLength` of `params` (refreshed with the kernel).
    pub lm_min: f64,
    /// A regularised region has been reported (a log warning) and not yet left.
    pub warned: bool,
}

/// The fields of a [`Unit`] a step can change ([`Unit::step`], [`Unit::step_with`],
/// the outputs after it, a set's region report): what a set's failed step restores,
/// 248 of the unit's 696 bytes (docs/batched.md). Tested against the whole unit by
/// crates/muscle-unit/tests/batch.rs::step_fields_undo_a_step.
#[derive(Debug, Clone, Copy, Default)]
pub struct StepFields {
    lm: f64,
    act: f64,
    integration: Integration,
    l: f64,
    l_step_start: f64,
    h_last: f64,
    out: MuscleState,
    out_activation: f64,
    out_activation_rate: f64,
    lm_min: f64,
    warned: bool,
}

impl Unit {
    /// The fields a step can change, to undo it with [`Unit::restore_step_fields`].
    pub fn step_fields(&self) -> StepFields {
        StepFields {
            lm: self.lm,
            act: self.act,
            integration: self.integration,
            l: self.l,
            l_step_start: self.l_step_start,
            h_last: self.h_last,
            out: self.out,
            out_activation: self.out_activation,
            out_activation_rate: self.out_activation_rate,
            lm_min: self.lm_min,
            warned: self.warned,
        }
    }

    /// The unit as it was when `s` was taken, if only steps came in between.
    pub fn restore_step_fields(&mut self, s: &StepFields) {
        self.lm = s.lm;
        self.act = s.act;
        self.integration = s.integration;
        self.l = s.l;
        self.l_step_start = s.l_step_start;
        self.h_last = s.h_last;
        self.out = s.out;
        self.out_activation = s.out_activation;
        self.out_activation_rate = s.out_activation_rate;
        self.lm_min = s.lm_min;
        self.warned = s.warned;
    }

    /// Recomputes what depends on the parameters only.
    pub fn refresh(&mut self) {
        self.kernel = Kernel::new(&self.params);
    }

    /// Checks beyond the table of a value about to be set for the unit's variable `var`
    /// (HillMuscle's, or a set muscle's row): a parameter by the physics' rules
    /// ([`check_param`]), and after initialisation a `totalLength` the fibre can follow
    /// (docs/force-velocity.md, "Geometry"). Changes nothing. By local value reference
    /// first: totalLength is set every step, and the other inputs need no check.
    pub fn check_set(&self, var: &VariableInfo, value: f64) -> Result<(), String> {
        match var.value_reference {
            table::vr::TOTAL_LENGTH => {
                // Model Exchange: the importer's integrator owns LM and probes states,
                // so neither a state nor totalLength is refused for the geometry there
                // (docs/model.md §6)
                match (self.initialized && !self.me).then(|| self.path_problem(value)) {
                    Some(Some(why)) => Err(why),
                    _ => Ok(()),
                }
            }
            _ if var.causality == Causality::Parameter && PARAM_NAMES.contains(&var.name) => {
                check_param(var.name, value).map_err(|e| e.reason.to_string())
            }
            _ => Ok(()),
        }
    }

    /// After a value of the unit's variable of local value reference `local` (of
    /// `causality`) was put in: the rate given, the fibre carried along, or the derived
    /// constants of a parameter refreshed.
    pub fn after_set(&mut self, local: u32, causality: Causality) {
        match local {
            table::vr::TOTAL_LENGTH_RATE => self.rate_given = true,
            table::vr::TOTAL_LENGTH => self.length_set(),
            _ if causality == Causality::Parameter => self.refresh(),
            _ => {}
        }
    }

    /// The shortest total length the unit can follow now. Co-Simulation: the shortest
    /// fibre's projection (a path shorter than the fibre's projection carries the fibre
    /// along with a tendon of length 0, [`Unit::carry_fiber`], down to
    /// `minimumFiberLength`); Model Exchange: the state's projection LM cos(alpha) (the
    /// importer's integrator owns the state, the FMU cannot move it).
    pub fn shortest_path(&self) -> f64 {
        let geo = self.kernel.geometry();
        if self.me {
            geo.at(self.lm).proj
        } else {
            self.kernel.min_projection()
        }
    }

    /// Co-Simulation: a path shorter than the fibre's projection carries the fibre
    /// along (docs/force-velocity.md, "Geometry"): a fully slack musculotendon, the
    /// tendon at length 0 and LM cos(alpha) = L. No-op otherwise (and in Model Exchange
    /// or rigid mode, where LM follows L anyway).
    /// The master set `totalLength` (Co-Simulation): a new value for the rate estimate
    /// ([`Unit::input_rate`]), and the fibre carried along where the path is shorter.
    pub fn length_set(&mut self) {
        self.h_last = self.h_last.abs();
        self.carry_fiber();
    }

    pub fn carry_fiber(&mut self) {
        if self.me || !self.initialized || self.tendon == Tendon::Rigid {
            return;
        }
        let geo = self.kernel.geometry();
        if geo.at(self.lm).proj > self.l {
            self.lm = geo.fiber_of_projection(self.l).0;
        }
    }

    /// Why the path length `l` cannot be followed now, if it cannot.
    pub fn path_problem(&self, l: f64) -> Option<String> {
        let shortest = self.shortest_path();
        (l < shortest).then(|| {
            format!(
                "totalLength = {l} m is shorter than the unit can follow: the tendon would have a negative length; the shortest feasible length now is {shortest} m (minimumFiberLength = {} m)",
                self.kernel.geometry().lm_min
            )
        })
    }

    /// Absolute error allowed on LM per step. FT's sensitivity to LM is the tendon
    /// stiffness (~1e6 N/m at F0), so an error budget relative to LMopt would allow
    /// ~1e-3 F0 of force error at rtol 1e-6; the budget is instead rtol F0 of tendon
    /// force at F0: the tendon's stretch at F0, LT0 - LTs, divided by its stiffness
    /// there in F0 / (LT0 - LTs) (docs/solver.md, "tolerance scaling").
    pub fn lm_tolerance(&self, rtol: f64) -> f64 {
        rtol * (self.params.lt0() - self.params.lts) / self.kernel.tendon_slope_at_f0()
    }

    /// The first step of a run (Co-Simulation) in which no master has set
    /// `totalLengthRate`: from here on the rate is estimated ([`Unit::input_rate`]).
    pub fn starts_estimating_rate(&self) -> bool {
        !self.me && !self.rate_given && self.h_last == 0.0
    }

    /// The message logged once when the rate is estimated.
    pub const RATE_ESTIMATE_NOTE: &'static str = "totalLengthRate has not been set: dL/dt is estimated from successive totalLength values, (L_k - L_(k-1))/h (error O(h^2 d2L/dt2) in L); set totalLengthRate (or an FMI 2 input derivative) for the exact rate, it is used from the first set on";

    /// dL/dt of the inputs (docs/model.md §1, "Rigid-tendon mode"): `totalLengthRate` (or
    /// an FMI 2 input derivative) once a master set it; else estimated causally from the
    /// last two `totalLength` values, (L_k - L_(k-1)) / h (right after a step, before
    /// the master sets the next value: the rate the step extrapolated with), 0 before
    /// the first step. The rigid force law uses it, and the elastic step extrapolates L
    /// with it (first-order hold; [`Unit::step`] holds L when no new value was set): its
    /// error against the exact rate is O(h^2 d2L/dt2) in L (docs/fmi.md, "Masters that give
    /// only totalLength").
    pub fn input_rate(&self) -> f64 {
        if self.rate_given {
            self.l_dot
        } else if self.h_last != 0.0 {
            (self.l - self.l_step_start) / self.h_last.abs()
        } else {
            0.0
        }
    }

    /// The activation in force now: the input, or the state (its steady state u before
    /// initialisation).
    pub fn current_activation(&self) -> f64 {
        match self.activation.mode {
            ActivationDynamics::None => self.a_input,
            ActivationDynamics::FirstOrder if self.initialized => self.act,
            ActivationDynamics::FirstOrder => self.u,
        }
    }

    /// The muscle length in force now: the state after initialisation, before it the
    /// static equilibrium of the current inputs (elastic) or L - LT (rigid).
    pub fn current_lm(&self) -> f64 {
        if self.initialized {
            self.lm
        } else if self.tendon == Tendon::Rigid {
            self.fiber_of_projection(self.l - self.rigid_tendon_length())
        } else {
            self.initial_lm().unwrap_or(f64::NAN)
        }
    }

    /// The fibre length whose projection LM cos(alpha) is `proj` (`proj` itself without
    /// pennation; held at `minimumFiberLength` below the shortest fibre's projection).
    fn fiber_of_projection(&self, proj: f64) -> f64 {
        self.kernel.geometry().fiber_of_projection(proj).0
    }

    /// LM at initialisation: the static equilibrium, or L - LT(FT given).
    fn initial_lm(&self) -> Result<f64, InitError> {
        let a = match self.activation.mode {
            ActivationDynamics::None => self.a_input,
            ActivationDynamics::FirstOrder => self.u,
        };
        let lm = match self.init {
            Initialization::StaticEquilibrium => equilibrium_muscle_length(&self.params, self.l, a),
            Initialization::TendonForce => {
                let lt = tendon_length_at_force(&self.params, self.initial_ft);
                let lm = if self.params.penn0 == 0.0 {
                    self.l - lt
                } else {
                    self.fiber_of_projection(self.l - lt)
                };
                if lm.is_nan() || lm <= 0.0 {
                    // the tendon alone would be longer than L at that force
                    return Err(InitError::TendonForce {
                        ft: self.initial_ft,
                        max: tendon_force(&self.params, self.l),
                        l: self.l,
                    });
                }
                lm
            }
        };
        if lm.is_finite() {
            // With law 2 or pennation a fibre shorter than minimumFiberLength sits there,
            // the tendon slack; the thesis' configuration (law 1, alpha0 = 0) keeps the
            // thesis' equilibrium unless it is not a length (LM <= 0: L <= LTs).
            let thesis = self.params.law == ForceVelocityLaw::Thesis && self.params.penn0 == 0.0;
            let lm_min = self.kernel.geometry().lm_min;
            Ok(if thesis && lm > 0.0 {
                lm
            } else {
                lm.max(lm_min)
            })
        } else {
            Err(InitError::NoEquilibrium { l: self.l, a })
        }
    }

    /// The rigid tendon's length in force now.
    pub fn rigid_tendon_length(&self) -> f64 {
        match self.rigid_length {
            RigidTendonLength::Slack => self.params.lts,
            RigidTendonLength::InitialLoaded if self.initialized => self.lt_rigid,
            RigidTendonLength::InitialLoaded => {
                let lm = self.initial_lm().unwrap_or(f64::NAN);
                self.l - self.kernel.geometry().at(lm).proj
            }
        }
    }

    pub fn update_outputs(&mut self) {
        self.update_outputs_from(None);
    }

    /// [`Unit::update_outputs`], with the elastic tendon from `e` if given: the
    /// evolution law evaluated at (the current LM, L, activation), e.g. by a chunk's
    /// lanes at the end of a step (the same values bit for bit).
    pub(crate) fn update_outputs_from(&mut self, e: Option<&Evolution>) {
        self.lm_min = self.kernel.geometry().lm_min;
        let a = self.current_activation();
        self.out_activation = a;
        self.out_activation_rate = self.activation_rate_now();
        self.out = match self.tendon {
            Tendon::Elastic => match e {
                Some(e) => self.kernel.state_from(&self.params, e, self.l_dot),
                None => self.kernel.elastic_state(
                    &self.params,
                    self.current_lm(),
                    self.l,
                    self.l_dot,
                    a,
                ),
            },
            // Model Exchange: LM is the state, LT = L - LM, the fibre moves at dL/dt.
            Tendon::Rigid if self.me => rigid_state_at(
                &self.params,
                self.l - self.kernel.geometry().at(self.current_lm()).proj,
                self.l,
                self.l_dot,
                a,
            ),
            Tendon::Rigid => rigid_state_at(
                &self.params,
                self.rigid_tendon_length(),
                self.l,
                self.input_rate(),
                a,
            ),
        };
        if self.clutch == ClutchLaw::Cubic {
            let o = &mut self.out;
            o.fm = clutch_force_cubic(&self.params, force_length(&self.params, o.lm), a, o.lm_dot);
            o.fd = o.ft - o.fpe - o.fm;
        }
        // Model Exchange: the importer's trial state may put the fibre's projection beyond
        // the path (LM cos(alpha) > L); a tendon cannot be compressed, so it is reported
        // slack at length 0 (its force is 0 there anyway: LT < LTs), never negative
        // (docs/model.md §6). Co-Simulation never gets here: it carries the fibre along.
        if self.out.lt < 0.0 {
            self.out.lt = 0.0;
        }
    }

    /// Warnings about the options in force, logged at initialisation: the cubic clutch
    /// law (3.27) breaks the thesis' own condition zeta > 0 (3.30) for fL a >= 0.77 and
    /// the dissipation inequality (3.24) for fL a > 0.82 in fast shortening
    /// (docs/clutch-law.md).
    pub fn option_warning(&self) -> Option<&'static str> {
        (self.clutch == ClutchLaw::Cubic).then_some(
            "clutchLaw = cubic (3.27): the thesis' condition zeta > 0 (3.30) fails for fL a >= 0.77 and the dissipation D (3.24) is negative for fL a > 0.82 in fast shortening (docs/clutch-law.md)",
        )
    }

    /// The regularised regions the unit is in now (docs/regularisation.md).
    pub fn regions(&self) -> Regions {
        let a = self.current_activation();
        match self.tendon {
            Tendon::Elastic => {
                self.kernel
                    .elastic_regions(&self.params, self.current_lm(), self.l, a)
            }
            Tendon::Rigid => rigid_regions_at(
                &self.params,
                self.rigid_tendon_length(),
                self.l,
                self.input_rate(),
                a,
            ),
        }
    }

    /// The consistent initial state: a = u (steady state) with activation dynamics,
    /// LM the static equilibrium of the inputs. Unchanged on error.
    pub fn initialize(&mut self) -> Result<(), InitError> {
        self.params.validate().map_err(InitError::Parameter)?;
        let lm = self.initial_lm()?;
        self.act = self.u;
        self.lm = lm;
        self.lt_rigid = match self.rigid_length {
            RigidTendonLength::Slack => self.params.lts,
            RigidTendonLength::InitialLoaded => self.l - self.kernel.geometry().at(lm).proj,
        };
        if self.tendon == Tendon::Rigid {
            // the rigid fibre's length (Model Exchange integrates it at dL/dt)
            self.lm = self
                .kernel
                .geometry()
                .fiber_of_projection(self.l - self.lt_rigid)
                .0;
        }
        let proj = self.kernel.geometry().at(self.lm).proj;
        if self.l < proj || self.l.is_nan() {
            return Err(InitError::Geometry {
                l: self.l,
                shortest: self.kernel.geometry().min_projection(),
            });
        }
        self.initialized = true;
        self.integration.solver = Default::default();
        self.l_step_start = self.l;
        self.h_last = 0.0;
        Ok(())
    }

    /// Advances from `t` to `t + h`; `rtol` is the tolerance in force. Integrates when
    /// there is a state (elastic tendon, or activation dynamics). On `Err` the unit
    /// may be partly updated: the caller restores its snapshot (the FMU layer does).
    pub fn step(&mut self, t: f64, h: f64, rtol: f64) -> Result<bool, StepError> {
        let plan = self.plan(h)?;
        let (l_start, l_dot) = (plan.l_start, plan.l_dot);
        let mut solver = self.integration.solver;
        let fibre = Fibre {
            k: self.kernel,
            l: LengthRamp {
                t0: t,
                l0: l_start,
                l_dot,
            },
        };
        let stats = match (self.tendon, self.activation.mode) {
            (Tendon::Elastic, ActivationDynamics::None) => {
                let opts = Options::new(0.0, self.lm_tolerance(rtol));
                let mut sys = Scalar(ElasticOde {
                    fibre,
                    a: self.a_input,
                });
                let (s, y) = solve(&mut sys, &mut solver, &opts, t, h, [self.lm])?;
                self.lm = y[0];
                Some(s)
            }
            (Tendon::Elastic, ActivationDynamics::FirstOrder) => {
                // One error budget for the pair, scaled per component: LM by the
                // tendon stretch at F0 (as above), a by 1 (it lives in [0, 1]).
                let scale = self.lm_tolerance(1.0);
                let opts = Options::new(0.0, rtol);
                let mut sys = ElasticActivationOde {
                    fibre,
                    act: self.activation,
                    u: self.u,
                    scale,
                };
                let (s, y) = solve(
                    &mut sys,
                    &mut solver,
                    &opts,
                    t,
                    h,
                    [self.lm / scale, self.act],
                )?;
                self.lm = y[0] * scale;
                self.act = y[1];
                Some(s)
            }
            (Tendon::Rigid, ActivationDynamics::FirstOrder) => {
                let opts = Options::new(0.0, rtol);
                let mut sys = Scalar(ActivationOde {
                    act: self.activation,
                    u: self.u,
                });
                let (s, y) = solve(&mut sys, &mut solver, &opts, t, h, [self.act])?;
                self.act = y[0];
                Some(s)
            }
            (Tendon::Rigid, ActivationDynamics::None) => None,
        };
        if let Some(s) = stats {
            self.integration.record(solver, s);
        }
        self.finish(plan, h)?;
        Ok(stats.is_some())
    }

    /// The inputs' hold over a step of length `h` (docs/model.md §3), or why L would
    /// leave its range.
    pub(crate) fn plan(&self, h: f64) -> Result<StepPlan, StepError> {
        // Without a rate and without a new totalLength since the last step (h_last < 0),
        // L is held at the last value set (the start of the last step), not at its
        // extrapolation: a jump in L is then taken once, not carried on.
        let l_start = if !self.rate_given && self.h_last < 0.0 {
            self.l_step_start
        } else {
            self.l
        };
        // the given rate, or the estimate from a new totalLength (h_last > 0); no new
        // value since the last step (h_last < 0) or none before (0): L held
        let l_dot = if self.rate_given || self.h_last > 0.0 {
            self.input_rate()
        } else {
            0.0
        };
        let l_end = l_start + l_dot * h;
        if !l_end.is_finite() || l_end.abs() > LENGTH_LIMIT {
            return Err(StepError::Length { l_end });
        }
        Ok(StepPlan {
            l_start,
            l_dot,
            l_end,
        })
    }

    /// The end of a step whose states are integrated: L moves on to its end value.
    pub(crate) fn finish(&mut self, plan: StepPlan, h: f64) -> Result<(), StepError> {
        if let Some(why) = self.path_problem(plan.l_end) {
            return Err(StepError::Geometry(why));
        }
        self.l_step_start = plan.l_start;
        // no new totalLength yet (length_set makes it positive again)
        self.h_last = -h;
        self.l = plan.l_end;
        self.carry_fiber();
        Ok(())
    }

    /// da/dt now: the activation dynamics with the excitation held, 0 when the
    /// activation is the (held) input (the output derivative of muscleActivation).
    pub fn activation_rate_now(&self) -> f64 {
        match self.activation.mode {
            ActivationDynamics::FirstOrder => activation_rate(&self.activation, self.act, self.u).0,
            ActivationDynamics::None => 0.0,
        }
    }

    /// After a serialised state was loaded: the derived constants refreshed; the
    /// parameters checked together for an initialised unit (before
    /// ExitInitializationMode a state may hold parameters that are valid one by one but
    /// not yet together).
    pub fn revalidate(&mut self) -> Result<(), ParamError> {
        self.refresh();
        if self.initialized {
            self.params.validate()?;
        }
        Ok(())
    }

    /// dFT/dt at the current point (the output derivative of tendonForce).
    pub fn tendon_force_rate(&self) -> f64 {
        let s = self.out;
        match self.tendon {
            // dFT/dt = dFT/dLT * dLT/dt (4.6); zero while slack.
            Tendon::Elastic => tendon_stiffness(&self.params, s.lt) * s.lt_dot,
            // Rigid: FT(L(t)) with the rate held, differentiated centrally in time.
            Tendon::Rigid => {
                let v = self.input_rate();
                let a = self.current_activation();
                let lt = self.rigid_tendon_length();
                let dt = 1e-6;
                let plus = rigid_state_at(&self.params, lt, self.l + v * dt, v, a).ft;
                let minus = rigid_state_at(&self.params, lt, self.l - v * dt, v, a).ft;
                (plus - minus) / (2.0 * dt)
            }
        }
    }
}

/// Why a unit could not be initialised.
#[derive(Debug, Clone, PartialEq)]
pub enum InitError {
    Parameter(ParamError),
    NoEquilibrium {
        l: f64,
        a: f64,
    },
    /// `initialTendonForce` needs a tendon longer than `totalLength`.
    TendonForce {
        ft: f64,
        max: f64,
        l: f64,
    },
    /// `totalLength` shorter than the initial fibre's projection.
    Geometry {
        l: f64,
        shortest: f64,
    },
}

impl std::fmt::Display for InitError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            InitError::Parameter(e) => {
                write!(f, "parameter '{}' = {}: {}", e.name, e.value, e.reason)
            }
            InitError::NoEquilibrium { l, a } => write!(
                f,
                "no finite static equilibrium for totalLength = {l}, activation = {a}"
            ),
            InitError::TendonForce { ft, max, l } => write!(
                f,
                "initialTendonForce = {ft} N is above what the tendon carries at totalLength = {l} m ({max} N with LM = 0)"
            ),
            InitError::Geometry { l, shortest } => write!(
                f,
                "totalLength = {l} m is shorter than the initial fibre's projection LM cos(alpha) (the tendon would have a negative length); the shortest feasible length is {shortest} m (minimumFiberLength's projection)"
            ),
        }
    }
}

impl std::fmt::Display for StepError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StepError::Length { l_end } => write!(
                f,
                "totalLength would reach {l_end:e} m (limit {LENGTH_LIMIT:e} m)"
            ),
            StepError::Integration(e) => write!(f, "{e}"),
            StepError::Geometry(why) => write!(f, "{why}"),
        }
    }
}

#[cfg(test)]
mod tests;
