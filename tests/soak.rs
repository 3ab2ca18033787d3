//! Soak: one HillMuscle instance (FMI 3, through the packaged FMU's C ABI) stepped at
//! 1 kHz with an exactly periodic input (period 1 s = 1000 steps: a sinusoidal
//! stretch and a sinusoidal activation), checking
//! - no drift of L - LM - LT (every step),
//! - no growth of memory: the process's RSS and glibc's allocated heap bytes
//!   (`mallinfo2().uordblks`, which counts the FMU's allocations too: it uses the same
//!   malloc) sampled every 10 % of the run,
//! - periodic outputs repeat: every signal over the last period against the period
//!   after the 10 s settling.
//!
//! `soak_1e6_steps` (1000 s simulated, ~1 s) runs with every `cargo test`;
//! `cargo test --release --test soak -- --ignored --nocapture` runs 1e7 steps
//! (2.8 h simulated, ~10 s). Figures: docs/robustness.md, "Soak".

mod common;

use common::{DescExt, Slave, Slave3, Version, OK};

const H: f64 = 1e-3;
const PERIOD: usize = 1000;
const SETTLE: usize = 10 * PERIOD;

#[repr(C)]
#[derive(Default)]
struct Mallinfo2 {
    arena: usize,
    ordblks: usize,
    smblks: usize,
    hblks: usize,
    hblkhd: usize,
    usmblks: usize,
    fsmblks: usize,
    uordblks: usize,
    fordblks: usize,
    keepcost: usize,
}

extern "C" {
    fn mallinfo2() -> Mallinfo2;
}

fn heap_bytes() -> usize {
    // SAFETY: glibc >= 2.33; returns a struct by value, no side effects.
    let m = unsafe { mallinfo2() };
    m.uordblks + m.hblkhd
}

/// VmRSS of /proc/self/status, read into a stack buffer: a heap buffer freed again
/// stays in glibc's thread cache, which mallinfo2 counts as in use, so the
/// measurement itself showed up as 2 KiB of "heap growth" (seen in CI).
fn rss_kib() -> usize {
    use std::io::Read;
    let mut buf = [0u8; 8192];
    let n = std::fs::File::open("/proc/self/status")
        .and_then(|mut f| f.read(&mut buf))
        .unwrap_or(0);
    std::str::from_utf8(&buf[..n])
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("VmRSS:"))
                .and_then(|l| l.split_whitespace().nth(1).and_then(|x| x.parse().ok()))
        })
        .unwrap_or(0)
}

/// Inputs at step k: exactly periodic in k (computed from k mod PERIOD).
fn inputs(k: usize) -> (f64, f64, f64) {
    let ph = 2.0 * std::f64::consts::PI * (k % PERIOD) as f64 / PERIOD as f64;
    let w = 2.0 * std::f64::consts::PI; // 1 Hz
    let l = 0.14145 + 0.004 * ph.sin();
    let rate = 0.004 * w * ph.cos();
    let a = 0.5 + 0.5 * (ph + 1.0).sin();
    (l, rate, a)
}

fn soak(steps: usize) {
    let Some(fmu) = common::load(Version::Fmi3) else {
        return;
    };
    assert!(steps >= SETTLE + 2 * PERIOD);
    let start = std::time::Instant::now();
    let mut s = Slave3::new(fmu, "soak");
    let (l, r, a) = inputs(0);
    let in_vrs = [
        s.vr("totalLength"),
        s.vr("totalLengthRate"),
        s.vr("activation"),
    ];
    assert_eq!(s.set_real(&in_vrs, &[l, r, a]), OK);
    assert_eq!(s.enter_init(None), OK);
    assert_eq!(s.exit_init(), OK);
    let sig = fmu.desc.real_signals();
    let lengths = [
        s.vr("totalLength"),
        s.vr("muscleLength"),
        s.vr("tendonLength"),
    ];
    let mut out = vec![0.0; sig.len()];
    let mut len = [0.0; 3];
    let mut max_drift = 0.0f64;
    let mut reference: Vec<Vec<f64>> = Vec::with_capacity(PERIOD);
    let mut max_period_diff = vec![0.0f64; sig.len()];
    let mut scale = vec![0.0f64; sig.len()];
    let mut samples = Vec::with_capacity(64);
    let last_period = steps - PERIOD;
    let mut t = 0.0;
    for k in 0..steps {
        let (l, r, a) = inputs(k);
        assert_eq!(s.set_real(&in_vrs, &[l, r, a]), OK);
        let st = s.do_step(t, H);
        assert_eq!(st, OK, "step {k}: {:?}", s.logs());
        t = (k + 1) as f64 * H;
        assert_eq!(s.get_real(&lengths, &mut len), OK);
        let drift = (len[0] - len[1] - len[2]).abs();
        max_drift = max_drift.max(drift);
        if (SETTLE..SETTLE + PERIOD).contains(&k) || k >= last_period {
            assert_eq!(s.get_real(&sig, &mut out), OK);
            assert!(out.iter().all(|x| x.is_finite()));
            if k < SETTLE + PERIOD {
                reference.push(out.clone());
            } else {
                let refp = &reference[k - last_period];
                for (j, (x, y)) in out.iter().zip(refp).enumerate() {
                    if j == 0 {
                        continue; // time
                    }
                    max_period_diff[j] = max_period_diff[j].max((x - y).abs());
                    scale[j] = scale[j].max(y.abs());
                }
            }
        }
        // baseline once the reference period is stored, then every 10 % of the run
        if k == SETTLE + PERIOD || (k + 1) % (steps / 10) == 0 {
            samples.push((k + 1, rss_kib(), heap_bytes()));
        }
    }
    let elapsed = start.elapsed();
    let names: Vec<&str> = sig
        .iter()
        .map(|vr| {
            fmu.desc
                .variables
                .iter()
                .find(|v| v.value_reference == *vr)
                .unwrap()
                .name
                .as_str()
        })
        .collect();
    eprintln!(
        "soak: {steps} steps ({:.0} s simulated) in {:.1} s wall ({:.2} us/step incl. 2 get calls)",
        steps as f64 * H,
        elapsed.as_secs_f64(),
        elapsed.as_secs_f64() * 1e6 / steps as f64
    );
    eprintln!("soak: max |L - LM - LT| = {max_drift:e} m");
    for (j, n) in names.iter().enumerate().skip(1) {
        eprintln!(
            "soak: {n}: max |last period - period 11| = {:e} (max |value| {:e})",
            max_period_diff[j], scale[j]
        );
    }
    for (k, rss, heap) in &samples {
        eprintln!("soak: after {k} steps: RSS {rss} KiB, heap {heap} B");
    }
    assert!(max_drift <= 1e-16, "L - LM - LT drifted to {max_drift:e}");
    // memory: the heap in use does not grow after the settling period, RSS by < 256 KiB
    let (_, rss0, heap0) = samples[0];
    for (k, rss, heap) in &samples[1..] {
        assert!(
            *heap <= heap0,
            "heap grew to {heap} B after {k} steps (from {heap0})"
        );
        assert!(
            *rss <= rss0 + 256,
            "RSS grew to {rss} KiB after {k} steps (from {rss0})"
        );
    }
    // periodic: forces within 1e-6 F0, lengths within 1e-9 m, speeds within 1e-6 m/s
    for (j, n) in names.iter().enumerate().skip(1) {
        let tol = if n.contains("Force") {
            1e-6 * common::F0
        } else if n.contains("Length") || n.contains("length") {
            1e-9
        } else {
            1e-6
        };
        assert!(
            max_period_diff[j] <= tol,
            "{n} not periodic: {:e} > {tol:e}",
            max_period_diff[j]
        );
    }
}

#[test]
fn soak_1e6_steps() {
    soak(1_000_000);
}

#[test]
#[ignore = "1e7 steps, ~10 s: run by hand and in scripts/test.d/30-robustness.sh"]
fn soak_1e7_steps() {
    soak(10_000_000);
}
