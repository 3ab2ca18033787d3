//! Isometric twitch (docs/model.md section 4, thesis section 4.3.1, Fig. 5.1 and 5.2).

use super::isotonic::{activation_panel, cols, tendon_force_panel, time_panel};
use super::{argmax, argmin, at, figure, run_system, Context};
use harness::Result;

pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let t = run_system(&system, None)?;
    cx.write_csv(&t, "isometric.csv")?;
    let fig = figure(
        "isometric twitch: L = LMopt + LTs = 0.1845 m, LTs = 0.5 LMopt, a = 1 in [0.1, 0.13) s",
        1,
        vec![
            time_panel(
                &t,
                "muscle and tendon length (thesis Fig. 5.1)",
                "LM, LT [m]",
                &[("muscle.muscleLength", "LM"), ("muscle.tendonLength", "LT")],
            )?,
            tendon_force_panel(&t, "tendon force (thesis Fig. 5.2)")?,
            activation_panel(&t)?,
        ],
    );
    cx.save(&fig, "isometric.png")?;

    let [l, lm, lt, ft] = cols(
        &t,
        [
            "muscle.totalLength",
            "muscle.muscleLength",
            "muscle.tendonLength",
            "muscle.tendonForce",
        ],
    )?;
    let closure = (0..t.time.len())
        .map(|i| (l[i] - lm[i] - lt[i]).abs())
        .fold(0.0, f64::max);
    let (ip, fp) = argmax(ft);
    let (im, lmmin) = argmin(lm);
    let i013 = at(&t, 0.13);
    cx.say(format!(
        "FT peak {fp:.1} N at t = {:.4} s; FT(0.13 s) = {:.1} N, FT(0.14 s) = {:.1} N, FT(0.3 s) = {:.3} N",
        t.time[ip],
        ft[i013],
        ft[at(&t, 0.14)],
        ft[ft.len() - 1]
    ));
    cx.say(format!(
        "LM from {:.5} m to {lmmin:.5} m (t = {:.4} s, {:.2} % shorter), LT up to {:.5} m; \
         LM(0.3 s) = {:.5} m",
        lm[0],
        t.time[im],
        100.0 * (lm[0] - lmmin) / lm[0],
        lt.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        lm[lm.len() - 1]
    ));
    cx.say(format!(
        "max |L - LM - LT| = {closure:.2e} m over {} rows",
        t.time.len()
    ));
    Ok(())
}
