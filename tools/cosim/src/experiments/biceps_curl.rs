//! The biceps curl (docs/model.md section 4, thesis section 4.4): one prescribed L(t), an
//! elastic and a rigid tendon muscle side by side, compared with the thesis' measures
//! (sections 4.4.1-4.4.3): modified R^2, muscle work, tendon-speed share.

use super::{col, figure, over_time, panel, run_system, Context};
use harness::master::MasterConfig;
use harness::plot::Series;
use harness::{Result, Table};

/// The modified coefficient of determination of the thesis (section 4.4.1): R^2 of the
/// curves after removing each one's mean, with `reference` (the elastic mode) as the
/// observed curve:
/// `1 - sum(((y_e - mean y_e) - (y_r - mean y_r))^2) / sum((y_e - mean y_e)^2)`.
/// 1 for curves of the same shape (equal up to an offset); unbounded below. NaN when the
/// reference curve is constant.
pub fn modified_r2(reference: &[f64], other: &[f64]) -> f64 {
    let n = reference.len().min(other.len()) as f64;
    let me = reference.iter().sum::<f64>() / n;
    let mr = other.iter().sum::<f64>() / n;
    let (mut ss_res, mut ss_tot) = (0.0, 0.0);
    for (e, r) in reference.iter().zip(other) {
        ss_res += ((e - me) - (r - mr)).powi(2);
        ss_tot += (e - me).powi(2);
    }
    1.0 - ss_res / ss_tot
}

/// `|trapz(x, y)|`: the muscle work |integral FM dLM| (thesis section 4.4.2).
pub fn work(x: &[f64], y: &[f64]) -> f64 {
    x.windows(2)
        .zip(y.windows(2))
        .map(|(x, y)| (x[1] - x[0]) * (y[0] + y[1]) / 2.0)
        .sum::<f64>()
        .abs()
}

/// How a rigid-tendon muscle agrees with the elastic one: modified R^2 of LM, dLM/dt
/// and FM, and the muscle work of each.
pub(super) struct Agreement {
    pub r2_lm: f64,
    pub r2_v: f64,
    pub r2_fm: f64,
    pub work_e: f64,
    pub work_r: f64,
}

/// The [`Agreement`] of instance `rigid` with instance `elastic` in `t`.
pub(super) fn agreement(t: &Table, elastic: &str, rigid: &str) -> Result<Agreement> {
    let c = |i: &str, v: &str| col(t, &format!("{i}.{v}"));
    let (lm_e, lm_r) = (c(elastic, "muscleLength")?, c(rigid, "muscleLength")?);
    let (v_e, v_r) = (c(elastic, "muscleVelocity")?, c(rigid, "muscleVelocity")?);
    let (fm_e, fm_r) = (c(elastic, "activeForce")?, c(rigid, "activeForce")?);
    Ok(Agreement {
        r2_lm: modified_r2(lm_e, lm_r),
        r2_v: modified_r2(v_e, v_r),
        r2_fm: modified_r2(fm_e, fm_r),
        work_e: work(lm_e, fm_e),
        work_r: work(lm_r, fm_r),
    })
}

struct Measures {
    agree: Agreement,
    share_max: f64,
    share_mean: f64,
    share_n: usize,
    lt_range_e: f64,
    lt_range_r: f64,
    dlm_max: f64,
    dfm_max: f64,
    dft_max: f64,
}

fn range(y: &[f64]) -> f64 {
    let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |a, &v| {
        (a.0.min(v), a.1.max(v))
    });
    hi - lo
}

pub(super) fn max_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

fn measures(t: &Table) -> Result<Measures> {
    let c = |n: &str| col(t, n);
    let (lm_e, lm_r) = (c("elastic.muscleLength")?, c("rigid.muscleLength")?);
    let (fm_e, fm_r) = (c("elastic.activeForce")?, c("rigid.activeForce")?);
    let vl = c("limb.totalLengthRate")?;
    let vt = c("elastic.tendonVelocity")?;
    let vmax = vl.iter().fold(0.0f64, |a, v| a.max(v.abs()));
    let shares: Vec<f64> = vl
        .iter()
        .zip(vt)
        .filter(|(l, _)| l.abs() > 0.01 * vmax)
        .map(|(l, t)| t / l)
        .collect();
    Ok(Measures {
        agree: agreement(t, "elastic", "rigid")?,
        share_max: shares.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        share_mean: shares.iter().sum::<f64>() / shares.len() as f64,
        share_n: shares.len(),
        lt_range_e: range(c("elastic.tendonLength")?),
        lt_range_r: range(c("rigid.tendonLength")?),
        dlm_max: max_diff(lm_e, lm_r),
        dfm_max: max_diff(fm_e, fm_r),
        dft_max: max_diff(c("elastic.tendonForce")?, c("rigid.tendonForce")?),
    })
}

pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let t = run_system(&system, None)?;
    cx.write_csv(&t, "biceps-curl.csv")?;
    let m = measures(&t)?;
    // The same at a ten times smaller communication step (step independence).
    let fine_cfg = MasterConfig {
        step: system.file.step / 10.0,
        ..system.config()?
    };
    let fine = measures(&run_system(&system, Some(fine_cfg))?)?;

    curl_figure(cx, &t)?;
    let rows = report_rows(&m, &fine);
    write_report(cx, system.file.step * 1e3, m.share_n, &rows)
}

/// `biceps-curl.png`: LM, dLM/dt, FM over time and FM over LM, elastic and rigid.
fn curl_figure(cx: &mut Context, t: &Table) -> Result<()> {
    let both = |v: &str| -> Result<Vec<Series>> {
        Ok(vec![
            over_time(t, &format!("elastic.{v}"), "elastic tendon")?,
            over_time(t, &format!("rigid.{v}"), "rigid tendon")?,
        ])
    };
    let xy = |x: &str, y: &str, label: &str| -> Result<Series> {
        Ok(Series::new(label, col(t, x)?.to_vec(), col(t, y)?.to_vec()))
    };
    // elastic - rigid of a variable, scaled (the curves alone lie on top of each other)
    let diff = |v: &str, scale: f64| -> Result<Vec<Series>> {
        let (e, r) = (
            col(t, &format!("elastic.{v}"))?,
            col(t, &format!("rigid.{v}"))?,
        );
        let d = e.iter().zip(r).map(|(a, b)| scale * (a - b)).collect();
        Ok(vec![Series::new("elastic - rigid", t.time.clone(), d)])
    };
    // per variable: the elastic and rigid curves (title, y label), then elastic - rigid
    // (title, y label, scale)
    let rows = [
        (
            "muscleLength",
            ("muscle length LM", "LM [m]"),
            ("LM, elastic - rigid", "delta LM [mm]", 1e3),
        ),
        (
            "muscleVelocity",
            ("muscle velocity dLM/dt", "dLM/dt [m/s]"),
            ("dLM/dt, elastic - rigid", "delta dLM/dt [mm/s]", 1e3),
        ),
        (
            "activeForce",
            ("muscle (clutch) force FM", "FM [N]"),
            ("FM, elastic - rigid", "delta FM [N]", 1.0),
        ),
    ];
    let mut panels = Vec::new();
    for (v, (title, y), (d_title, d_y, scale)) in rows {
        panels.push(panel(title, "time [s]", y, both(v)?));
        panels.push(panel(d_title, "time [s]", d_y, diff(v, scale)?));
    }
    panels.push(panel(
        "FM over LM",
        "LM [m]",
        "FM [N]",
        vec![
            xy(
                "elastic.muscleLength",
                "elastic.activeForce",
                "elastic tendon",
            )?,
            xy("rigid.muscleLength", "rigid.activeForce", "rigid tendon")?,
        ],
    ));
    panels.push(panel(
        "tendon force FT, elastic - rigid",
        "time [s]",
        "delta FT [N]",
        diff("tendonForce", 1.0)?,
    ));
    let fig = figure(
        "biceps curl: prescribed elbow flexion 0 -> 90 deg in 1 s (Limb), a = 1, same L(t); \
         right column: elastic - rigid",
        2,
        panels,
    );
    cx.save(&fig, "biceps-curl.png")
}

/// The report's rows: (measure, unit, value at h, value at h / 10).
fn report_rows(m: &Measures, fine: &Measures) -> Vec<(&'static str, String, f64, f64)> {
    vec![
        (
            "modified R^2, LM (elastic vs rigid)",
            "1".into(),
            m.agree.r2_lm,
            fine.agree.r2_lm,
        ),
        (
            "modified R^2, dLM/dt",
            "1".into(),
            m.agree.r2_v,
            fine.agree.r2_v,
        ),
        (
            "modified R^2, FM",
            "1".into(),
            m.agree.r2_fm,
            fine.agree.r2_fm,
        ),
        (
            "muscle work abs(trapz(LM, FM)), elastic",
            "J".into(),
            m.agree.work_e,
            fine.agree.work_e,
        ),
        (
            "muscle work abs(trapz(LM, FM)), rigid",
            "J".into(),
            m.agree.work_r,
            fine.agree.work_r,
        ),
        (
            "work difference (rigid - elastic) / elastic",
            "%".into(),
            100.0 * (m.agree.work_r - m.agree.work_e) / m.agree.work_e,
            100.0 * (fine.agree.work_r - fine.agree.work_e) / fine.agree.work_e,
        ),
        (
            "tendon-speed share dLT/dt / dL/dt, elastic, max",
            "1".into(),
            m.share_max,
            fine.share_max,
        ),
        (
            "tendon-speed share dLT/dt / dL/dt, elastic, mean",
            "1".into(),
            m.share_mean,
            fine.share_mean,
        ),
        (
            "LT range (max - min), elastic",
            "mm".into(),
            1e3 * m.lt_range_e,
            1e3 * fine.lt_range_e,
        ),
        (
            "LT range (max - min), rigid",
            "mm".into(),
            1e3 * m.lt_range_r,
            1e3 * fine.lt_range_r,
        ),
        (
            "max abs(LM elastic - LM rigid)",
            "mm".into(),
            1e3 * m.dlm_max,
            1e3 * fine.dlm_max,
        ),
        (
            "max abs(FM elastic - FM rigid)",
            "N".into(),
            m.dfm_max,
            fine.dfm_max,
        ),
        (
            "max abs(FT elastic - FT rigid)",
            "N".into(),
            m.dft_max,
            fine.dft_max,
        ),
    ]
}

/// `report.md`, `report.csv` and the summary's table (`share_n`: the samples of the
/// tendon-speed share).
fn write_report(
    cx: &mut Context,
    h_ms: f64,
    share_n: usize,
    rows: &[(&str, String, f64, f64)],
) -> Result<()> {
    let mut md = format!(
        "# biceps-curl: elastic vs rigid tendon on the same prescribed L(t)\n\n\
         `cosim experiment biceps-curl` (FMI {}.0). Modified R^2 (thesis section 4.4.1): \
         R^2 after removing each curve's mean, elastic mode as the reference, \
         `1 - sum(((y_e - mean y_e) - (y_r - mean y_r))^2) / sum((y_e - mean y_e)^2)`. \
         Work (section 4.4.2): `abs(trapz(LM, FM))`. Tendon-speed share (section 4.4.3): \
         `dLT/dt / dL/dt` of the elastic mode over the {} samples with `abs(dL/dt) > 1 %` of its \
         maximum (the rigid mode's share is 0 by construction).\n\n\
         | measure | unit | h = {h_ms} ms | h = {} ms |\n|---|---|---|---|\n",
        cx.fmi,
        share_n,
        h_ms / 10.0
    );
    let mut csv = format!("measure,unit,h={h_ms}ms,h={}ms\n", h_ms / 10.0);
    cx.say(format!(
        "{:<50} {:>4} {:>12} {:>12}",
        "measure",
        "unit",
        format!("h={h_ms}ms"),
        format!("h={}ms", h_ms / 10.0)
    ));
    for (name, unit, a, b) in rows {
        md.push_str(&format!("| {name} | {unit} | {a:.6} | {b:.6} |\n"));
        csv.push_str(&format!("\"{name}\",{unit},{a:.9},{b:.9}\n"));
        cx.say(format!("{name:<50} {unit:>4} {a:>12.6} {b:>12.6}"));
    }
    cx.write_text("report.md", &md)?;
    cx.write_text("report.csv", &csv)
}
