//! The lane path is the scalar path bit for bit (docs/batched.md): a set of units
//! stepped through `Batch` (LANES at a time, on every instruction set this CPU runs)
//! against the same units stepped one by one with `Unit::step`, over random parameters
//! (both force–velocity laws, with and without pennation, soft and stiff tendons),
//! activation jumps 0 <-> 1, moving lengths, 1 ms and 10 ms steps, and units the lanes
//! do not take (rigid tendon, activation dynamics).

use hill_physics::{ForceVelocityLaw, Params};
use lanes::Isa;
use muscle_unit::batch::Batch;
use muscle_unit::{ActivationDynamics, ActivationParams, Tendon, Unit};

#[path = "common/rng.rs"]
mod rng;
use rng::Rng;

fn random_unit(r: &mut Rng, i: usize) -> Unit {
    let lm_opt = r.range(0.03, 0.2);
    let params = Params {
        f0: r.range(100.0, 4000.0),
        lm_opt,
        lts: r.range(0.1, 4.0) * lm_opt,
        eps0: r.range(0.03, 0.08),
        jt: r.range(1.0, 12.0),
        vmax: r.range(5.0, 10.0) * lm_opt,
        mu: lm_opt,
        sigma: r.range(0.15, 0.3) * lm_opt,
        c2: r.range(0.3, 3.0),
        penn0: if i.is_multiple_of(3) {
            0.0
        } else {
            r.range(0.0, 0.4)
        },
        law: if i.is_multiple_of(2) {
            ForceVelocityLaw::Thesis
        } else {
            ForceVelocityLaw::EccentricSaturating
        },
        ..Params::default()
    };
    params.validate().unwrap();
    let (tendon, mode) = match i % 11 {
        5 => (Tendon::Rigid, ActivationDynamics::None),
        7 => (Tendon::Elastic, ActivationDynamics::FirstOrder),
        _ => (Tendon::Elastic, ActivationDynamics::None),
    };
    let mut u = Unit {
        params,
        tendon,
        activation: ActivationParams {
            mode,
            ..Default::default()
        },
        l: lm_opt * params.penn0.cos() + 1.02 * params.lts,
        a_input: 0.5,
        u: 0.5,
        rate_given: true,
        ..Default::default()
    };
    u.refresh();
    u.initialize().unwrap();
    u
}

/// Path length and rate of unit i at time t: a slow stretch-shorten cycle.
fn path(u0: &Unit, i: usize, t: f64) -> (f64, f64) {
    let (amp, w) = (0.05 * u0.params.lm_opt, 2.0 + i as f64 % 5.0);
    (u0.l + amp * (w * t).sin(), amp * w * (w * t).cos())
}

/// The same state and outputs to the bit (Debug prints each f64 exactly, -0 included).
fn same(a: &Unit, b: &Unit) -> bool {
    a.lm.to_bits() == b.lm.to_bits()
        && a.act.to_bits() == b.act.to_bits()
        && a.l.to_bits() == b.l.to_bits()
        && a.integration == b.integration
        && format!("{:?}", a.out) == format!("{:?}", b.out)
        && a.out_activation.to_bits() == b.out_activation.to_bits()
}

#[test]
fn lanes_step_the_units_bit_for_bit_as_the_scalar_path() {
    let mut r = Rng(0x9e37_79b9_7f4a_7c15);
    let start: Vec<Unit> = (0..53).map(|i| random_unit(&mut r, i)).collect();
    let mut covered = Vec::new();
    for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
        let (mut laned, mut fallback, mut outputs_from_lanes, mut own_accepts) = (0, 0, 0, 0);
        let mut batched = start.clone();
        let mut scalar = start.clone();
        let mut batch = Batch::new(Some(isa));
        let mut t = 0.0;
        for k in 0..400 {
            // 1 ms steps, then 10 ms steps; the activation jumps every 50 steps
            let h = if k < 300 { 1e-3 } else { 1e-2 };
            let a = if (k / 50usize).is_multiple_of(2) {
                1.0
            } else {
                0.0
            };
            for set in [&mut batched, &mut scalar] {
                if k == 150 {
                    // a parameter changes mid-run: the chunks' kept constants must follow
                    for u in set.iter_mut().step_by(3) {
                        u.params.f0 *= 1.25;
                        u.refresh();
                    }
                }
                for (i, u) in set.iter_mut().enumerate() {
                    let (l, l_dot) = path(&start[i], i, t);
                    u.l = l;
                    u.l_dot = l_dot;
                    u.length_set();
                    u.a_input = a;
                    u.u = a;
                }
            }
            batch.attempt(&batched, t, h, 1e-6);
            laned += batch.laned;
            for (i, (b, s)) in batched.iter_mut().zip(scalar.iter_mut()).enumerate() {
                let pre = batch.prestep(i);
                fallback += usize::from(!pre.done && b.tendon == Tendon::Elastic);
                // the lane step without the lanes' solver state: the scalar `accept`
                // (the path of a method whose error order is not 4)
                let mut own = *pre;
                own.solver = None;
                let mut c = b.clone();
                let rc = c.step_with(&own, t, h, 1e-6);
                let rb = b.step_with(pre, t, h, 1e-6);
                let rs = s.step(t, h, 1e-6);
                assert_eq!(rb, rs, "{isa:?} step {k} unit {i}");
                // the batched unit's outputs from the lanes' evaluation at the step's end
                b.update_outputs_after(pre);
                s.update_outputs();
                c.update_outputs_after(&own);
                outputs_from_lanes += usize::from(pre.end.is_some());
                own_accepts += usize::from(pre.done && pre.solver.is_some());
                assert!(same(b, s), "{isa:?} step {k} unit {i}: {b:?}\n{s:?}");
                assert_eq!(rc, rb, "{isa:?} step {k} unit {i}");
                assert!(same(&c, b), "{isa:?} step {k} unit {i}: {c:?}\n{b:?}");
            }
            t += h;
        }
        // the lanes took most elastic steps with the activation input (66 % with the
        // tolerance in force: the stiff tendons, JT up to 12, need shorter steps), and
        // the scalar path the rest
        let lane_kind = start
            .iter()
            .filter(|u| {
                u.tendon == Tendon::Elastic && u.activation.mode == ActivationDynamics::None
            })
            .count();
        assert!(
            laned * 5 > lane_kind * 400 * 3,
            "{isa:?}: {laned} lane steps of {} unit steps",
            lane_kind * 400
        );
        assert!(fallback > 50, "{isa:?}: {fallback} fallbacks");
        assert_eq!(outputs_from_lanes, laned);
        assert_eq!(own_accepts, laned, "{isa:?}");
        covered.push(isa);
    }
    assert!(covered.contains(&Isa::Scalar));
    eprintln!("instruction sets compared with the scalar path: {covered:?}");
    // and without chunks every unit takes its own step
    let mut off = Batch::new(None);
    off.attempt(&start, 0.0, 1e-3, 1e-6);
    assert!((0..start.len()).all(|i| !off.prestep(i).done) && off.laned == 0);
}

/// A set's failed step restores its units from their step fields (models/muscle-set's
/// rollback copy), so every field a step changes must be among them: each unit is
/// stepped (lanes and scalar paths, elastic, rigid and activation-dynamics units, 1 ms
/// and 10 ms steps, activation jumps, the region flag flipped as the set's report
/// would), its step fields restored, and the whole unit compared with a copy taken
/// before the step (Debug prints every field, each f64 exactly).
#[test]
fn step_fields_undo_a_step() {
    let mut r = Rng(0x2545_f491_4f6c_dd1d);
    let start: Vec<Unit> = (0..24).map(|i| random_unit(&mut r, i)).collect();
    let mut units = start.clone();
    let mut batch = Batch::new(Some(Isa::Scalar));
    let (mut t, mut laned) = (0.0, 0);
    for k in 0..60 {
        let h = if k < 40 { 1e-3 } else { 1e-2 };
        let a = if k % 20 < 10 { 1.0 } else { 0.0 };
        for (i, u) in units.iter_mut().enumerate() {
            (u.l, u.l_dot) = path(&start[i], i, t);
            u.length_set();
            (u.a_input, u.u) = (a, a);
        }
        let before = units.clone();
        let fields: Vec<_> = units.iter().map(Unit::step_fields).collect();
        batch.attempt(&units, t, h, 1e-6);
        laned += batch.laned;
        for (i, u) in units.iter_mut().enumerate() {
            let pre = batch.prestep(i);
            assert!(u.step_with(pre, t, h, 1e-6).is_ok(), "step {k} unit {i}");
            u.update_outputs_after(pre);
            u.warned = !u.warned;
        }
        let stepped = units.clone();
        for (i, (u, s)) in units.iter_mut().zip(&fields).enumerate() {
            u.restore_step_fields(s);
            assert_eq!(
                format!("{u:?}"),
                format!("{:?}", before[i]),
                "step {k} unit {i}"
            );
        }
        units = stepped;
        t += h;
    }
    assert!(laned > 0, "the lanes took steps");
}

/// Law 2 changes branch at v = 0 (continuous in slope, not in curvature): a step across
/// that point is ended there (stiff_ode::kink_inside), so the tendon force stays within
/// 2e-6 F0 of the same units at relativeTolerance 1e-10 through activation jumps
/// 0 <-> 1, where the fibre turns from shortening to lengthening. Without the switch
/// the worst unit here is 4.5e-6 F0 off (checked by making the switch a constant).
#[test]
fn law2_crossing_v0_stays_within_tolerance() {
    let mut r = Rng(0x51ed_270b_1f3c_9a47);
    let start: Vec<Unit> = (0..60)
        .map(|i| random_unit(&mut r, 2 * i + 1))
        .filter(|u| u.tendon == Tendon::Elastic)
        .collect();
    assert!(start
        .iter()
        .all(|u| u.params.law == ForceVelocityLaw::EccentricSaturating));
    let run = |rtol: f64| {
        let mut units = start.clone();
        let mut ft = Vec::new();
        for k in 0..400 {
            let t = k as f64 * 1e-3;
            let a = if (k / 50usize).is_multiple_of(2) {
                1.0
            } else {
                0.0
            };
            for (i, u) in units.iter_mut().enumerate() {
                (u.l, u.l_dot) = path(&start[i], i, t);
                u.length_set();
                (u.a_input, u.u) = (a, a);
                u.step(t, 1e-3, rtol).unwrap();
                u.update_outputs();
                ft.push(u.out.ft / u.params.f0);
            }
        }
        ft
    };
    let worst = run(1e-6)
        .iter()
        .zip(run(1e-10))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(worst <= 2e-6, "max |dFT|/F0 = {worst:e}");
}
