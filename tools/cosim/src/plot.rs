//! Line plots to PNG without system dependencies: a small raster renderer (lines, axes,
//! ticks, legend) with the 8×8 bitmap font of the `font8x8` crate, encoded with `png`.
//! Lean on purpose (no font files, no fontconfig); good enough to look at results.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each with several [`Series`]; [`plot_table`]
//! draws one panel per column of a result [`Table`].

use std::path::Path;

use crate::error::{Error, Result};
use crate::signal::Table;

/// An RGB colour.
pub type Rgb = [u8; 3];

/// The default series colours (a colour-blind-friendly palette).
pub const PALETTE: [Rgb; 8] = [
    [0, 114, 178],
    [213, 94, 0],
    [0, 158, 115],
    [204, 121, 167],
    [230, 159, 0],
    [86, 180, 233],
    [0, 0, 0],
    [240, 228, 66],
];

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// x values.
    pub x: Vec<f64>,
    /// y values (same length).
    pub y: Vec<f64>,
    /// Colour (`None`: from the palette by position).
    pub color: Option<Rgb>,
}

impl Series {
    /// A series with a palette colour.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Series {
        Series {
            label: label.into(),
            x,
            y,
            color: None,
        }
    }
}

/// One plot area.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label (drawn in the title line, after the title).
    pub y_label: String,
    /// The curves.
    pub series: Vec<Series>,
}

/// A grid of panels.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// Figure title (top line; may be empty).
    pub title: String,
    /// Panels, filled row by row.
    pub panels: Vec<Panel>,
    /// Number of panel columns.
    pub columns: usize,
    /// Width of one panel in pixels.
    pub panel_width: usize,
    /// Height of one panel in pixels.
    pub panel_height: usize,
}

impl Default for Figure {
    fn default() -> Self {
        Figure {
            title: String::new(),
            panels: Vec::new(),
            columns: 1,
            panel_width: 900,
            panel_height: 220,
        }
    }
}

struct Canvas {
    w: usize,
    h: usize,
    px: Vec<u8>,
}

impl Canvas {
    fn new(w: usize, h: usize) -> Canvas {
        Canvas {
            w,
            h,
            px: vec![255; w * h * 3],
        }
    }

    fn put(&mut self, x: i64, y: i64, c: Rgb) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = (y as usize * self.w + x as usize) * 3;
            self.px[i..i + 3].copy_from_slice(&c);
        }
    }

    fn line(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb, thick: bool) {
        let (dx, dy) = ((x1 - x0).abs(), -(y1 - y0).abs());
        let (sx, sy) = (if x0 < x1 { 1 } else { -1 }, if y0 < y1 { 1 } else { -1 });
        let (mut x, mut y, mut err) = (x0, y0, dx + dy);
        loop {
            self.put(x, y, c);
            if thick {
                self.put(x + 1, y, c);
                self.put(x, y + 1, c);
            }
            if x == x1 && y == y1 {
                break;
            }
            let e2 = 2 * err;
            if e2 >= dy {
                err += dy;
                x += sx;
            }
            if e2 <= dx {
                err += dx;
                y += sy;
            }
        }
    }

    fn rect(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        self.line(x0, y0, x1, y0, c, false);
        self.line(x1, y0, x1, y1, c, false);
        self.line(x1, y1, x0, y1, c, false);
        self.line(x0, y1, x0, y0, c, false);
    }

    fn text(&mut self, x: i64, y: i64, s: &str, c: Rgb) {
        for (k, ch) in s.chars().enumerate() {
            let code = ch as usize;
            let glyph = if code < 128 {
                font8x8::legacy::BASIC_LEGACY[code]
            } else {
                font8x8::legacy::BASIC_LEGACY[b'?' as usize]
            };
            for (row, bits) in glyph.iter().enumerate() {
                for col in 0..8 {
                    if bits & (1 << col) != 0 {
                        self.put(x + 8 * k as i64 + col, y + row as i64, c);
                    }
                }
            }
        }
    }

    fn save(&self, path: &Path) -> Result<()> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
        }
        let file = std::fs::File::create(path).map_err(|e| Error::io(path, e))?;
        let mut enc =
            png::Encoder::new(std::io::BufWriter::new(file), self.w as u32, self.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let io = |e: png::EncodingError| Error::io(path, std::io::Error::other(e.to_string()));
        let mut writer = enc.write_header().map_err(io)?;
        writer.write_image_data(&self.px).map_err(io)?;
        writer.finish().map_err(io)
    }
}

/// Tick positions: a 1-2-5 step giving about `n` ticks over `[lo, hi]`.
fn ticks(lo: f64, hi: f64, n: usize) -> (Vec<f64>, f64) {
    let span = hi - lo;
    let raw = span / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    let first = (lo / step).ceil() * step;
    let mut out = Vec::new();
    let mut k = 0;
    loop {
        let v = first + k as f64 * step;
        if v > hi + step * 1e-9 || k > 100 {
            break;
        }
        out.push(if v.abs() < step * 1e-9 { 0.0 } else { v });
        k += 1;
    }
    (out, step)
}

fn tick_label(v: f64, step: f64) -> String {
    let a = v.abs().max(step);
    if !(1e-3..1e5).contains(&a) {
        format!("{v:.2e}")
    } else {
        let decimals = (-step.log10().floor()).max(0.0) as usize + usize::from(step_has_half(step));
        format!("{v:.decimals$}")
    }
}

fn step_has_half(step: f64) -> bool {
    let mag = 10f64.powf(step.log10().floor());
    ((step / mag) - 2.5).abs() < 1e-9
}

fn range(values: impl Iterator<Item = f64>) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return None;
    }
    if hi - lo <= 1e-12 * hi.abs().max(lo.abs()).max(1e-300) {
        let d = if lo == 0.0 { 1.0 } else { 0.05 * lo.abs() };
        return Some((lo - d, hi + d));
    }
    let pad = 0.04 * (hi - lo);
    Some((lo - pad, hi + pad))
}

impl Figure {
    /// Renders the figure to a PNG file.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let top = if self.title.is_empty() { 0 } else { 20 };
        let (pw, ph) = (self.panel_width.max(200), self.panel_height.max(120));
        let mut c = Canvas::new(pw * cols, ph * rows + top);
        if !self.title.is_empty() {
            c.text(10, 6, &self.title, [0, 0, 0]);
        }
        for (k, p) in self.panels.iter().enumerate() {
            let ox = (k % cols * pw) as i64;
            let oy = (k / cols * ph + top) as i64;
            draw_panel(&mut c, p, ox, oy, pw as i64, ph as i64);
        }
        c.save(path)
    }
}

fn draw_panel(c: &mut Canvas, p: &Panel, ox: i64, oy: i64, w: i64, h: i64) {
    let (l, r, t, b) = (ox + 84, ox + w - 14, oy + 22, oy + h - 34);
    let black = [0, 0, 0];
    let grey = [225, 225, 225];
    let mut head = p.title.clone();
    if !p.y_label.is_empty() {
        head = if head.is_empty() {
            p.y_label.clone()
        } else {
            format!("{head}  [{}]", p.y_label)
        };
    }
    c.text(l, oy + 8, &head, black);
    let xr = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
    let yr = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
    let (Some((x0, x1)), Some((y0, y1))) = (xr, yr) else {
        c.rect(l, t, r, b, black);
        c.text(l + 10, t + 10, "no finite data", black);
        return;
    };
    let sx = |x: f64| l + ((x - x0) / (x1 - x0) * (r - l) as f64).round() as i64;
    let sy = |y: f64| b - ((y - y0) / (y1 - y0) * (b - t) as f64).round() as i64;
    let (xt, xs) = ticks(x0, x1, 8);
    for v in &xt {
        let x = sx(*v);
        c.line(x, t, x, b, grey, false);
        c.line(x, b, x, b + 4, black, false);
        let s = tick_label(*v, xs);
        c.text(x - 4 * s.len() as i64, b + 8, &s, black);
    }
    let (yt, ys) = ticks(y0, y1, 5);
    for v in &yt {
        let y = sy(*v);
        c.line(l, y, r, y, grey, false);
        c.line(l - 4, y, l, y, black, false);
        let s = tick_label(*v, ys);
        c.text(l - 8 - 8 * s.len() as i64, y - 4, &s, black);
    }
    if !p.x_label.is_empty() {
        c.text(r - 8 * p.x_label.len() as i64, b + 22, &p.x_label, black);
    }
    for (k, s) in p.series.iter().enumerate() {
        let col = s.color.unwrap_or(PALETTE[k % PALETTE.len()]);
        let mut last: Option<(i64, i64)> = None;
        for (x, y) in s.x.iter().zip(&s.y) {
            if !(x.is_finite() && y.is_finite()) {
                last = None;
                continue;
            }
            let pt = (sx(*x).clamp(l, r), sy(*y).clamp(t, b));
            if let Some(q) = last {
                c.line(q.0, q.1, pt.0, pt.1, col, true);
            } else {
                c.put(pt.0, pt.1, col);
            }
            last = Some(pt);
        }
    }
    c.rect(l, t, r, b, black);
    // Legend (top right, inside), only with more than one series or a label that
    // differs from the title.
    let labelled: Vec<(usize, &Series)> = p
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .collect();
    if labelled.len() > 1 || labelled.first().is_some_and(|(_, s)| s.label != p.title) {
        let width = labelled
            .iter()
            .map(|(_, s)| s.label.len())
            .max()
            .unwrap_or(0) as i64
            * 8
            + 30;
        let x = r - width - 6;
        let mut y = t + 6;
        for (k, s) in labelled {
            let col = s.color.unwrap_or(PALETTE[k % PALETTE.len()]);
            c.line(x, y + 4, x + 18, y + 4, col, true);
            c.text(x + 24, y, &s.label, black);
            y += 12;
        }
    }
}

/// One panel per recorded variable over time, stacked (two columns beyond 6 variables).
pub fn plot_table(table: &Table, title: &str, path: impl AsRef<Path>) -> Result<()> {
    let panels: Vec<Panel> = table
        .names
        .iter()
        .zip(&table.columns)
        .map(|(n, col)| Panel {
            title: n.clone(),
            x_label: "time [s]".into(),
            y_label: String::new(),
            series: vec![Series::new(n.clone(), table.time.clone(), col.clone())],
        })
        .collect();
    let columns = if panels.len() > 6 { 2 } else { 1 };
    Figure {
        title: title.to_string(),
        panels,
        columns,
        panel_width: if columns == 2 { 640 } else { 900 },
        panel_height: 200,
    }
    .save_png(path)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_steps() {
        let (t, s) = ticks(0.0, 1.0, 5);
        assert_eq!(s, 0.2);
        assert_eq!(t.len(), 6);
        assert_eq!(tick_label(0.4, 0.2), "0.4");
        assert_eq!(tick_label(250.0, 50.0), "250");
    }

    #[test]
    fn renders_png() {
        let dir = tempfile::tempdir().unwrap();
        let mut t = Table::new(vec!["a".into(), "b".into()]);
        for k in 0..100 {
            let x = k as f64 / 99.0;
            t.push(x, &[x.sin(), f64::NAN]);
        }
        let p = dir.path().join("x.png");
        plot_table(&t, "test", &p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
    }
}
