//! Sinusoidal stretch at activations 0, 0.5, 1: FT, LM and work loops (FT over L).

use super::isotonic::time_panel;
use super::{col, figure, over_time, panel, Context};
use harness::plot::Series;
use harness::Result;

const INSTANCES: [(&str, &str); 3] = [("a0", "a = 0"), ("a05", "a = 0.5"), ("a1", "a = 1")];

pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let t = super::run_system(&system, None)?;
    cx.write_csv(&t, "sinusoid.csv")?;
    let stop = t.time[t.time.len() - 1];
    // The last full cycle (period 1 s).
    let last: Vec<usize> = (0..t.time.len())
        .filter(|&i| t.time[i] >= stop - 1.0 - 1e-9)
        .collect();
    let series = |var: &str| -> Result<Vec<Series>> {
        INSTANCES
            .iter()
            .map(|(n, l)| over_time(&t, &format!("{n}.{var}"), l))
            .collect()
    };
    let mut loops = Vec::new();
    for (n, l) in INSTANCES {
        let x = col(&t, &format!("{n}.totalLength")).or_else(|_| col(&t, "a0.totalLength"))?;
        let y = col(&t, &format!("{n}.tendonForce"))?;
        loops.push(Series::new(
            l,
            last.iter().map(|&i| x[i]).collect(),
            last.iter().map(|&i| y[i]).collect(),
        ));
    }
    let fig = figure(
        "sinusoidal stretch L = L0 + 0.05 LMopt sin(2 pi t), L0 = LMopt + LTs, a = 0 / 0.5 / 1",
        2,
        vec![
            panel(
                "tendon force FT",
                "time [s]",
                "FT [N]",
                series("tendonForce")?,
            ),
            panel(
                "muscle length LM",
                "time [s]",
                "LM [m]",
                series("muscleLength")?,
            ),
            panel(
                &format!(
                    "work loop FT over L, last cycle ({:.0} .. {stop:.0} s)",
                    stop - 1.0
                ),
                "L [m]",
                "FT [N]",
                loops,
            ),
            time_panel(
                &t,
                "total length L (input)",
                "L [m]",
                &[("a0.totalLength", "L")],
            )?,
        ],
    );
    cx.save(&fig, "sinusoid.png")?;

    let l = col(&t, "a0.totalLength")?;
    for (n, label) in INSTANCES {
        let ft = col(&t, &format!("{n}.tendonForce"))?;
        let lm = col(&t, &format!("{n}.muscleLength"))?;
        let fm = col(&t, &format!("{n}.activeForce"))?;
        // Work done ON the muscle-tendon unit by the stretch over the last cycle:
        // the closed integral of FT dL (trapezoidal); > 0: the unit absorbs energy.
        let w: f64 = last
            .windows(2)
            .map(|p| (l[p[1]] - l[p[0]]) * (ft[p[0]] + ft[p[1]]) / 2.0)
            .sum();
        let mm = |y: &[f64]| {
            last.iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &i| {
                    (a.0.min(y[i]), a.1.max(y[i]))
                })
        };
        let (f_lo, f_hi) = mm(ft);
        let (lm_lo, lm_hi) = mm(lm);
        let fm_max = fm.iter().copied().fold(0.0f64, |a, v| a.max(v.abs()));
        cx.say(format!(
            "{label:<8}: last cycle FT {f_lo:7.2} .. {f_hi:7.2} N, LM {lm_lo:.5} .. {lm_hi:.5} m, \
             loop work (integral of FT dL) {w:+.4} J, max |FM| {fm_max:.2} N"
        ));
    }
    Ok(())
}
