//! Walking with OpenSim's Gait10dof18musc, kinematics-driven (issue 10 part 1,
//! docs/experiments.md "gait"): the 18-muscle set FMU follows the musculotendon lengths
//! OpenSim 4.6 computed over the walking motion (`walk_lengths.csv`, scripts/gait-lengths.sh)
//! and CMC's excitations (`walk_cmc_excitations.csv`), once with elastic and once with
//! rigid tendons, compared with each other (the biceps-curl measures) and with CMC's
//! forces of OpenSim's own Millard muscles (`walk_cmc_forces.csv`).
//!
//! The scenario's input tables are resampled onto the communication grid before the run:
//! L(t) and dL/dt(t) by the cubic Hermite interpolant through the 60 Hz samples (L and
//! its rate consistent, C1), the excitations as the zero-order hold CMC applied (one value
//! per 5 ms window). Every communication point then sets `totalLength` and
//! `totalLengthRate` (first-order hold inside the step) and `excitation`.

use std::path::{Path, PathBuf};

use super::biceps_curl::modified_r2;
use super::gait_stance::{change, Motion};
use super::{col, figure, panel, Context};
use harness::import::{Causality, Fmu};
use harness::plot::Series;
use harness::system::System;
use harness::{Error, Result, Table};

/// The recorded variables of every muscle.
const RECORDED: [&str; 11] = [
    "pennationAngle",
    "tendonForce",
    "muscleLength",
    "tendonLength",
    "muscleVelocity",
    "tendonVelocity",
    "activeForce",
    "passiveForce",
    "muscleActivation",
    "totalLength",
    "excitation",
];

/// Measures are taken from this long after the start (initialisation: a = u(t0) and the
/// static equilibrium, while CMC's muscles carry their history).
const SETTLE: f64 = 0.2;

/// A muscle of the FMU and its parameters (start values of the model description).
struct Muscle {
    name: String,
    f0: f64,
    lmopt: f64,
    lts: f64,
    /// beta = k vmax, the lengthening speed of the Hill hyperbola's pole.
    beta: f64,
}

fn start_value(fmu: &Fmu, name: &str) -> Result<f64> {
    super::start_value(fmu, name, name)
}

/// The muscles of the scenario's one FMU, the muscle set.
fn muscles(scenario: &Path, system: &System) -> Result<Vec<Muscle>> {
    if system.file.fmus.len() != 1 {
        return Err(Error::Config(format!(
            "{}: the gait scenario has one FMU (the muscle set), found {}",
            scenario.display(),
            system.file.fmus.len()
        )));
    }
    muscles_of(&Fmu::load(system.resolve(&system.file.fmus[0].path))?)
}

/// The muscles of a set FMU: every input `<muscle>.totalLength`, in FMU order.
fn muscles_of(fmu: &Fmu) -> Result<Vec<Muscle>> {
    let names: Vec<String> = fmu
        .model_description()
        .variables
        .iter()
        .filter(|v| v.causality == Causality::Input)
        .filter_map(|v| v.name.strip_suffix(".totalLength").map(str::to_string))
        .collect();
    if names.is_empty() {
        return Err(Error::Config(
            "the FMU has no <muscle>.totalLength input: not a muscle set FMU".into(),
        ));
    }
    names
        .into_iter()
        .map(|n| {
            Ok(Muscle {
                f0: start_value(fmu, &format!("{n}.maxIsometricForce"))?,
                lmopt: start_value(fmu, &format!("{n}.optimalMuscleLength"))?,
                lts: start_value(fmu, &format!("{n}.tendonSlackLength"))?,
                beta: start_value(fmu, &format!("{n}.hillCurvature"))?
                    * start_value(fmu, &format!("{n}.maxContractionVelocity"))?,
                name: n,
            })
        })
        .collect()
}

/// A data table with its file (for error messages).
struct Data {
    path: PathBuf,
    table: Table,
}

impl Data {
    fn read(path: PathBuf) -> Result<Data> {
        let table = Table::read_csv(&path)?;
        Ok(Data { path, table })
    }

    fn file(&self) -> String {
        self.path.display().to_string()
    }

    /// The column `name` (an error naming the file and the muscle when absent).
    fn column(&self, muscle: &str, name: &str) -> Result<&[f64]> {
        self.table.column(name).ok_or_else(|| {
            Error::Config(format!(
                "{}: no column {name} for muscle {muscle} of the FMU (every muscle of the FMU \
                 needs one)",
                self.file()
            ))
        })
    }

    /// Every column is `<muscle>.<suffix>` of a muscle of the FMU.
    fn only(&self, muscles: &[Muscle], suffixes: &[&str]) -> Result<()> {
        for n in &self.table.names {
            let known = suffixes.iter().any(|s| {
                n.strip_suffix(s)
                    .and_then(|m| m.strip_suffix('.'))
                    .is_some_and(|m| muscles.iter().any(|x| x.name == m))
            });
            if !known {
                return Err(Error::Config(format!(
                    "{}: column {n} names no muscle of the FMU (expected <muscle>.{})",
                    self.file(),
                    suffixes.join(" or <muscle>.")
                )));
            }
        }
        Ok(())
    }

    /// The run interval lies inside the table's time range.
    fn covers(&self, t0: f64, t1: f64) -> Result<()> {
        let (a, b) = (self.table.time[0], *self.table.time.last().unwrap());
        if t0 < a - 1e-9 || t1 > b + 1e-9 {
            return Err(Error::Config(format!(
                "{}: covers {a} .. {b} s, the run needs {t0} .. {t1} s",
                self.file()
            )));
        }
        Ok(())
    }
}

/// Cubic Hermite interpolation of (L, dL/dt) samples at `t`: (L(t), dL/dt(t)).
fn hermite(time: &[f64], l: &[f64], v: &[f64], t: f64) -> (f64, f64) {
    let n = time.len();
    if n == 1 {
        return (l[0], v[0]);
    }
    let i = time.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
    let d = time[i + 1] - time[i];
    let s = (t - time[i]) / d;
    let (s2, s3) = (s * s, s * s * s);
    let val = (2.0 * s3 - 3.0 * s2 + 1.0) * l[i]
        + (s3 - 2.0 * s2 + s) * d * v[i]
        + (-2.0 * s3 + 3.0 * s2) * l[i + 1]
        + (s3 - s2) * d * v[i + 1];
    let der = (6.0 * s2 - 6.0 * s) / d * l[i]
        + (3.0 * s2 - 4.0 * s + 1.0) * v[i]
        + (-6.0 * s2 + 6.0 * s) / d * l[i + 1]
        + (3.0 * s2 - 2.0 * s) * v[i + 1];
    (val, der)
}

/// The value held at `t` (zero-order hold: the last row at or before `t`).
fn hold(time: &[f64], y: &[f64], t: f64) -> f64 {
    let i = time.partition_point(|&x| x <= t + 1e-9).max(1) - 1;
    y[i]
}

/// Linear interpolation.
fn lerp(time: &[f64], y: &[f64], t: f64) -> f64 {
    let n = time.len();
    let i = time.partition_point(|&x| x <= t).clamp(1, n - 1) - 1;
    let d = time[i + 1] - time[i];
    if d <= 0.0 {
        return y[i + 1];
    }
    let s = ((t - time[i]) / d).clamp(0.0, 1.0);
    y[i] + s * (y[i + 1] - y[i])
}

/// The communication grid of the scenario.
fn grid(system: &System) -> Vec<f64> {
    let f = &system.file;
    let n = ((f.stop_time - f.start_time) / f.step).round() as usize;
    (0..=n).map(|k| f.start_time + k as f64 * f.step).collect()
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    sab / (saa * sbb).sqrt()
}

fn rms_diff(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn peak(a: &[f64]) -> f64 {
    a.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

/// Signed muscle work integral FM dLM (trapezoidal): > 0 while the force acts on a
/// lengthening fibre (work absorbed by the muscle), < 0 when it shortens.
fn work(lm: &[f64], fm: &[f64]) -> f64 {
    lm.windows(2)
        .zip(fm.windows(2))
        .map(|(x, y)| (x[1] - x[0]) * (y[0] + y[1]) / 2.0)
        .sum()
}

/// One row of the report.
struct Row {
    name: String,
    f0: f64,
    lts_lmopt: f64,
    peak_e: f64,
    peak_r: f64,
    peak_cmc: f64,
    rms_er: f64,
    max_er: f64,
    r2_lm: f64,
    share: f64,
    work_e: f64,
    work_r: f64,
    corr_e: f64,
    corr_r: f64,
    rms_e: f64,
    rms_r: f64,
    /// Largest fibre lengthening speed over beta = k vmax, elastic and rigid.
    vb_e: f64,
    vb_r: f64,
    /// The same muscle with the thesis' force-velocity law (forceVelocityLaw = 1).
    law1: Law1,
    /// Length changes in the muscle's leg's first single support (NaN without one).
    support: Support,
}

/// Length changes over single support [m] (Fukunaga et al. 2001, docs/validation.md):
/// the musculotendon, the elastic run's fibre and tendon (law 2, law 1), the rigid fibre.
struct Support {
    window: (f64, f64),
    dl: f64,
    dlm_e: f64,
    dlt_e: f64,
    dlm_e1: f64,
    dlt_e1: f64,
    dlm_r: f64,
}

/// Peaks and the agreement with CMC of the law-1 runs (issue 16: law 1 beside law 2).
struct Law1 {
    peak_e: f64,
    peak_r: f64,
    corr_e: f64,
    corr_r: f64,
    rms_e: f64,
    rms_r: f64,
}

/// The tendon-speed share over the window: `integral |dLT/dt| / integral |dL/dt|` of the
/// elastic run, the part of the musculotendon's length travel taken up by the tendon
/// (0 for a rigid tendon; the biceps curl's pointwise ratio dLT/dt / dL/dt is unbounded
/// where dL/dt changes sign, several times per stride).
fn share(vt: &[f64], vl: &[f64]) -> f64 {
    vt.iter().map(|v| v.abs()).sum::<f64>() / vl.iter().map(|v| v.abs()).sum::<f64>()
}

/// Every value the FMU would get passes `ok`: else an error naming the file, the muscle,
/// the variable, the time and the value.
fn check(
    data: &Data,
    m: &Muscle,
    var: &str,
    t: &[f64],
    y: &[f64],
    ok: impl Fn(f64) -> bool,
    why: impl Fn() -> String,
) -> Result<()> {
    match t.iter().zip(y).find(|(_, &v)| !ok(v)) {
        None => Ok(()),
        Some((ti, v)) => Err(Error::Config(format!(
            "{}: muscle {}: {}.{var} = {v} at t = {ti:.4} s is {}",
            data.file(),
            m.name,
            m.name,
            why()
        ))),
    }
}

fn inputs_for(
    system: &System,
    muscles: &[Muscle],
    lengths: &Data,
    excitations: &Data,
) -> Result<Table> {
    let t = grid(system);
    let mut names = Vec::new();
    let mut columns = Vec::new();
    for m in muscles {
        let n = &m.name;
        let l = lengths.column(n, &format!("{n}.totalLength"))?;
        let v = lengths.column(n, &format!("{n}.totalLengthRate"))?;
        let u = excitations.column(n, &format!("{n}.excitation"))?;
        let lt = &lengths.table.time;
        let (lc, vc): (Vec<f64>, Vec<f64>) = t.iter().map(|&x| hermite(lt, l, v, x)).unzip();
        let uc: Vec<f64> = t
            .iter()
            .map(|&x| hold(&excitations.table.time, u, x))
            .collect();
        check(
            lengths,
            m,
            "totalLength",
            &t,
            &lc,
            |x| x > m.lts,
            || {
                format!(
                    "outside the model's range: shorter than the tendon slack length LTs = {} m \
                 (no fibre left with a rigid tendon, LM = L - LTs <= 0)",
                    m.lts
                )
            },
        )?;
        check(
            lengths,
            m,
            "totalLengthRate",
            &t,
            &vc,
            f64::is_finite,
            || "not finite".into(),
        )?;
        check(
            excitations,
            m,
            "excitation",
            &t,
            &uc,
            |x| (0.0..=1.0).contains(&x),
            || "outside the excitation's range [0, 1]".into(),
        )?;
        names.extend([
            format!("{n}.totalLength"),
            format!("{n}.totalLengthRate"),
            format!("{n}.excitation"),
        ]);
        columns.extend([lc, vc, uc]);
    }
    Ok(Table {
        names,
        time: t,
        columns,
    })
}

/// Runs the scenario's FMU with every muscle's `tendonModel` set to `tendon` and, with
/// `law`, its `forceVelocityLaw` (else the set's own, law 2 for sets from OpenSim).
fn run_mode(
    system: &System,
    muscles: &[Muscle],
    inputs: &Table,
    (tendon, law): (i64, Option<i64>),
    label: &str,
) -> Result<Table> {
    let mut s = system.clone();
    s.file.inputs.clear();
    let params = &mut s.file.fmus[0].parameters;
    for m in muscles {
        let n = &m.name;
        params.insert(format!("{n}.tendonModel"), toml::Value::Integer(tendon));
        if let Some(law) = law {
            params.insert(format!("{n}.forceVelocityLaw"), toml::Value::Integer(law));
        }
    }
    let record: Vec<String> = muscles
        .iter()
        .flat_map(|m| RECORDED.iter().map(move |v| format!("{}.{v}", m.name)))
        .collect();
    let go = || -> Result<Table> {
        let mut master = s.build(None)?;
        master.add_inputs(inputs.clone())?;
        master.record(&record)?;
        master.run()
    };
    go().map_err(|e| Error::Config(format!("gait, {label} tendons: {e}")))
}

/// What a gait run compares: the lengths and excitations it is driven by, the reference
/// forces (CMC's, or the user's `--forces`), the motion for the gait events, the words.
pub struct Case {
    /// The set FMU's muscles.
    muscles: Vec<Muscle>,
    lengths: Data,
    excitations: Data,
    forces: Option<Data>,
    motion: Option<Motion>,
    /// The figure's title.
    title: String,
    /// report.md's heading.
    heading: String,
    /// The command that made the report (report.md).
    command: String,
    /// The reference forces' curve label and where they come from (report.md).
    reference: (String, String),
}

/// `cosim experiment gait`: the committed Gait10dof18musc walk (scenarios/gait.toml), CMC's
/// forces and the IK motion beside the lengths table.
pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let (lengths, excitations) = scenario_tables(cx, &system)?;
    let dir = lengths
        .path
        .parent()
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let case = Case {
        muscles: muscles(&cx.scenario, &system)?,
        lengths,
        excitations,
        forces: Some(Data::read(dir.join("walk_cmc_forces.csv"))?),
        motion: Some(Motion::read(&dir.join("subject01_walk_IK.mot"))?),
        title: "Gait10dof18musc walking (subject01_walk_IK, CMC excitations): tendon force".into(),
        heading: "gait: Gait10dof18musc walking, elastic vs rigid tendon vs OpenSim CMC".into(),
        command: "cosim experiment gait".into(),
        reference: (
            "OpenSim CMC (Millard)".into(),
            "CMC's Actuation_force".into(),
        ),
    };
    run_case(cx, &system, &case)
}

/// The scenario's two input tables: the lengths and the excitations.
fn scenario_tables(cx: &Context, system: &System) -> Result<(Data, Data)> {
    let mut lengths = None;
    let mut excitations = None;
    for i in &system.file.inputs {
        let d = Data::read(system.resolve(&i.file))?;
        if d.table.names.iter().any(|n| n.ends_with(".excitation")) {
            excitations = Some(d);
        } else {
            lengths = Some(d);
        }
    }
    let missing = |what: &str| {
        Error::Config(format!(
            "{}: needs an [[input]] table of {what}",
            cx.scenario.display()
        ))
    };
    Ok((
        lengths.ok_or_else(|| missing("<muscle>.totalLength, .totalLengthRate"))?,
        excitations.ok_or_else(|| missing("<muscle>.excitation"))?,
    ))
}

/// The reference forces on the run's grid (NaN without a reference).
fn reference_on(ms: &[Muscle], forces: Option<&Data>, time: &[f64]) -> Result<Table> {
    let mut t = Table::new(
        ms.iter()
            .map(|m| format!("{}.tendonForce", m.name))
            .collect(),
    );
    let cols: Vec<&[f64]> = match forces {
        Some(f) => ms
            .iter()
            .map(|m| f.column(&m.name, &format!("{}.tendonForce", m.name)))
            .collect::<Result<_>>()?,
        None => Vec::new(),
    };
    for &x in time {
        let row: Vec<f64> = match forces {
            Some(f) => cols.iter().map(|c| lerp(&f.table.time, c, x)).collect(),
            None => vec![f64::NAN; ms.len()],
        };
        t.push(x, &row);
    }
    Ok(t)
}

/// Runs a gait case on the system's (one) set FMU: elastic and rigid, law 2 and law 1;
/// writes the runs, report.md/.csv and the figures.
pub fn run_case(cx: &mut Context, system: &System, case: &Case) -> Result<()> {
    let ms = &case.muscles;
    let (lengths, excitations) = (&case.lengths, &case.excitations);
    lengths.only(ms, &["totalLength", "totalLengthRate"])?;
    excitations.only(ms, &["excitation"])?;
    let (t0, t1) = (system.file.start_time, system.file.stop_time);
    for d in [Some(lengths), Some(excitations), case.forces.as_ref()]
        .into_iter()
        .flatten()
    {
        d.covers(t0, t1)?;
    }
    let inputs = inputs_for(system, ms, lengths, excitations)?;
    let el = run_mode(system, ms, &inputs, (1, None), "elastic")?;
    let ri = run_mode(system, ms, &inputs, (2, None), "rigid")?;
    let el1 = run_mode(system, ms, &inputs, (1, Some(1)), "elastic law-1")?;
    let ri1 = run_mode(system, ms, &inputs, (2, Some(1)), "rigid law-1")?;
    cx.write_csv(&el, "gait-elastic.csv")?;
    cx.write_csv(&ri, "gait-rigid.csv")?;
    cx.write_csv(&el1, "gait-elastic-law1.csv")?;
    cx.write_csv(&ri1, "gait-rigid-law1.csv")?;
    let cmc_t = reference_on(ms, case.forces.as_ref(), &el.time)?;
    if case.forces.is_some() {
        cx.write_csv(&cmc_t, "gait-cmc.csv")?;
    }
    // Measures over [t0 + settle, t1] (half the run at most).
    let settle = SETTLE.min((t1 - t0) / 2.0);
    let w0 = el.time.partition_point(|&x| x < t0 + settle - 1e-9);
    let runs = Runs {
        el: &el,
        ri: &ri,
        el1: &el1,
        ri1: &ri1,
        cmc: &cmc_t,
        inputs: &inputs,
    };
    let rows = ms
        .iter()
        .map(|m| row(m, &runs, w0, case.motion.as_ref(), (t0 + settle, t1)))
        .collect::<Result<Vec<_>>>()?;
    plots(cx, case, ms, &rows, [&el, &ri, &cmc_t])?;
    report(cx, system, case, settle, &rows)
}

/// The tables of one gait case's runs.
struct Runs<'a> {
    el: &'a Table,
    ri: &'a Table,
    el1: &'a Table,
    ri1: &'a Table,
    cmc: &'a Table,
    inputs: &'a Table,
}

/// The report row of muscle `m`, measured from sample `w0` on.
fn row(m: &Muscle, r: &Runs, w0: usize, motion: Option<&Motion>, span: (f64, f64)) -> Result<Row> {
    let n = &m.name;
    let win = |y: &[f64]| y[w0..].to_vec();
    let g = |t: &Table, v: &str| -> Result<Vec<f64>> { Ok(win(col(t, &format!("{n}.{v}"))?)) };
    let (fe, fr) = (g(r.el, "tendonForce")?, g(r.ri, "tendonForce")?);
    let fc = win(col(r.cmc, &format!("{n}.tendonForce"))?);
    let rate = win(col(r.inputs, &format!("{n}.totalLengthRate"))?);
    let (fe1, fr1) = (g(r.el1, "tendonForce")?, g(r.ri1, "tendonForce")?);
    Ok(Row {
        name: n.clone(),
        f0: m.f0,
        lts_lmopt: m.lts / m.lmopt,
        peak_e: peak(&fe),
        peak_r: peak(&fr),
        peak_cmc: peak(&fc),
        rms_er: rms_diff(&fe, &fr),
        max_er: max_abs_diff(&fe, &fr),
        r2_lm: modified_r2(&g(r.el, "muscleLength")?, &g(r.ri, "muscleLength")?),
        share: share(&g(r.el, "tendonVelocity")?, &rate),
        work_e: work(&g(r.el, "muscleLength")?, &g(r.el, "activeForce")?),
        work_r: work(&g(r.ri, "muscleLength")?, &g(r.ri, "activeForce")?),
        corr_e: pearson(&fe, &fc),
        corr_r: pearson(&fr, &fc),
        rms_e: rms_diff(&fe, &fc),
        rms_r: rms_diff(&fr, &fc),
        vb_e: peak(&g(r.el, "muscleVelocity")?) / m.beta,
        vb_r: peak(&g(r.ri, "muscleVelocity")?) / m.beta,
        support: support(motion, n, span, [r.el, r.el1, r.ri])?,
        law1: Law1 {
            peak_e: peak(&fe1),
            peak_r: peak(&fr1),
            corr_e: pearson(&fe1, &fc),
            corr_r: pearson(&fr1, &fc),
            rms_e: rms_diff(&fe1, &fc),
            rms_r: rms_diff(&fr1, &fc),
        },
    })
}

/// Muscles per page of the grid plot (4 columns x 6 rows); up to this many: one page, 3 columns.
const PAGE: usize = 24;

/// The grid plot (every muscle's tendon force: elastic, rigid, the reference) as gait.png
/// for up to [`PAGE`] muscles; more muscles: pages gait-1.png, gait-2.png, ... and the
/// summary figure gait.png (peak force and elastic - rigid difference per muscle).
fn plots(
    cx: &mut Context,
    case: &Case,
    ms: &[Muscle],
    rows: &[Row],
    runs: [&Table; 3],
) -> Result<()> {
    let reference = case.forces.as_ref().map(|_| case.reference.0.as_str());
    if ms.len() <= PAGE {
        return grid_plot(cx, &case.title, reference, ms, runs, (3, "gait.png".into()));
    }
    let pages = ms.len().div_ceil(PAGE);
    for (k, chunk) in ms.chunks(PAGE).enumerate() {
        let title = format!("{} (page {} of {pages})", case.title, k + 1);
        let file = format!("gait-{}.png", k + 1);
        grid_plot(cx, &title, reference, chunk, runs, (4, file))?;
    }
    summary_plot(cx, &case.title, reference, rows)
}

/// One page of the grid plot: `ms`' tendon forces in `columns` columns, saved as `file`.
fn grid_plot(
    cx: &mut Context,
    title: &str,
    reference: Option<&str>,
    ms: &[Muscle],
    [el, ri, cmc_t]: [&Table; 3],
    (columns, file): (usize, String),
) -> Result<()> {
    let panels = ms
        .iter()
        .map(|m| {
            let s = |t: &Table, label: &str| -> Result<Series> {
                Ok(Series::new(
                    label,
                    t.time.clone(),
                    col(t, &format!("{}.tendonForce", m.name))?.to_vec(),
                ))
            };
            let mut series = vec![s(el, "elastic tendon")?, s(ri, "rigid tendon")?];
            if let Some(label) = reference {
                series.push(s(cmc_t, label)?);
            }
            Ok(panel(
                &format!(
                    "{} (F0 {:.0} N, LTs/LMopt {:.2})",
                    m.name,
                    m.f0,
                    m.lts / m.lmopt
                ),
                "time [s]",
                "FT [N]",
                series,
            ))
        })
        .collect::<Result<Vec<_>>>()?;
    let mut fig = figure(title, columns, panels);
    fig.panel_width = 560;
    fig.panel_height = 260;
    cx.save(&fig, &file)?;
    Ok(())
}

/// The summary figure of a many-muscle case: per muscle (by its row number in report.md)
/// the peak tendon force over F0 and the elastic - rigid RMS and largest difference over F0.
fn summary_plot(
    cx: &mut Context,
    title: &str,
    reference: Option<&str>,
    rows: &[Row],
) -> Result<()> {
    let x: Vec<f64> = (1..=rows.len()).map(|i| i as f64).collect();
    let per = |label: &str, f: &dyn Fn(&Row) -> f64| {
        Series::new(label, x.clone(), rows.iter().map(f).collect())
    };
    let mut peaks = vec![
        per("elastic tendon", &|r| r.peak_e / r.f0),
        per("rigid tendon", &|r| r.peak_r / r.f0),
    ];
    if let Some(label) = reference {
        peaks.push(per(label, &|r| r.peak_cmc / r.f0));
    }
    let diffs = vec![
        per("RMS elastic - rigid", &|r| r.rms_er / r.f0),
        per("max |elastic - rigid|", &|r| r.max_er / r.f0),
    ];
    let mut fig = figure(
        &format!("{title}: summary per muscle (numbers as in report.md)"),
        1,
        vec![
            panel(
                "peak tendon force",
                "muscle (row of report.md)",
                "peak FT / F0",
                peaks,
            ),
            panel(
                "elastic vs rigid tendon",
                "muscle (row of report.md)",
                "FT difference / F0",
                diffs,
            ),
        ],
    );
    fig.panel_width = 1100;
    fig.panel_height = 360;
    cx.save(&fig, "gait.png")
}

fn report(cx: &mut Context, system: &System, case: &Case, settle: f64, rows: &[Row]) -> Result<()> {
    let f = &system.file;
    let mut md = format!(
        "# {}\n\n\
         `{}` (FMI {}.0): {} muscles, t = {} .. {} s, h = {} ms; measures \
         over t >= {} s. FT: tendon force. RMS/max FT e-r: elastic vs rigid. R^2 LM: the \
         modified R^2 of the muscle length (biceps-curl, elastic as reference). tendon share: \
         integral |dLT/dt| / integral |dL/dt| (elastic). W: signed muscle work integral \
         FM dLM (J; < 0: the fibre shortened under force, > 0: it was stretched). r, RMS vs \
         CMC: Pearson correlation and RMS difference against {}. \
         max v/beta: the largest fibre lengthening speed over beta = k vmax (the thesis' \
         law 1 has its pole there; law 2, the set's default and this table's, has none). \
         Every figure with forceVelocityLaw = 2 (docs/force-velocity.md); law 1 beside it \
         in the second table.\n\n\
         | muscle | F0 [N] | LTs/LMopt | peak FT e [N] | peak FT r [N] | peak FT CMC [N] | \
         RMS FT e-r [N] | RMS e-r [% F0] | max FT e-r [N] | max e-r [% F0] | R^2 LM | \
         tendon share | W e [J] | W r [J] | r e-CMC | r r-CMC | RMS e-CMC [N] | RMS r-CMC [N] | max v/beta e | max v/beta r |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
        case.heading,
        case.command,
        cx.fmi,
        rows.len(),
        f.start_time,
        f.stop_time,
        f.step * 1e3,
        f.start_time + settle,
        case.reference.1,
    );
    let mut csv = String::from(
        "muscle,F0_N,LTs_over_LMopt,peak_FT_elastic_N,peak_FT_rigid_N,peak_FT_cmc_N,\
         rms_FT_elastic_rigid_N,rms_FT_elastic_rigid_pct_F0,max_FT_elastic_rigid_N,\
         max_FT_elastic_rigid_pct_F0,modified_R2_LM,tendon_speed_share,work_elastic_J,\
         work_rigid_J,corr_elastic_cmc,corr_rigid_cmc,rms_elastic_cmc_N,rms_rigid_cmc_N,\
         max_v_over_beta_elastic,max_v_over_beta_rigid,F0,peakFT_elastic,peakFT_rigid,\
         peakFT_elastic_law1,peakFT_rigid_law1,corr_elastic_cmc_law1,corr_rigid_cmc_law1,\
         rms_elastic_cmc_law1_N,rms_rigid_cmc_law1_N,single_support_start_s,\
         single_support_end_s,single_support_dL_mm,single_support_dLM_elastic_mm,\
         single_support_dLT_elastic_mm,single_support_dLM_elastic_law1_mm,\
         single_support_dLT_elastic_law1_mm,single_support_dLM_rigid_mm\n",
    );
    // the summary's table: (heading, column of `cols` below, width, precision)
    const SAY: [(&str, usize, usize, usize); 14] = [
        ("LTs/LMopt", 1, 9, 2),
        ("peak e", 2, 8, 0),
        ("peak r", 3, 8, 0),
        ("peak CMC", 4, 8, 0),
        ("RMS%F0", 6, 7, 2),
        ("max%F0", 8, 7, 2),
        ("R2 LM", 9, 8, 4),
        ("share", 10, 6, 3),
        ("W e", 11, 7, 2),
        ("W r", 12, 7, 2),
        ("r e", 13, 6, 3),
        ("r r", 14, 6, 3),
        ("v/b e", 17, 5, 2),
        ("v/b r", 18, 5, 2),
    ];
    let mut head = format!("{:<13}", "muscle");
    for (h, _, w, _) in SAY {
        head.push_str(&format!(" {h:>w$}"));
    }
    cx.say(head);
    for r in rows {
        let pct = |x: f64| 100.0 * x / r.f0;
        // report.md and report.csv: the same columns, each at its own precision
        // (report.csv's maximum isometric force as is)
        let cols = [
            r.f0,
            r.lts_lmopt,
            r.peak_e,
            r.peak_r,
            r.peak_cmc,
            r.rms_er,
            pct(r.rms_er),
            r.max_er,
            pct(r.max_er),
            r.r2_lm,
            r.share,
            r.work_e,
            r.work_r,
            r.corr_e,
            r.corr_r,
            r.rms_e,
            r.rms_r,
            r.vb_e,
            r.vb_r,
        ];
        const MD: [usize; 19] = [0, 2, 0, 0, 0, 1, 2, 1, 2, 4, 3, 2, 2, 3, 3, 0, 0, 2, 2];
        const CSV: [usize; 18] = [6, 4, 4, 4, 4, 6, 4, 6, 8, 6, 6, 6, 6, 6, 4, 4, 4, 4];
        md.push_str(&format!("| {} |", r.name));
        for (x, p) in cols.iter().zip(MD) {
            md.push_str(&format!(" {x:.p$} |"));
        }
        md.push('\n');
        csv.push_str(&format!("{},{}", r.name, r.f0));
        for (x, p) in cols[1..].iter().zip(CSV) {
            csv.push_str(&format!(",{x:.p$}"));
        }
        // the names a script expects (issue 16): F0 [N] and the peak tendon forces [N]
        let l1 = &r.law1;
        csv.push_str(&format!(
            ",{},{:.4},{:.4},{:.4},{:.4},{:.6},{:.6},{:.4},{:.4}",
            r.f0,
            r.peak_e,
            r.peak_r,
            l1.peak_e,
            l1.peak_r,
            l1.corr_e,
            l1.corr_r,
            l1.rms_e,
            l1.rms_r
        ));
        let su = &r.support;
        csv.push_str(&format!(",{:.4},{:.4}", su.window.0, su.window.1));
        for x in [su.dl, su.dlm_e, su.dlt_e, su.dlm_e1, su.dlt_e1, su.dlm_r] {
            csv.push_str(&format!(",{:.3}", 1e3 * x));
        }
        csv.push('\n');
        let mut line = format!("{:<13}", r.name);
        for (_, i, w, p) in SAY {
            line.push_str(&format!(" {:>w$.p$}", cols[i]));
        }
        cx.say(line);
    }
    md.push_str(&law1_table(rows));
    md.push_str(&support_table(rows));
    cx.write_text("report.md", &md)?;
    cx.write_text("report.csv", &csv)
}

/// The length changes of muscle `n` over its leg's first single support inside `span`
/// (the leg from the name's suffix `_r`/`_l`; NaN for a muscle without one) in the runs
/// elastic law 2, elastic law 1, rigid law 2.
fn support(
    motion: Option<&Motion>,
    n: &str,
    span: (f64, f64),
    runs: [&Table; 3],
) -> Result<Support> {
    let side = n.rsplit('_').next().filter(|s| *s == "r" || *s == "l");
    let window = match (side, motion) {
        (Some(s), Some(motion)) => motion.single_support(s, span.0, span.1)?,
        _ => None,
    };
    let Some(w) = window else {
        let nan = f64::NAN;
        return Ok(Support {
            window: (nan, nan),
            dl: nan,
            dlm_e: nan,
            dlt_e: nan,
            dlm_e1: nan,
            dlt_e1: nan,
            dlm_r: nan,
        });
    };
    let d = |t: &Table, v: &str| -> Result<f64> {
        Ok(change(&t.time, col(t, &format!("{n}.{v}"))?, w))
    };
    let [el, el1, ri] = runs;
    Ok(Support {
        window: w,
        dl: d(el, "totalLength")?,
        dlm_e: d(el, "muscleLength")?,
        dlt_e: d(el, "tendonLength")?,
        dlm_e1: d(el1, "muscleLength")?,
        dlt_e1: d(el1, "tendonLength")?,
        dlm_r: d(ri, "muscleLength")?,
    })
}

/// report.md's third table: single support (Fukunaga et al. 2001).
fn support_table(rows: &[Row]) -> String {
    let mut md = String::from(
        "\n## Single support: fibre and tendon length changes (Fukunaga et al. 2001)\n\n\
         Over the leg's first single support after the settling time (the other leg's toe-off \
         to its heel strike; events from the IK motion by Zeni et al. 2008): the change of the \
         musculotendon length dL and of the fibre dLM and tendon dLT (last minus first \
         sample, mm). Fukunaga et al. measured the gastrocnemius medialis fascicles \
         near-isometric there while the tendon lengthened.\n\n\
         | muscle | window [s] | dL | dLM e law 2 | dLT e law 2 | dLM e law 1 | dLT e law 1 | \
         dLM rigid |\n|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let s = &r.support;
        md.push_str(&format!(
            "| {} | {:.3}-{:.3} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |\n",
            r.name,
            s.window.0,
            s.window.1,
            1e3 * s.dl,
            1e3 * s.dlm_e,
            1e3 * s.dlt_e,
            1e3 * s.dlm_e1,
            1e3 * s.dlt_e1,
            1e3 * s.dlm_r
        ));
    }
    md
}

/// report.md's second table: the thesis' force-velocity law beside law 2.
fn law1_table(rows: &[Row]) -> String {
    let mut md = String::from(
        "\n## The thesis' force-velocity law (forceVelocityLaw = 1) beside law 2\n\n\
         The same runs with every muscle's forceVelocityLaw = 1 (3.38: a pole at v = k vmax \
         and a damper F0/vmax at every activation).\n\n\
         | muscle | F0 [N] | peak FT e law 2 [N] | peak FT e law 1 [N] | peak FT r law 2 [N] | \
         peak FT r law 1 [N] | r e-CMC law 2 | r e-CMC law 1 | r r-CMC law 2 | r r-CMC law 1 | \
         RMS e-CMC law 2 [N] | RMS e-CMC law 1 [N] | RMS r-CMC law 2 [N] | RMS r-CMC law 1 [N] |\n\
         |---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let l1 = &r.law1;
        md.push_str(&format!(
            "| {} | {:.0} | {:.0} | {:.0} | {:.0} | {:.0} | {:.3} | {:.3} | {:.3} | {:.3} | \
             {:.0} | {:.0} | {:.0} | {:.0} |\n",
            r.name,
            r.f0,
            r.peak_e,
            l1.peak_e,
            r.peak_r,
            l1.peak_r,
            r.corr_e,
            l1.corr_e,
            r.corr_r,
            l1.corr_r,
            r.rms_e,
            l1.rms_e,
            r.rms_r,
            l1.rms_r
        ));
    }
    md
}

/// `cosim gait`: a muscle-set FMU driven by a model's musculotendon lengths over a motion
/// (scripts/gait.sh makes the inputs with OpenSim and packages the FMU).
#[derive(clap::Args, Debug)]
pub struct GaitArgs {
    /// The muscle-set FMU (`package --muscles MODEL.osim`), FMI 2 or 3.
    #[arg(long)]
    pub fmu: PathBuf,
    /// CSV: `time`, then `<muscle>.totalLength` [m] and `<muscle>.totalLengthRate` [m/s]
    /// of every muscle of the FMU (cubic Hermite between the rows).
    #[arg(long)]
    pub lengths: PathBuf,
    /// CSV: `time`, then `<muscle>.excitation` of every muscle, each value held to the
    /// next row (as CMC applies its controls); activation dynamics on.
    #[arg(
        long,
        required_unless_present = "activation",
        conflicts_with = "activation"
    )]
    pub excitations: Option<PathBuf>,
    /// Instead of --excitations: the same constant excitation A in [0, 1] for every
    /// muscle (the activation starts and stays at A).
    #[arg(long, value_name = "A")]
    pub activation: Option<f64>,
    /// CSV: `time`, then `<muscle>.tendonForce` [N] of every muscle: the reference the
    /// report compares with (RMS, correlation; the `cmc` columns of report.csv).
    #[arg(long)]
    pub forces: Option<PathBuf>,
    /// The motion (.mot) the lengths come from, for the single-support table (gait
    /// events from pelvis_tilt, hip_flexion_r/l, knee_angle_r/l when it has them).
    #[arg(long)]
    pub motion: Option<PathBuf>,
    /// Start time [s] (default: the latest start of the tables).
    #[arg(long, allow_negative_numbers = true)]
    pub start: Option<f64>,
    /// Stop time [s] (default: the earliest end of the tables).
    #[arg(long, allow_negative_numbers = true)]
    pub stop: Option<f64>,
    /// Communication step [s].
    #[arg(long, default_value_t = 1e-3)]
    pub step: f64,
    /// Result directory: scenario.toml, report.md/.csv, gait*.png/.svg, the runs' CSVs.
    #[arg(long, default_value = "results/gait-user")]
    pub out: PathBuf,
    /// The figures' title (default: the FMU's name and the lengths file's).
    #[arg(long)]
    pub title: Option<String>,
}

/// `cosim gait`: writes OUT/scenario.toml (rerun it with `cosim run`), then the case.
pub fn run_user(a: GaitArgs) -> Result<()> {
    std::fs::create_dir_all(&a.out).map_err(|e| Error::io(&a.out, e))?;
    let abs = |p: &Path| std::fs::canonicalize(p).map_err(|e| Error::io(p, e));
    let fmu = abs(&a.fmu)?;
    let set = Fmu::load(&fmu)?;
    let ms = muscles_of(&set)?;
    let lengths = Data::read(abs(&a.lengths)?)?;
    let forces = a
        .forces
        .as_deref()
        .map(|p| Data::read(abs(p)?))
        .transpose()?;
    let excitations = match (&a.excitations, a.activation) {
        (Some(p), _) => Data::read(abs(p)?)?,
        (None, Some(x)) => constant_excitation(&a.out, &ms, x, &lengths)?,
        (None, None) => return Err(Error::Config("give --excitations or --activation".into())),
    };
    let (t0, t1) = window(&a, [Some(&lengths), Some(&excitations), forces.as_ref()])?;
    let scenario = a.out.join("scenario.toml");
    let text = scenario_text(&fmu, &ms, (t0, t1, a.step), [&lengths, &excitations]);
    std::fs::write(&scenario, text).map_err(|e| Error::io(&scenario, e))?;
    let system = System::read(&scenario)?;
    let fmi = match set.model_description().fmi_version {
        harness::import::FmiVersion::Fmi2 => 2,
        harness::import::FmiVersion::Fmi3 => 3,
    };
    let stem = |p: &Path| {
        p.file_stem()
            .unwrap_or_default()
            .to_string_lossy()
            .into_owned()
    };
    let over = a.motion.as_deref().unwrap_or(&lengths.path);
    let title = a
        .title
        .clone()
        .unwrap_or_else(|| format!("{} over {}: tendon force", stem(&fmu), stem(over)));
    let reference = forces
        .as_ref()
        .map(|f| f.file())
        .unwrap_or_else(|| "none".into());
    let case = Case {
        muscles: ms,
        lengths,
        excitations,
        forces,
        motion: a.motion.as_deref().map(Motion::read).transpose()?,
        heading: format!("gait: {title}, elastic vs rigid tendon"),
        title,
        command: "cosim gait".into(),
        reference: (
            "reference (--forces)".into(),
            format!("the --forces file {reference}"),
        ),
    };
    let mut cx = Context {
        scenario,
        out: a.out.clone(),
        fmi,
        summary: vec![format!(
            "cosim gait (FMI {fmi}.0): {} muscles",
            case.muscles.len()
        )],
    };
    run_case(&mut cx, &system, &case)?;
    let mut text = cx.summary.join("\n");
    text.push('\n');
    println!("{text}");
    cx.write_text("summary.txt", &text)
}

/// `--activation A`: OUT/excitations.csv, A for every muscle over the lengths' time range.
fn constant_excitation(out: &Path, ms: &[Muscle], x: f64, lengths: &Data) -> Result<Data> {
    if !(0.0..=1.0).contains(&x) {
        return Err(Error::Config(format!(
            "--activation {x}: outside the excitation's range [0, 1]"
        )));
    }
    let mut t = Table::new(
        ms.iter()
            .map(|m| format!("{}.excitation", m.name))
            .collect(),
    );
    let time = &lengths.table.time;
    for x0 in [time[0], *time.last().unwrap()] {
        t.push(x0, &vec![x; ms.len()]);
    }
    let path = out.join("excitations.csv");
    t.write_csv(&path)?;
    Data::read(path)
}

/// The run's interval: --start/--stop, else where every table has data; whole steps.
fn window(a: &GaitArgs, tables: [Option<&Data>; 3]) -> Result<(f64, f64)> {
    if !(a.step.is_finite() && a.step > 0.0) {
        return Err(Error::Config(format!("--step {}: must be > 0", a.step)));
    }
    let present = tables.iter().flatten();
    let first = present
        .clone()
        .map(|d| d.table.time[0])
        .fold(f64::MIN, f64::max);
    let last = present
        .map(|d| *d.table.time.last().unwrap())
        .fold(f64::MAX, f64::min);
    let t0 = a.start.unwrap_or(first);
    let t1 = a.stop.unwrap_or(last);
    let n = ((t1 - t0) / a.step + 1e-9).floor();
    if n.is_nan() || n < 1.0 {
        return Err(Error::Config(format!(
            "the run's interval {t0} .. {t1} s holds no step of {} s (the tables overlap \
             in {first} .. {last} s)",
            a.step
        )));
    }
    Ok((t0, t0 + n * a.step))
}

/// The scenario file of a `cosim gait` run: the FMU with every muscle's elastic tendon
/// and activation dynamics, the two input tables.
fn scenario_text(
    fmu: &Path,
    ms: &[Muscle],
    (t0, t1, h): (f64, f64, f64),
    inputs: [&Data; 2],
) -> String {
    let q = |p: &Path| format!("{:?}", p.display().to_string());
    let mut s = format!(
        "# written by `cosim gait`; `cosim run` reruns it (linear interpolation of the\n\
         # inputs; `cosim gait` resamples the lengths by cubic Hermite first)\n\
         start_time = {t0:?}\nstop_time = {t1:?}\nstep = {h:?}\nscheme = \"jacobi\"\n\n\
         [[fmu]]\nname = \"muscles\"\npath = {}\n[fmu.parameters]\n",
        q(fmu)
    );
    for m in ms {
        s.push_str(&format!(
            "\"{0}.tendonModel\" = 1\n\"{0}.activationDynamics\" = 2\n",
            m.name
        ));
    }
    for d in inputs {
        s.push_str(&format!("\n[[input]]\nfile = {}\n", q(&d.path)));
    }
    s
}
