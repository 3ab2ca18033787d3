//! Model Exchange and directional derivatives on the version-independent instance:
//! the ME state machine (Event Mode, Continuous-Time Mode), the continuous state
//! vector, derivatives, nominals, and the partial derivatives of FMI 2's
//! `fmi2GetDirectionalDerivative` and FMI 3's directional and adjoint derivatives.
//! Every refusal leaves the instance unchanged, as in Co-Simulation.

use crate::instance::{CallResult, Instance, Op, Phase, Refusal};
use crate::model::{Interface, Model};
use crate::variables::{Causality, VarType, Variability, VariableInfo};

/// What the importer asks `fmi*NewDiscreteStates`/`fmi3UpdateDiscreteStates`:
/// this FMU has no discrete states and no events, so every flag is false.
#[derive(Debug, Clone, Copy, Default)]
pub struct DiscreteStatesResult {
    pub new_discrete_states_needed: bool,
    pub terminate_simulation: bool,
    pub nominals_changed: bool,
    pub values_changed: bool,
    pub next_event_time: Option<f64>,
}

impl<M: Model> Instance<M> {
    fn n_states() -> usize {
        M::info().continuous_states.len()
    }

    fn state_names() -> String {
        let names: Vec<&str> = M::info()
            .continuous_states
            .iter()
            .filter_map(|(s, _)| M::info().variable(*s).map(|v| v.name))
            .collect();
        names.join(", ")
    }

    fn check_nx(func: &str, what: &str, n: usize) -> CallResult {
        let nx = Self::n_states();
        if n == nx {
            Ok(())
        } else {
            Err(Refusal::error(format!(
                "{func}: {what} = {n}, but this FMU has {nx} continuous states ({})",
                Self::state_names()
            )))
        }
    }

    fn me(&self, func: &str, op: Op) -> CallResult {
        self.require_interface(func, Interface::ModelExchange)?;
        self.require(func, op)
    }

    pub(crate) fn set_time(&mut self, func: &str, t: f64) -> CallResult {
        self.log_call(func, || format!("t = {t}"));
        self.me(func, Op::SetTime)?;
        if !t.is_finite() {
            return Err(Refusal::error(format!(
                "{func}: time = {t} is not finite; instance unchanged"
            )));
        }
        self.time = t;
        self.stale = true;
        Ok(())
    }

    pub(crate) fn enter_event_mode(&mut self, func: &str) -> CallResult {
        self.me(func, Op::EnterEventMode)?;
        self.phase = Phase::Event;
        Ok(())
    }

    pub(crate) fn update_discrete_states(
        &mut self,
        func: &str,
    ) -> CallResult<DiscreteStatesResult> {
        self.me(func, Op::UpdateDiscreteStates)?;
        Ok(DiscreteStatesResult::default())
    }

    pub(crate) fn enter_continuous_time_mode(&mut self, func: &str) -> CallResult {
        self.me(func, Op::EnterContinuousTimeMode)?;
        self.phase = Phase::ContinuousTime;
        Ok(())
    }

    /// `(enterEventMode, terminateSimulation)`: never an event, never a stop.
    pub(crate) fn completed_integrator_step(&mut self, func: &str) -> CallResult<(bool, bool)> {
        self.me(func, Op::CompletedIntegratorStep)?;
        Ok((false, false))
    }

    pub(crate) fn set_continuous_states(&mut self, func: &str, x: &[f64]) -> CallResult {
        self.log_call(func, || format!("x = {x:?}"));
        self.me(func, Op::SetContinuousStates)?;
        Self::check_nx(func, "nx", x.len())?;
        let name = |i: usize| {
            M::info()
                .variable(M::info().continuous_states[i].0)
                .map_or("?", |v| v.name)
        };
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Refusal::error(format!(
                "{func}: continuous state '{}' (x[{i}]): value {v} is not finite; instance unchanged",
                name(i)
            )));
        }
        let Some(hooks) = self.model.model_exchange() else {
            return Err(Refusal::error(format!(
                "{func}: not a Model Exchange model"
            )));
        };
        if let Err((i, reason)) = hooks.check_continuous_states(x) {
            return Err(Refusal::error(format!(
                "{func}: continuous state '{}' (x[{i}]): value {} refused: {reason}; instance unchanged",
                name(i),
                x.get(i).copied().unwrap_or(f64::NAN)
            )));
        }
        hooks.set_continuous_states(x);
        self.stale = true;
        Ok(())
    }

    pub(crate) fn get_continuous_states(&mut self, func: &str, out: &mut [f64]) -> CallResult {
        self.me(func, Op::ReadStates)?;
        Self::check_nx(func, "nx", out.len())?;
        if let Some(hooks) = self.model.model_exchange() {
            hooks.get_continuous_states(out);
        }
        self.log_call(func, || format!("-> {out:?}"));
        Self::check_state_values(func, out, false)
    }

    /// An OK status never carries a non-finite state or derivative (no allocation:
    /// this runs per right-hand-side evaluation of the importer's integrator).
    fn check_state_values(func: &str, values: &[f64], derivatives: bool) -> CallResult {
        let states = M::info().continuous_states;
        match values.iter().position(|v| !v.is_finite()) {
            None => Ok(()),
            Some(i) => {
                let vr = if derivatives {
                    states[i].1
                } else {
                    states[i].0
                };
                let name = M::info().variable(vr).map_or("?", |v| v.name);
                Err(Refusal::error(format!(
                    "{func}: '{name}' (vr {vr}) evaluates to {} with the current states, parameters and inputs",
                    values[i]
                )))
            }
        }
    }

    pub(crate) fn get_nominals(&mut self, func: &str, out: &mut [f64]) -> CallResult {
        self.me(func, Op::GetNominals)?;
        Self::check_nx(func, "nx", out.len())?;
        if let Some(hooks) = self.model.model_exchange() {
            hooks.get_nominals(out);
        }
        // A nominal is a positive magnitude; never hand out anything else.
        for v in out.iter_mut() {
            if !(v.is_finite() && *v > 0.0) {
                *v = 1.0;
            }
        }
        Ok(())
    }

    pub(crate) fn get_derivatives(&mut self, func: &str, out: &mut [f64]) -> CallResult {
        self.me(func, Op::ReadStates)?;
        Self::check_nx(func, "nx", out.len())?;
        self.fresh_outputs();
        for ((_, d), o) in M::info().continuous_states.iter().zip(out.iter_mut()) {
            *o = match self.model.bound_get_f64(*d) {
                Some(x) => x,
                None => self.model.get_f64(*d),
            };
        }
        self.log_call(func, || format!("-> {out:?}"));
        Self::check_state_values(func, out, true)
    }

    pub(crate) fn get_event_indicators(&mut self, func: &str, n: usize) -> CallResult {
        self.me(func, Op::ReadStates)?;
        if n == 0 {
            Ok(())
        } else {
            Err(Refusal::error(format!(
                "{func}: ni = {n}, but this FMU has no event indicators (its laws are continuous)"
            )))
        }
    }

    /// `unknown` may be differentiated now: an output, or (Model Exchange) the
    /// derivative of a continuous state.
    fn check_unknown(&self, func: &str, vr: u32) -> CallResult {
        self.check_role(
            func,
            vr,
            "unknown",
            |var, me| {
                var.causality == Causality::Output || (me && M::info().is_state_derivative(vr))
            },
            (
                "an output or a state derivative",
                "an output (Co-Simulation)",
            ),
        )
    }

    /// `known` may be varied: a continuous input, or (Model Exchange) a continuous state.
    fn check_known(&self, func: &str, vr: u32) -> CallResult {
        self.check_role(
            func,
            vr,
            "known",
            |var, me| {
                (var.causality == Causality::Input && var.variability == Variability::Continuous)
                    || (me && M::info().state_index(vr).is_some())
            },
            (
                "a continuous input or a continuous state",
                "a continuous input (Co-Simulation)",
            ),
        )
    }

    /// The Float64 variable `vr` may be the `role` of a derivative: `ok(variable, Model
    /// Exchange)`, else Error saying what it must be (`expected`: in Model Exchange, in
    /// Co-Simulation).
    fn check_role(
        &self,
        func: &str,
        vr: u32,
        role: &str,
        ok: impl Fn(&VariableInfo, bool) -> bool,
        expected: (&str, &str),
    ) -> CallResult {
        let var = Self::variable(vr, &[VarType::Float64], func)?;
        let me = self.interface == Interface::ModelExchange;
        if ok(var, me) {
            return Ok(());
        }
        Err(Refusal::error(format!(
            "{func}: {role} '{}' (vr {vr}) is not {}",
            var.name,
            if me { expected.0 } else { expected.1 }
        )))
    }

    /// Directional (`adjoint = false`: out[i] = sum_j d unknown_i / d known_j seed[j])
    /// or adjoint (`adjoint = true`: out[j] = sum_i seed[i] d unknown_i / d known_j)
    /// derivatives at the current point.
    pub(crate) fn directional_derivative(
        &mut self,
        func: &str,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
        out: &mut [f64],
        adjoint: bool,
    ) -> CallResult {
        self.log_call(func, || {
            format!("unknowns = {unknowns:?}, knowns = {knowns:?}, seed = {seed:?}")
        });
        if !M::info().directional_derivatives {
            return Err(Refusal::error(format!(
                "{func}: not supported: directional derivatives are not provided"
            )));
        }
        self.require(func, Op::Get)?;
        let (n_seed, n_out) = if adjoint {
            (unknowns.len(), knowns.len())
        } else {
            (knowns.len(), unknowns.len())
        };
        if seed.len() != n_seed || out.len() != n_out {
            return Err(Refusal::error(format!(
                "{func}: nSeed = {} and nSensitivity = {} must be {n_seed} and {n_out} (scalar variables)",
                seed.len(),
                out.len()
            )));
        }
        for &u in unknowns {
            self.check_unknown(func, u)?;
        }
        for &k in knowns {
            self.check_known(func, k)?;
        }
        if let Some(i) = seed.iter().position(|v| !v.is_finite()) {
            return Err(Refusal::error(format!(
                "{func}: seed[{i}] = {} is not finite",
                seed[i]
            )));
        }
        self.fresh_outputs();
        let Some(dd) = self.model.directional_derivatives() else {
            return Err(Refusal::error(format!("{func}: not supported")));
        };
        out.fill(0.0);
        for (i, &u) in unknowns.iter().enumerate() {
            for (j, &k) in knowns.iter().enumerate() {
                let p = dd
                    .partial_derivative(u, k)
                    .map_err(|r| Refusal::error(format!("{func}: d(vr {u})/d(vr {k}): {r}")))?;
                if adjoint {
                    out[j] += seed[i] * p;
                } else {
                    out[i] += p * seed[j];
                }
            }
        }
        let targets = if adjoint { knowns } else { unknowns };
        if let Some(i) = out.iter().position(|v| !v.is_finite()) {
            let name = M::info().variable(targets[i]).map_or("?", |v| v.name);
            return Err(Refusal::error(format!(
                "{func}: the derivative for '{name}' evaluates to {} at the current point",
                out[i]
            )));
        }
        Ok(())
    }
}
