//! The co-simulation master: several FMU instances, output → input connections by
//! `instance.variable` name, CSV input signals, a fixed or variable communication step,
//! Jacobi or Gauss–Seidel ordering, input derivatives, and optional step rejection with
//! FMU state rollback.
//!
//! One communication step from `t` to `t + h`:
//! 1. (rejection on) every FMU's state is saved;
//! 2. table inputs are set to their value at `t` (and, with input derivatives on, FMI 2
//!    FMUs that can interpolate inputs get the table's slope);
//! 3. **Jacobi**: every connection copies the source's output at `t` into its target, then
//!    every FMU steps; **Gauss–Seidel**: the FMUs step one after the other in the order
//!    they were added, each just after its incoming connections were copied, so an FMU
//!    added later sees the outputs at `t + h` of those added before it;
//! 4. (rejection on) if any FMU returned Discard or a monitored signal changed by more
//!    than its limit, every FMU's state is restored and the step is retried with `h/2`;
//! 5. the connections are copied again, so that the values recorded at `t + h` are
//!    consistent (direct feedthrough).
//!
//! Algebraic loops are not iterated: a loop through direct-feedthrough variables is
//! broken by the one-step delay of Jacobi or of the Gauss–Seidel order.

use std::collections::HashSet;

use crate::error::{Error, Result};
use crate::import::{Causality, FmiVersion, Fmu, Instance, Variable};
use crate::signal::Table;

/// Order in which FMUs see each other's new outputs within a communication step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Scheme {
    /// All FMUs step from the outputs at the start of the step (parallel in principle).
    #[default]
    Jacobi,
    /// FMUs step in the order they were added; each sees the newest outputs.
    GaussSeidel,
}

impl std::str::FromStr for Scheme {
    type Err = Error;
    fn from_str(s: &str) -> Result<Scheme> {
        match s {
            "jacobi" | "Jacobi" => Ok(Scheme::Jacobi),
            "gauss-seidel" | "gauss_seidel" | "GaussSeidel" | "Gauss-Seidel" => {
                Ok(Scheme::GaussSeidel)
            }
            other => Err(Error::Config(format!(
                "unknown coupling scheme \"{other}\" (jacobi, gauss-seidel)"
            ))),
        }
    }
}

/// Step rejection: when to throw a communication step away and retry it with half the
/// step (needs canGetAndSetFMUstate on every FMU).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Rejection {
    /// Retry when an FMU returns Discard from doStep (otherwise Discard is an error).
    pub on_discard: bool,
    /// `("instance.variable", limit)`: retry when the variable changes by more than
    /// `limit` (absolute) over one step.
    pub signals: Vec<(String, f64)>,
    /// The smallest step tried before giving up with an error.
    pub min_step: f64,
}

/// Variable communication step: grow after accepted steps, shrink on rejection.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VariableStep {
    /// Smallest step (also the rejection floor).
    pub min_step: f64,
    /// Largest step.
    pub max_step: f64,
}

/// How a simulation is run.
#[derive(Debug, Clone, PartialEq)]
pub struct MasterConfig {
    /// Start time.
    pub start_time: f64,
    /// Stop time.
    pub stop_time: f64,
    /// Communication step (the initial one when variable).
    pub step: f64,
    /// Tolerance passed to the FMUs (setupExperiment / enterInitializationMode).
    pub tolerance: Option<f64>,
    /// Coupling order.
    pub scheme: Scheme,
    /// FMI 2 input derivatives: for connected and table inputs of FMUs that declare
    /// canInterpolateInputs, pass the first derivative (the connection's `rate` variable
    /// where given, else a finite difference of the last two communication points; the
    /// segment slope for table inputs).
    pub input_derivatives: bool,
    /// Variable communication step (`None`: fixed step on the grid `start + k step`).
    pub variable_step: Option<VariableStep>,
    /// Step rejection (`None`: never).
    pub rejection: Option<Rejection>,
}

impl Default for MasterConfig {
    fn default() -> Self {
        MasterConfig {
            start_time: 0.0,
            stop_time: 1.0,
            step: 1e-3,
            tolerance: None,
            scheme: Scheme::Jacobi,
            input_derivatives: false,
            variable_step: None,
            rejection: None,
        }
    }
}

/// A connection between an output and an input, by `instance.variable` names.
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
pub struct Connection {
    /// Source, `instance.variable`.
    pub from: String,
    /// Target, `instance.variable`.
    pub to: String,
    /// Optional source of the time derivative of `from` (`instance.variable`), passed as
    /// the FMI 2 input derivative of `to` when input derivatives are on.
    #[serde(default)]
    pub rate: Option<String>,
    /// `target = a * source + b` (SSP unit conversions and linear transformations; not
    /// in system files). Applied to the rate as `a * rate`.
    #[serde(skip)]
    pub transform: Option<(f64, f64)>,
}

/// A resolved variable of one member.
#[derive(Debug, Clone)]
struct Port {
    member: usize,
    var: Variable,
}

#[derive(Debug, Clone)]
struct Link {
    src: Port,
    dst: Port,
    rate: Option<Port>,
    transform: Option<(f64, f64)>,
    /// Source value and time at the previous communication point (finite differences).
    prev: Option<(f64, f64)>,
}

struct TableInput {
    table: Table,
    /// (column index, target)
    targets: Vec<(usize, Port)>,
}

struct Member {
    name: String,
    inst: Instance,
}

/// Progress callback: `(t, start, stop)`.
type ProgressFn = Box<dyn FnMut(f64, f64, f64)>;

/// Counters of a finished run.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Accepted communication steps.
    pub steps: usize,
    /// Rejected (rolled back) attempts.
    pub rejected: usize,
    /// Smallest step taken.
    pub min_step: f64,
    /// Largest step taken.
    pub max_step: f64,
    /// An FMU asked to terminate before the stop time (FMI 3), at this time.
    pub terminated_at: Option<f64>,
}

/// The master. Build it with [`Master::add`], [`Master::connect`], ..., then [`Master::run`].
pub struct Master {
    cfg: MasterConfig,
    members: Vec<Member>,
    links: Vec<Link>,
    tables: Vec<TableInput>,
    recorded: Vec<(String, Port)>,
    warned: HashSet<String>,
    progress: Option<ProgressFn>,
    stats: RunStats,
}

impl Master {
    /// A master with no FMUs.
    pub fn new(cfg: MasterConfig) -> Master {
        Master {
            cfg,
            members: Vec::new(),
            links: Vec::new(),
            tables: Vec::new(),
            recorded: Vec::new(),
            warned: HashSet::new(),
            progress: None,
            stats: RunStats::default(),
        }
    }

    /// The configuration.
    pub fn config(&self) -> &MasterConfig {
        &self.cfg
    }

    /// Counters of the last run.
    pub fn stats(&self) -> RunStats {
        self.stats
    }

    /// Called after every accepted step with `(t, start, stop)`.
    pub fn on_progress(&mut self, f: impl FnMut(f64, f64, f64) + 'static) {
        self.progress = Some(Box::new(f));
    }

    /// Instantiates `fmu` under the instance name `name` (unique, no dots).
    pub fn add(&mut self, name: &str, fmu: &Fmu, logging: bool) -> Result<()> {
        self.check_name(name)?;
        let inst = fmu.instantiate(name, logging)?;
        self.add_instance(name, inst)
    }

    /// Adds an instance made by the caller (e.g. with its own log context,
    /// [`Fmu::instantiate_with_log`]) under the name `name` (unique, no dots).
    pub fn add_instance(&mut self, name: &str, inst: Instance) -> Result<()> {
        self.check_name(name)?;
        self.members.push(Member {
            name: name.to_string(),
            inst,
        });
        Ok(())
    }

    fn check_name(&self, name: &str) -> Result<()> {
        if name.is_empty() || name.contains('.') {
            return Err(Error::Config(format!(
                "instance name \"{name}\" must be non-empty and contain no '.'"
            )));
        }
        if self.members.iter().any(|m| m.name == name) {
            return Err(Error::Config(format!(
                "instance name \"{name}\" used twice"
            )));
        }
        Ok(())
    }

    /// The instance named `name`.
    pub fn instance(&mut self, name: &str) -> Option<&mut Instance> {
        self.members
            .iter_mut()
            .find(|m| m.name == name)
            .map(|m| &mut m.inst)
    }

    /// Resolves `instance.variable`; with a single FMU the instance prefix may be left out.
    fn resolve(&self, name: &str) -> Result<Port> {
        for (i, m) in self.members.iter().enumerate() {
            if let Some(var) = name
                .strip_prefix(m.name.as_str())
                .and_then(|r| r.strip_prefix('.'))
            {
                let v = m.inst.variable(var)?.clone();
                return Ok(Port { member: i, var: v });
            }
        }
        if self.members.len() == 1 {
            let v = self.members[0].inst.variable(name)?.clone();
            return Ok(Port { member: 0, var: v });
        }
        Err(Error::Config(format!(
            "\"{name}\": no instance of that name (instances: {}); write instance.variable",
            self.members
                .iter()
                .map(|m| m.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        )))
    }

    /// Sets a parameter or start value by name (before the run), parsed by the variable's
    /// type (see [`Instance::set_start`]).
    ///
    /// `*` (any run of characters) and `?` (one character) in the name set every
    /// matching variable (`*.tendonModel`, `soleus_?.activation`, `muscles.*.tendonModel`);
    /// a pattern that matches nothing is an error.
    pub fn set_start(&mut self, name: &str, value: &str) -> Result<()> {
        if !name.contains(['*', '?']) {
            let p = self.resolve(name)?;
            return self.members[p.member].inst.set_start(&p.var.name, value);
        }
        let single = self.members.len() == 1;
        let mut targets = Vec::new();
        for (i, m) in self.members.iter().enumerate() {
            for v in &m.inst.model_description().variables {
                let full = format!("{}.{}", m.name, v.name);
                if glob(name, &full) || (single && glob(name, &v.name)) {
                    targets.push((i, v.name.clone()));
                }
            }
        }
        if targets.is_empty() {
            return Err(Error::Config(format!(
                "\"{name}\": the pattern matches no variable"
            )));
        }
        for (i, v) in targets {
            self.members[i].inst.set_start(&v, value)?;
        }
        Ok(())
    }

    /// Connects an output (or any readable variable) to an input.
    pub fn connect(&mut self, c: &Connection) -> Result<()> {
        let src = self.resolve(&c.from)?;
        let dst = self.resolve(&c.to)?;
        if dst.var.causality != Causality::Input {
            return Err(Error::Variable {
                instance: self.members[dst.member].name.clone(),
                variable: dst.var.name.clone(),
                message: "a connection target must have causality input".into(),
            });
        }
        for p in [&src, &dst] {
            if !p.var.var_type.is_numeric() {
                return Err(Error::Variable {
                    instance: self.members[p.member].name.clone(),
                    variable: p.var.name.clone(),
                    message: format!("type {:?} cannot be connected", p.var.var_type),
                });
            }
        }
        if self
            .links
            .iter()
            .any(|l| l.dst.member == dst.member && l.dst.var.name == dst.var.name)
        {
            return Err(Error::Config(format!("\"{}\" is connected twice", c.to)));
        }
        let rate = c.rate.as_deref().map(|r| self.resolve(r)).transpose()?;
        self.links.push(Link {
            src,
            dst,
            rate,
            transform: c.transform,
            prev: None,
        });
        Ok(())
    }

    /// Adds an input table whose columns are named `instance.variable` (or just the
    /// variable with one FMU). Columns naming no variable are an error.
    pub fn add_inputs(&mut self, table: Table) -> Result<()> {
        let mut targets = Vec::new();
        for (i, n) in table.names.iter().enumerate() {
            let p = self.resolve(n)?;
            if !matches!(p.var.causality, Causality::Input | Causality::Parameter)
                || !p.var.var_type.is_numeric()
            {
                return Err(Error::Variable {
                    instance: self.members[p.member].name.clone(),
                    variable: p.var.name.clone(),
                    message: "an input signal must drive a numeric input".into(),
                });
            }
            targets.push((i, p));
        }
        self.tables.push(TableInput { table, targets });
        Ok(())
    }

    /// Chooses the recorded variables; `label` is the CSV column name.
    pub fn record(&mut self, names: &[String]) -> Result<()> {
        self.recorded.clear();
        for n in names {
            let p = self.resolve(n)?;
            if !p.var.var_type.is_numeric() {
                return Err(Error::Variable {
                    instance: self.members[p.member].name.clone(),
                    variable: p.var.name.clone(),
                    message: "only numeric variables can be recorded".into(),
                });
            }
            self.recorded.push((n.clone(), p));
        }
        Ok(())
    }

    /// The default selection: every output of every FMU, named `instance.variable` (just
    /// `variable` with one FMU, as fmpy does).
    pub fn default_outputs(&self) -> Vec<String> {
        let single = self.members.len() == 1;
        let mut out = Vec::new();
        for m in &self.members {
            for v in m.inst.model_description().outputs() {
                if v.is_array || !v.var_type.is_numeric() {
                    continue;
                }
                out.push(if single {
                    v.name.clone()
                } else {
                    format!("{}.{}", m.name, v.name)
                });
            }
        }
        out
    }

    fn warn_once(&mut self, key: String, msg: String) {
        if self.warned.insert(key) {
            eprintln!("warning: {msg}");
        }
    }

    fn get(&mut self, p: &Port) -> Result<f64> {
        self.members[p.member].inst.get_var(&p.var)
    }

    fn set(&mut self, p: &Port, v: f64) -> Result<()> {
        self.members[p.member].inst.set_var(&p.var, v)
    }

    /// Copies connection values into targets; `only`: just the links into that member.
    /// `t`: current communication point (for finite-difference derivatives, when
    /// `derivatives` is set).
    fn propagate(&mut self, only: Option<usize>, t: f64, derivatives: bool) -> Result<()> {
        for k in 0..self.links.len() {
            let link = self.links[k].clone();
            if only.is_some_and(|m| m != link.dst.member) {
                continue;
            }
            let v = self.get(&link.src)?;
            let (a, b) = link.transform.unwrap_or((1.0, 0.0));
            if link.transform.is_some() {
                self.set(&link.dst, a * v + b)?;
            } else {
                self.set(&link.dst, v)?;
            }
            if derivatives && self.cfg.input_derivatives {
                let d = match &link.rate {
                    Some(r) => self.get(r)?,
                    None => match link.prev {
                        Some((t0, v0)) if t > t0 => (v - v0) / (t - t0),
                        _ => 0.0,
                    },
                };
                self.set_derivative(&link.dst, a * d)?;
            }
        }
        Ok(())
    }

    /// The connection source values now.
    fn source_values(&mut self) -> Result<Vec<f64>> {
        let srcs: Vec<Port> = self.links.iter().map(|l| l.src.clone()).collect();
        srcs.iter().map(|p| self.get(p)).collect()
    }

    fn set_derivative(&mut self, p: &Port, d: f64) -> Result<()> {
        let m = &self.members[p.member];
        let md = m.inst.model_description();
        let key = format!("{}.{}", m.name, p.var.name);
        if !p.var.var_type.is_real() {
            return Ok(());
        }
        if md.fmi_version != FmiVersion::Fmi2 {
            self.warn_once(
                key.clone(),
                format!("{key}: FMI 3 has no input derivatives; the derivative is not passed"),
            );
            return Ok(());
        }
        if !md.co_simulation.can_interpolate_inputs {
            self.warn_once(
                key.clone(),
                format!("{key}: the FMU cannot interpolate inputs; the derivative is not passed"),
            );
            return Ok(());
        }
        let vr = p.var.value_reference;
        self.members[p.member]
            .inst
            .set_input_derivatives(&[vr], 1, &[d])
    }

    fn apply_tables(&mut self, t: f64, derivatives: bool) -> Result<()> {
        for k in 0..self.tables.len() {
            for j in 0..self.tables[k].targets.len() {
                let (col, p) = self.tables[k].targets[j].clone();
                let continuous = p.var.var_type.is_real()
                    && p.var.variability == crate::import::Variability::Continuous;
                let v = if continuous {
                    self.tables[k].table.value(col, t)
                } else {
                    self.tables[k].table.value_hold(col, t)
                };
                self.set(&p, v)?;
                if continuous && derivatives && self.cfg.input_derivatives {
                    let d = self.tables[k].table.slope(col, t);
                    self.set_derivative(&p, d)?;
                }
            }
        }
        Ok(())
    }

    fn sample(&mut self) -> Result<Vec<f64>> {
        let ports: Vec<Port> = self.recorded.iter().map(|(_, p)| p.clone()).collect();
        ports.iter().map(|p| self.get(p)).collect()
    }

    fn validate(&self) -> Result<()> {
        let c = &self.cfg;
        if !(c.step > 0.0 && c.step.is_finite()) {
            return Err(Error::Config(format!("step must be > 0 (got {})", c.step)));
        }
        if c.stop_time.partial_cmp(&c.start_time) != Some(std::cmp::Ordering::Greater) {
            return Err(Error::Config(format!(
                "stop time {} must be after start time {}",
                c.stop_time, c.start_time
            )));
        }
        if self.members.is_empty() {
            return Err(Error::Config("no FMU in the system".into()));
        }
        let needs_variable = c.variable_step.is_some() || c.rejection.is_some();
        for m in &self.members {
            let cs = &m.inst.model_description().co_simulation;
            if needs_variable && !cs.can_handle_variable_step {
                return Err(Error::Config(format!(
                    "instance '{}': variable step or step rejection needs \
                     canHandleVariableCommunicationStepSize, which the FMU does not declare",
                    m.name
                )));
            }
            if c.rejection.is_some() && !m.inst.can_save_state() {
                return Err(Error::Config(format!(
                    "instance '{}': step rejection needs get/set FMU state, which the FMU \
                     does not provide",
                    m.name
                )));
            }
        }
        Ok(())
    }

    /// Initialises every FMU, then steps to the stop time, recording the selected
    /// variables (every output by default) at each communication point (fixed step: the
    /// grid `start + k step` and the stop time; variable step: every accepted step).
    pub fn run(&mut self) -> Result<Table> {
        self.validate()?;
        if self.recorded.is_empty() {
            let names = self.default_outputs();
            self.record(&names)?;
        }
        let (t0, t_end) = (self.cfg.start_time, self.cfg.stop_time);
        let monitors: Vec<(Port, f64)> = match &self.cfg.rejection {
            Some(r) => r
                .signals
                .iter()
                .map(|(n, lim)| Ok((self.resolve(n)?, *lim)))
                .collect::<Result<_>>()?,
            None => Vec::new(),
        };

        // Initialisation: inputs and connections are set inside initialization mode so
        // that each FMU initialises with them (two passes for chains).
        let tol = self.cfg.tolerance;
        for m in &mut self.members {
            m.inst.enter_initialization_mode(tol, t0, Some(t_end))?;
        }
        self.apply_tables(t0, false)?;
        self.propagate(None, t0, false)?;
        self.propagate(None, t0, false)?;
        for m in &mut self.members {
            m.inst.exit_initialization_mode()?;
        }
        self.apply_tables(t0, false)?;
        self.propagate(None, t0, false)?;

        let mut table = Table::new(self.recorded.iter().map(|(n, _)| n.clone()).collect());
        let row = self.sample()?;
        table.push(t0, &row);
        self.stats = RunStats {
            min_step: f64::INFINITY,
            ..RunStats::default()
        };

        let eps = 1e-9 * self.cfg.step.max((t_end - t0).abs() * 1e-6);
        let mut t = t0;
        let mut k: u64 = 0; // fixed-step grid index
        let mut h = self.cfg.step;
        let min_step = self
            .cfg
            .variable_step
            .map(|v| v.min_step)
            .or(self.cfg.rejection.as_ref().map(|r| r.min_step))
            .unwrap_or(0.0)
            .max(1e-14);
        'outer: while t < t_end - eps {
            // The target of this macro step.
            let target = match self.cfg.variable_step {
                None => (t0 + (k + 1) as f64 * self.cfg.step).min(t_end),
                Some(v) => (t + h.clamp(v.min_step, v.max_step)).min(t_end),
            };
            if self.cfg.variable_step.is_none() {
                h = h.min(target - t);
            } else {
                h = target - t;
            }
            // Sub-steps until the target is reached (more than one only after rejection).
            while t < target - eps {
                let hh = h.min(target - t);
                let (accepted, ratio, terminate) = self.attempt(t, hh, &monitors)?;
                if !accepted {
                    self.stats.rejected += 1;
                    h = hh / 2.0;
                    if h < min_step {
                        return Err(Error::Config(format!(
                            "step rejected at t = {t} with h = {hh}: below the minimum step \
                             {min_step}"
                        )));
                    }
                    continue;
                }
                t = if (target - (t + hh)).abs() <= eps {
                    target
                } else {
                    t + hh
                };
                self.stats.steps += 1;
                self.stats.min_step = self.stats.min_step.min(hh);
                self.stats.max_step = self.stats.max_step.max(hh);
                if let Some(v) = self.cfg.variable_step {
                    // Grow by up to 2 (halve at most) from the monitored change ratio.
                    let f = if ratio > 0.0 {
                        (0.8 / ratio.sqrt()).clamp(0.5, 2.0)
                    } else {
                        2.0
                    };
                    h = (hh * f).clamp(v.min_step, v.max_step);
                    if terminate {
                        self.stats.terminated_at = Some(t);
                    }
                    break;
                }
                if terminate {
                    self.stats.terminated_at = Some(t);
                    break;
                }
            }
            if self.cfg.variable_step.is_none() {
                k += 1;
                // Back to the nominal step after a rejected macro step.
                h = self.cfg.step;
            }
            let row = self.sample()?;
            table.push(t, &row);
            if let Some(p) = self.progress.as_mut() {
                p(t, t0, t_end);
            }
            if self.stats.terminated_at.is_some() {
                eprintln!("note: an FMU requested termination at t = {t}");
                break 'outer;
            }
        }
        for m in &mut self.members {
            m.inst.terminate()?;
        }
        if self.stats.steps == 0 {
            self.stats.min_step = 0.0;
        }
        Ok(table)
    }

    /// One attempt of a step from `t` of length `h`. Returns (accepted, the largest
    /// monitored change / limit, an FMU asked to terminate).
    fn attempt(&mut self, t: f64, h: f64, monitors: &[(Port, f64)]) -> Result<(bool, f64, bool)> {
        let rejection = self.cfg.rejection.clone();
        if rejection.is_some() {
            for m in &mut self.members {
                m.inst.save_state()?;
            }
        }
        let before: Vec<f64> = monitors
            .iter()
            .map(|(p, _)| self.get(p))
            .collect::<Result<_>>()?;
        let sources_at_t = self.source_values()?;
        self.apply_tables(t, true)?;
        let mut discarded = false;
        let mut terminate = false;
        let no_prior = rejection.is_none();
        match self.cfg.scheme {
            Scheme::Jacobi => {
                self.propagate(None, t, true)?;
                for m in &mut self.members {
                    let r = m.inst.do_step(t, h, no_prior)?;
                    discarded |= r.discarded;
                    terminate |= r.terminate;
                }
            }
            Scheme::GaussSeidel => {
                for i in 0..self.members.len() {
                    self.propagate(Some(i), t, true)?;
                    let r = self.members[i].inst.do_step(t, h, no_prior)?;
                    discarded |= r.discarded;
                    terminate |= r.terminate;
                }
            }
        }
        if discarded && !rejection.as_ref().is_some_and(|r| r.on_discard) {
            let who: Vec<&str> = self.members.iter().map(|m| m.name.as_str()).collect();
            return Err(Error::Config(format!(
                "doStep returned Discard at t = {t} (h = {h}) in one of [{}]; enable \
                 rejection on discard to retry with a smaller step",
                who.join(", ")
            )));
        }
        let mut ratio = 0.0f64;
        for ((p, lim), b) in monitors.iter().zip(&before) {
            let a = self.get(p)?;
            let r = if *lim > 0.0 { (a - b).abs() / lim } else { 0.0 };
            ratio = ratio.max(if r.is_nan() { f64::INFINITY } else { r });
        }
        if discarded || ratio > 1.0 {
            for m in &mut self.members {
                m.inst.restore_state()?;
            }
            // Restore the connected inputs too (the FMU state includes them, but be
            // explicit for the next attempt).
            return Ok((false, ratio, false));
        }
        for (l, v) in self.links.iter_mut().zip(sources_at_t) {
            l.prev = Some((t, v));
        }
        self.propagate(None, t + h, false)?;
        Ok((true, ratio, terminate))
    }
}

/// `name` matches `pattern`: `*` any run of characters (also none), `?` one character.
pub fn glob(pattern: &str, name: &str) -> bool {
    let (p, n): (Vec<char>, Vec<char>) = (pattern.chars().collect(), name.chars().collect());
    // the last `*` seen and where in `name` it resumes: linear backtracking
    let (mut i, mut j, mut star, mut resume) = (0, 0, None, 0);
    while j < n.len() {
        if i < p.len() && (p[i] == '?' || p[i] == n[j]) {
            i += 1;
            j += 1;
        } else if i < p.len() && p[i] == '*' {
            star = Some(i);
            resume = j;
            i += 1;
        } else if let Some(s) = star {
            i = s + 1;
            resume += 1;
            j = resume;
        } else {
            return false;
        }
    }
    p[i..].iter().all(|&c| c == '*')
}

#[cfg(test)]
mod glob_tests {
    use super::glob;

    #[test]
    fn stars_and_question_marks() {
        assert!(glob("*.tendonModel", "soleus_r.tendonModel"));
        assert!(glob("soleus_?.activation", "soleus_l.activation"));
        assert!(!glob("soleus_?.activation", "soleus_rr.activation"));
        assert!(glob("m.*.x*", "m.a.b.xyz"));
        assert!(glob("*", ""));
        assert!(!glob("*.tendonModel", "soleus_r.tendonModelX"));
        assert!(!glob("a*b", "acd"));
        assert!(glob("a*b*c", "aXbYbZc"));
    }
}
