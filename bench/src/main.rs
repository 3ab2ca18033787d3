//! `hillbench`: the Rust half of the issue-4 benchmark (`scripts/bench.sh`).
//!
//! ```text
//! hillbench contenders OUT [--quick]   HillMuscle through the harness library (FMI 2 and 3):
//!                                      CPU s per simulated s, outputs to OUT/hill_*.csv
//! hillbench work OUT [--quick]         solver work per communication step (RHS, Jacobians,
//!                                      rejections) over h x rtol, in-process Model trait
//! hillbench scale OUT [--quick]        1, 10, 100, 1000 instances (different parameters)
//!                                      stepped together at 1 kHz through the C API
//! hillbench all OUT [--quick]          the three above
//! hillbench set-scale OUT             packaged Set1000/Set10000: load, instantiate, 1 s at 1 kHz
//! hillbench set-tables DIR [--quick]   TOML muscle tables DIR/set{1,10,100,1000}.toml
//! hillbench sets OUT [--quick]         muscle-set FMUs (SetN.fmu) vs N HillMuscle
//!                                      instances (module `set`; HILLBENCH_SET_TABLES =
//!                                      the tables' DIR, default target/bench/sets)
//! ```
//!
//! Every timing is process CPU time (`clock_gettime(CLOCK_PROCESS_CPUTIME_ID)`), the
//! median of repeated runs. Results are JSON (and CSV for the trajectories) written to
//! OUT; `bench/python/bench.py` turns them into errors, ratios, tables and plots.

use std::f64::consts::PI;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use fmu_export::Direct;
use harness::import::{Fmu, Instance};
use HillMuscle::{vr, HillMuscle as Muscle};

mod serial;
mod set;

/// Default brachialis (docs/model.md section 2).
const LM_OPT: f64 = 0.123;
const LTS: f64 = 0.01845;
const L0: f64 = LM_OPT + LTS;
const F0: f64 = 289.0;
/// Communication step of the contender runs.
const H: f64 = 1e-3;
const T_END: f64 = 1.0;

/// Process CPU time in seconds.
pub fn cpu_time() -> f64 {
    let mut ts = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: a valid pointer to a timespec.
    let rc = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime");
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Resident set size in bytes (/proc/self/status VmRSS).
fn rss_bytes() -> f64 {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    for line in s.lines() {
        if let Some(rest) = line.strip_prefix("VmRSS:") {
            let kb: f64 = rest
                .trim()
                .trim_end_matches("kB")
                .trim()
                .parse()
                .unwrap_or(0.0);
            return kb * 1024.0;
        }
    }
    f64::NAN
}

/// Bytes of heap in use (glibc `mallinfo2().uordblks`): the FMU's allocations go through
/// the same malloc as this process's.
fn heap_bytes() -> f64 {
    // SAFETY: mallinfo2 only reads allocator statistics.
    unsafe { libc::mallinfo2() }.uordblks as f64
}

pub(crate) fn median(v: &mut [f64]) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// The prescribed work: musculotendon length and rate at time t, and the activation.
#[derive(Clone, Copy, Debug)]
enum Scenario {
    /// L = L0 + 0.05 LMopt sin(2 pi t), activation a.
    Sine(f64),
    /// Biceps curl: minimum-jerk elbow flexion 0 -> pi/2 over 1 s (the Limb FMU's
    /// prescribed mode), L = 0.14145 - 0.025 theta, a = 1.
    Curl,
}

impl Scenario {
    const ALL: [Scenario; 4] = [
        Scenario::Sine(0.0),
        Scenario::Sine(0.5),
        Scenario::Sine(1.0),
        Scenario::Curl,
    ];

    fn name(&self) -> String {
        match self {
            Scenario::Sine(a) => format!("sine_a{a}"),
            Scenario::Curl => "curl".into(),
        }
    }

    fn activation(&self) -> f64 {
        match self {
            Scenario::Sine(a) => *a,
            Scenario::Curl => 1.0,
        }
    }

    /// (L, dL/dt) at t.
    fn length(&self, t: f64) -> (f64, f64) {
        match self {
            Scenario::Sine(_) => {
                let w = 2.0 * PI;
                let amp = 0.05 * LM_OPT;
                (L0 + amp * (w * t).sin(), amp * w * (w * t).cos())
            }
            Scenario::Curl => {
                // models/limb/src/physics.rs LimbParams::prescribed with theta 0 -> pi/2, T = 1 s
                let (d, big_t) = (PI / 2.0, 1.0);
                let s = (t / big_t).clamp(0.0, 1.0);
                let s2 = s * s;
                let theta = d * s2 * s * (10.0 - 15.0 * s + 6.0 * s2);
                let omega = if s <= 0.0 || s >= 1.0 {
                    0.0
                } else {
                    d * 30.0 * s2 * (1.0 - s) * (1.0 - s) / big_t
                };
                (L0 - 0.025 * theta, -0.025 * omega)
            }
        }
    }
}

/// The packaged FMU: `$HILLBENCH_FMU_DIR/fmi{2,3}/HillMuscle.fmu`, default
/// `<workspace>/target/fmu` (where `cargo run --release -p package` puts it).
fn fmu_path(root: &Path, fmi: u8) -> PathBuf {
    let dir = std::env::var_os("HILLBENCH_FMU_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| root.join("target/fmu"));
    dir.join(format!("fmi{fmi}/HillMuscle.fmu"))
}

struct Vrs {
    l: u32,
    l_dot: u32,
    a: u32,
    rtol: u32,
    ft: u32,
    lm: u32,
}

fn vrs(inst: &Instance) -> Vrs {
    let v = |n: &str| inst.variable(n).expect(n).value_reference;
    Vrs {
        l: v("totalLength"),
        l_dot: v("totalLengthRate"),
        a: v("activation"),
        rtol: v("relativeTolerance"),
        ft: v("tendonForce"),
        lm: v("muscleLength"),
    }
}

/// One 1 s run at 1 kHz through the harness; returns (times, FT, LM).
fn run_harness(fmu: &Fmu, sc: Scenario, rtol: f64) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = (T_END / H).round() as usize;
    let mut inst = fmu.instantiate("muscle", false).expect("instantiate");
    let v = vrs(&inst);
    let (l, ld) = sc.length(0.0);
    inst.set_real(
        &[v.rtol, v.a, v.l, v.l_dot],
        &[rtol, sc.activation(), l, ld],
    )
    .expect("set");
    inst.enter_initialization_mode(None, 0.0, Some(T_END))
        .expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut ts = Vec::with_capacity(n + 1);
    let mut ft = Vec::with_capacity(n + 1);
    let mut lm = Vec::with_capacity(n + 1);
    let mut out = [0.0; 2];
    inst.get_real(&[v.ft, v.lm], &mut out).expect("get");
    ts.push(0.0);
    ft.push(out[0]);
    lm.push(out[1]);
    for k in 0..n {
        let t = k as f64 * H;
        let (l, ld) = sc.length(t);
        inst.set_real(&[v.l, v.l_dot], &[l, ld]).expect("set");
        inst.do_step(t, H, true).expect("doStep");
        inst.get_real(&[v.ft, v.lm], &mut out).expect("get");
        ts.push((k + 1) as f64 * H);
        ft.push(out[0]);
        lm.push(out[1]);
    }
    inst.terminate().expect("terminate");
    (ts, ft, lm)
}

fn write_csv(path: &Path, cols: &[(&str, &[f64])]) {
    let mut s = String::new();
    let names: Vec<&str> = cols.iter().map(|c| c.0).collect();
    s.push_str(&names.join(","));
    s.push('\n');
    for i in 0..cols[0].1.len() {
        let row: Vec<String> = cols.iter().map(|c| format!("{:.17e}", c.1[i])).collect();
        s.push_str(&row.join(","));
        s.push('\n');
    }
    std::fs::write(path, s).expect("write csv");
}

/// Repeats `f` (at least `min_reps` times and until `min_total` CPU seconds), returns
/// the CPU seconds of every repetition.
fn repeat(min_reps: usize, min_total: f64, mut f: impl FnMut()) -> Vec<f64> {
    let mut samples = Vec::new();
    let mut total = 0.0;
    while samples.len() < min_reps || (total < min_total && samples.len() < 1000) {
        let t0 = cpu_time();
        f();
        let dt = cpu_time() - t0;
        total += dt;
        samples.push(dt);
    }
    samples
}

fn contenders(root: &Path, out: &Path, quick: bool) {
    let rtols: &[f64] = if quick {
        &[1e-6]
    } else {
        &[1e-6, 1e-7, 1e-8, 1e-10]
    };
    let (min_reps, min_total) = if quick { (3, 0.0) } else { (15, 0.5) };
    let mut json = String::from("[\n");
    let mut first = true;
    for fmi in [2u8, 3] {
        let fmu =
            Fmu::load(fmu_path(root, fmi)).expect("load FMU (cargo run --release -p package)");
        for sc in Scenario::ALL {
            for &rtol in rtols {
                let (ts, ft, lm) = run_harness(&fmu, sc, rtol);
                write_csv(
                    &out.join(format!("hill_fmi{fmi}_{}_rtol{rtol:e}.csv", sc.name())),
                    &[("time", &ts), ("tendonForce", &ft), ("muscleLength", &lm)],
                );
                let mut samples = repeat(min_reps, min_total, || {
                    std::hint::black_box(run_harness(&fmu, sc, rtol));
                });
                let reps = samples.len();
                let med = median(&mut samples) / T_END;
                println!(
                    "HillMuscle harness FMI {fmi} {:>8} rtol {rtol:.0e}: {:.3e} CPU s / sim s ({reps} runs), {:.3} us / step",
                    sc.name(),
                    med,
                    med / (T_END / H) * 1e6
                );
                let _ = write!(
                    json_entry(&mut json, &mut first),
                    "  {{\"fmi\": {fmi}, \"scenario\": \"{}\", \"rtol\": {rtol:e}, \"cpu_per_sim_s\": {med:e}, \"reps\": {reps}}}",
                    sc.name()
                );
            }
        }
    }
    json.push_str("\n]\n");
    std::fs::write(out.join("contenders.json"), json).expect("write");
}

/// In-process run through the Model trait: (FT at every communication point, work totals).
fn run_model(sc: Scenario, h: f64, rtol: f64) -> (Vec<f64>, [u64; 4]) {
    let mut m = Direct::<Muscle>::new();
    let (l, ld) = sc.length(0.0);
    m.set_f64(vr::RELATIVE_TOLERANCE, rtol).expect("set");
    m.set_f64(vr::ACTIVATION, sc.activation()).expect("set");
    m.set_f64(vr::TOTAL_LENGTH, l).expect("set");
    m.set_f64(vr::TOTAL_LENGTH_RATE, ld).expect("set");
    m.exit_initialization().expect("init");
    let n = (T_END / h).round() as usize;
    let mut ft = Vec::with_capacity(n + 1);
    ft.push(m.get_f64(vr::TENDON_FORCE));
    let mut w = [0u64; 4];
    for k in 0..n {
        let t = k as f64 * h;
        let (l, ld) = sc.length(t);
        m.set_f64(vr::TOTAL_LENGTH, l).expect("set");
        m.set_f64(vr::TOTAL_LENGTH_RATE, ld).expect("set");
        m.do_step(t, h).expect("step");
        let s = m.model().last_stats();
        w[0] += s.rhs_evals;
        w[1] += s.jac_evals;
        w[2] += s.rejected;
        w[3] += s.steps;
        ft.push(m.get_f64(vr::TENDON_FORCE));
    }
    (ft, w)
}

fn work(out: &Path, quick: bool) {
    let hs: &[f64] = &[1e-4, 1e-3, 1e-2, 5e-2];
    let rtols: &[f64] = if quick {
        &[1e-4, 1e-6, 1e-8]
    } else {
        &[1e-4, 1e-5, 1e-6, 1e-7, 1e-8, 1e-9, 1e-10]
    };
    let scenarios: &[Scenario] = if quick {
        &[Scenario::Sine(1.0)]
    } else {
        &[Scenario::Sine(1.0), Scenario::Curl]
    };
    let tight = 1e-12;
    let mut json = String::from("[\n");
    let mut first = true;
    println!(
        "{:>8} {:>6} {:>7} {:>9} {:>9} {:>9} {:>9} {:>10} {:>11}",
        "scenario",
        "h[ms]",
        "rtol",
        "RHS/step",
        "Jac/step",
        "rej/step",
        "stp/step",
        "max dFT/F0",
        "CPU s/sim s"
    );
    for &sc in scenarios {
        for &h in hs {
            let (ft_ref, _) = run_model(sc, h, tight);
            for &rtol in rtols {
                let (ft, w) = run_model(sc, h, rtol);
                let err = ft
                    .iter()
                    .zip(&ft_ref)
                    .map(|(a, b)| (a - b).abs())
                    .fold(0.0, f64::max)
                    / F0;
                let mut samples = repeat(
                    if quick { 1 } else { 5 },
                    if quick { 0.0 } else { 0.2 },
                    || {
                        std::hint::black_box(run_model(sc, h, rtol));
                    },
                );
                let cpu = median(&mut samples) / T_END;
                let n = (T_END / h).round();
                let per = |x: u64| x as f64 / n;
                println!(
                    "{:>8} {:>6} {:>7.0e} {:>9.3} {:>9.3} {:>9.3} {:>9.3} {:>10.2e} {:>11.3e}",
                    sc.name(),
                    h * 1e3,
                    rtol,
                    per(w[0]),
                    per(w[1]),
                    per(w[2]),
                    per(w[3]),
                    err,
                    cpu
                );
                let _ = write!(
                    json_entry(&mut json, &mut first),
                    "  {{\"scenario\": \"{}\", \"h\": {h:e}, \"rtol\": {rtol:e}, \"rhs_per_step\": {:e}, \"jac_per_step\": {:e}, \"rejected_per_step\": {:e}, \"steps_per_step\": {:e}, \"max_dft_over_f0_vs_rtol1e-12\": {err:e}, \"cpu_per_sim_s\": {cpu:e}}}",
                    sc.name(),
                    per(w[0]),
                    per(w[1]),
                    per(w[2]),
                    per(w[3])
                );
            }
        }
    }
    json.push_str("\n]\n");
    std::fs::write(out.join("work.json"), json).expect("write");
}

/// Deterministic per-instance parameters (the pytest random_params ranges).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 11) as f64 / (1u64 << 53) as f64
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.next()
    }
}

struct Member {
    inst: Instance,
    l0: f64,
    amp: f64,
    phase: f64,
}

fn scale(root: &Path, out: &Path, quick: bool) {
    let ns: &[usize] = if quick {
        &[1, 10, 100]
    } else {
        &[1, 10, 100, 1000]
    };
    let mut json = String::from("{\n  \"runs\": [\n");
    for fmi in [2u8, 3] {
        let fmu = Fmu::load(fmu_path(root, fmi)).expect("load FMU");
        for (i, &n) in ns.iter().enumerate() {
            let mut rng = Lcg(12345 + n as u64);
            let rss0 = rss_bytes();
            let heap0 = heap_bytes();
            let mut members: Vec<Member> = Vec::with_capacity(n);
            for j in 0..n {
                let mut inst = fmu
                    .instantiate(&format!("m{j}"), false)
                    .expect("instantiate");
                let lm_opt = rng.uniform(0.05, 0.2);
                let lts = rng.uniform(0.1, 1.0) * lm_opt;
                let params = [
                    ("maxIsometricForce", rng.uniform(100.0, 1000.0)),
                    ("optimalMuscleLength", lm_opt),
                    ("tendonSlackLength", lts),
                    ("tendonStrainAtMaxForce", rng.uniform(0.03, 0.08)),
                    ("tendonShapeFactor", rng.uniform(2.0, 4.0)),
                    ("maxContractionVelocity", rng.uniform(5.0, 10.0) * lm_opt),
                    ("forceLengthCenter", lm_opt),
                    ("forceLengthWidth", rng.uniform(0.15, 0.3) * lm_opt),
                    ("activation", rng.uniform(0.2, 1.0)),
                ];
                for (name, value) in params {
                    inst.set(name, value).expect(name);
                }
                let m = Member {
                    l0: lm_opt + lts,
                    amp: 0.05 * lm_opt,
                    phase: rng.uniform(0.0, 2.0 * PI),
                    inst,
                };
                let v = vrs(&m.inst);
                let (l, ld) = member_length(&m, 0.0);
                members.push(m);
                let inst = &mut members.last_mut().unwrap().inst;
                inst.set_real(&[v.l, v.l_dot], &[l, ld]).expect("set");
                inst.enter_initialization_mode(None, 0.0, None)
                    .expect("init");
                inst.exit_initialization_mode().expect("exit init");
            }
            let rss1 = rss_bytes();
            let heap1 = heap_bytes();
            let v = vrs(&members[0].inst);
            let steps = (T_END / H).round() as usize;
            let reps = if quick {
                1
            } else if n <= 10 {
                7
            } else {
                3
            };
            let mut samples = Vec::new();
            let mut t = 0.0;
            let mut sink = 0.0;
            for _ in 0..reps {
                // each repetition continues the simulation for one more second
                let c0 = cpu_time();
                for _ in 0..steps {
                    for m in members.iter_mut() {
                        let (l, ld) = member_length(m, t);
                        m.inst.set_real(&[v.l, v.l_dot], &[l, ld]).expect("set");
                        m.inst.do_step(t, H, true).expect("doStep");
                        let mut ft = [0.0];
                        m.inst.get_real(&[v.ft], &mut ft).expect("get");
                        sink += ft[0];
                    }
                    t += H;
                }
                samples.push(cpu_time() - c0);
            }
            std::hint::black_box(sink);
            let rss2 = rss_bytes();
            let cpu = median(&mut samples) / T_END;
            let per_step_us = cpu / (n as f64 * steps as f64 / T_END) * 1e6;
            let rt = 1.0 / cpu;
            println!(
                "scale FMI {fmi} N = {n:>4}: {cpu:.3e} CPU s / sim s ({:.1}x real time), {per_step_us:.3} us per muscle-step, heap +{:.0} B / instance, RSS +{:.0} B / instance after init ({:.0} after run)",
                rt,
                (heap1 - heap0) / n as f64,
                (rss1 - rss0) / n as f64,
                (rss2 - rss0) / n as f64
            );
            if fmi != 2 || i != 0 {
                json.push_str(",\n");
            }
            let _ = write!(
                json,
                "    {{\"fmi\": {fmi}, \"n\": {n}, \"cpu_per_sim_s\": {cpu:e}, \"us_per_muscle_step\": {per_step_us:e}, \"realtime_factor\": {rt:e}, \"heap_per_instance\": {:e}, \"rss_delta_per_instance_init\": {:e}, \"rss_delta_per_instance_run\": {:e}, \"reps\": {reps}}}",
                (heap1 - heap0) / n as f64,
                (rss1 - rss0) / n as f64,
                (rss2 - rss0) / n as f64
            );
            drop(members);
        }
    }
    let ser = serial::serialized_state_size();
    let inst_size = std::mem::size_of::<Muscle>();
    println!("serialized FMU state: {ser} bytes; HillMuscle instance data: {inst_size} bytes");
    let _ = write!(
        json,
        "\n  ],\n  \"serialized_state_bytes\": {ser},\n  \"model_struct_bytes\": {inst_size}\n}}\n"
    );
    std::fs::write(out.join("scale.json"), json).expect("write");
}

fn member_length(m: &Member, t: f64) -> (f64, f64) {
    let w = 2.0 * PI;
    (
        m.l0 + m.amp * (w * t + m.phase).sin(),
        m.amp * w * (w * t + m.phase).cos(),
    )
}

/// `json` ready for its next list entry: a separator before all but the first.
pub(crate) fn json_entry<'j>(json: &'j mut String, first: &mut bool) -> &'j mut String {
    if !*first {
        json.push_str(",\n");
    }
    *first = false;
    json
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let pos: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    if pos.len() != 2 {
        eprintln!("usage: hillbench contenders|work|scale|all|sets|set-scale OUT [--quick] | set-tables DIR [--quick]");
        std::process::exit(2);
    }
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..");
    let out = PathBuf::from(pos[1]);
    let what = pos[0].as_str();
    if what == "set-tables" {
        set::tables(&root, &out, quick);
        return;
    }
    std::fs::create_dir_all(&out).expect("create OUT");
    if what == "set-scale" {
        let tables = std::env::var_os("HILLBENCH_SET_TABLES")
            .map(PathBuf::from)
            .unwrap_or_else(|| root.join("target/bench/sets"));
        set::scale(&root, &tables, &out);
        return;
    }
    if what == "sets" {
        let tables = std::env::var_os("HILLBENCH_SET_TABLES")
            .map(PathBuf::from)
            .unwrap_or_else(|| root.join("target/bench/sets"));
        set::bench(&root, &tables, &out, quick);
        return;
    }
    if matches!(what, "contenders" | "all") {
        contenders(&root, &out, quick);
    }
    if matches!(what, "work" | "all") {
        work(&out, quick);
    }
    if what == "profile" {
        // a steady loop for perf / callgrind: the in-process model, sine a = 1, 1 ms, rtol 1e-6
        let reps: usize = std::env::var("HILLBENCH_PROFILE_REPS")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(500);
        let t0 = cpu_time();
        for _ in 0..reps {
            std::hint::black_box(run_model(Scenario::Sine(1.0), H, 1e-6));
        }
        let us = (cpu_time() - t0) / (reps as f64 * T_END / H) * 1e6;
        println!("profile: {us:.3} us per doStep (Model trait, incl. get tendonForce)");
    }
    if matches!(what, "scale" | "all") {
        scale(&root, &out, quick);
    }
}
