//! Isotonic contraction against a hanging weight (docs/model.md section 4, thesis section
//! 4.3.2, Fig. 5.3 and 5.4), plus the coupling study: schemes, orders, steps, with and
//! without the rate connection.

use super::{
    argmax, argmin, at, col, figure, instance, over_time, panel, parameter, run_system, Context,
};
use harness::import::Instance;
use harness::master::Scheme;
use harness::plot::{Panel, Series};
use harness::system::System;
use harness::{Error, Result, Table};

/// One coupling variant.
struct Variant {
    scheme: Scheme,
    /// Gauss-Seidel order: the muscle steps first (the load then sees FT at t + h).
    muscle_first: bool,
    step: f64,
    /// The load's dL/dt connected to the muscle's totalLengthRate.
    rate: bool,
}

impl Variant {
    fn label(&self) -> String {
        let s = match (self.scheme, self.muscle_first) {
            (Scheme::Jacobi, _) => "jacobi".to_string(),
            (Scheme::GaussSeidel, true) => "gs muscle>load".to_string(),
            (Scheme::GaussSeidel, false) => "gs load>muscle".to_string(),
        };
        format!(
            "{s} h={}ms{}",
            self.step * 1e3,
            if self.rate { "" } else { " no-rate" }
        )
    }

    fn system(&self, base: &System) -> System {
        let mut s = base.clone();
        let muscle_at = s.file.fmus.iter().position(|f| f.name == "muscle");
        if let Some(i) = muscle_at {
            let m = s.file.fmus.remove(i);
            if self.muscle_first {
                s.file.fmus.insert(0, m);
            } else {
                s.file.fmus.push(m);
            }
        }
        if !self.rate {
            s.file
                .connections
                .retain(|c| c.to != "muscle.totalLengthRate");
            for c in &mut s.file.connections {
                c.rate = None;
            }
        }
        s.file.scheme = Some(super::scheme_name(self.scheme).into());
        s.file.step = self.step;
        s
    }
}

/// Muscle constants for the quasi-static formulas (docs/model.md section 1), read from the
/// scenario (else the FMU's start values): the laws evaluated here independently of the FMU.
pub(super) struct Muscle {
    pub f0: f64,
    pub vmax: f64,
    pub k: f64,
    pub mu: f64,
    pub sigma: f64,
    pub lmopt: f64,
    pub c1: f64,
    pub c2: f64,
    pub lts: f64,
    pub eps0: f64,
    pub jt: f64,
}

impl Muscle {
    /// The constants of instance `instance` of the scenario.
    pub fn of(s: &System, instance: &str) -> Result<Muscle> {
        let p = |n: &str| parameter(s, instance, n);
        Ok(Muscle {
            lts: p("tendonSlackLength")?,
            eps0: p("tendonStrainAtMaxForce")?,
            jt: p("tendonShapeFactor")?,
            f0: p("maxIsometricForce")?,
            vmax: p("maxContractionVelocity")?,
            k: p("hillCurvature")?,
            mu: p("forceLengthCenter")?,
            sigma: p("forceLengthWidth")?,
            lmopt: p("optimalMuscleLength")?,
            c1: p("passiveC1")?,
            c2: p("passiveC2")?,
        })
    }
    fn read(s: &System) -> Result<Muscle> {
        Muscle::of(s, "muscle")
    }
    /// The tendon length carrying `ft` (4.6 inverted; inside the exponential range).
    pub fn lt_of_ft(&self, ft: f64) -> f64 {
        let d = self.lts * self.eps0;
        self.lts + d * (1.0 + ft / self.f0 * (self.jt.exp() - 1.0)).ln() / self.jt
    }
    /// The muscle length where the passive force (4.9) equals `f` (bisection; > LMopt).
    pub fn fpe_inverse(&self, f: f64) -> f64 {
        let (mut lo, mut hi) = (self.lmopt, self.lmopt);
        while self.fpe(hi) < f {
            hi += 0.1 * self.lmopt;
        }
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if self.fpe(mid) < f {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }
    pub fn fl(&self, lm: f64) -> f64 {
        (-(lm - self.mu).powi(2) / (2.0 * self.sigma * self.sigma)).exp()
    }
    /// FPE (4.9).
    pub fn fpe(&self, lm: f64) -> f64 {
        let l = lm / self.lmopt;
        if l < 1.0 {
            0.0
        } else {
            2.0 * self.c1 * l / self.lmopt * (l * l - 1.0) * (self.c2 * (l * l - 1.0).powi(2)).exp()
        }
    }
    /// The thesis' quasi-static muscle force: FT = W held, a = 1, at muscle length lm
    /// (Eq. 3.38 for dLM/dt, then Eq. 3.26).
    pub fn quasi_static_fm(&self, w: f64, lm: f64) -> (f64, f64) {
        let (alpha, beta) = (self.k * self.f0, self.k * self.vmax);
        let tau = w - self.fpe(lm);
        let tau0 = self.f0 * self.fl(lm);
        let v = beta * (tau - tau0) / (tau + alpha);
        let kappa = self.f0 / self.vmax * self.fl(lm);
        (kappa * (v + self.vmax), v)
    }
}

struct Metrics {
    ok: bool,
    note: String,
    peak_ft: f64,
    peak_fm: f64,
    lift: f64,
    hold_dev: f64,
    landed: bool,
    rms_l: f64,
}

fn metrics(t: &Table, w: f64, l0: f64, reference: Option<&Table>) -> Result<Metrics> {
    let [l, ft, fm] = cols(
        t,
        [
            "load.totalLength",
            "muscle.tendonForce",
            "muscle.activeForce",
        ],
    )?;
    let finite = t.columns.iter().all(|c| c.iter().all(|v| v.is_finite()));
    let hold: Vec<usize> = (0..t.time.len())
        .filter(|&i| t.time[i] >= 1.6 && t.time[i] < 2.2)
        .collect();
    let hold_dev = hold.iter().map(|&i| (ft[i] - w).abs()).fold(0.0, f64::max);
    let rms_l = match reference {
        Some(r) => {
            let lr = col(r, "load.totalLength")?;
            let s: f64 = (0..t.time.len())
                .map(|i| (l[i] - lr[at(r, t.time[i])]).powi(2))
                .sum();
            (s / t.time.len() as f64).sqrt()
        }
        None => 0.0,
    };
    let peak_ft = argmax(ft).1;
    let ok = finite && hold_dev < 1.0 && peak_ft < 1e4;
    let accurate = match reference {
        Some(r) => {
            let ref_peak = argmax(col(r, "muscle.tendonForce")?).1;
            rms_l < 1e-4 && (peak_ft - ref_peak).abs() < 0.05 * ref_peak
        }
        None => true,
    };
    Ok(Metrics {
        ok,
        note: if ok && accurate {
            "stable".into()
        } else if ok {
            "stable but inaccurate (rms dL > 0.1 mm or peak FT off by > 5 %)".into()
        } else if !finite {
            "non-finite values".into()
        } else {
            format!("oscillates: max |FT - W| = {hold_dev:.1} N in [1.6, 2.2) s")
        },
        peak_ft,
        peak_fm: argmax(fm).1,
        lift: l0 - argmin(l).1,
        hold_dev,
        landed: (l[l.len() - 1] - l0).abs() < 1e-9,
        rms_l,
    })
}

/// The scenario with the support released at lift-off: Gauss-Seidel, muscle first, at the
/// scenario's step, stepped here rather than by the master because HangingLoad's `support`
/// is fixed for a run. After the first step that ends with the weight off its support, the
/// load instance is replaced by a fresh one with `support = 1` (none), started at that time
/// from the weight's position and velocity: an exact continuation, the support carrying no
/// force while the weight is above it. Returns the table of the scenario's output variables
/// plus `load.released` (0, then 1) and the release time.
fn release_run(system: &System) -> Result<(Table, Option<f64>)> {
    let (t0, stop, h) = (
        system.file.start_time,
        system.file.stop_time,
        system.file.step,
    );
    let tol = system.file.tolerance;
    let (act, ac) = activation_input(system, "isotonic")?;
    let a_at = |t: f64| act.value(ac, t + 1e-9 * h);
    let mut mu = instance(system, "muscle", "muscle", &[])?;
    let mut load = instance(system, "load", "load", &[])?;
    let couple_in = |mu: &mut Instance, load: &mut Instance| -> Result<()> {
        mu.set("totalLength", load.get("totalLength")?)?;
        mu.set("totalLengthRate", load.get("totalLengthRate")?)
    };
    mu.enter_initialization_mode(tol, t0, Some(stop))?;
    load.enter_initialization_mode(tol, t0, Some(stop))?;
    mu.set("activation", a_at(t0))?;
    couple_in(&mut mu, &mut load)?;
    load.set("tendonForce", mu.get("tendonForce")?)?;
    mu.exit_initialization_mode()?;
    load.exit_initialization_mode()?;
    couple_in(&mut mu, &mut load)?;
    load.set("tendonForce", mu.get("tendonForce")?)?;

    let vars = system.file.output.variables.clone();
    let mut names = vars.clone();
    names.push("load.released".into());
    let mut table = Table::new(names);
    let mut released: Option<f64> = None;
    let sample = |mu: &mut Instance, load: &mut Instance, rel: bool| -> Result<Vec<f64>> {
        let mut row = Vec::with_capacity(vars.len() + 1);
        for v in &vars {
            let (who, name) = v.split_once('.').unwrap_or(("muscle", v));
            row.push(match who {
                "load" => load.get(name)?,
                _ => mu.get(name)?,
            });
        }
        row.push(if rel { 1.0 } else { 0.0 });
        Ok(row)
    };
    table.push(t0, &sample(&mut mu, &mut load, false)?);
    let mut k = 0u64;
    let mut t = t0;
    while t < stop - 1e-9 * h {
        let hh = h.min(stop - t);
        mu.set("activation", a_at(t))?;
        couple_in(&mut mu, &mut load)?;
        mu.do_step(t, hh, true)?;
        load.set("tendonForce", mu.get("tendonForce")?)?;
        load.do_step(t, hh, true)?;
        k += 1;
        t = if stop - (t0 + k as f64 * h) < 1e-9 * h {
            stop
        } else {
            t0 + k as f64 * h
        };
        if released.is_none() && load.get("onSupport")? < 0.5 {
            let (x, v) = (load.get("totalLength")?, load.get("totalLengthRate")?);
            let mut free = instance(
                system,
                "load",
                "load",
                &[
                    ("support", "1".into()),
                    ("initialLength", format!("{x:?}")),
                    ("initialVelocity", format!("{v:?}")),
                ],
            )?;
            free.enter_initialization_mode(tol, t, Some(stop))?;
            free.set("tendonForce", mu.get("tendonForce")?)?;
            free.exit_initialization_mode()?;
            load.terminate()?;
            load = free;
            released = Some(t);
        }
        couple_in(&mut mu, &mut load)?;
        load.set("tendonForce", mu.get("tendonForce")?)?;
        table.push(t, &sample(&mut mu, &mut load, released.is_some())?);
    }
    mu.terminate()?;
    load.terminate()?;
    Ok((table, released))
}

/// The scenario's activation input table and its `muscle.activation` column.
pub(super) fn activation_input(system: &System, experiment: &str) -> Result<(Table, usize)> {
    let act = first_input(system, experiment, "activation")?;
    let ac = act
        .names
        .iter()
        .position(|n| n == "muscle.activation")
        .ok_or_else(|| Error::Config("activation table has no column muscle.activation".into()))?;
    Ok((act, ac))
}

/// The thesis' Fig. 5.4 panel: FM, FPE and FT over time (shared by the isotonic runs).
pub(super) fn force_panel(t: &Table) -> Result<Panel> {
    time_panel(
        t,
        "muscle force and parallel element force (thesis Fig. 5.4), tendon force",
        "FM, FPE, FT [N]",
        &[
            ("muscle.activeForce", "FM"),
            ("muscle.passiveForce", "FPE"),
            ("muscle.tendonForce", "FT"),
        ],
    )
}

/// The system's first input CSV (`what` it holds, for the error).
pub(super) fn first_input(system: &System, experiment: &str, what: &str) -> Result<Table> {
    let input = system
        .file
        .inputs
        .first()
        .ok_or_else(|| Error::Config(format!("{experiment}: no {what} input")))?;
    Table::read_csv(system.resolve(&input.file))
}

/// The columns `names` of `t`, in order.
pub(super) fn cols<'t, const N: usize>(t: &'t Table, names: [&str; N]) -> Result<[&'t [f64]; N]> {
    let mut out: [&[f64]; N] = [&[]; N];
    for (o, name) in out.iter_mut().zip(names) {
        *o = col(t, name)?;
    }
    Ok(out)
}

/// The activation over time.
pub(super) fn activation_panel(t: &Table) -> Result<Panel> {
    time_panel(t, "activation", "a [1]", &[("muscle.activation", "a")])
}

/// The tendon force over time.
pub(super) fn tendon_force_panel(t: &Table, title: &str) -> Result<Panel> {
    time_panel(t, title, "FT [N]", &[("muscle.tendonForce", "FT")])
}

/// A panel of variables over time: (column, curve label) each.
pub(super) fn time_panel(
    t: &Table,
    title: &str,
    y_label: &str,
    curves: &[(&str, &str)],
) -> Result<Panel> {
    let series = curves
        .iter()
        .map(|(name, label)| over_time(t, name, label))
        .collect::<Result<Vec<_>>>()?;
    Ok(panel(title, "time [s]", y_label, series))
}

/// The coupling of a system as the summaries state it: the scheme (default Jacobi),
/// the step in ms and the FMU order ("muscle > load").
pub(super) fn coupling(system: &System) -> (&str, f64, String) {
    let order: Vec<&str> = system.file.fmus.iter().map(|f| f.name.as_str()).collect();
    (
        system.file.scheme.as_deref().unwrap_or("jacobi"),
        system.file.step * 1e3,
        order.join(" > "),
    )
}

/// The thesis' Fig. 5.3 panel: LM and the total length (column `l_col`) over time.
pub(super) fn length_panel(t: &Table, l_col: &str) -> Result<Panel> {
    time_panel(
        t,
        "muscle length and total length (thesis Fig. 5.3)",
        "LM, L [m]",
        &[("muscle.muscleLength", "LM"), (l_col, "L")],
    )
}

pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let w = parameter(&system, "load", "weight")?;
    let l0 = parameter(&system, "load", "supportLength")?;
    let m = Muscle::read(&system)?;

    // The scenario as written (the support stays: the weight lands on it again).
    let t = run_system(&system, None)?;
    cx.write_csv(&t, "isotonic-support.csv")?;

    // The support released after lift-off: the deactivation phase.
    release_summary(cx, &system, &m, w, l0, &t)?;

    support_figure(cx, &system, w, &t)?;
    support_summary(cx, &system, &m, w, l0, &t)?;
    coupling_study(cx, &system, w, l0)
}

/// `isotonic-support.png`: the scenario as written.
fn support_figure(cx: &mut Context, system: &System, w: f64, t: &Table) -> Result<()> {
    let fig = figure(
        &format!(
            "isotonic, support kept: W = {w} N on the tendon, a = 1 in [1, 2.2) s ({}, h = {} ms)",
            system.file.scheme.as_deref().unwrap_or("jacobi"),
            system.file.step * 1e3
        ),
        1,
        vec![
            length_panel(t, "load.totalLength")?,
            force_panel(t)?,
            time_panel(
                t,
                "activation, weight on the support",
                "a, onSupport [1]",
                &[("muscle.activation", "a"), ("load.onSupport", "onSupport")],
            )?,
        ],
    );
    cx.save(&fig, "isotonic-support.png")
}

/// The support run's summary: the coupling, lift-off against the quasi-static case,
/// the hold and the landing.
fn support_summary(
    cx: &mut Context,
    system: &System,
    m: &Muscle,
    w: f64,
    l0: f64,
    t: &Table,
) -> Result<()> {
    let [lm, fm, fpe, ft, on] = cols(
        t,
        [
            "muscle.muscleLength",
            "muscle.activeForce",
            "muscle.passiveForce",
            "muscle.tendonForce",
            "load.onSupport",
        ],
    )?;
    let (ipk, fm_peak) = argmax(fm);
    let lo = (0..t.time.len()).find(|&i| t.time[i] >= 1.0 && on[i] < 0.5);
    let (fm_qs_opt, v_qs_opt) = m.quasi_static_fm(w, m.lmopt);
    cx.say("support kept (isotonic-support.csv, the scenario as `cosim run` runs it):");
    let (scheme, h_ms, order) = coupling(system);
    cx.say(format!(
        "coupling: {scheme} with h = {h_ms} ms (FMU order {order}), rate connection {}",
        if system
            .file
            .connections
            .iter()
            .any(|c| c.to == "muscle.totalLengthRate")
        {
            "on"
        } else {
            "off"
        }
    ));
    cx.say(format!(
        "FM peak {fm_peak:.1} N at t = {:.4} s (LM = {:.5} m); FT peak {:.1} N",
        t.time[ipk],
        lm[ipk],
        argmax(ft).1
    ));
    cx.say(format!(
        "thesis' quasi-static case (FT = W from the start, LM = LMopt): dLM/dt = {v_qs_opt:.4} m/s, \
         FM = {fm_qs_opt:.1} N (thesis: ~210 N)"
    ));
    if let Some(i) = lo {
        let (fq, vq) = m.quasi_static_fm(w, lm[i]);
        cx.say(format!(
            "lift-off at t = {:.4} s: LM = {:.5} m ({:.2} % below LMopt), FT = {:.1} N, co-simulated \
             FM = {:.1} N; quasi-static FM at this LM = {fq:.1} N (dLM/dt = {vq:.4} m/s)",
            t.time[i],
            lm[i],
            100.0 * (m.lmopt - lm[i]) / m.lmopt,
            ft[i],
            fm[i]
        ));
    }
    let lmin = argmin(col(t, "load.totalLength")?);
    let hold_lm = lm[at(t, 2.19)];
    cx.say(format!(
        "weight lifted by {:.2} mm (L min {:.5} m at t = {:.3} s); LM during the hold {hold_lm:.5} m \
         (F0 fL(LM) = {:.1} N = W - FPE: quasi-static FM = W - FPE(LM) = {:.1} N); FPE max {:.2} N",
        1e3 * (l0 - lmin.1),
        lmin.1,
        t.time[lmin.0],
        m.f0 * m.fl(hold_lm),
        w - m.fpe(hold_lm),
        argmax(fpe).1
    ));
    let down = (0..t.time.len()).find(|&i| t.time[i] > 2.2 && on[i] > 0.5);
    if let Some(i) = down {
        cx.say(format!(
            "after relaxation the weight lands on the support at t = {:.4} s, LM back to {:.5} m",
            t.time[i],
            lm[lm.len() - 1]
        ));
    }
    Ok(())
}

/// The coupling study's variants: each scheme and order at 1 and 0.1 ms and without the
/// rate connection; Gauss-Seidel muscle first at 10 ms. Index 1 is the reference.
fn coupling_variants() -> Vec<Variant> {
    let mut variants = Vec::new();
    for (scheme, muscle_first) in [
        (Scheme::GaussSeidel, true),
        (Scheme::GaussSeidel, false),
        (Scheme::Jacobi, true),
    ] {
        for step in [1e-3, 1e-4] {
            variants.push(Variant {
                scheme,
                muscle_first,
                step,
                rate: true,
            });
        }
        variants.push(Variant {
            scheme,
            muscle_first,
            step: 1e-3,
            rate: false,
        });
    }
    variants.push(Variant {
        scheme: Scheme::GaussSeidel,
        muscle_first: true,
        step: 1e-2,
        rate: true,
    });
    variants
}

/// The coupling study on the system with the support: `coupling.csv`, `coupling.png`.
fn coupling_study(cx: &mut Context, system: &System, w: f64, l0: f64) -> Result<()> {
    let variants = coupling_variants();
    // Reference: Gauss-Seidel muscle first at 0.1 ms (run first).
    let reference = run_system(&variants[1].system(system), None)?;
    cx.say("coupling study on the system with the support (isotonic-support.csv):");
    let mut lines = vec![
        "variant,result,peak FT [N],peak FM [N],lift [mm],max |FT-W| in hold [N],landed,rms L - ref [mm]"
            .to_string(),
    ];
    let mut curves: Vec<(String, Table)> = Vec::new();
    cx.say("  (reference for rms: gs muscle>load h=0.1ms)");
    for v in &variants {
        let label = v.label();
        let line = match run_system(&v.system(system), None) {
            Ok(tv) => {
                let line = coupling_line(cx, &label, &metrics(&tv, w, l0, Some(&reference))?);
                curves.push((label, tv));
                line
            }
            Err(e) => {
                cx.say(format!("  {label:<28} FAILED: {e}"));
                format!("{label},failed: {},,,,,,", e.to_string().replace(',', ";"))
            }
        };
        lines.push(line);
    }
    cx.write_text("coupling.csv", &(lines.join("\n") + "\n"))?;
    coupling_figure(cx, &curves)
}

/// One variant's summary line (said) and its `coupling.csv` row (returned).
fn coupling_line(cx: &mut Context, label: &str, mm: &Metrics) -> String {
    cx.say(format!(
        "  {label:<28} {:<8} peak FT {:6.1} N, peak FM {:6.1} N, lift {:5.2} mm, \
         hold |FT-W| <= {:.3} N, rms dL {:.4} mm",
        if !mm.ok {
            "UNSTABLE"
        } else if mm.note == "stable" {
            "stable"
        } else {
            "inexact"
        },
        mm.peak_ft,
        mm.peak_fm,
        1e3 * mm.lift,
        mm.hold_dev,
        1e3 * mm.rms_l
    ));
    format!(
        "{label},{},{:.1},{:.1},{:.2},{:.3},{},{:.4}",
        mm.note,
        mm.peak_ft,
        mm.peak_fm,
        1e3 * mm.lift,
        mm.hold_dev,
        mm.landed,
        1e3 * mm.rms_l
    )
}

/// `coupling.png`: FT and L around lift-off of the variants with the rate connection
/// and h <= 1 ms.
fn coupling_figure(cx: &mut Context, curves: &[(String, Table)]) -> Result<()> {
    let window = |tv: &Table, name: &str, label: &str| -> Result<Series> {
        let y = col(tv, name)?;
        let idx: Vec<usize> = (0..tv.time.len())
            .filter(|&i| tv.time[i] >= 0.98 && tv.time[i] <= 1.3)
            .collect();
        Ok(Series::new(
            label,
            idx.iter().map(|&i| tv.time[i]).collect(),
            idx.iter().map(|&i| y[i]).collect(),
        ))
    };
    let mut ft_series = Vec::new();
    let mut l_series = Vec::new();
    for (label, tv) in curves {
        if label.ends_with("no-rate") || label.contains("h=10ms") {
            continue;
        }
        ft_series.push(window(tv, "muscle.tendonForce", label)?);
        l_series.push(window(tv, "load.totalLength", label)?);
    }
    let fig = figure(
        "isotonic coupling study: lift-off (t = 0.98 .. 1.3 s)",
        1,
        vec![
            panel("tendon force", "time [s]", "FT [N]", ft_series),
            panel(
                "total length (weight position)",
                "time [s]",
                "L [m]",
                l_series,
            ),
        ],
    );
    cx.save(&fig, "coupling.png")
}

/// The run with the support released at lift-off (`isotonic.csv`, `isotonic.png`) and its
/// summary, with the support run `sup` beside it in the figure.
fn release_summary(
    cx: &mut Context,
    system: &System,
    m: &Muscle,
    w: f64,
    l0: f64,
    sup: &Table,
) -> Result<()> {
    let (t, rel) = release_run(system)?;
    cx.write_csv(&t, "isotonic.csv")?;
    let [lm, ft, fm, fpe, l] = cols(
        &t,
        [
            "muscle.muscleLength",
            "muscle.tendonForce",
            "muscle.activeForce",
            "muscle.passiveForce",
            "load.totalLength",
        ],
    )?;
    let fig = figure(
        &format!(
            "isotonic: W = {w} N (m = {:.2} kg), support released at lift-off, a = 1 in \
             [1, 2.2) s, h = {} ms",
            w / parameter(system, "load", "gravity")?,
            system.file.step * 1e3
        ),
        1,
        vec![
            panel(
                "muscle length and total length (thesis Fig. 5.3), released and with the support kept",
                "time [s]",
                "LM, L [m]",
                vec![
                    over_time(&t, "muscle.muscleLength", "LM")?,
                    over_time(&t, "load.totalLength", "L")?,
                    over_time(sup, "muscle.muscleLength", "LM, support kept")?,
                    over_time(sup, "load.totalLength", "L, support kept")?,
                ],
            ),
            force_panel(&t)?,
            time_panel(
                &t,
                "activation, weight on the support, support released",
                "a, onSupport, released [1]",
                &[
                    ("muscle.activation", "a"),
                    ("load.onSupport", "onSupport"),
                    ("load.released", "released"),
                ],
            )?,
        ],
    );
    cx.save(&fig, "isotonic.png")?;
    cx.say(format!(
        "support released at lift-off: t = {} (run isotonic.csv; the supported run is \
         isotonic-support.csv)",
        match rel {
            Some(r) => format!("{r:.4} s, L = {:.5} m", l[at(&t, r)]),
            None => "never lifted".into(),
        }
    ));
    let i_off = at(&t, 2.2);
    let n = lm.len() - 1;
    let lm_eq = m.fpe_inverse(w);
    let (ilmax, lmax) = argmax(lm);
    let late: Vec<usize> = (0..=n).filter(|&i| t.time[i] >= t.time[n] - 0.5).collect();
    let lm_range = late
        .iter()
        .map(|&i| lm[i])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
            (a.0.min(v), a.1.max(v))
        });
    let ft_range = late
        .iter()
        .map(|&i| ft[i])
        .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
            (a.0.min(v), a.1.max(v))
        });
    cx.say(format!(
        "released: FM peak {:.1} N, FT peak {:.1} N; hold LM({:.2} s) = {:.5} m; after \
         deactivation the weight falls and stretches the passive muscle: LM max {lmax:.5} m at \
         t = {:.3} s, FPE max {:.1} N, FT min {:.2} N after {:.1} s",
        argmax(fm).1,
        argmax(ft).1,
        t.time[i_off],
        lm[i_off],
        t.time[ilmax],
        argmax(fpe).1,
        (i_off..=n).map(|i| ft[i]).fold(f64::INFINITY, f64::min),
        t.time[i_off]
    ));
    cx.say(format!(
        "released, end (t = {:.2} s): LM = {:.5} m, L = {:.5} m, FT = {:.2} N, FPE = {:.2} N \
         (by 4.9 at that LM: {:.2} N); the static end state FPE(LM) = W: LM = {lm_eq:.5} m \
         (LM - that = {:+.2} mm); last 0.5 s: LM {:.5} .. {:.5} m, FT {:.1} .. {:.1} N; \
         weight {:.2} mm below the start length",
        t.time[n],
        lm[n],
        l[n],
        ft[n],
        fpe[n],
        m.fpe(lm[n]),
        1e3 * (lm[n] - lm_eq),
        lm_range.0,
        lm_range.1,
        ft_range.0,
        ft_range.1,
        1e3 * (l[n] - l0)
    ));
    Ok(())
}
