//! CSV signals: input tables (a time column plus value columns, linearly interpolated)
//! and result tables written with an fmpy-compatible header (`"time","a","b",...`).

use std::io::Write;
use std::path::Path;

use crate::error::{Error, Result};

/// A table of samples: `time` plus named columns of the same length.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Table {
    /// Column names (without the time column).
    pub names: Vec<String>,
    /// Sample times.
    pub time: Vec<f64>,
    /// One vector per name, each as long as `time`.
    pub columns: Vec<Vec<f64>>,
}

fn unquote(s: &str) -> String {
    let s = s.trim();
    if s.len() >= 2 && s.starts_with('"') && s.ends_with('"') {
        s[1..s.len() - 1].replace("\"\"", "\"")
    } else {
        s.to_string()
    }
}

impl Table {
    /// An empty table with the given column names.
    pub fn new(names: Vec<String>) -> Table {
        let columns = vec![Vec::new(); names.len()];
        Table {
            names,
            time: Vec::new(),
            columns,
        }
    }

    /// Appends one row; `values` in the order of `names`.
    pub fn push(&mut self, t: f64, values: &[f64]) {
        self.time.push(t);
        for (c, v) in self.columns.iter_mut().zip(values) {
            c.push(*v);
        }
    }

    /// The column named `name`.
    pub fn column(&self, name: &str) -> Option<&[f64]> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| self.columns[i].as_slice())
    }

    /// Parses CSV text: a header row whose first column is the time (any name), names
    /// optionally in double quotes; numeric rows; `#` comment lines and blank lines are
    /// skipped. Times must not decrease (equal times are allowed: a jump).
    pub fn parse_csv(text: &str, origin: &str) -> Result<Table> {
        let mut lines = text
            .lines()
            .enumerate()
            .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
        let (_, header) = lines
            .next()
            .ok_or_else(|| Error::Config(format!("{origin}: empty CSV file")))?;
        let cols: Vec<String> = header.split(',').map(unquote).collect();
        if cols.len() < 2 {
            return Err(Error::Config(format!(
                "{origin}: the header needs a time column and at least one signal column"
            )));
        }
        let mut table = Table::new(cols[1..].to_vec());
        let mut row = vec![0.0; cols.len() - 1];
        for (n, line) in lines {
            let fields: Vec<&str> = line.split(',').collect();
            if fields.len() != cols.len() {
                return Err(Error::Config(format!(
                    "{origin}:{}: {} fields, the header has {}",
                    n + 1,
                    fields.len(),
                    cols.len()
                )));
            }
            let parse = |s: &str| -> Result<f64> {
                let s = unquote(s);
                match s.as_str() {
                    "true" | "True" => Ok(1.0),
                    "false" | "False" => Ok(0.0),
                    _ => s.parse::<f64>().map_err(|_| {
                        Error::Config(format!("{origin}:{}: \"{s}\" is not a number", n + 1))
                    }),
                }
            };
            let t = parse(fields[0])?;
            if let Some(&last) = table.time.last() {
                if t < last {
                    return Err(Error::Config(format!(
                        "{origin}:{}: time {t} is before the previous row's {last}",
                        n + 1
                    )));
                }
            }
            for (r, f) in row.iter_mut().zip(&fields[1..]) {
                *r = parse(f)?;
            }
            table.push(t, &row);
        }
        if table.time.is_empty() {
            return Err(Error::Config(format!("{origin}: no data rows")));
        }
        Ok(table)
    }

    /// Reads a CSV file (see [`Table::parse_csv`]).
    pub fn read_csv(path: impl AsRef<Path>) -> Result<Table> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        Table::parse_csv(&text, &path.display().to_string())
    }

    /// The index `i` with `time[i] <= t < time[i+1]` (the last sample of a jump), clamped.
    fn segment(&self, t: f64) -> usize {
        let n = self.time.len();
        if n < 2 || t <= self.time[0] {
            return 0;
        }
        // Upper bound: first index with time > t.
        let ub = self.time.partition_point(|&x| x <= t);
        ub.saturating_sub(1).min(n - 2)
    }

    /// Column `col` at time `t`: linear interpolation, the first/last value held outside
    /// the table. At a jump (two rows with the same time) the later row counts from that
    /// time on.
    pub fn value(&self, col: usize, t: f64) -> f64 {
        let y = &self.columns[col];
        let n = self.time.len();
        if n == 1 || t <= self.time[0] {
            return y[0];
        }
        if t >= self.time[n - 1] {
            return y[n - 1];
        }
        let i = self.segment(t);
        let (t0, t1) = (self.time[i], self.time[i + 1]);
        if t1 <= t0 {
            return y[i + 1];
        }
        let w = (t - t0) / (t1 - t0);
        y[i] + w * (y[i + 1] - y[i])
    }

    /// Column `col` at time `t` held from the last sample at or before `t` (zero-order
    /// hold, for discrete and non-real inputs); the first value before the table.
    pub fn value_hold(&self, col: usize, t: f64) -> f64 {
        let ub = self.time.partition_point(|&x| x <= t);
        self.columns[col][ub.saturating_sub(1)]
    }

    /// The slope of the interpolant of column `col` on the segment starting at `t`
    /// (zero outside the table): the input derivative a master may pass on.
    pub fn slope(&self, col: usize, t: f64) -> f64 {
        let n = self.time.len();
        if n < 2 || t < self.time[0] || t >= self.time[n - 1] {
            return 0.0;
        }
        let i = self.segment(t);
        let (t0, t1) = (self.time[i], self.time[i + 1]);
        if t1 <= t0 {
            0.0
        } else {
            (self.columns[col][i + 1] - self.columns[col][i]) / (t1 - t0)
        }
    }

    /// Writes the table as CSV: header `"time","name",...` (the layout fmpy writes), one row
    /// per sample, numbers in Rust's shortest round-trip form.
    pub fn write_csv_to(&self, out: &mut impl Write) -> std::io::Result<()> {
        let mut header = String::from("\"time\"");
        for n in &self.names {
            header.push_str(&format!(",\"{}\"", n.replace('"', "\"\"")));
        }
        writeln!(out, "{header}")?;
        let mut line = String::new();
        for (i, t) in self.time.iter().enumerate() {
            line.clear();
            line.push_str(&format!("{t}"));
            for c in &self.columns {
                line.push_str(&format!(",{}", c[i]));
            }
            writeln!(out, "{line}")?;
        }
        Ok(())
    }

    /// Writes the table to a CSV file (creating parent directories).
    pub fn write_csv(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let mut w = std::io::BufWriter::new(file);
        self.write_csv_to(&mut w)
            .and_then(|_| w.flush())
            .map_err(|e| Error::io(path, e))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_and_jumps() {
        let t =
            Table::parse_csv("\"time\",\"a\"\n# comment\n0,0\n1,10\n1,20\n2,20\n", "test").unwrap();
        assert_eq!(t.names, vec!["a"]);
        assert_eq!(t.value(0, -1.0), 0.0);
        assert_eq!(t.value(0, 0.5), 5.0);
        assert_eq!(t.value(0, 1.0), 20.0);
        assert_eq!(t.value(0, 1.5), 20.0);
        assert_eq!(t.value(0, 3.0), 20.0);
        assert_eq!(t.slope(0, 0.25), 10.0);
        assert_eq!(t.slope(0, 1.0), 0.0);
        assert_eq!(t.slope(0, 5.0), 0.0);
    }

    #[test]
    fn round_trip() {
        let mut t = Table::new(vec!["m.x".into(), "m.y".into()]);
        t.push(0.0, &[1.0, 0.1]);
        t.push(0.5, &[2.0, 1e-300]);
        let mut buf = Vec::new();
        t.write_csv_to(&mut buf).unwrap();
        let text = String::from_utf8(buf).unwrap();
        assert!(text.starts_with("\"time\",\"m.x\",\"m.y\"\n"));
        assert_eq!(Table::parse_csv(&text, "x").unwrap(), t);
    }

    #[test]
    fn errors() {
        assert!(Table::parse_csv("", "e").is_err());
        assert!(Table::parse_csv("time\n0\n", "e").is_err());
        assert!(Table::parse_csv("time,a\n0,x\n", "e").is_err());
        assert!(Table::parse_csv("time,a\n1,0\n0,1\n", "e").is_err());
        assert!(Table::parse_csv("time,a\n0,1,2\n", "e").is_err());
    }
}
