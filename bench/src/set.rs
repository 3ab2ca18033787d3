//! Many muscles in one FMU: the muscle-set FMU (`SetN.fmu`, N = 1, 10, 100, 1000) against
//! N separate HillMuscle instances, both through fmi-import (FMI 2), 1 kHz communication
//! steps, one core.
//!
//! ```text
//! hillbench set-tables DIR [--quick]   DIR/set{N}.toml: the 18 Gait10dof18musc muscles
//!                                      repeated with suffixes _k (muscle i = base i mod 18,
//!                                      k = i / 18), N = 1, 10, 100, 1000 (--quick: 1, 10)
//! hillbench sets OUT [--quick]         the benchmark; needs target/fmu/fmi2/SetN.fmu
//!                                      (cargo run --release -p package -- --muscles
//!                                      DIR/setN.toml --name SetN); writes OUT/sets.json
//! ```
//!
//! Scenario: muscle i follows L = LMopt + LTs + 0.05 LMopt sin(2 pi t + phi_i) with
//! totalLengthRate given, phi_i = 2 pi frac(0.618034 i). Row set `none`: activation 1
//! (activationDynamics = none); row set `firstOrder`: activationDynamics = firstOrder,
//! excitation u = 0.5 + 0.4 sin(4 pi t + phi_i) held per step. Columns: CPU s per simulated
//! s (median of the repetitions, process CPU clock), real-time factor, RHS evaluations per
//! muscle-step (the logSolver messages of an untimed run), serialized FMU state / N, and
//! max over muscles and time of |FT - FT_ref| / F0, FT_ref the single HillMuscle FMU with
//! the same parameters and inputs at relativeTolerance 1e-10.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use fmi_import::fmi2::{Fmi2Slave, Instantiate};
use fmi_import::logger::{LogContext, LogMessage};
use fmi_import::{Causality, Fmu, Slave};
use muscle_set::{MuscleSet, MuscleSpec};

use crate::{cpu_time, median};

const H: f64 = 1e-3;
const BASE: &str = "data/opensim/Gait10dof18musc/subject01.osim";

/// N of the sets: HILLBENCH_SET_N (a comma list, e.g. `1,10,100`), else 1, 10, 100, 1000,
/// 10,000 (--quick: 1, 10).
fn sizes(quick: bool) -> Vec<usize> {
    sizes_or(if quick {
        &[1, 10]
    } else {
        &[1, 10, 100, 1000, 10_000]
    })
}

/// HILLBENCH_SET_N (a comma list), else `default`.
fn sizes_or(default: &[usize]) -> Vec<usize> {
    match std::env::var("HILLBENCH_SET_N") {
        Ok(s) => s
            .split(',')
            .map(|x| {
                x.trim()
                    .parse()
                    .expect("HILLBENCH_SET_N: a comma list of N")
            })
            .collect(),
        Err(_) => default.to_vec(),
    }
}

/// The N-muscle set: Gait10dof18musc's muscles repeated, `<name>_<k>`.
pub fn make_set(base: &MuscleSet, n: usize) -> MuscleSet {
    let muscles = (0..n)
        .map(|i| {
            let b = &base.muscles[i % base.muscles.len()];
            MuscleSpec {
                name: format!("{}_{}", b.name, i / base.muscles.len()),
                ..b.clone()
            }
        })
        .collect();
    MuscleSet {
        name: format!("Set{n}"),
        muscles,
    }
}

/// The second committed model whose muscles span the hard table's parameter ranges.
const SECOND: &str = "data/opensim/Gait2354/subject01_simbody_adjusted.osim";

pub fn tables(root: &Path, dir: &Path, quick: bool) {
    let base = muscle_set::read_file(root.join(BASE)).unwrap_or_else(|e| panic!("{e}"));
    let mut pool = base.muscles.clone();
    pool.extend(
        muscle_set::read_file(root.join(SECOND))
            .unwrap_or_else(|e| panic!("{e}"))
            .muscles,
    );
    std::fs::create_dir_all(dir).expect("create DIR");
    for n in sizes(quick) {
        for (name, set) in [("set", make_set(&base, n)), ("hard", hard_set(&pool, n))] {
            let path = dir.join(format!("{name}{n}.toml"));
            muscle_set::table::write_file(&set, &path).expect("write table");
            println!("{}", path.display());
        }
    }
}

#[path = "../../crates/muscle-unit/tests/common/rng.rs"]
mod rng;
use rng::Rng;

/// The hard table: N muscles whose parameters are drawn independently, each from a
/// random muscle of the committed models (the lengths from one, the shape ratios, strain,
/// stiffness, speed, pennation and damping from others), both force–velocity laws; a
/// draw the physics refuses is drawn again.
pub fn hard_set(pool: &[MuscleSpec], n: usize) -> MuscleSet {
    let mut r = Rng(0x9e37_79b9_7f4a_7c15 ^ n as u64);
    let muscles = (0..n)
        .map(|i| loop {
            let b = r.pick(pool).clone();
            let mut p = b.params;
            let lm = p.lm_opt;
            let other = |r: &mut Rng| r.pick(pool).params;
            p.lts = other(&mut r).lts / other(&mut r).lm_opt * lm;
            let q = other(&mut r);
            (p.eps0, p.jt) = (q.eps0, q.jt);
            p.vmax = {
                let q = other(&mut r);
                q.vmax / q.lm_opt
            } * lm;
            let q = other(&mut r);
            (p.mu, p.sigma) = (q.mu / q.lm_opt * lm, q.sigma / q.lm_opt * lm);
            let q = other(&mut r);
            p.c1 = q.c1 / (q.f0 * q.lm_opt) * p.f0 * lm;
            p.c2 = q.c2;
            p.penn0 = other(&mut r).penn0;
            let q = other(&mut r);
            (p.fecc, p.se, p.damping, p.k) = (q.fecc, q.se, q.damping, q.k);
            p.law = if r.next() < 0.5 {
                muscle_unit::ForceVelocityLaw::Thesis
            } else {
                muscle_unit::ForceVelocityLaw::EccentricSaturating
            };
            if p.validate().is_ok() {
                break MuscleSpec {
                    name: format!("{}_h{i}", b.name),
                    params: p,
                    ..b
                };
            }
        })
        .collect();
    MuscleSet {
        name: format!("Hard{n}"),
        muscles,
    }
}

#[derive(Clone, Copy, PartialEq)]
enum Act {
    /// activation input 1
    None,
    /// first-order activation dynamics, a smooth excitation
    FirstOrder,
    /// activation input jumping 0 <-> 1 every 50 ms (the hard scenario)
    Jumps,
    /// first-order activation dynamics, the excitation jumping 0 <-> 1 every 50 ms
    ExcitationJumps,
}

impl Act {
    fn name(self) -> &'static str {
        match self {
            Act::None => "none",
            Act::FirstOrder => "firstOrder",
            Act::Jumps => "jumps",
            Act::ExcitationJumps => "excitationJumps",
        }
    }
    fn dynamics(self) -> bool {
        matches!(self, Act::FirstOrder | Act::ExcitationJumps)
    }
    /// The variable set every step, if any.
    fn stepped(self) -> Option<&'static str> {
        match self {
            Act::None => None,
            Act::Jumps => Some("activation"),
            Act::FirstOrder | Act::ExcitationJumps => Some("excitation"),
        }
    }
}

/// A row set of the benchmark: the table (`set`: Gait10dof18musc repeated, `hard`:
/// random parameters over the committed models' ranges), the activation input and the
/// communication step.
#[derive(Clone, Copy)]
struct Scenario {
    table: &'static str,
    act: Act,
    h: f64,
}

const SCENARIOS: [Scenario; 5] = [
    Scenario {
        table: "set",
        act: Act::None,
        h: 1e-3,
    },
    Scenario {
        table: "set",
        act: Act::FirstOrder,
        h: 1e-3,
    },
    Scenario {
        table: "hard",
        act: Act::Jumps,
        h: 1e-3,
    },
    Scenario {
        table: "hard",
        act: Act::Jumps,
        h: 1e-2,
    },
    Scenario {
        table: "hard",
        act: Act::ExcitationJumps,
        h: 1e-3,
    },
];

/// The prescribed inputs of one muscle.
#[derive(Clone, Copy)]
struct Drive {
    l0: f64,
    amp: f64,
    phase: f64,
}

impl Drive {
    fn new(m: &MuscleSpec, i: usize) -> Self {
        Drive {
            l0: m.params.lm_opt + m.params.lts,
            amp: 0.05 * m.params.lm_opt,
            phase: 2.0 * PI * (0.618034 * i as f64).fract(),
        }
    }
    /// (L, dL/dt, the activation or excitation input) at t.
    fn at(&self, t: f64, act: Act) -> (f64, f64, f64) {
        let w = 2.0 * PI;
        let x = w * t + self.phase;
        let u = match act {
            Act::None => 1.0,
            Act::FirstOrder => 0.5 + 0.4 * (2.0 * w * t + self.phase).sin(),
            // 0 <-> 1 every 50 ms, the muscles' jumps spread over the period
            Act::Jumps | Act::ExcitationJumps => {
                let k = (t / 0.05 + self.phase / (2.0 * PI)).floor() as i64;
                if k % 2 == 0 {
                    1.0
                } else {
                    0.0
                }
            }
        };
        (self.l0 + self.amp * x.sin(), self.amp * w * x.cos(), u)
    }
}

/// RHS evaluations and integrated muscle-steps reported in logSolver (the counting runs).
static RHS: AtomicU64 = AtomicU64::new(0);
static SOLVER_STEPS: AtomicU64 = AtomicU64::new(0);

fn count_solver(m: &LogMessage) {
    if m.category != "logSolver" {
        return;
    }
    // "t = .., h = ..: S steps, R rejected, X RHS, J Jacobians, next h = .." (HillMuscle)
    if let Some(x) = m
        .message
        .split(", ")
        .find_map(|p| p.strip_suffix(" RHS"))
        .and_then(|x| x.trim().parse::<u64>().ok())
    {
        RHS.fetch_add(x, Ordering::Relaxed);
        // a set logs one line per step: "..: K of N muscles integrated: .."
        let integrated = m
            .message
            .split_once(" of ")
            .and_then(|(a, _)| a.rsplit(' ').next())
            .and_then(|k| k.parse::<u64>().ok())
            .filter(|_| m.message.contains(" muscles integrated"))
            .unwrap_or(1);
        SOLVER_STEPS.fetch_add(integrated, Ordering::Relaxed);
    }
}

fn instantiate(fmu: &Fmu, name: &str, count: bool) -> Fmi2Slave {
    let uri = fmu.resource_uri();
    let mut s = fmu
        .instantiate_fmi2(Instantiate {
            name,
            fmu_type: fmi_import::types::FMI2_CO_SIMULATION,
            guid: &fmu.model_description().guid,
            resource_location: Some(&uri),
            logging_on: count,
            log: if count {
                LogContext::Function(count_solver)
            } else {
                LogContext::Stderr {
                    instance: name.into(),
                    verbose: false,
                }
            },
        })
        .expect("fmi2Instantiate");
    if count {
        s.set_debug_logging(true, &["logSolver"])
            .expect("fmi2SetDebugLogging");
    }
    s
}

fn set_by_name(s: &mut Fmi2Slave, fmu: &Fmu, name: &str, x: f64) {
    let v = fmu
        .model_description()
        .variable(name)
        .unwrap_or_else(|| panic!("no variable {name}"));
    s.set_numeric(v.var_type, &[v.value_reference], &[x])
        .unwrap_or_else(|e| panic!("{name}: {e}"));
}

/// The activation input of the muscle whose variables start with `prefix`, at t = 0:
/// the excitation `u` through first-order dynamics, or the activation `u`.
fn set_activation(s: &mut Fmi2Slave, fmu: &Fmu, prefix: &str, act: Act, u: f64) {
    if act.dynamics() {
        set_by_name(s, fmu, &format!("{prefix}activationDynamics"), 2.0);
        set_by_name(s, fmu, &format!("{prefix}excitation"), u);
    } else {
        set_by_name(s, fmu, &format!("{prefix}activation"), u);
    }
}

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.model_description()
        .variable(name)
        .unwrap_or_else(|| panic!("no variable {name}"))
        .value_reference
}

/// What the stepping loop drives: one set instance or N HillMuscle instances.
enum Target {
    Set {
        s: Fmi2Slave,
        l_vrs: Vec<u32>,
        u_vrs: Vec<u32>,
        ft_vrs: Vec<u32>,
    },
    Separate {
        s: Vec<Fmi2Slave>,
        l_vrs: [u32; 2],
        u_vr: u32,
        ft_vr: u32,
    },
}

/// What a run instantiates: the FMU, the muscles and their drives, the activation
/// input, the tolerance, whether the solver's work is counted.
#[derive(Clone, Copy)]
struct Setup<'a> {
    fmu: &'a Fmu,
    muscles: &'a MuscleSet,
    drives: &'a [Drive],
    act: Act,
    rtol: f64,
    count: bool,
}

impl Target {
    /// One set instance: the tolerance, the activation inputs and the lengths at t = 0,
    /// initialised.
    fn set(setup: &Setup) -> Self {
        let Setup {
            fmu,
            muscles,
            drives,
            act,
            rtol,
            count,
        } = *setup;
        let n = muscles.muscles.len();
        let mut s = instantiate(fmu, "set", count);
        let names: Vec<&str> = muscles.muscles.iter().map(|m| m.name.as_str()).collect();
        set_by_name(&mut s, fmu, "relativeTolerance", rtol);
        let mut l_vrs = Vec::with_capacity(2 * n);
        let mut vals = Vec::with_capacity(2 * n);
        for (name, d) in names.iter().zip(drives) {
            let (l, ld, u) = d.at(0.0, act);
            l_vrs.push(vr(fmu, &format!("{name}.totalLength")));
            l_vrs.push(vr(fmu, &format!("{name}.totalLengthRate")));
            vals.extend([l, ld]);
            set_activation(&mut s, fmu, &format!("{name}."), act, u);
        }
        s.set_real(&l_vrs, &vals).expect("set");
        s.enter_initialization_mode(None, 0.0, None).expect("init");
        s.exit_initialization_mode().expect("exit init");
        let stepped = act.stepped().unwrap_or("excitation");
        let u_vrs = names
            .iter()
            .map(|m| vr(fmu, &format!("{m}.{stepped}")))
            .collect();
        let ft_vrs = names
            .iter()
            .map(|m| vr(fmu, &format!("{m}.tendonForce")))
            .collect();
        Target::Set {
            s,
            l_vrs,
            u_vrs,
            ft_vrs,
        }
    }

    /// One HillMuscle instance per muscle, each given the muscle's parameters,
    /// initialised.
    fn separate(setup: &Setup) -> Self {
        let (fmu, muscles, act, rtol) = (setup.fmu, setup.muscles, setup.act, setup.rtol);
        let mut v = Vec::with_capacity(muscles.muscles.len());
        for (m, d) in muscles.muscles.iter().zip(setup.drives) {
            let mut s = instantiate(fmu, &m.name, setup.count);
            set_by_name(&mut s, fmu, "relativeTolerance", rtol);
            // every parameter the set gives its unit (law, pennation, damping included),
            // from the same source as the set's XML and resources
            for v in &fmu.model_description().variables {
                if v.causality != Causality::Parameter {
                    continue;
                }
                if let Some(x) = muscle_set::fmu::start_value(m, &v.name) {
                    set_by_name(&mut s, fmu, &v.name, x);
                }
            }
            let (l, ld, u) = d.at(0.0, act);
            set_activation(&mut s, fmu, "", act, u);
            set_by_name(&mut s, fmu, "totalLength", l);
            set_by_name(&mut s, fmu, "totalLengthRate", ld);
            s.enter_initialization_mode(None, 0.0, None).expect("init");
            s.exit_initialization_mode().expect("exit init");
            v.push(s);
        }
        Target::Separate {
            s: v,
            l_vrs: [vr(fmu, "totalLength"), vr(fmu, "totalLengthRate")],
            u_vr: vr(fmu, act.stepped().unwrap_or("excitation")),
            ft_vr: vr(fmu, "tendonForce"),
        }
    }

    /// The tendon forces of all muscles into `out`.
    fn tendon_forces(&mut self, out: &mut [f64]) {
        match self {
            Target::Set { s, ft_vrs, .. } => s.get_real(ft_vrs, out).expect("get"),
            Target::Separate { s, ft_vr, .. } => {
                for (i, s) in s.iter_mut().enumerate() {
                    s.get_real(&[*ft_vr], &mut out[i..i + 1]).expect("get");
                }
            }
        }
    }

    /// Sets the inputs at `t`, steps by `h` and reads the tendon forces into `out`
    /// (`lvals`, `uvals`: the set's input buffers, allocated once).
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        drives: &[Drive],
        (t, h): (f64, f64),
        act: Act,
        lvals: &mut [f64],
        uvals: &mut [f64],
        out: &mut [f64],
    ) {
        let stepped = act.stepped().is_some();
        match self {
            Target::Set {
                s,
                l_vrs,
                u_vrs,
                ft_vrs,
            } => {
                for (i, d) in drives.iter().enumerate() {
                    let (l, ld, u) = d.at(t, act);
                    lvals[2 * i] = l;
                    lvals[2 * i + 1] = ld;
                    uvals[i] = u;
                }
                s.set_real(l_vrs, lvals).expect("set");
                if stepped {
                    s.set_real(u_vrs, uvals).expect("set");
                }
                s.do_step(t, h, true).expect("doStep");
                s.get_real(ft_vrs, out).expect("get");
            }
            Target::Separate {
                s,
                l_vrs,
                u_vr,
                ft_vr,
            } => {
                for (i, (s, d)) in s.iter_mut().zip(drives).enumerate() {
                    let (l, ld, u) = d.at(t, act);
                    s.set_real(l_vrs, &[l, ld]).expect("set");
                    if stepped {
                        s.set_real(&[*u_vr], &[u]).expect("set");
                    }
                    s.do_step(t, h, true).expect("doStep");
                    s.get_real(&[*ft_vr], &mut out[i..i + 1]).expect("get");
                }
            }
        }
    }
}

struct Run {
    cpu: f64,
    /// FT of muscle i at step k: ft[k * n + i] (k = 0: after initialisation).
    ft: Vec<f64>,
}

/// Instantiates and initialises (untimed), then steps `steps` times (timed).
#[allow(clippy::too_many_arguments)]
fn run(
    fmu: &Fmu,
    set: Option<&MuscleSet>,
    muscles: &MuscleSet,
    (act, h): (Act, f64),
    rtol: f64,
    steps: usize,
    count: bool,
) -> Run {
    let n = muscles.muscles.len();
    let drives: Vec<Drive> = muscles
        .muscles
        .iter()
        .enumerate()
        .map(|(i, m)| Drive::new(m, i))
        .collect();
    let setup = Setup {
        fmu,
        muscles,
        drives: &drives,
        act,
        rtol,
        count,
    };
    let mut target = match set {
        Some(_) => Target::set(&setup),
        None => Target::separate(&setup),
    };
    let mut ft = vec![0.0; (steps + 1) * n];
    // outputs after initialisation
    target.tendon_forces(&mut ft[..n]);
    let mut lvals = vec![0.0; 2 * n];
    let mut uvals = vec![0.0; n];
    let c0 = cpu_time();
    for k in 0..steps {
        let t = k as f64 * h;
        let out = &mut ft[(k + 1) * n..(k + 2) * n];
        target.step(&drives, (t, h), act, &mut lvals, &mut uvals, out);
    }
    let cpu = cpu_time() - c0;
    Run { cpu, ft }
}

/// max over muscles and steps of |a - b| / F0.
fn max_err(a: &[f64], b: &[f64], muscles: &MuscleSet) -> f64 {
    let n = muscles.muscles.len();
    a.iter()
        .zip(b)
        .enumerate()
        .map(|(j, (x, y))| (x - y).abs() / muscles.muscles[j % n].params.f0)
        .fold(0.0, f64::max)
}

fn fmu_dir(root: &Path) -> PathBuf {
    std::env::var_os("HILLBENCH_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/fmu"))
}

/// Bytes of fmi2SerializeFMUstate after init and one step.
fn state_bytes(fmu: &Fmu) -> usize {
    let mut s = instantiate(fmu, "size", false);
    s.enter_initialization_mode(None, 0.0, None).expect("init");
    s.exit_initialization_mode().expect("exit init");
    s.do_step(0.0, H, true).expect("doStep");
    s.serialize_state().expect("serialize").len()
}

/// The rows of one N: the set on each chunk path this CPU runs ("set off": every muscle
/// on its own, the path before batching; docs/batched.md), then the separate instances.
fn variants() -> Vec<(&'static str, Option<&'static str>)> {
    let mut v = vec![("set off", Some("off"))];
    for isa in lanes::Isa::ALL.into_iter().filter(|i| i.available()) {
        let label = match isa {
            lanes::Isa::Scalar => "set scalar",
            lanes::Isa::Avx2 => "set avx2",
            lanes::Isa::Avx512 => "set avx512",
        };
        v.push((label, Some(isa.name())));
    }
    v.push(("separate", None));
    // HILLBENCH_SET_PATHS = a comma list of labels (e.g. `set avx512,separate`): those
    // rows alone (for a profile of one path)
    if let Ok(only) = std::env::var("HILLBENCH_SET_PATHS") {
        v.retain(|(label, _)| only.split(',').any(|o| o.trim() == *label));
    }
    v
}

/// What every row of one (N, scenario) needs.
struct Rows<'a> {
    hill: &'a Fmu,
    set_fmu: &'a Fmu,
    muscles: &'a MuscleSet,
    sc: Scenario,
    t_end: f64,
    reps: usize,
    set_state: usize,
    hill_state: usize,
}

impl Rows<'_> {
    /// The rows of every chunk path and the separate instances, against separate
    /// HillMuscle instances at relativeTolerance 1e-10.
    fn run_all(&self, rtol: f64, json: &mut String, first: &mut bool) {
        let (n, sc) = (self.muscles.muscles.len(), self.sc);
        let steps = (self.t_end / sc.h).round() as usize;
        let drive = (sc.act, sc.h);
        let reference = run(self.hill, None, self.muscles, drive, 1e-10, steps, false);
        for (label, isa) in variants() {
            // the set's chunk path is read at instantiation (lanes::Isa::from_env)
            std::env::set_var("HILLMUSCLE_ISA", isa.unwrap_or("off"));
            let set = isa.is_some().then_some(self.muscles);
            let fmu = if set.is_some() {
                self.set_fmu
            } else {
                self.hill
            };
            let mut samples = Vec::with_capacity(self.reps);
            let mut err = 0.0;
            for _ in 0..self.reps {
                let r = run(fmu, set, self.muscles, drive, rtol, steps, false);
                err = max_err(&r.ft, &reference.ft, self.muscles);
                samples.push(r.cpu / self.t_end);
            }
            let cpu = median(&mut samples);
            RHS.store(0, Ordering::Relaxed);
            SOLVER_STEPS.store(0, Ordering::Relaxed);
            let counted = run(fmu, set, self.muscles, drive, rtol, steps, true);
            let rhs = RHS.load(Ordering::Relaxed) as f64;
            let integrated = SOLVER_STEPS.load(Ordering::Relaxed) as f64;
            // rigid muscles with the activation input integrate nothing
            assert!(
                integrated <= (n * steps) as f64,
                "at most one logSolver count per muscle-step"
            );
            // logging must not change the result
            assert_eq!(max_err(&counted.ft, &reference.ft, self.muscles), err);
            let rhs_per = rhs / (n * steps) as f64;
            let us = cpu / (n as f64 / sc.h) * 1e6;
            let state = if set.is_some() {
                self.set_state as f64 / n as f64
            } else {
                self.hill_state as f64
            };
            let (table, act, h_ms) = (sc.table, sc.act.name(), sc.h * 1e3);
            println!(
                "| {n} | {table} | {act} | {h_ms} | {label} | {cpu:.3e} | {:.3} | {us:.3} | {rhs_per:.2} | {state:.0} | {err:.2e} |",
                1.0 / cpu
            );
            let _ = write!(
                crate::json_entry(json, first),
                "    {{\"n\": {n}, \"table\": \"{table}\", \"activation\": \"{act}\", \"h\": {}, \"fmu\": \"{label}\", \"sim_s\": {}, \"reps\": {}, \"cpu_per_sim_s\": {cpu:e}, \"realtime_factor\": {:e}, \"us_per_muscle_step\": {us:e}, \"rhs_per_muscle_step\": {rhs_per:e}, \"state_bytes_per_muscle\": {state:e}, \"max_dft_over_f0_vs_rtol1e-10\": {err:e}}}",
                sc.h,
                self.t_end,
                self.reps,
                1.0 / cpu
            );
        }
    }
}

/// The simulated time of one run of N muscles.
fn sim_time(n: usize, quick: bool) -> f64 {
    if quick {
        0.1
    } else if n >= 10_000 {
        0.05
    } else if n >= 1000 {
        0.2
    } else {
        2.0
    }
}

pub fn bench(root: &Path, tables: &Path, out: &Path, quick: bool) {
    let dir = fmu_dir(root).join("fmi2");
    let hill = Fmu::load(dir.join("HillMuscle.fmu")).expect("load HillMuscle.fmu");
    let hill_state = state_bytes(&hill);
    let unit = std::mem::size_of::<muscle_unit::Unit>();
    println!(
        "size_of::<muscle_unit::Unit>() = {unit} B; HillMuscle serialized FMU state {hill_state} B"
    );
    let rtol = 1e-6; // relativeTolerance's default
    let mut json = String::from("{\n  \"runs\": [\n");
    let mut first = true;
    println!(
        "| N | table | activation | h [ms] | FMU | CPU s / sim s | x real time | us / muscle-step | RHS / muscle-step | state B / muscle | max dFT/F0 vs HillMuscle 1e-10 |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    // HILLBENCH_SET_ACTIVATION = none, firstOrder, jumps or excitationJumps: those rows
    // alone; HILLBENCH_SET_TABLE = set or hard: that table alone
    let only_act = std::env::var("HILLBENCH_SET_ACTIVATION").ok();
    let only_table = std::env::var("HILLBENCH_SET_TABLE").ok();
    for n in sizes(quick) {
        for sc in SCENARIOS {
            if only_act.as_deref().is_some_and(|o| o != sc.act.name())
                || only_table.as_deref().is_some_and(|o| o != sc.table)
            {
                continue;
            }
            let path = tables.join(format!("{}{n}.toml", sc.table));
            let muscles = muscle_set::read_file(&path).unwrap_or_else(|e| panic!("{e}"));
            assert_eq!(muscles.muscles.len(), n);
            let name = fmu_name(sc.table, n);
            let set_fmu = Fmu::load(dir.join(format!("{name}.fmu")))
                .unwrap_or_else(|e| panic!("{name}.fmu: {e} (build it: docs/performance.md)"));
            let rows = Rows {
                hill: &hill,
                set_fmu: &set_fmu,
                muscles: &muscles,
                sc,
                t_end: sim_time(n, quick),
                reps: if quick || n >= 10_000 { 1 } else { 3 },
                set_state: state_bytes(&set_fmu),
                hill_state,
            };
            rows.run_all(rtol, &mut json, &mut first);
        }
    }
    let _ = write!(
        json,
        "\n  ],\n  \"unit_bytes\": {unit},\n  \"hill_muscle_state_bytes\": {hill_state},\n  \"rtol\": {rtol:e}\n}}\n"
    );
    std::fs::write(out.join("sets.json"), json).expect("write sets.json");
    std::env::remove_var("HILLMUSCLE_ISA");
}

/// The FMU of a bench table: `Set{n}` (table `set`), `Hard{n}` (table `hard`).
pub fn fmu_name(table: &str, n: usize) -> String {
    match table {
        "hard" => format!("Hard{n}"),
        _ => format!("Set{n}"),
    }
}

/// `hillbench set-scale OUT`: for each N of HILLBENCH_SET_N (default 1000, 10000) the
/// packaged `HILLBENCH_SET_FMUS/fmi2/SetN.fmu` (default target/bench/fmu) loaded
/// (unzip + modelDescription.xml, wall), instantiated and initialised (wall), then 1 s
/// at 1 kHz with activation 1 (CPU, real-time factor); OUT/set_scale.md.
pub fn scale(root: &Path, tables: &Path, out: &Path) {
    let ns: Vec<usize> = std::env::var("HILLBENCH_SET_N")
        .unwrap_or_else(|_| "1000,10000".into())
        .split(',')
        .map(|x| {
            x.trim()
                .parse()
                .expect("HILLBENCH_SET_N: a comma list of N")
        })
        .collect();
    let fmus = std::env::var_os("HILLBENCH_SET_FMUS")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/bench/fmu"));
    let mut md = String::from(
        "| N | load FMU (unzip + XML) [s] | instantiate + initialise [s] | CPU for 1 s at 1 kHz [s] | real-time factor | µs per muscle-step |\n|---|---|---|---|---|---|\n",
    );
    for n in ns {
        let table = tables.join(format!("set{n}.toml"));
        let muscles = muscle_set::read_file(&table).unwrap_or_else(|e| panic!("{e}"));
        let path = fmus.join("fmi2").join(format!("Set{n}.fmu"));
        let w0 = std::time::Instant::now();
        let fmu = Fmu::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        let load = w0.elapsed().as_secs_f64();
        // A run of `steps` steps (0: instantiate and initialise only).
        let run_steps = |steps| {
            run(
                &fmu,
                Some(&muscles),
                &muscles,
                (Act::None, H),
                1e-6,
                steps,
                false,
            )
        };
        let w1 = std::time::Instant::now();
        let r = run_steps(0);
        let init = w1.elapsed().as_secs_f64() - r.cpu;
        let steps = 1000;
        let r = run_steps(steps);
        let per = 1e6 * r.cpu / (steps as f64 * n as f64);
        let _ = writeln!(
            md,
            "| {n} | {load:.2} | {init:.2} | {:.2} | {:.1} | {per:.3} |",
            r.cpu,
            steps as f64 * H / r.cpu
        );
        assert!(r.ft.iter().all(|f| f.is_finite()), "Set{n}: non-finite FT");
    }
    print!("{md}");
    std::fs::write(out.join("set_scale.md"), md).expect("write set_scale.md");
}
