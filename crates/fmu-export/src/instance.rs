//! The version-independent core of an FMU instance: the co-simulation state machine,
//! checked get/set by value reference, stepping, FMU state snapshots and their
//! serialisation. `fmi2.rs` and `fmi3.rs` only translate C arguments to these calls.
//!
//! Refused calls (illegal value, wrong state, unknown value reference) return Error
//! with a message and leave the instance exactly as it was, so a master may go on;
//! the FMI standards allow an FMU to be this lenient after Error.

use std::ffi::CString;

use crate::log::{Callback, Log};
use crate::model::{ErrorStatus, Experiment, Interface, Model, ModelError};
use crate::state::{self, StateError, StateReader, StateWriter};
use crate::variables::{Causality, VarType, Variability, VariableInfo};
use crate::Status;

/// Tag of a live instance, checked on every call to catch foreign or freed pointers early.
const INSTANCE_MAGIC: u64 = 0x484d_5553_434c_4531;
const SNAPSHOT_MAGIC: u64 = 0x484d_5553_534e_4150;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FmiVersion {
    Fmi2,
    Fmi3,
}

/// The states of FMI 2.0 and FMI 3.0 common to both: Co-Simulation's Step Mode, Model
/// Exchange's Event and Continuous-Time Modes (FMI 3's configuration modes and
/// Co-Simulation event mode are not offered: `hasEventMode = false`, no structural
/// parameters).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Phase {
    Instantiated,
    Initialization,
    /// Co-Simulation.
    Step,
    /// Model Exchange.
    Event,
    /// Model Exchange.
    ContinuousTime,
    Terminated,
    /// A panic was caught inside a call: the model may be half-updated, so only
    /// Reset and FreeInstance are accepted.
    Poisoned,
}

impl Phase {
    /// Code in a serialised state (Poisoned is never saved: no call runs on it).
    fn code(self) -> u8 {
        match self {
            Phase::Instantiated => 0,
            Phase::Initialization => 1,
            Phase::Step => 2,
            Phase::Terminated => 3,
            Phase::Event => 4,
            Phase::ContinuousTime => 5,
            Phase::Poisoned => 255,
        }
    }

    fn from_code(code: u8) -> Option<Self> {
        Some(match code {
            0 => Phase::Instantiated,
            1 => Phase::Initialization,
            2 => Phase::Step,
            3 => Phase::Terminated,
            4 => Phase::Event,
            5 => Phase::ContinuousTime,
            _ => return None,
        })
    }

    fn name(self) -> &'static str {
        match self {
            Phase::Instantiated => "Instantiated",
            Phase::Initialization => "Initialization Mode",
            Phase::Step => "Step Mode",
            Phase::Event => "Event Mode",
            Phase::ContinuousTime => "Continuous-Time Mode",
            Phase::Terminated => "Terminated",
            Phase::Poisoned => "Poisoned (after an internal error)",
        }
    }
}

/// The function groups of the phase table ([`Op::phases`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Op {
    SetupExperiment,
    EnterInitialization,
    ExitInitialization,
    /// Getting values, partial derivatives.
    Get,
    Terminate,
    /// Get/set of a type the model has no variables of.
    NoVariables,
    /// Get/set/serialise the FMU state.
    State,
    DoStep,
    SetInputDerivatives,
    GetOutputDerivatives,
    SetTime,
    EnterEventMode,
    UpdateDiscreteStates,
    EnterContinuousTimeMode,
    CompletedIntegratorStep,
    SetContinuousStates,
    /// Continuous states and their derivatives.
    ReadStates,
    GetNominals,
}

impl Op {
    /// Where the functions of the group may be called: the one table of allowed
    /// phases, as the Reference FMUs' per-function state masks (FMI 2.0 section 3.2.3,
    /// 4.2.4; FMI 3.0 section 2.3.4). Whether a variable may be set also depends on
    /// its causality and variability: `Instance::check_settable`.
    #[rustfmt::skip] // a table: one row per line
    pub(crate) const fn phases(self) -> &'static [Phase] {
        use Phase::*;
        match self {
            Op::SetupExperiment | Op::EnterInitialization => &[Instantiated],
            Op::ExitInitialization => &[Initialization],
            Op::Get | Op::Terminate => &[Initialization, Step, Event, ContinuousTime, Terminated],
            Op::NoVariables => &[Instantiated, Initialization, Step, Terminated],
            Op::State => &[Instantiated, Initialization, Step, Event, ContinuousTime, Terminated],
            Op::DoStep => &[Step],
            Op::SetInputDerivatives => &[Instantiated, Initialization, Step],
            Op::GetOutputDerivatives => &[Step, Terminated],
            Op::SetTime | Op::EnterEventMode => &[Event, ContinuousTime],
            Op::UpdateDiscreteStates | Op::EnterContinuousTimeMode => &[Event],
            Op::CompletedIntegratorStep | Op::SetContinuousStates => &[ContinuousTime],
            Op::ReadStates => &[Initialization, Event, ContinuousTime, Terminated],
            Op::GetNominals => &[Instantiated, Initialization, Event, ContinuousTime, Terminated],
        }
    }
}

/// Failure of a call: the status to return and the reason to log.
pub(crate) struct Refusal {
    pub status: Status,
    pub message: String,
}

impl Refusal {
    pub fn error(message: impl Into<String>) -> Self {
        Self {
            status: Status::Error,
            message: message.into(),
        }
    }
}

impl From<ModelError> for Refusal {
    fn from(e: ModelError) -> Self {
        let status = match e.status {
            ErrorStatus::Discard => Status::Discard,
            ErrorStatus::Error => Status::Error,
        };
        Self {
            status,
            message: e.message,
        }
    }
}

impl From<StateError> for Refusal {
    fn from(e: StateError) -> Self {
        Self::error(e.to_string())
    }
}

pub(crate) type CallResult<T = ()> = Result<T, Refusal>;

/// A snapshot handed out by `fmi*GetFMUState`.
#[derive(Clone)]
pub struct Snapshot<M: Model> {
    magic: u64,
    /// The state machine is part of the FMU state: restoring a state taken before
    /// initialisation must not leave the instance in Step Mode with an uninitialised
    /// model (and vice versa).
    phase: Phase,
    /// A state of a Model Exchange instance only restores into one (and CS alike).
    interface: Interface,
    time: f64,
    model: M,
}

impl<M: Model> Snapshot<M> {
    pub(crate) fn is_valid(&self) -> bool {
        self.magic == SNAPSHOT_MAGIC
    }
    pub(crate) fn invalidate(&mut self) {
        self.magic = 0;
    }
    pub(crate) fn interface(&self) -> Interface {
        self.interface
    }
}

pub struct Instance<M: Model> {
    magic: u64,
    pub(crate) version: FmiVersion,
    pub(crate) log: Log,
    pub(crate) interface: Interface,
    pub(crate) phase: Phase,
    pub(crate) time: f64,
    pub(crate) model: M,
    /// The rollback buffer of doStep: a copy of the model before the step
    /// (`clone_from`, which reuses a model's heap parts, so a step allocates nothing),
    /// swapped back in when the step fails.
    spare: M,
    /// The model's outputs must be recomputed before the next get.
    pub(crate) stale: bool,
    /// The current call logged itself with its arguments (`logCalls`).
    pub(crate) call_logged: bool,
    /// An input just outside its range was taken as the bound (logged once).
    tolerated: bool,
}

/// How far outside its declared min/max an input may be set and be taken as the bound,
/// relative to max(1, |bound|): a master's numerical probe (pathsim perturbs every input
/// by 1e-8 around 0 while it assembles its graph) or rounding, not a physical value.
pub const INPUT_TOLERANCE: f64 = 1e-6;

/// `value` for input `var`: the bound when it lies outside min/max by at most
/// [`INPUT_TOLERANCE`], else `value` as given (refused later when outside).
fn tolerated(var: &VariableInfo, value: f64) -> f64 {
    if var.causality != Causality::Input {
        return value;
    }
    let near = |b: f64| (value - b).abs() <= INPUT_TOLERANCE * b.abs().max(1.0);
    match (var.min, var.max) {
        (Some(m), _) if value < m && near(m) => m,
        (_, Some(m)) if value > m && near(m) => m,
        _ => value,
    }
}

/// A new model with every start value applied (and announced through `after_set`).
fn fresh<M: Model>(interface: Interface) -> M {
    let mut m = M::default();
    m.apply_starts();
    // after the start values: a model whose starts rebuild its parts (the set's units,
    // cloned from the table's start rows) must not lose the interface
    m.set_interface(interface);
    for var in M::info().variables {
        if var.causality == Causality::Parameter {
            m.after_set(var);
        }
    }
    m
}

impl<M: Model> Instance<M> {
    pub(crate) fn new(
        version: FmiVersion,
        interface: Interface,
        name: CString,
        callback: Callback,
        logging_on: bool,
    ) -> Self {
        let categories = M::info().log_categories;
        let model: M = fresh(interface);
        Self {
            magic: INSTANCE_MAGIC,
            version,
            log: Log {
                callback,
                instance_name: name,
                logging_on,
                // loggingOn without fmi*SetDebugLogging enables every category.
                enabled: u64::MAX,
                categories,
            },
            interface,
            phase: Phase::Instantiated,
            time: 0.0,
            spare: model.clone(),
            model,
            stale: true,
            call_logged: false,
            tolerated: false,
        }
    }

    /// `logCalls` with the call's arguments (formatted only when enabled).
    pub(crate) fn log_call(&mut self, func: &str, args: impl FnOnce() -> String) {
        self.call_logged = true;
        if self.log.enabled_name("logCalls") {
            let msg = format!("{func}({})", args());
            self.log.log_name(Status::Ok, "logCalls", &msg);
        }
    }

    pub(crate) fn fresh_outputs(&mut self) {
        if self.stale {
            self.model.update_outputs();
            self.stale = false;
        }
    }

    pub(crate) fn is_valid(&self) -> bool {
        self.magic == INSTANCE_MAGIC
    }

    pub(crate) fn invalidate(&mut self) {
        self.magic = 0;
    }

    /// Refuses a call outside the phases of its group (the table [`Op::phases`]).
    pub(crate) fn require(&self, func: &str, op: Op) -> CallResult {
        let allowed = op.phases();
        if allowed.contains(&self.phase) {
            Ok(())
        } else {
            let names: Vec<&str> = allowed.iter().map(|p| p.name()).collect();
            Err(Refusal::error(format!(
                "illegal call sequence: {func} is not allowed in {} (allowed in: {})",
                self.phase.name(),
                names.join(", ")
            )))
        }
    }

    pub(crate) fn variable(
        vr: u32,
        expected: &[VarType],
        func: &str,
    ) -> CallResult<&'static VariableInfo> {
        let var = M::info()
            .variable(vr)
            .ok_or_else(|| Refusal::error(format!("{func}: unknown value reference {vr}")))?;
        if !expected.contains(&var.var_type) {
            return Err(Refusal::error(format!(
                "{func}: variable '{}' (vr {vr}) is of type {:?}, not {}",
                var.name,
                var.var_type,
                expected
                    .iter()
                    .map(|t| format!("{t:?}"))
                    .collect::<Vec<_>>()
                    .join(" or ")
            )));
        }
        Ok(var)
    }

    /// The rules row of `vr` ([`crate::ModelInfo::rule`]), of one of the `expected`
    /// types; the refusal names the variable by its own row.
    pub(crate) fn rule(
        vr: u32,
        expected: &[VarType],
        func: &str,
    ) -> CallResult<&'static VariableInfo> {
        match M::info().rule(vr) {
            Some(rule) if expected.contains(&rule.var_type) => Ok(rule),
            _ => Self::variable(vr, expected, func),
        }
    }

    /// The name of `vr` in messages.
    fn name_of(vr: u32) -> &'static str {
        M::info().variable(vr).map_or("?", |v| v.name)
    }

    /// May `vr` (its rules row `var`) be set now? (FMI 2.0 §3.2.3, §4.2.4 / FMI 3.0
    /// §2.3.4 tables.)
    #[inline]
    fn check_settable(&self, vr: u32, var: &VariableInfo, func: &str) -> CallResult {
        match self.settable_now(var) {
            Some(true) => Ok(()),
            never_or_not_now => Err(self.not_settable(vr, var, func, never_or_not_now.is_none())),
        }
    }

    /// Whether `var` may be set in this phase; None: in no phase.
    #[inline]
    fn settable_now(&self, var: &VariableInfo) -> Option<bool> {
        use Phase::*;
        Some(match (var.causality, var.variability) {
            (Causality::Input, Variability::Continuous) => matches!(
                self.phase,
                Instantiated | Initialization | Step | Event | ContinuousTime
            ),
            (Causality::Input, _) => {
                matches!(self.phase, Instantiated | Initialization | Step | Event)
            }
            (Causality::Parameter, Variability::Tunable) => {
                matches!(self.phase, Instantiated | Initialization | Step | Event)
            }
            (Causality::Parameter, Variability::Fixed) => {
                matches!(self.phase, Phase::Instantiated | Phase::Initialization)
            }
            _ => return None,
        })
    }

    #[cold]
    #[inline(never)]
    fn not_settable(&self, vr: u32, var: &VariableInfo, func: &str, never: bool) -> Refusal {
        if never {
            Refusal::error(format!(
                "{func}: variable '{}' (vr {vr}) has causality {:?} and variability {:?} and cannot be set",
                Self::name_of(vr), var.causality, var.variability
            ))
        } else {
            Refusal::error(format!(
                "illegal call sequence: {func}: variable '{}' ({:?} {:?}) cannot be set in {}",
                Self::name_of(vr),
                var.variability,
                var.causality,
                self.phase.name()
            ))
        }
    }

    fn check_range(vr: u32, var: &VariableInfo, value: f64, func: &str) -> CallResult {
        match crate::kit::range_problem(var, value) {
            None => Ok(()),
            Some(r) => Err(Refusal::error(format!(
                "{func}: variable '{}' (vr {vr}): value {value} {r}; value refused, instance unchanged",
                Self::name_of(vr)
            ))),
        }
    }

    fn model_refusal(
        vr: u32,
        value: impl std::fmt::Display,
        reason: String,
        func: &str,
    ) -> Refusal {
        Refusal::error(format!(
            "{func}: variable '{}' (vr {vr}): value {value} refused: {reason}; instance unchanged",
            Self::name_of(vr)
        ))
    }

    /// A typed get: in a phase that reads, the outputs fresh, then `value` of each
    /// reference (a variable of `types`) into `out`, logged. One lookup per value: an
    /// unknown reference or a wrong type refuses the call (`out` then holds what was
    /// read before it; the instance is unchanged).
    fn get_values<T: std::fmt::Debug>(
        &mut self,
        func: &str,
        types: &[VarType],
        vrs: &[u32],
        out: &mut [T],
        value: impl Fn(&Self, u32, &'static VariableInfo) -> T,
    ) -> CallResult {
        self.require(func, Op::Get)?;
        self.fresh_outputs();
        for (vr, o) in vrs.iter().zip(out.iter_mut()) {
            *o = value(self, *vr, Self::rule(*vr, types, func)?);
        }
        self.log_call(func, || format!("vr = {vrs:?} -> {out:?}"));
        Ok(())
    }

    pub(crate) fn get_f64(&mut self, func: &str, vrs: &[u32], out: &mut [f64]) -> CallResult {
        self.get_values(func, &[VarType::Float64], vrs, out, |s, vr, rule| {
            if rule.causality == Causality::Independent {
                s.time
            } else {
                s.model.value_f64(vr)
            }
        })?;
        // An OK status never carries a non-finite value (possible only with parameters
        // that ExitInitializationMode would refuse, read in Initialization Mode).
        Self::check_finite(func, vrs, out)
    }

    pub(crate) fn check_finite(func: &str, vrs: &[u32], values: &[f64]) -> CallResult {
        match vrs.iter().zip(values).find(|(_, v)| !v.is_finite()) {
            None => Ok(()),
            Some((vr, v)) => {
                let name = M::info().variable(*vr).map_or("?", |var| var.name);
                Err(Refusal::error(format!(
                    "{func}: variable '{name}' (vr {vr}) evaluates to {v} with the current parameters and inputs (ExitInitializationMode validates the parameters together)"
                )))
            }
        }
    }

    pub(crate) fn set_f64(&mut self, func: &str, vrs: &[u32], values: &[f64]) -> CallResult {
        self.log_call(func, || format!("vr = {vrs:?}, value = {values:?}"));
        // Check every value before applying any, so a refused call changes nothing.
        let mut moved = None;
        for (vr, given) in vrs.iter().zip(values) {
            let rule = Self::rule(*vr, &[VarType::Float64], func)?;
            // the common case, a value within what the variable declares, is taken as
            // given without the tolerance's and the range's messages
            let within = crate::kit::within_declared(rule, *given);
            let v = if within {
                *given
            } else {
                tolerated(rule, *given)
            };
            if v != *given && moved.is_none() {
                moved = Some((*vr, *given, v));
            }
            self.check_settable(*vr, rule, func)?;
            if !within {
                Self::check_range(*vr, rule, v, func)?;
            }
            self.model
                .check_f64_at(*vr, rule, v)
                .map_err(|r| Self::model_refusal(*vr, v, r, func))?;
        }
        if let (Some((vr, given, v)), false) = (moved, self.tolerated) {
            self.tolerated = true;
            self.log.warning(&format!(
                "{func}: variable '{}' (vr {vr}): value {given} lies outside its range by less \
                 than {INPUT_TOLERANCE:e} (relative): taken as {v} (a master's probe or \
                 rounding); such values of any input are taken as the bound from now on \
                 without a further message",
                Self::name_of(vr)
            ));
        }
        for (vr, given) in vrs.iter().zip(values) {
            // every reference passed the checks above
            if let Some(rule) = M::info().rule(*vr) {
                // no value was moved to a bound: each is taken as given
                let v = if moved.is_some() {
                    tolerated(rule, *given)
                } else {
                    *given
                };
                self.model.apply_f64(*vr, rule, v);
            }
        }
        self.stale = true;
        Ok(())
    }

    /// Int32 and Enumeration variables (FMI 2 `fmi2*Integer` carries both).
    pub(crate) fn get_int(
        &mut self,
        func: &str,
        types: &[VarType],
        vrs: &[u32],
        out: &mut [i64],
    ) -> CallResult {
        self.get_values(func, types, vrs, out, |s, vr, _| {
            s.model.bound_get_int(vr).unwrap_or(0)
        })
    }

    pub(crate) fn set_int(&mut self, func: &str, vrs: &[u32], values: &[i64]) -> CallResult {
        self.set_int_of(func, &[VarType::Int32, VarType::Enumeration], vrs, values)
    }

    pub(crate) fn set_int_of(
        &mut self,
        func: &str,
        types: &[VarType],
        vrs: &[u32],
        values: &[i64],
    ) -> CallResult {
        self.log_call(func, || format!("vr = {vrs:?}, value = {values:?}"));
        for (vr, v) in vrs.iter().zip(values) {
            let var = Self::variable(*vr, types, func)?;
            self.check_settable(*vr, var, func)?;
            Self::check_range(*vr, var, *v as f64, func)?;
        }
        self.apply(vrs, values, |m, vr, v| {
            m.bound_set_int(vr, v);
        });
        Ok(())
    }

    /// Applies checked values: `set` puts each into the model, then its variable's
    /// `after_set`; the outputs are stale from here on.
    fn apply<T: Copy>(&mut self, vrs: &[u32], values: &[T], set: impl Fn(&mut M, u32, T)) {
        for (vr, v) in vrs.iter().zip(values) {
            set(&mut self.model, *vr, *v);
            if let Some(var) = M::info().variable(*vr) {
                self.model.after_set(var);
            }
        }
        self.stale = true;
    }

    pub(crate) fn get_bool(&mut self, func: &str, vrs: &[u32], out: &mut [bool]) -> CallResult {
        self.get_values(func, &[VarType::Boolean], vrs, out, |s, vr, _| {
            s.model.bound_get_bool(vr).unwrap_or(false)
        })
    }

    pub(crate) fn set_bool(&mut self, func: &str, vrs: &[u32], values: &[bool]) -> CallResult {
        self.log_call(func, || format!("vr = {vrs:?}, value = {values:?}"));
        for vr in vrs {
            let var = Self::variable(*vr, &[VarType::Boolean], func)?;
            self.check_settable(*vr, var, func)?;
        }
        self.apply(vrs, values, |m, vr, v| {
            m.bound_set_bool(vr, v);
        });
        Ok(())
    }

    /// Get/set of a type the model has no variables of: only an empty list is legal.
    pub(crate) fn no_variables_of_type(&self, func: &str, vrs: &[u32]) -> CallResult {
        self.require(func, Op::NoVariables)?;
        match vrs.first() {
            None => Ok(()),
            Some(vr) => Err(Refusal::error(match M::info().variable(*vr) {
                Some(v) => format!(
                    "{func}: variable '{}' (vr {vr}) is of type {:?}, which {func} does not access",
                    v.name, v.var_type
                ),
                None => format!("{func}: unknown value reference {vr}"),
            })),
        }
    }

    pub(crate) fn setup_experiment(&mut self, experiment: Experiment, func: &str) -> CallResult {
        for (name, v) in [
            ("startTime", Some(experiment.start_time)),
            ("tolerance", experiment.tolerance),
            ("stopTime", experiment.stop_time),
        ] {
            if let Some(v) = v {
                if !v.is_finite() {
                    return Err(Refusal::error(format!(
                        "{func}: {name} = {v} is not finite"
                    )));
                }
            }
        }
        if let Some(tol) = experiment.tolerance {
            if tol <= 0.0 {
                return Err(Refusal::error(format!(
                    "{func}: tolerance = {tol} must be > 0"
                )));
            }
        }
        if let Some(stop) = experiment.stop_time {
            if stop < experiment.start_time {
                return Err(Refusal::error(format!(
                    "{func}: stopTime = {stop} is before startTime = {}",
                    experiment.start_time
                )));
            }
        }
        self.log_call(func, || format!("{experiment:?}"));
        if let Some(t) = self.model.tolerance_mut() {
            t.set_master(experiment.tolerance);
        }
        self.model.setup_experiment(&experiment);
        self.time = experiment.start_time;
        self.stale = true;
        Ok(())
    }

    pub(crate) fn enter_initialization(&mut self, func: &str) -> CallResult {
        self.require(func, Op::EnterInitialization)?;
        self.phase = Phase::Initialization;
        Ok(())
    }

    pub(crate) fn exit_initialization(&mut self, func: &str) -> CallResult {
        self.require(func, Op::ExitInitialization)?;
        // The model leaves itself unchanged on error, so the instance stays in
        // Initialization Mode and the master may correct its inputs.
        let mut trial = self.model.clone();
        trial
            .exit_initialization(&self.log)
            .map_err(Refusal::from)?;
        self.model = trial;
        self.phase = match self.interface {
            Interface::CoSimulation => Phase::Step,
            Interface::ModelExchange => Phase::Event,
        };
        self.stale = true;
        Ok(())
    }

    /// Refuses a call of the other interface (a Co-Simulation function on a Model
    /// Exchange instance or vice versa).
    pub(crate) fn require_interface(&self, func: &str, interface: Interface) -> CallResult {
        if self.interface == interface {
            return Ok(());
        }
        let name = |i: Interface| match i {
            Interface::CoSimulation => "Co-Simulation",
            Interface::ModelExchange => "Model Exchange",
        };
        Err(Refusal::error(format!(
            "illegal call sequence: {func} is a {} function, but this instance was instantiated for {}",
            name(interface),
            name(self.interface)
        )))
    }

    pub(crate) fn do_step(&mut self, func: &str, t: f64, h: f64) -> CallResult {
        self.require_interface(func, Interface::CoSimulation)?;
        self.require(func, Op::DoStep)?;
        if !t.is_finite() {
            return Err(Refusal::error(format!(
                "{func}: currentCommunicationPoint = {t} is not finite"
            )));
        }
        if !(h.is_finite() && h > 0.0) {
            return Err(Refusal::error(format!(
                "{func}: communicationStepSize = {h} must be finite and > 0"
            )));
        }
        let end = t + h;
        if !end.is_finite() || end <= t {
            return Err(Refusal::error(format!(
                "{func}: currentCommunicationPoint + communicationStepSize = {t} + {h} = {end} is not a finite time after {t}"
            )));
        }
        // Masters accumulate t in floating point; accept rounding, refuse real gaps.
        let slack = 1e-9 * self.time.abs().max(1.0);
        if (t - self.time).abs() > slack {
            return Err(Refusal::error(format!(
                "{func}: currentCommunicationPoint = {t} differs from the FMU's time {} (restore an FMU state to go back)",
                self.time
            )));
        }
        self.log_call(func, || format!("t = {t}, h = {h}"));
        // The layer keeps the instance unchanged by a failed step: the model before the
        // step in the spare buffer (no allocation), unless the model keeps what its
        // step changes itself.
        let saved = self.model.save_before_step();
        if !saved {
            self.spare.clone_from(&self.model);
        }
        self.stale = true;
        if let Err(e) = self.model.do_step(t, h, &self.log) {
            if saved {
                self.model.restore_failed_step();
            } else {
                std::mem::swap(&mut self.model, &mut self.spare);
            }
            return Err(Refusal::from(e));
        }
        self.stale = !self.model.step_updates_outputs();
        self.time = t + h;
        Ok(())
    }

    pub(crate) fn terminate(&mut self, func: &str) -> CallResult {
        self.require(func, Op::Terminate)?;
        self.phase = Phase::Terminated;
        Ok(())
    }

    /// Back to the state right after instantiation, with every start value.
    pub(crate) fn reset(&mut self) {
        self.model = fresh(self.interface);
        self.time = 0.0;
        self.phase = Phase::Instantiated;
        self.stale = true;
    }

    pub(crate) fn set_debug_logging(
        &mut self,
        func: &str,
        on: bool,
        categories: &[&str],
    ) -> CallResult {
        let mut mask = 0u64;
        for c in categories {
            match self.log.category_index(c) {
                Some(i) if i < 64 => mask |= 1 << i,
                _ => {
                    return Err(Refusal::error(format!(
                        "{func}: unknown log category '{c}' (declared: {})",
                        self.log.categories.join(", ")
                    )))
                }
            }
        }
        self.log.logging_on = on;
        self.log.enabled = if categories.is_empty() {
            u64::MAX
        } else {
            mask
        };
        Ok(())
    }

    pub(crate) fn snapshot(&self, func: &str) -> CallResult<Snapshot<M>> {
        self.require(func, Op::State)?;
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            phase: self.phase,
            interface: self.interface,
            time: self.time,
            model: self.model.clone(),
        })
    }

    /// Overwrites an existing snapshot in place (`fmi*GetFMUState` with a non-NULL state).
    pub(crate) fn snapshot_into(&self, func: &str, target: &mut Snapshot<M>) -> CallResult {
        self.require(func, Op::State)?;
        target.phase = self.phase;
        target.interface = self.interface;
        target.time = self.time;
        target.model.clone_from(&self.model);
        Ok(())
    }

    pub(crate) fn restore(&mut self, func: &str, snap: &Snapshot<M>) -> CallResult {
        self.require(func, Op::State)?;
        if snap.interface != self.interface {
            return Err(Refusal::error(format!(
                "{func}: the FMU state was taken from a {:?} instance, this instance is {:?}; instance unchanged",
                snap.interface, self.interface
            )));
        }
        self.phase = snap.phase;
        self.time = snap.time;
        self.model.clone_from(&snap.model);
        self.model.set_interface(self.interface);
        self.stale = true;
        Ok(())
    }

    pub(crate) fn serialize(snap: &Snapshot<M>) -> Vec<u8> {
        state::seal(M::info().instantiation_token, &Self::payload(snap))
    }

    /// The length of [`Self::serialize`]'s bytes, without sealing them.
    pub(crate) fn serialized_len(snap: &Snapshot<M>) -> usize {
        state::sealed_len(Self::payload(snap).len())
    }

    fn payload(snap: &Snapshot<M>) -> Vec<u8> {
        let mut w = StateWriter::new();
        // The interface rides in the phase byte's high bit (states written before Model
        // Exchange existed are Co-Simulation states with that bit clear).
        let me = u8::from(snap.interface == Interface::ModelExchange) << 7;
        w.u8(snap.phase.code() | me);
        w.f64(snap.time);
        w.u32(M::STATE_VERSION);
        snap.model.save_bound(&mut w);
        snap.model.save_fields(&mut w);
        w.into_payload()
    }

    pub(crate) fn deserialize(bytes: &[u8]) -> CallResult<Snapshot<M>> {
        let payload = state::open(M::info().instantiation_token, bytes)?;
        let mut r = StateReader::new(payload);
        let byte = r.u8("phase")?;
        let interface = if byte & 0x80 != 0 {
            Interface::ModelExchange
        } else {
            Interface::CoSimulation
        };
        let code = byte & 0x7f;
        let phase = Phase::from_code(code)
            .filter(|p| match interface {
                Interface::CoSimulation => !matches!(p, Phase::Event | Phase::ContinuousTime),
                Interface::ModelExchange => *p != Phase::Step,
            })
            .ok_or_else(|| StateError::Invalid {
                field: "phase",
                reason: format!("unknown state-machine code {byte}"),
            })?;
        let time = r.finite_f64("time")?;
        let version = r.u32("model state version")?;
        let mut model: M = fresh(interface);
        if version == M::STATE_VERSION {
            model.load_bound(&mut r)?;
            model.load_fields(&mut r)?;
        } else {
            // An older layout the model can still read (its migration), else refused.
            model
                .load_older(version, &mut r)
                .unwrap_or(Err(StateError::Version {
                    found: version,
                    expected: M::STATE_VERSION,
                }))?;
        }
        model.validate_loaded()?;
        r.finish()?;
        Ok(Snapshot {
            magic: SNAPSHOT_MAGIC,
            phase,
            interface,
            time,
            model,
        })
    }

    pub(crate) fn set_input_derivatives(
        &mut self,
        func: &str,
        vrs: &[u32],
        orders: &[i32],
        values: &[f64],
    ) -> CallResult {
        self.require_interface(func, Interface::CoSimulation)?;
        self.require(func, Op::SetInputDerivatives)?;
        self.log_call(func, || {
            format!("vr = {vrs:?}, order = {orders:?}, value = {values:?}")
        });
        for ((vr, order), v) in vrs.iter().zip(orders).zip(values) {
            let var = Self::variable(*vr, &[VarType::Float64], func)?;
            if var.causality != Causality::Input {
                return Err(Refusal::error(format!(
                    "{func}: variable '{}' (vr {vr}) is not an input",
                    var.name
                )));
            }
            if !v.is_finite() {
                return Err(Refusal::error(format!(
                    "{func}: derivative of order {order} of '{}' (vr {vr}): value {v} is not finite; instance unchanged",
                    var.name
                )));
            }
        }
        // Apply on a copy: all or nothing.
        let mut trial = self.model.clone();
        for ((vr, order), v) in vrs.iter().zip(orders).zip(values) {
            let var = Self::variable(*vr, &[VarType::Float64], func)?;
            let refuse = |r: String| {
                Refusal::error(format!(
                    "{func}: '{}' (vr {vr}) order {order}: {r}",
                    var.name
                ))
            };
            if let Some(target) = trial.input_derivative(var, *order, *v).map_err(refuse)? {
                // The derivative is that variable: set it with all of its checks.
                let tv = Self::variable(target, &[VarType::Float64], func)?;
                let reason =
                    crate::kit::range_problem(tv, *v).or_else(|| trial.check_f64(tv, *v).err());
                if let Some(r) = reason {
                    return Err(refuse(format!("as '{}' = {v}: {r}", tv.name)));
                }
                if !trial.bound_set_f64(target, *v) {
                    trial.set_f64(target, *v);
                }
                trial.after_set(tv);
            }
        }
        self.model = trial;
        self.stale = true;
        Ok(())
    }

    pub(crate) fn get_output_derivatives(
        &mut self,
        func: &str,
        vrs: &[u32],
        orders: &[i32],
        out: &mut [f64],
    ) -> CallResult {
        self.require_interface(func, Interface::CoSimulation)?;
        self.require(func, Op::GetOutputDerivatives)?;
        self.fresh_outputs();
        for ((vr, order), o) in vrs.iter().zip(orders).zip(out.iter_mut()) {
            let var = Self::variable(*vr, &[VarType::Float64], func)?;
            if var.causality != Causality::Output {
                return Err(Refusal::error(format!(
                    "{func}: variable '{}' (vr {vr}) is not an output",
                    var.name
                )));
            }
            *o = self
                .model
                .dispatch_output_derivative(var, *order)
                .map_err(|r| {
                    Refusal::error(format!(
                        "{func}: '{}' (vr {vr}) order {order}: {r}",
                        var.name
                    ))
                })?;
        }
        Self::check_finite(func, vrs, out)
    }
}
