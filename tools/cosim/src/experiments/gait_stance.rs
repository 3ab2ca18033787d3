//! Gait events of the walking motion, for the fascicle check of docs/validation.md
//! (Fukunaga et al. 2001: gastrocnemius fascicles near-isometric in single support while
//! the tendon lengthens).
//!
//! Heel strike and toe-off by Zeni et al. (2008, Gait & Posture 27:710-714): heel strike
//! where the foot is furthest ahead of the pelvis, toe-off where it is furthest behind.
//! The foot here is the ankle joint of the planar leg of the IK motion: its forward
//! distance from the hip is `LTH sin(tilt + hip) + LSH sin(tilt + hip + knee)` (OpenSim's
//! sagittal coordinates about +z, knee_angle < 0 in flexion). Single support of one leg
//! runs from the other leg's toe-off to its next heel strike.

use std::collections::HashMap;
use std::path::Path;

use harness::{Error, Result};

/// Hip to knee (Gait10dof18musc's femur, the knee's translation at full extension,
/// rounded) and knee to ankle (its tibia offset of the ankle joint) [m]. The events
/// depend on these only through the shape of the foot's path.
const LTH: f64 = 0.40;
const LSH: f64 = 0.425;

/// An OpenSim motion (.mot): time and the coordinates (rotations in degrees).
pub struct Motion {
    file: String,
    time: Vec<f64>,
    columns: HashMap<String, Vec<f64>>,
}

/// The coordinates the events need (OpenSim's gait models' names).
const EVENT_COLUMNS: [&str; 3] = ["pelvis_tilt", "hip_flexion_", "knee_angle_"];

impl Motion {
    /// Reads a .mot file (header up to `endheader`, a tab-separated column line, rows).
    pub fn read(path: &Path) -> Result<Motion> {
        let what = |why: &str| Error::Config(format!("{}: {why}", path.display()));
        let text = std::fs::read_to_string(path)
            .map_err(|e| what(&format!("cannot read the motion: {e}")))?;
        let mut lines = text.lines().skip_while(|l| l.trim() != "endheader").skip(1);
        let names: Vec<String> = lines
            .next()
            .ok_or_else(|| what("no column line after endheader"))?
            .split_whitespace()
            .map(str::to_string)
            .collect();
        let degrees = text.contains("inDegrees=yes");
        if !degrees && !text.contains("inDegrees=no") {
            return Err(what("the header has no inDegrees=yes/no"));
        }
        let mut cols = vec![Vec::new(); names.len()];
        for (i, l) in lines.filter(|l| !l.trim().is_empty()).enumerate() {
            let row: Vec<f64> = l
                .split_whitespace()
                .map(str::parse)
                .collect::<std::result::Result<_, _>>()
                .map_err(|e| what(&format!("row {}: {e}", i + 1)))?;
            if row.len() != names.len() {
                return Err(what(&format!("row {}: {} values", i + 1, row.len())));
            }
            for (c, x) in cols.iter_mut().zip(row) {
                c.push(x);
            }
        }
        let mut columns: HashMap<String, Vec<f64>> = names.into_iter().zip(cols).collect();
        let time = columns
            .remove("time")
            .ok_or_else(|| what("no time column"))?;
        if !degrees {
            // the event coordinates are rotations: radians to the degrees used below
            for (n, c) in columns.iter_mut() {
                if EVENT_COLUMNS.iter().any(|p| n.starts_with(p)) {
                    c.iter_mut().for_each(|x| *x = x.to_degrees());
                }
            }
        }
        let file = path.display().to_string();
        Ok(Motion {
            file,
            time,
            columns,
        })
    }

    fn column(&self, name: &str) -> Result<&[f64]> {
        self.columns
            .get(name)
            .map(Vec::as_slice)
            .ok_or_else(|| Error::Config(format!("{}: the motion has no column {name}", self.file)))
    }

    /// Heel strikes and toe-offs of leg `side` ("r" or "l") [s].
    fn events(&self, side: &str) -> Result<(Vec<f64>, Vec<f64>)> {
        let tilt = self.column("pelvis_tilt")?;
        let hip = self.column(&format!("hip_flexion_{side}"))?;
        let knee = self.column(&format!("knee_angle_{side}"))?;
        let x: Vec<f64> = (0..self.time.len())
            .map(|i| {
                let th = (tilt[i] + hip[i]).to_radians();
                LTH * th.sin() + LSH * (th + knee[i].to_radians()).sin()
            })
            .collect();
        let (mut hs, mut to) = (Vec::new(), Vec::new());
        for i in 1..x.len().saturating_sub(1) {
            if x[i] > x[i - 1] && x[i] >= x[i + 1] {
                hs.push(self.time[i]);
            }
            if x[i] < x[i - 1] && x[i] <= x[i + 1] {
                to.push(self.time[i]);
            }
        }
        Ok((hs, to))
    }

    /// The first complete single-support phase of leg `side` inside `[t0, t1]`: the other
    /// leg's toe-off to its next heel strike. None also for a motion without the
    /// coordinates `pelvis_tilt`, `hip_flexion_<side>`, `knee_angle_<side>` of both legs.
    pub fn single_support(&self, side: &str, t0: f64, t1: f64) -> Result<Option<(f64, f64)>> {
        let other = if side == "r" { "l" } else { "r" };
        let has = |n: String| self.columns.contains_key(&n);
        if !(has("pelvis_tilt".into())
            && has(format!("hip_flexion_{other}"))
            && has(format!("knee_angle_{other}")))
        {
            return Ok(None);
        }
        let (hs, to) = self.events(other)?;
        Ok(to
            .iter()
            .filter(|&&a| a >= t0)
            .find_map(|&a| hs.iter().find(|&&b| b > a).map(|&b| (a, b)))
            .filter(|&(_, b)| b <= t1))
    }
}

/// Length changes over a window [m]: last minus first sample of `y` between `a` and `b`.
pub fn change(time: &[f64], y: &[f64], (a, b): (f64, f64)) -> f64 {
    let i = time.partition_point(|&t| t < a - 1e-9);
    let j = time.partition_point(|&t| t <= b + 1e-9).saturating_sub(1);
    y[j] - y[i]
}
