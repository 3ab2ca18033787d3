//! The thesis' general contraction runs (section 4.4, 5.2.1): `curl-ascent` and
//! `curl-descent`, 1 s each over the thesis' LM ranges, an elastic muscle and a rigid one in
//! both conventions (LT = LTs, LT = its loaded length at the start) on the same L(t),
//! started from a given tendon force (`initialization = 2`). L(t) is held constant within
//! each sample (zero-order hold, as the thesis' MATLAB loop) and, beside it, interpolated
//! linearly (first-order hold: `totalLengthRate` = the slope to the next sample), both at
//! the sample step and at a ten times smaller one. The measures are biceps-curl's.

use super::biceps_curl::{agreement, max_diff, Agreement};
use super::isotonic::first_input;
use super::{col, figure, instance, over_time, panel, parameter, Context};
use harness::plot::Series;
use harness::system::System;
use harness::{Error, Result, Table};

/// The muscles of the scenario: the elastic reference and the two rigid conventions.
const ELASTIC: &str = "elastic";
const RIGID: [(&str, &str); 2] = [
    ("rigid_lts", "rigid, LT = LTs"),
    ("rigid_loaded", "rigid, LT = loaded LT(0)"),
];

/// One run: hold and step.
struct Run {
    foh: bool,
    step: f64,
    table: Table,
}

impl Run {
    fn label(&self) -> String {
        format!(
            "{} h = {} ms",
            if self.foh { "FOH" } else { "ZOH" },
            self.step * 1e3
        )
    }
}

/// One run, stepped here (Jacobi: every muscle gets the same L): at each communication
/// point t_k the lengths L(t_k) (the table, linearly interpolated between its samples) are
/// set, with FOH also `totalLengthRate` = the slope to L(t_k + h), and the outputs are
/// recorded right after setting them, before the step: the thesis' sampling (its LM(i) and
/// LMdot(i) are the values at the start of the interval over which Lmt(i) is held). The
/// last row is the stop time with the last length set. With ZOH (the thesis' loop) the
/// elastic muscles get `totalLengthRate` = 0 (L held over the step) and the rigid ones
/// the backward difference (L(t_k) - L(t_k - h)) / h, 0 at the first point: set
/// explicitly, so the run does not depend on the FMU's own estimate for masters that
/// give no rate (docs/fmi.md), and stays the thesis' bit for bit.
fn simulate(system: &System, lengths: &Table, foh: bool, step: f64) -> Result<Table> {
    let (t0, stop) = (system.file.start_time, system.file.stop_time);
    let names: Vec<String> = system.file.fmus.iter().map(|f| f.name.clone()).collect();
    let mut insts = Vec::new();
    for n in &names {
        let c = lengths
            .names
            .iter()
            .position(|c| *c == format!("{n}.totalLength"))
            .ok_or_else(|| Error::Config(format!("length table has no {n}.totalLength")))?;
        insts.push((c, instance(system, n, n, &[])?));
    }
    let rigid: Vec<bool> = system
        .file
        .fmus
        .iter()
        .map(|f| f.parameters.get("tendonModel").and_then(|v| v.as_integer()) == Some(2))
        .collect();
    let mut previous: Vec<Option<f64>> = vec![None; insts.len()];
    let vars = system.file.output.variables.clone();
    let mut table = Table::new(vars.clone());
    let steps = ((stop - t0) / step).round() as u64;
    let time = |k: u64| t0 + k as f64 * step;
    for (c, i) in &mut insts {
        i.enter_initialization_mode(system.file.tolerance, t0, Some(stop))?;
        i.set("totalLength", lengths.value(*c, t0))?;
        i.exit_initialization_mode()?;
    }
    for k in 0..=steps {
        let t = time(k);
        for (j, (c, i)) in insts.iter_mut().enumerate() {
            let l = lengths.value(*c, t);
            i.set("totalLength", l)?;
            let rate = match (foh, rigid[j], previous[j]) {
                (true, _, _) if k < steps => (lengths.value(*c, time(k + 1)) - l) / step,
                (false, true, Some(p)) => (l - p) / step,
                _ => 0.0,
            };
            i.set("totalLengthRate", rate)?;
            previous[j] = Some(l);
        }
        let mut row = Vec::with_capacity(vars.len());
        for v in &vars {
            let (who, var) = v
                .split_once('.')
                .ok_or_else(|| Error::Config(format!("output {v}: write instance.variable")))?;
            let (_, i) = insts
                .iter_mut()
                .find(|(_, i)| i.instance_name() == who)
                .ok_or_else(|| Error::Config(format!("output {v}: no instance {who}")))?;
            row.push(i.get(var)?);
        }
        table.push(t, &row);
        if k < steps {
            for (_, i) in &mut insts {
                i.do_step(t, step, true)?;
            }
        }
    }
    for (_, i) in &mut insts {
        i.terminate()?;
    }
    Ok(table)
}

/// The measures of one rigid convention against the elastic muscle in one run.
struct Measures {
    agree: Agreement,
    dfm_max: f64,
    dlm_mean: f64,
}

fn measures(t: &Table, rigid: &str) -> Result<Measures> {
    let c = |i: &str, v: &str| col(t, &format!("{i}.{v}"));
    let (lm_e, lm_r) = (c(ELASTIC, "muscleLength")?, c(rigid, "muscleLength")?);
    let (fm_e, fm_r) = (c(ELASTIC, "activeForce")?, c(rigid, "activeForce")?);
    let n = lm_e.len() as f64;
    Ok(Measures {
        agree: agreement(t, ELASTIC, rigid)?,
        dfm_max: max_diff(fm_e, fm_r),
        dlm_mean: lm_r.iter().zip(lm_e).map(|(r, e)| r - e).sum::<f64>() / n,
    })
}

pub fn run(cx: &mut Context) -> Result<()> {
    let name = cx
        .scenario
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("curl")
        .to_string();
    let system = cx.system()?;
    let lengths = first_input(&system, &name, "length")?;
    let h = system.file.step;
    let f_given = parameter(&system, ELASTIC, "initialTendonForce")?;

    let mut runs = Vec::new();
    for step in [h, h / 10.0] {
        for foh in [false, true] {
            let table = simulate(&system, &lengths, foh, step)?;
            runs.push(Run { foh, step, table });
        }
    }
    cx.write_csv(&runs[0].table, &format!("{name}.csv"))?;
    cx.write_csv(&runs[1].table, &format!("{name}-foh.csv"))?;
    start_summary(cx, &name, &system, &lengths, f_given, &runs[0].table)?;
    report(cx, &name, f_given, &runs)?;
    curl_figure(cx, &name, f_given, h, &runs)
}

/// The input, and the start (the given force) of the elastic and both rigid muscles
/// in the ZOH run `t0`.
fn start_summary(
    cx: &mut Context,
    name: &str,
    system: &System,
    lengths: &Table,
    f_given: f64,
    t0: &Table,
) -> Result<()> {
    let h = system.file.step;
    let first = |i: &str, v: &str| -> Result<f64> { Ok(col(t0, &format!("{i}.{v}"))?[0]) };
    let lm = col(t0, "elastic.muscleLength")?;
    cx.say(format!(
        "L from {:.5} m to {:.5} m in {} s (curl-{}: {} samples), a = 1; given tendon force \
         {f_given:.3} N",
        lengths.columns[0][0],
        lengths.columns[0][lengths.time.len() - 1],
        system.file.stop_time - system.file.start_time,
        name.trim_start_matches("curl-"),
        lengths.time.len()
    ));
    cx.say(format!(
        "t = 0: elastic FT = {:.6} N, LM = {:.6} m, LT = {:.6} m; rigid (LT = LTs) FT = {:.3} N, \
         LM = {:.6} m; rigid (loaded LT) FT = {:.3} N, LM = {:.6} m, LT = {:.6} m",
        first(ELASTIC, "tendonForce")?,
        lm[0],
        first(ELASTIC, "tendonLength")?,
        first("rigid_lts", "tendonForce")?,
        first("rigid_lts", "muscleLength")?,
        first("rigid_loaded", "tendonForce")?,
        first("rigid_loaded", "muscleLength")?,
        first("rigid_loaded", "tendonLength")?
    ));
    let lm_min = lm.iter().copied().fold(f64::INFINITY, f64::min);
    let lm_max = lm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    cx.say(format!(
        "elastic LM range (ZOH h = {} ms) {lm_min:.5} .. {lm_max:.5} m; FT {:.1} -> {:.1} N",
        h * 1e3,
        first(ELASTIC, "tendonForce")?,
        col(t0, "elastic.tendonForce")?[lm.len() - 1]
    ));
    Ok(())
}

/// The report (`report.md`, `report.csv`, the summary's table): every run, both
/// rigid conventions.
fn report(cx: &mut Context, name: &str, f_given: f64, runs: &[Run]) -> Result<()> {
    let mut md = format!(
        "# {name}: elastic vs rigid tendon, zero- and first-order hold, both rigid \
         conventions\n\n`cosim experiment {name}` (FMI {}.0). Modified R^2 (thesis \
         section 4.4.1, elastic as the reference), muscle work `abs(trapz(LM, FM))` \
         (section 4.4.2); ZOH: totalLength set at each communication point and held, FOH: \
         with totalLengthRate = the slope to the next sample. Given tendon force {f_given:.3} \
         N at t = 0.\n\n| hold | rigid convention | R^2 LM | R^2 dLM/dt | R^2 FM | work \
         elastic [J] | work rigid [J] | (rigid - elastic) / elastic [%] | max abs dFM [N] | \
         mean LM rigid - elastic [mm] |\n|---|---|---|---|---|---|---|---|---|---|\n",
        cx.fmi
    );
    let mut csv = "hold,step_ms,rigid,r2_lm,r2_dlm,r2_fm,work_elastic_J,work_rigid_J,\
                   work_diff_pct,max_dfm_N,mean_dlm_mm\n"
        .to_string();
    cx.say(format!(
        "{:<14} {:<26} {:>9} {:>9} {:>9} {:>9} {:>9} {:>8} {:>8}",
        "hold",
        "rigid convention",
        "R2 LM",
        "R2 dLM",
        "R2 FM",
        "W el [J]",
        "W ri [J]",
        "dW [%]",
        "dFM [N]"
    ));
    for r in runs {
        for (inst, label) in RIGID {
            let Measures {
                agree:
                    Agreement {
                        r2_lm,
                        r2_v,
                        r2_fm,
                        work_e,
                        work_r,
                    },
                dfm_max,
                dlm_mean,
            } = measures(&r.table, inst)?;
            let dw = 100.0 * (work_r - work_e) / work_e;
            let (run, dlm_mm) = (r.label(), 1e3 * dlm_mean);
            md.push_str(&format!(
                "| {run} | {label} | {r2_lm:.6} | {r2_v:.6} | {r2_fm:.6} | {work_e:.6} | \
                 {work_r:.6} | {dw:+.3} | {dfm_max:.3} | {dlm_mm:+.4} |\n"
            ));
            let (hold, step_ms) = (if r.foh { "foh" } else { "zoh" }, r.step * 1e3);
            csv.push_str(&format!(
                "{hold},{step_ms},{inst},{r2_lm:.9},{r2_v:.9},{r2_fm:.9},{work_e:.9},{work_r:.9},\
                 {dw:.6},{dfm_max:.6},{dlm_mm:.6}\n"
            ));
            cx.say(format!(
                "{run:<14} {label:<26} {r2_lm:>9.6} {r2_v:>9.6} {r2_fm:>9.6} {work_e:>9.5} \
                 {work_r:>9.5} {dw:>+8.3} {dfm_max:>8.3}"
            ));
        }
    }
    cx.write_text("report.md", &md)?;
    cx.write_text("report.csv", &csv)
}

/// The figure of the sample-step runs, ZOH and FOH.
fn curl_figure(cx: &mut Context, name: &str, f_given: f64, h: f64, runs: &[Run]) -> Result<()> {
    let (z, f) = (&runs[0].table, &runs[1].table);
    let five = |v: &str| -> Result<Vec<Series>> {
        Ok(vec![
            over_time(z, &format!("{ELASTIC}.{v}"), "elastic, ZOH")?,
            over_time(f, &format!("{ELASTIC}.{v}"), "elastic, FOH")?,
            over_time(z, &format!("rigid_lts.{v}"), "rigid LTs, ZOH")?,
            over_time(f, &format!("rigid_lts.{v}"), "rigid LTs, FOH")?,
            over_time(f, &format!("rigid_loaded.{v}"), "rigid loaded, FOH")?,
        ])
    };
    let xy = |t: &Table, inst: &str, label: &str| -> Result<Series> {
        Ok(Series::new(
            label,
            col(t, &format!("{inst}.muscleLength"))?.to_vec(),
            col(t, &format!("{inst}.activeForce"))?.to_vec(),
        ))
    };
    let fig = figure(
        &format!(
            "{name}: L(t) over the thesis' LM range, a = 1, from FT = {f_given:.1} N, \
             h = {} ms",
            h * 1e3
        ),
        2,
        vec![
            panel(
                "muscle length LM",
                "time [s]",
                "LM [m]",
                five("muscleLength")?,
            ),
            panel(
                "muscle (clutch) force FM",
                "time [s]",
                "FM [N]",
                five("activeForce")?,
            ),
            panel(
                "tendon force FT",
                "time [s]",
                "FT [N]",
                five("tendonForce")?,
            ),
            panel(
                "FM over LM (thesis Fig. 5.6 / 5.7)",
                "LM [m]",
                "FM [N]",
                vec![
                    xy(z, ELASTIC, "elastic, ZOH")?,
                    xy(f, ELASTIC, "elastic, FOH")?,
                    xy(z, "rigid_lts", "rigid LTs, ZOH")?,
                    xy(f, "rigid_lts", "rigid LTs, FOH")?,
                    xy(f, "rigid_loaded", "rigid loaded, FOH")?,
                ],
            ),
        ],
    );
    cx.save(&fig, &format!("{name}.png"))
}
