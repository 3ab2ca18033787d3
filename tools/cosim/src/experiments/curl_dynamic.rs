//! The closed loop: activation -> muscle -> dynamic forearm against gravity -> L, dL/dt ->
//! muscle.

use super::isotonic::{activation_panel, coupling, tendon_force_panel};
use super::{argmax, at, col, figure, over_time, panel, parameter, run_system, Context};
use harness::Result;

pub fn run(cx: &mut Context) -> Result<()> {
    let system = cx.system()?;
    let t = run_system(&system, None)?;
    cx.write_csv(&t, "curl-dynamic.csv")?;
    let deg = |name: &str, label: &str| -> Result<harness::plot::Series> {
        let mut s = over_time(&t, name, label)?;
        s.y.iter_mut().for_each(|v| *v = v.to_degrees());
        Ok(s)
    };
    let fig = figure(
        "dynamic curl: activation ramp 0 -> 0.6 (0.2 .. 0.7 s) drives the forearm against gravity",
        1,
        vec![
            panel(
                "elbow flexion angle",
                "time [s]",
                "elbow angle [deg]",
                vec![deg("limb.elbowAngle", "theta")?],
            ),
            tendon_force_panel(&t, "tendon force")?,
            activation_panel(&t)?,
        ],
    );
    cx.save(&fig, "curl-dynamic.png")?;

    let th = col(&t, "limb.elbowAngle")?;
    let ft = col(&t, "muscle.tendonForce")?;
    let tg = col(&t, "limb.gravityTorque")?;
    let lm = col(&t, "muscle.muscleLength")?;
    let n = t.time.len() - 1;
    let rm = parameter(&system, "limb", "momentArm")?;
    let (ipk, thpk) = argmax(th);
    // Settling: the last time the angle is more than 1 deg from its final value.
    let settle = (0..=n)
        .rev()
        .find(|&i| (th[i] - th[n]).abs() > 1f64.to_radians())
        .map(|i| t.time[i])
        .unwrap_or(0.0);
    let (scheme, h_ms, order) = coupling(&system);
    cx.say(format!("coupling: {scheme} h = {h_ms} ms (order {order})"));
    cx.say(format!(
        "flexion starts at t = {:.3} s (theta > 1 deg); peak {:.1} deg at t = {:.3} s; \
         theta(1 s) = {:.1} deg; final theta({:.1} s) = {:.1} deg, within 1 deg of it after {settle:.2} s",
        (0..=n)
            .find(|&i| th[i] > 1f64.to_radians())
            .map(|i| t.time[i])
            .unwrap_or(f64::NAN),
        thpk.to_degrees(),
        t.time[ipk],
        th[at(&t, 1.0)].to_degrees(),
        t.time[n],
        th[n].to_degrees()
    ));
    cx.say(format!(
        "final FT = {:.1} N (peak {:.1} N), LM = {:.5} m; torque balance r_m FT = {:.3} N m vs \
         gravity {:.3} N m",
        ft[n],
        argmax(ft).1,
        lm[n],
        rm * ft[n],
        -tg[n]
    ));
    Ok(())
}
