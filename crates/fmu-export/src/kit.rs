//! What every model of this project needs besides its physics, written once: the
//! [`Persist`] trait for the pieces of an FMU state (with the solver's state and
//! counters among them), the integrator record [`Integration`], the checks a loaded
//! value goes through (the same as a set call), and [`Direct`], a model driven
//! through the export layer's checks without the C ABI (benchmarks, unit tests).

pub use stiff_ode::Integration;
use stiff_ode::{SolverState, Stats};

use crate::instance::{FmiVersion, Instance};
use crate::log::{Callback, Category, Log};
use crate::model::Model;
use crate::state::{StateError, StateReader, StateWriter};
use crate::tolerance::Tolerance;
use crate::variables::VariableInfo;
use crate::Status;

/// A value that is part of a serialised FMU state.
pub trait Persist: Sized {
    fn save(&self, w: &mut StateWriter);
    /// `field` names the value in a refusal.
    fn load(r: &mut StateReader, field: &'static str) -> Result<Self, StateError>;
}

impl Persist for f64 {
    fn save(&self, w: &mut StateWriter) {
        w.f64(*self);
    }
    /// Every f64 of a state is finite: NaN or infinity means a corrupted state.
    fn load(r: &mut StateReader, field: &'static str) -> Result<Self, StateError> {
        r.finite_f64(field)
    }
}

/// `Persist` for types the writer and reader carry as they are, by the method of the
/// type's name.
macro_rules! persist_as_is {
    ($($t:ident),*) => {$(
        impl Persist for $t {
            fn save(&self, w: &mut StateWriter) {
                w.$t(*self);
            }
            fn load(r: &mut StateReader, field: &'static str) -> Result<Self, StateError> {
                r.$t(field)
            }
        }
    )*};
}

persist_as_is!(bool, u64);

impl Persist for i32 {
    fn save(&self, w: &mut StateWriter) {
        w.i64(i64::from(*self));
    }
    fn load(r: &mut StateReader, field: &'static str) -> Result<Self, StateError> {
        let v = r.i64(field)?;
        i32::try_from(v).map_err(|_| StateError::Invalid {
            field,
            reason: format!("{v} is not an Int32"),
        })
    }
}

impl Persist for Tolerance {
    fn save(&self, w: &mut StateWriter) {
        Tolerance::save(self, w);
    }
    fn load(r: &mut StateReader, _field: &'static str) -> Result<Self, StateError> {
        Tolerance::load(r)
    }
}

impl Persist for SolverState {
    fn save(&self, w: &mut StateWriter) {
        for x in self.to_words() {
            w.f64(x);
        }
    }
    fn load(r: &mut StateReader, field: &'static str) -> Result<Self, StateError> {
        let mut words = [0.0; SolverState::WORDS];
        for x in &mut words {
            *x = r.finite_f64(field)?;
        }
        Ok(SolverState::from_words(words))
    }
}

impl Persist for Stats {
    fn save(&self, w: &mut StateWriter) {
        for x in self.to_words() {
            w.u64(x);
        }
    }
    fn load(r: &mut StateReader, field: &'static str) -> Result<Self, StateError> {
        let mut words = [0u64; Stats::WORDS];
        for x in &mut words {
            *x = r.u64(field)?;
        }
        Ok(Stats::from_words(words))
    }
}

impl StateWriter {
    pub fn put<T: Persist>(&mut self, value: &T) {
        value.save(self);
    }
}

impl StateReader<'_> {
    pub fn get<T: Persist>(&mut self, field: &'static str) -> Result<T, StateError> {
        T::load(self, field)
    }
}

impl Log {
    /// The `logSolver` line of a step of `integration`, sent only when `category` is
    /// enabled.
    pub fn log_step(&self, integration: &Integration, category: Category, t: f64, h: f64) {
        if self.enabled(category) {
            let s = integration.last;
            self.log(
                Status::Ok,
                category,
                &format!(
                    "t = {t}, h = {h}: {} steps, {} rejected, {} RHS, {} Jacobians, next h = {:.3e}",
                    s.steps, s.rejected, s.rhs_evals, s.jac_evals, integration.solver.h_next
                ),
            );
        }
    }
}

impl Persist for Integration {
    fn save(&self, w: &mut StateWriter) {
        w.put(&self.solver);
        w.put(&self.last);
        w.put(&self.total);
    }
    fn load(r: &mut StateReader, _field: &'static str) -> Result<Self, StateError> {
        Ok(Self {
            solver: r.get("solver state")?,
            last: r.get("solver stats")?,
            total: r.get("solver stats")?,
        })
    }
}

/// Whether `value` is what `var` declares: finite, within min/max, one of the
/// enumeration items (the common case of a set, tested without building a message).
#[inline]
pub fn within_declared(var: &VariableInfo, value: f64) -> bool {
    value.is_finite()
        && var.min.is_none_or(|m| value >= m)
        && var.max.is_none_or(|m| value <= m)
        && (var.enum_values.is_empty() || var.enum_values.contains(&(value as i64)))
}

/// The checks of a set call (finite, declared min/max), as the reason of a refusal.
/// Why `value` is outside what `var` declares (finite, min/max, enumeration items).
#[inline]
pub fn range_problem(var: &VariableInfo, value: f64) -> Option<String> {
    if within_declared(var, value) {
        None
    } else {
        Some(range_reason(var, value))
    }
}

#[cold]
#[inline(never)]
fn range_reason(var: &VariableInfo, value: f64) -> String {
    if !value.is_finite() {
        "is not finite".to_string()
    } else if var.min.is_some_and(|m| value < m) {
        format!("is below min {}", var.min.unwrap_or_default())
    } else if var.max.is_some_and(|m| value > m) {
        format!("is above max {}", var.max.unwrap_or_default())
    } else {
        format!("is not an item value (items: {:?})", var.enum_values)
    }
}

fn var_of<M: Model>(vr: u32) -> Result<&'static VariableInfo, StateError> {
    M::info().variable(vr).ok_or(StateError::Invalid {
        field: "value reference",
        reason: format!("{vr} is not a variable of {}", M::info().model_name),
    })
}

/// For the generated [`Binding::load_bound`]: a loaded Float64 passes the checks of a
/// set call, or the state is refused naming the variable.
pub fn check_loaded_f64<M: Model>(model: &M, vr: u32, value: f64) -> Result<f64, StateError> {
    let var = var_of::<M>(vr)?;
    let reason = range_problem(var, value).or_else(|| model.check_f64(var, value).err());
    match reason {
        None => Ok(value),
        Some(reason) => Err(StateError::Invalid {
            field: var.name,
            reason: format!("{} = {value} {reason}", var.name),
        }),
    }
}

/// As [`check_loaded_f64`] for Int32 and Enumeration values.
pub fn check_loaded_int<M: Model>(vr: u32, value: i64) -> Result<i64, StateError> {
    let var = var_of::<M>(vr)?;
    match range_problem(var, value as f64) {
        None => Ok(value),
        Some(reason) => Err(StateError::Invalid {
            field: var.name,
            reason: format!("{} = {value} {reason}", var.name),
        }),
    }
}

/// A model instance driven in-process through the export layer's checks (the same
/// code as the C functions, without the C ABI and with a silent logger): for
/// benchmarks, examples and the models' unit tests. It starts in Initialization
/// Mode, so parameters and inputs can be set and read at once.
pub struct Direct<M: Model> {
    inst: Instance<M>,
}

impl<M: Model> Default for Direct<M> {
    fn default() -> Self {
        Self::new()
    }
}

impl<M: Model> Clone for Direct<M> {
    /// A second instance in the same state (through an FMU state snapshot).
    fn clone(&self) -> Self {
        let mut d = Self::with_interface(self.inst.interface);
        if let Ok(snap) = self.inst.snapshot("getFMUState") {
            let _ = d.inst.restore("setFMUState", &snap);
        }
        d
    }
}

/// Methods of [`Direct`] that forward one argument to the [`Instance`] method of the same
/// name, under the FMI function name given, the error as its message.
macro_rules! forward {
    ($($name:ident($arg:ident: $ty:ty) => $func:literal;)*) => {
        $(
            pub fn $name(&mut self, $arg: $ty) -> Result<(), String> {
                self.inst.$name($func, $arg).map_err(|r| r.message)
            }
        )*
    };
}

impl<M: Model> Direct<M> {
    /// A Co-Simulation instance.
    pub fn new() -> Self {
        Self::with_interface(crate::Interface::CoSimulation)
    }
    /// A Model Exchange instance (after `exit_initialization` it is in Event Mode).
    pub fn new_model_exchange() -> Self {
        Self::with_interface(crate::Interface::ModelExchange)
    }
    fn with_interface(interface: crate::Interface) -> Self {
        let name = std::ffi::CString::new("direct").unwrap_or_default();
        let mut inst = Instance::new(FmiVersion::Fmi3, interface, name, Callback::None, false);
        // Instantiated -> Initialization Mode cannot be refused.
        let _ = inst.enter_initialization("enterInitializationMode");
        Self { inst }
    }
    /// Model Exchange: Event Mode -> Continuous-Time Mode.
    pub fn enter_continuous_time_mode(&mut self) -> Result<(), String> {
        self.inst
            .enter_continuous_time_mode("enterContinuousTimeMode")
            .map_err(|r| r.message)
    }
    forward! {
        set_time(t: f64) => "setTime";
        set_continuous_states(x: &[f64]) => "setContinuousStates";
        get_continuous_states(x: &mut [f64]) => "getContinuousStates";
        get_derivatives(dx: &mut [f64]) => "getDerivatives";
        get_nominals(x: &mut [f64]) => "getNominals";
    }
    /// d unknowns / d knowns · seed (`adjoint`: seed · d unknowns / d knowns).
    pub fn directional_derivative(
        &mut self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        adjoint: bool,
    ) -> Result<(), String> {
        self.inst
            .directional_derivative(
                "getDirectionalDerivative",
                unknowns,
                knowns,
                seed,
                out,
                adjoint,
            )
            .map_err(|r| r.message)
    }
    /// The experiment's start time and tolerance (before `exit_initialization`).
    pub fn setup_experiment(&mut self, start: f64, tolerance: Option<f64>) -> Result<(), String> {
        let e = crate::model::Experiment {
            start_time: start,
            tolerance,
            stop_time: None,
        };
        self.inst
            .setup_experiment(e, "setupExperiment")
            .map_err(|r| r.message)
    }
    pub fn exit_initialization(&mut self) -> Result<(), String> {
        self.inst
            .exit_initialization("exitInitializationMode")
            .map_err(|r| r.message)
    }
    pub fn set_f64(&mut self, vr: u32, value: f64) -> Result<(), String> {
        self.inst
            .set_f64("set", &[vr], &[value])
            .map_err(|r| r.message)
    }
    pub fn set_int(&mut self, vr: u32, value: i64) -> Result<(), String> {
        self.inst
            .set_int("set", &[vr], &[value])
            .map_err(|r| r.message)
    }
    /// The value, or the refusal's message.
    pub fn try_get_f64(&mut self, vr: u32) -> Result<f64, String> {
        let mut out = [0.0];
        self.inst
            .get_f64("get", &[vr], &mut out)
            .map_err(|r| r.message)?;
        Ok(out[0])
    }
    /// The value; NaN where a get is refused (e.g. a non-finite output).
    pub fn get_f64(&mut self, vr: u32) -> f64 {
        self.try_get_f64(vr).unwrap_or(f64::NAN)
    }
    pub fn set_bool(&mut self, vr: u32, value: bool) -> Result<(), String> {
        self.inst
            .set_bool("set", &[vr], &[value])
            .map_err(|r| r.message)
    }
    /// An Int32 or Enumeration value; 0 where a get is refused.
    pub fn get_int(&mut self, vr: u32) -> i64 {
        let mut out = [0];
        let types = [crate::VarType::Int32, crate::VarType::Enumeration];
        match self.inst.get_int("get", &types, &[vr], &mut out) {
            Ok(()) => out[0],
            Err(_) => 0,
        }
    }
    /// A Boolean value; false where a get is refused.
    pub fn get_bool(&mut self, vr: u32) -> bool {
        let mut out = [false];
        self.inst.get_bool("get", &[vr], &mut out).is_ok() && out[0]
    }
    /// Whether a set of `value` would be accepted (the checks only; nothing changes).
    pub fn check_f64(&self, vr: u32, value: f64) -> Result<(), String> {
        let var = var_of::<M>(vr).map_err(|e| e.to_string())?;
        match range_problem(var, value).or_else(|| self.inst.model.check_f64(var, value).err()) {
            None => Ok(()),
            Some(r) => Err(format!("{} = {value}: {r}", var.name)),
        }
    }
    pub fn set_input_derivative(&mut self, vr: u32, order: i32, value: f64) -> Result<(), String> {
        self.inst
            .set_input_derivatives("setInputDerivatives", &[vr], &[order], &[value])
            .map_err(|r| r.message)
    }
    pub fn get_output_derivative(&mut self, vr: u32, order: i32) -> Result<f64, String> {
        let mut out = [0.0];
        self.inst
            .get_output_derivatives("getOutputDerivatives", &[vr], &[order], &mut out)
            .map_err(|r| r.message)?;
        Ok(out[0])
    }
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), String> {
        self.inst.do_step("doStep", t, h).map_err(|r| r.message)
    }
    /// `n` equal steps from `t0` to `t1`; the first refusal ends them.
    pub fn steps(&mut self, t0: f64, t1: f64, n: usize) -> Result<(), String> {
        let h = (t1 - t0) / n as f64;
        for k in 0..n {
            self.do_step(t0 + k as f64 * h, h)?;
        }
        Ok(())
    }
    /// The serialised FMU state (as `fmi*SerializeFMUState` writes it).
    pub fn serialize(&self) -> Vec<u8> {
        match self.inst.snapshot("getFMUState") {
            Ok(snap) => Instance::<M>::serialize(&snap),
            Err(_) => Vec::new(),
        }
    }
    /// An instance restored from a serialised state (of the interface it was taken
    /// from).
    pub fn deserialize(bytes: &[u8]) -> Result<Self, String> {
        let snap = Instance::<M>::deserialize(bytes).map_err(|r| r.message)?;
        let mut d = Self::with_interface(snap.interface());
        d.inst
            .restore("setFMUState", &snap)
            .map_err(|r| r.message)?;
        Ok(d)
    }
    /// The model itself (read-only: everything that changes it goes through the checks).
    pub fn model(&self) -> &M {
        &self.inst.model
    }
    /// The time of the instance.
    pub fn time(&self) -> f64 {
        self.inst.time
    }
    /// Every Float64 variable of the model's table, its name and its value's bits: two
    /// instances in the same state give the same list.
    pub fn float64_bits(&mut self) -> Vec<(&'static str, u64)> {
        M::info()
            .variables
            .iter()
            .filter(|v| v.var_type == crate::VarType::Float64)
            .map(|v| (v.name, self.get_f64(v.value_reference).to_bits()))
            .collect()
    }
}
