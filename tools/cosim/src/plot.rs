//! Line plots with `plotters`: every figure is written as a PNG (bitmap backend) and an
//! SVG beside it. The only font is DejaVu Sans, embedded into the binary
//! (`fonts/DejaVuSans.ttf`, license in `fonts/LICENSE-DejaVu.txt`) and registered with
//! plotters' `ab_glyph` text renderer: no system font lookup, no fontconfig.
//!
//! A [`Figure`] is a grid of [`Panel`]s, each with several [`Series`]; [`plot_table`]
//! draws one panel per column of a result [`Table`].

use std::path::{Path, PathBuf};
use std::sync::Once;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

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

/// The embedded font (DejaVu Sans 2.37, Bitstream Vera license; see fonts/).
static FONT: &[u8] = include_bytes!("../fonts/DejaVuSans.ttf");
/// The family name it is registered under (plotters' `FontFamily::SansSerif`).
const FAMILY: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        if plotters::style::register_font(FAMILY, FontStyle::Normal, FONT).is_err() {
            // Cannot happen with the embedded file (a test parses it).
            panic!("the embedded font fonts/DejaVuSans.ttf does not parse");
        }
    });
}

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
    /// x axis label, with its unit (e.g. `time [s]`).
    pub x_label: String,
    /// y axis label, with its unit (e.g. `force [N]`).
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

/// Text sizes in pixels.
const TITLE_SIZE: f64 = 20.0;
const CAPTION_SIZE: f64 = 16.0;
const DESC_SIZE: f64 = 14.0;
const TICK_SIZE: f64 = 13.0;
const LEGEND_SIZE: f64 = 14.0;
/// Curve width in pixels.
const LINE_WIDTH: u32 = 2;
/// Height of the figure title line.
const TITLE_HEIGHT: usize = 32;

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

/// How tick labels of one axis are printed: the same number of decimals for all, the
/// fewest that show every tick exactly; scientific outside 1e-3 .. 1e5.
#[derive(Debug, Clone, Copy, PartialEq)]
struct TickFormat {
    decimals: usize,
    scientific: bool,
}

impl TickFormat {
    /// The format for the ticks plotters draws for `n` labels over `lo..hi` (the same
    /// key points as its mesh).
    fn for_axis(lo: f64, hi: f64, n: usize) -> TickFormat {
        let pts = RangedCoordf64::from(lo..hi).key_points(n);
        TickFormat::for_points(&pts)
    }

    fn for_points(pts: &[f64]) -> TickFormat {
        let step = pts
            .windows(2)
            .map(|w| (w[1] - w[0]).abs())
            .filter(|d| *d > 0.0)
            .fold(f64::INFINITY, f64::min);
        let big = pts.iter().fold(0.0f64, |a, v| a.max(v.abs()));
        if !(big == 0.0 || (1e-3..1e5).contains(&big)) {
            return TickFormat {
                decimals: 2,
                scientific: true,
            };
        }
        let step = if step.is_finite() { step } else { big.max(1.0) };
        let decimals = (0..=12)
            .find(|&d| {
                let k = 10f64.powi(d as i32);
                pts.iter()
                    .all(|p| ((p * k).round() / k - p).abs() <= 1e-6 * step)
            })
            .unwrap_or(12);
        TickFormat {
            decimals,
            scientific: false,
        }
    }

    fn label(&self, v: f64) -> String {
        let d = self.decimals;
        if self.scientific {
            if v == 0.0 {
                return "0".into();
            }
            return format!("{v:.d$e}");
        }
        // No "-0.00".
        let v = if v.abs() < 0.5 * 10f64.powi(-(d as i32)) {
            0.0
        } else {
            v
        };
        format!("{v:.d$}")
    }
}

/// The finite runs of a series (a non-finite point breaks the line), each thinned to
/// at most `4 * budget` points keeping every chunk's first, last, smallest and largest
/// y (so peaks survive; the order of the points is kept).
fn segments(s: &Series, budget: usize) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut cur = Vec::new();
    for (x, y) in s.x.iter().zip(&s.y) {
        if x.is_finite() && y.is_finite() {
            cur.push((*x, *y));
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    let budget = budget.max(16);
    out.into_iter()
        .map(|seg| {
            if seg.len() <= 4 * budget {
                return seg;
            }
            let chunk = seg.len().div_ceil(budget);
            let mut thin = Vec::with_capacity(4 * budget);
            for c in seg.chunks(chunk) {
                let (mut lo, mut hi) = (0, 0);
                for (i, p) in c.iter().enumerate() {
                    if p.1 < c[lo].1 {
                        lo = i;
                    }
                    if p.1 > c[hi].1 {
                        hi = i;
                    }
                }
                let mut idx = [0, lo, hi, c.len() - 1];
                idx.sort_unstable();
                let mut last = usize::MAX;
                for i in idx {
                    if i != last {
                        thin.push(c[i]);
                        last = i;
                    }
                }
            }
            thin
        })
        .collect()
}

fn rgb(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn font(size: f64) -> TextStyle<'static> {
    (FAMILY, size).into_font().color(&BLACK)
}

fn draw_err(path: &Path, e: impl std::fmt::Display) -> Error {
    Error::io(path, std::io::Error::other(format!("plot: {e}")))
}

impl Figure {
    /// The image size in pixels (width, height).
    pub fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let top = if self.title.is_empty() {
            0
        } else {
            TITLE_HEIGHT
        };
        let (pw, ph) = (self.panel_width.max(200), self.panel_height.max(120));
        ((pw * cols) as u32, (ph * rows + top) as u32)
    }

    /// Renders the figure to a PNG file.
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        create_parent(path)?;
        register_font();
        let root = png_text::Png::new(path, self.size()).into_drawing_area();
        self.draw(&root).map_err(|e| draw_err(path, e))?;
        root.present().map_err(|e| draw_err(path, e))
    }

    /// Renders the figure to an SVG file.
    pub fn save_svg(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        create_parent(path)?;
        register_font();
        let root = SVGBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root).map_err(|e| draw_err(path, e))?;
        root.present().map_err(|e| draw_err(path, e))
    }

    /// Renders the figure to `path` (PNG) and to the SVG beside it (the same name with
    /// the extension `svg`); returns the SVG's path.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<PathBuf> {
        let path = path.as_ref();
        self.save_png(path)?;
        let svg = svg_path(path);
        self.save_svg(&svg)?;
        Ok(svg)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, Shift>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let body = if self.title.is_empty() {
            root.clone()
        } else {
            let (head, body) = root.split_vertically(TITLE_HEIGHT as u32);
            head.draw(&Text::new(
                self.title.clone(),
                (10, (TITLE_HEIGHT as i32 - TITLE_SIZE as i32) / 2),
                font(TITLE_SIZE),
            ))?;
            body
        };
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let areas = body.split_evenly((rows, cols));
        for (p, area) in self.panels.iter().zip(&areas) {
            draw_panel(area, p)?;
        }
        Ok(())
    }
}

/// The SVG file beside a PNG: the same path with the extension `svg`.
pub fn svg_path(png: &Path) -> PathBuf {
    png.with_extension("svg")
}

fn create_parent(path: &Path) -> Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    }
    Ok(())
}

/// Where a panel's legend goes.
#[derive(Debug, Clone, Copy, PartialEq)]
enum LegendPlace {
    /// Inside the plot, the box's top-left corner at this fraction of the free room
    /// (0, 0): upper left, (1, 0): upper right, (1, 1): lower right.
    Inside(f64, f64),
    /// Right of the plot, at its top.
    Outside,
}

/// The candidate places inside the plot, best first.
const INSIDE: [(f64, f64); 8] = [
    (1.0, 0.0),
    (0.0, 0.0),
    (1.0, 1.0),
    (0.0, 1.0),
    (0.5, 0.0),
    (0.5, 1.0),
    (1.0, 0.5),
    (0.0, 0.5),
];
/// Gap between the plot frame and an inside legend, pixels.
const LEGEND_INSET: i32 = 6;
/// Height of one legend row, pixels.
const LEGEND_ROW: u32 = LEGEND_SIZE as u32 + 6;
/// Cell size of the occupancy grid, pixels.
const CELL: f64 = 4.0;

/// Which cells of a `w` x `h` pixel plot the curves pass through, with the y range
/// `y0..y1` (pixel rows count from the top).
struct Occupancy {
    cols: usize,
    rows: usize,
    cells: Vec<bool>,
}

impl Occupancy {
    fn new(
        segs: &[Vec<Vec<(f64, f64)>>],
        (x0, x1): (f64, f64),
        (y0, y1): (f64, f64),
        (w, h): (u32, u32),
    ) -> Occupancy {
        let cols = (w as f64 / CELL).ceil().max(1.0) as usize;
        let rows = (h as f64 / CELL).ceil().max(1.0) as usize;
        let mut cells = vec![false; cols * rows];
        let px = |x: f64, y: f64| {
            (
                (x - x0) / (x1 - x0) * w as f64,
                (y1 - y) / (y1 - y0) * h as f64,
            )
        };
        let mut mark = |u: f64, v: f64| {
            let (c, r) = ((u / CELL).floor(), (v / CELL).floor());
            if c >= 0.0 && r >= 0.0 && (c as usize) < cols && (r as usize) < rows {
                cells[r as usize * cols + c as usize] = true;
            }
        };
        for seg in segs.iter().flatten() {
            let mut last: Option<(f64, f64)> = None;
            for &(x, y) in seg {
                let (u, v) = px(x, y);
                if let Some((lu, lv)) = last {
                    let n = ((u - lu).abs().max((v - lv).abs()) / (CELL / 2.0)).ceil();
                    let n = n.clamp(1.0, 1e5) as usize;
                    for k in 1..=n {
                        let f = k as f64 / n as f64;
                        mark(lu + f * (u - lu), lv + f * (v - lv));
                    }
                } else {
                    mark(u, v);
                }
                last = Some((u, v));
            }
        }
        Occupancy { cols, rows, cells }
    }

    /// Occupied cells in the pixel box `(x, y, w, h)`.
    fn count(&self, (x, y, w, h): (i32, i32, u32, u32)) -> usize {
        let c0 = (x as f64 / CELL).floor().max(0.0) as usize;
        let r0 = (y as f64 / CELL).floor().max(0.0) as usize;
        let c1 = (((x + w as i32) as f64 / CELL).ceil() as usize).min(self.cols);
        let r1 = (((y + h as i32) as f64 / CELL).ceil() as usize).min(self.rows);
        (r0..r1)
            .map(|r| (c0..c1).filter(|&c| self.cells[r * self.cols + c]).count())
            .sum()
    }
}

/// The legend box inside a `w` x `h` plot at fractions `(fx, fy)` of the free room.
fn inside_box((fx, fy): (f64, f64), (lw, lh): (u32, u32), (w, h): (u32, u32)) -> (i32, i32) {
    let free_x = (w as i32 - lw as i32 - 2 * LEGEND_INSET).max(0);
    let free_y = (h as i32 - lh as i32 - 2 * LEGEND_INSET).max(0);
    (
        LEGEND_INSET + (fx * free_x as f64).round() as i32,
        LEGEND_INSET + (fy * free_y as f64).round() as i32,
    )
}

/// Chooses the legend's place (and the top of the y range: raised to make room above
/// the curves when no inside place is free and a band on top is cheap enough).
fn place_legend(
    segs: &[Vec<Vec<(f64, f64)>>],
    xr: (f64, f64),
    (y0, y1): (f64, f64),
    legend: (u32, u32),
    plot: (u32, u32),
) -> (LegendPlace, f64) {
    let occ = Occupancy::new(segs, xr, (y0, y1), plot);
    let fits = legend.0 + 2 * LEGEND_INSET as u32 <= plot.0
        && legend.1 + 2 * LEGEND_INSET as u32 <= plot.1;
    if fits {
        let scan = (0..=20).flat_map(|k| [(1.0, k as f64 / 20.0), (0.0, k as f64 / 20.0)]);
        for f in INSIDE.into_iter().chain(scan) {
            let (x, y) = inside_box(f, legend, plot);
            if occ.count((x, y, legend.0, legend.1)) == 0 {
                return (LegendPlace::Inside(f.0, f.1), y1);
            }
        }
    }
    // Else a band on top of the curves, at most a quarter of the plot's height.
    let band = (legend.1 as f64 + 2.0 * LEGEND_INSET as f64 + 4.0) / plot.1 as f64;
    if fits && band <= 0.25 {
        let top = y0 + (y1 - y0) / (1.0 - band);
        let occ = Occupancy::new(segs, xr, (y0, top), plot);
        for f in [(1.0, 0.0), (0.0, 0.0), (0.5, 0.0)] {
            let (x, y) = inside_box(f, legend, plot);
            if occ.count((x, y, legend.0, legend.1)) == 0 {
                return (LegendPlace::Inside(f.0, f.1), top);
            }
        }
    }
    (LegendPlace::Outside, y1)
}

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Panel,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (w, h) = area.dim_in_pixel();
    let caption_h = CAPTION_SIZE as u32 + 14;
    let (head, body) = area.split_vertically(caption_h);
    head.draw(&Text::new(
        p.title.clone(),
        (w as i32 / 2, 8),
        font(CAPTION_SIZE).pos(Pos::new(HPos::Center, VPos::Top)),
    ))?;
    let xr = range(p.series.iter().flat_map(|s| s.x.iter().copied()));
    let yr = range(p.series.iter().flat_map(|s| s.y.iter().copied()));
    let (Some((x0, x1)), Some((y0, y1))) = (xr, yr) else {
        body.draw(&Rectangle::new(
            [(60, 6), (w as i32 - 16, (h - caption_h) as i32 - 40)],
            BLACK.stroke_width(1),
        ))?;
        return body.draw(&Text::new("no finite data", (72, 18), font(DESC_SIZE)));
    };
    let segs: Vec<Vec<Vec<(f64, f64)>>> =
        p.series.iter().map(|s| segments(s, w as usize)).collect();

    let (entries, show_legend, legend) = legend_entries(&body, p);

    // The layout (the plot area is what remains of the body).
    let (nx, ny) = (((w as usize).saturating_sub(120) / 80).clamp(3, 11), 6);
    let (mt, mb, ml) = (4u32, 6u32, 8u32);
    let x_area = 42u32;
    let tick_w = |lo: f64, hi: f64| {
        let f = TickFormat::for_axis(lo, hi, ny);
        RangedCoordf64::from(lo..hi)
            .key_points(ny)
            .iter()
            .map(|v| {
                body.estimate_text_size(&f.label(*v), &font(TICK_SIZE))
                    .map(|d| d.0)
                    .unwrap_or(40)
            })
            .max()
            .unwrap_or(40)
    };
    let y_area = |lo: f64, hi: f64| tick_w(lo, hi) + if p.y_label.is_empty() { 14 } else { 36 };
    let plot_size = |mr: u32, ya: u32| {
        (
            w.saturating_sub(ml + mr + ya).max(10),
            (h - caption_h).saturating_sub(mt + mb + x_area).max(10),
        )
    };
    let mut mr = 18u32;
    let (mut place, mut top) = (LegendPlace::Inside(1.0, 0.0), y1);
    if show_legend {
        (place, top) = place_legend(
            &segs,
            (x0, x1),
            (y0, y1),
            legend,
            plot_size(mr, y_area(y0, y1)),
        );
        if place == LegendPlace::Outside {
            mr += legend.0 + 8;
        }
    }
    let xf = TickFormat::for_axis(x0, x1, nx);
    let yf = TickFormat::for_axis(y0, top, ny);
    let fx = |v: &f64| xf.label(*v);
    let fy = |v: &f64| yf.label(*v);
    let mut chart = ChartBuilder::on(&body)
        .margin_top(mt)
        .margin_bottom(mb)
        .margin_left(ml)
        .margin_right(mr)
        .x_label_area_size(x_area)
        .y_label_area_size(y_area(y0, top))
        .build_cartesian_2d(x0..x1, y0..top)?;
    chart
        .configure_mesh()
        .x_labels(nx)
        .y_labels(ny)
        .max_light_lines(4)
        .x_label_formatter(&fx)
        .y_label_formatter(&fy)
        .x_desc(p.x_label.as_str())
        .y_desc(p.y_label.as_str())
        .label_style(font(TICK_SIZE))
        .axis_desc_style(font(DESC_SIZE))
        .light_line_style(RGBColor(244, 244, 244))
        .bold_line_style(RGBColor(218, 218, 218))
        .axis_style(RGBColor(60, 60, 60))
        .draw()?;
    for (k, seg) in segs.iter().enumerate() {
        let style = series_style(&p.series[k], k);
        for run in seg {
            chart.draw_series(std::iter::once(PathElement::new(run.clone(), style)))?;
        }
    }
    // The plot frame.
    let (px, py) = chart.plotting_area().get_pixel_range();
    let (bx, by) = body.get_base_pixel();
    let (l, r, t, b) = (
        px.start - bx,
        px.end - bx - 1,
        py.start - by,
        py.end - by - 1,
    );
    body.draw(&Rectangle::new(
        [(l, t), (r, b)],
        RGBColor(60, 60, 60).stroke_width(1),
    ))?;
    if !show_legend {
        return Ok(());
    }
    let at = match place {
        LegendPlace::Inside(fx, fy) => {
            let (dx, dy) = inside_box((fx, fy), legend, ((r - l) as u32, (b - t) as u32));
            (l + dx, t + dy)
        }
        LegendPlace::Outside => (r + 10, t),
    };
    draw_legend(&body, &entries, legend, at)
}

/// A series' line: its colour or the palette's k-th.
fn series_style(s: &Series, k: usize) -> ShapeStyle {
    rgb(s.color.unwrap_or(PALETTE[k % PALETTE.len()])).stroke_width(LINE_WIDTH)
}

/// The legend's entries (series with a label), whether it is shown (more than one
/// entry, or a label that differs from the title) and its size in pixels.
fn legend_entries<'p, DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    p: &'p Panel,
) -> (Vec<(usize, &'p Series)>, bool, (u32, u32)) {
    let entries: Vec<(usize, &Series)> = p
        .series
        .iter()
        .enumerate()
        .filter(|(_, s)| !s.label.is_empty())
        .collect();
    let show_legend = entries.len() > 1 || entries.first().is_some_and(|(_, s)| s.label != p.title);
    let text_w = entries
        .iter()
        .map(|(_, s)| {
            body.estimate_text_size(&s.label, &font(LEGEND_SIZE))
                .map(|d| d.0)
                .unwrap_or(8 * s.label.len() as u32)
        })
        .max()
        .unwrap_or(0);
    let legend = (text_w + 44, entries.len() as u32 * LEGEND_ROW + 8);
    (entries, show_legend, legend)
}

/// The legend box of size `legend` at `(lx, ly)`: a line sample and the label per entry.
fn draw_legend<DB: DrawingBackend>(
    body: &DrawingArea<DB, Shift>,
    entries: &[(usize, &Series)],
    legend: (u32, u32),
    (lx, ly): (i32, i32),
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    body.draw(&Rectangle::new(
        [(lx, ly), (lx + legend.0 as i32, ly + legend.1 as i32)],
        WHITE.mix(0.9).filled(),
    ))?;
    body.draw(&Rectangle::new(
        [(lx, ly), (lx + legend.0 as i32, ly + legend.1 as i32)],
        RGBColor(170, 170, 170).stroke_width(1),
    ))?;
    for (row, (k, s)) in entries.iter().enumerate() {
        let y = ly + 4 + row as i32 * LEGEND_ROW as i32 + LEGEND_ROW as i32 / 2;
        let style = series_style(s, *k);
        body.draw(&PathElement::new(vec![(lx + 8, y), (lx + 30, y)], style))?;
        body.draw(&Text::new(
            s.label.clone(),
            (lx + 36, y),
            font(LEGEND_SIZE).pos(Pos::new(HPos::Left, VPos::Center)),
        ))?;
    }
    Ok(())
}

/// One panel per recorded variable over time, stacked (two columns beyond 6
/// variables); writes `path` (PNG) and the SVG beside it.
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
        panel_height: 220,
    }
    .save(path)
    .map(|_| ())
}

/// The PNG backend (see [`png_text::Png`]).
mod png_text {
    use std::path::Path;

    use plotters::prelude::*;
    use plotters::style::text_anchor::{HPos, VPos};
    use plotters_backend::{
        BackendColor, BackendCoord, BackendStyle, BackendTextStyle, DrawingErrorKind,
    };

    use super::FONT;

    /// The bitmap backend with the text drawn by `ab_glyph` directly: plotters 0.3.7's
    /// `ab_glyph` text renderer places every glyph at its outline's left edge instead of
    /// its origin (word spaces and side bearings get lost, plotters issue 576). Everything
    /// but text goes to the wrapped backend unchanged.
    pub(super) struct Png<'a> {
        inner: BitMapBackend<'a>,
        font: ab_glyph::FontRef<'static>,
    }

    impl<'a> Png<'a> {
        pub(super) fn new(path: &'a Path, size: (u32, u32)) -> Png<'a> {
            Png {
                inner: BitMapBackend::new(path, size),
                font: ab_glyph::FontRef::try_from_slice(FONT).expect("embedded font parses"),
            }
        }

        /// A 2 px wide line from `a` to `b` (Bresenham; each pixel also right and below).
        fn line(
            &mut self,
            a: BackendCoord,
            b: BackendCoord,
            c: BackendColor,
        ) -> std::result::Result<(), BackendError<'a>> {
            let (w, h) = self.inner.get_size();
            let (w, h) = (w as i32, h as i32);
            let (dx, dy) = ((b.0 - a.0).abs(), -(b.1 - a.1).abs());
            let (sx, sy) = (
                if a.0 < b.0 { 1 } else { -1 },
                if a.1 < b.1 { 1 } else { -1 },
            );
            let (mut x, mut y, mut err) = (a.0, a.1, dx + dy);
            loop {
                for (px, py) in [(x, y), (x + 1, y), (x, y + 1)] {
                    if px >= 0 && py >= 0 && px < w && py < h {
                        self.inner.draw_pixel((px, py), c)?;
                    }
                }
                if (x, y) == b {
                    return Ok(());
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

        /// Width (advances and kerning) and height (ascent - descent) of `text`.
        fn layout(&self, text: &str, size: f64) -> (f32, f32) {
            use ab_glyph::{Font, ScaleFont};
            let f = self.font.as_scaled(size as f32);
            let mut w = 0.0;
            let mut prev = None;
            for c in text.chars() {
                let g = f.glyph_id(c);
                if let Some(p) = prev {
                    w += f.kern(p, g);
                }
                w += f.h_advance(g);
                prev = Some(g);
            }
            (w, f.ascent() - f.descent())
        }
    }

    type BackendError<'a> = DrawingErrorKind<<BitMapBackend<'a> as DrawingBackend>::ErrorType>;

    impl<'a> DrawingBackend for Png<'a> {
        type ErrorType = <BitMapBackend<'a> as DrawingBackend>::ErrorType;

        fn get_size(&self) -> (u32, u32) {
            self.inner.get_size()
        }
        fn ensure_prepared(&mut self) -> std::result::Result<(), BackendError<'a>> {
            self.inner.ensure_prepared()
        }
        fn present(&mut self) -> std::result::Result<(), BackendError<'a>> {
            self.inner.present()
        }
        fn draw_pixel(
            &mut self,
            point: BackendCoord,
            color: BackendColor,
        ) -> std::result::Result<(), BackendError<'a>> {
            self.inner.draw_pixel(point, color)
        }
        fn draw_line<S: BackendStyle>(
            &mut self,
            from: BackendCoord,
            to: BackendCoord,
            style: &S,
        ) -> std::result::Result<(), BackendError<'a>> {
            self.inner.draw_line(from, to, style)
        }
        fn draw_rect<S: BackendStyle>(
            &mut self,
            upper_left: BackendCoord,
            bottom_right: BackendCoord,
            style: &S,
            fill: bool,
        ) -> std::result::Result<(), BackendError<'a>> {
            self.inner.draw_rect(upper_left, bottom_right, style, fill)
        }
        fn draw_path<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            path: I,
            style: &S,
        ) -> std::result::Result<(), BackendError<'a>> {
            // A 2 px curve as a 1 px Bresenham line drawn three times (the pixel, the one
            // right of it and the one below): plotters' wide paths are polygons whose
            // outline steps visibly on slopes, and its anti-aliased 1 px lines drop end
            // pixels of short falling segments (dotted curves).
            if style.stroke_width() == 2 {
                let color = style.color();
                let mut last: Option<BackendCoord> = None;
                for p in path {
                    match last {
                        Some(q) => self.line(q, p, color)?,
                        None => self.line(p, p, color)?,
                    }
                    last = Some(p);
                }
                return Ok(());
            }
            self.inner.draw_path(path, style)
        }
        fn draw_circle<S: BackendStyle>(
            &mut self,
            center: BackendCoord,
            radius: u32,
            style: &S,
            fill: bool,
        ) -> std::result::Result<(), BackendError<'a>> {
            self.inner.draw_circle(center, radius, style, fill)
        }
        fn fill_polygon<S: BackendStyle, I: IntoIterator<Item = BackendCoord>>(
            &mut self,
            vert: I,
            style: &S,
        ) -> std::result::Result<(), BackendError<'a>> {
            self.inner.fill_polygon(vert, style)
        }
        fn blit_bitmap(
            &mut self,
            pos: BackendCoord,
            size: (u32, u32),
            src: &[u8],
        ) -> std::result::Result<(), BackendError<'a>> {
            self.inner.blit_bitmap(pos, size, src)
        }

        fn estimate_text_size<TStyle: BackendTextStyle>(
            &self,
            text: &str,
            style: &TStyle,
        ) -> std::result::Result<(u32, u32), BackendError<'a>> {
            let (w, h) = self.layout(text, style.size());
            Ok((w.ceil() as u32, h.ceil() as u32))
        }

        fn draw_text<TStyle: BackendTextStyle>(
            &mut self,
            text: &str,
            style: &TStyle,
            pos: BackendCoord,
        ) -> std::result::Result<(), BackendError<'a>> {
            use ab_glyph::{Font, ScaleFont};
            let color = style.color();
            if color.alpha == 0.0 {
                return Ok(());
            }
            let size = style.size();
            let (width, height) = self.layout(text, size);
            let dx = match style.anchor().h_pos {
                HPos::Left => 0.0,
                HPos::Right => -width,
                HPos::Center => -width / 2.0,
            };
            let dy = match style.anchor().v_pos {
                VPos::Top => 0.0,
                VPos::Center => -height / 2.0,
                VPos::Bottom => -height,
            };
            let trans = style.transform();
            let font = self.font.clone();
            let f = font.as_scaled(size as f32);
            let (w, h) = self.get_size();
            let mut caret = 0.0f32;
            let mut prev = None;
            let mut pixels = Vec::new();
            for c in text.chars() {
                let id = f.glyph_id(c);
                if let Some(p) = prev {
                    caret += f.kern(p, id);
                }
                prev = Some(id);
                let glyph = id.with_scale_and_position(
                    f.scale(),
                    ab_glyph::point(caret + dx, f.ascent() + dy),
                );
                caret += f.h_advance(id);
                let Some(outline) = f.outline_glyph(glyph) else {
                    continue;
                };
                let b = outline.px_bounds();
                outline.draw(|x, y, cover| {
                    pixels.push((b.min.x as i32 + x as i32, b.min.y as i32 + y as i32, cover));
                });
            }
            for (x, y, cover) in pixels {
                if cover <= 0.0 {
                    continue;
                }
                let (x, y) = trans.transform(x, y);
                let (x, y) = (pos.0 + x, pos.1 + y);
                if x >= 0 && x < w as i32 && y >= 0 && y < h as i32 {
                    self.draw_pixel(
                        (x, y),
                        BackendColor {
                            alpha: color.alpha * f64::from(cover.min(1.0)),
                            rgb: color.rgb,
                        },
                    )?;
                }
            }
            Ok(())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels() {
        let f = TickFormat::for_points(&[0.0, 0.2, 0.4, 0.6]);
        assert_eq!(f.label(0.4), "0.4");
        assert_eq!(f.label(0.0), "0.0");
        assert_eq!(f.label(-1e-17), "0.0");
        let f = TickFormat::for_points(&[0.0, 500.0, 1000.0]);
        assert_eq!(f.label(1000.0), "1000");
        let f = TickFormat::for_points(&[0.12, 0.125, 0.13]);
        assert_eq!(
            (f.label(0.12), f.label(0.125)),
            ("0.120".into(), "0.125".into())
        );
        let f = TickFormat::for_points(&[0.0, 1e-5, 2e-5]);
        assert!(f.scientific);
        assert_eq!(f.label(2e-5), "2.00e-5");
        assert_eq!(f.label(0.0), "0");
        // The axis formats follow plotters' own key points.
        assert_eq!(TickFormat::for_axis(0.0, 1.0, 6).decimals, 1);
    }

    #[test]
    fn legend_avoids_the_curves() {
        // A rising line from lower left to upper right: the upper left is free.
        let segs = vec![vec![vec![(0.0, 0.0), (1.0, 1.0)]]];
        let (place, top) = place_legend(&segs, (0.0, 1.0), (0.0, 1.0), (100, 40), (600, 200));
        assert_eq!(place, LegendPlace::Inside(0.0, 0.0));
        assert_eq!(top, 1.0);
        // A horizontal line at mid-height, over the whole width: above it.
        let segs = vec![vec![vec![(0.0, 0.5), (1.0, 0.5)]]];
        let (place, _) = place_legend(&segs, (0.0, 1.0), (0.0, 1.0), (100, 40), (600, 200));
        assert_eq!(place, LegendPlace::Inside(1.0, 0.0));
        // Curves all over the plot: room is made on top or the legend goes outside.
        let zigzag: Vec<(f64, f64)> = (0..=200)
            .map(|i| (i as f64 / 200.0, (i % 2) as f64))
            .collect();
        let segs = vec![vec![zigzag]];
        let (place, top) = place_legend(&segs, (0.0, 1.0), (0.0, 1.0), (100, 40), (600, 300));
        assert!(
            place == LegendPlace::Inside(1.0, 0.0) && top > 1.2,
            "{place:?} {top}"
        );
        let (place, _) = place_legend(&segs, (0.0, 1.0), (0.0, 1.0), (100, 120), (600, 200));
        assert_eq!(place, LegendPlace::Outside);
    }

    #[test]
    fn embedded_font_parses() {
        assert!(plotters::style::register_font("test-font", FontStyle::Normal, FONT).is_ok());
    }

    #[test]
    fn segments_break_at_nan_and_thin_keeping_peaks() {
        let s = Series::new(
            "s",
            vec![0.0, 1.0, 2.0, 3.0, 4.0],
            vec![1.0, f64::NAN, 2.0, 3.0, f64::INFINITY],
        );
        assert_eq!(
            segments(&s, 100),
            vec![vec![(0.0, 1.0)], vec![(2.0, 2.0), (3.0, 3.0)]]
        );
        let n = 100_000;
        let x: Vec<f64> = (0..n).map(|i| i as f64).collect();
        let mut y = vec![0.0; n];
        y[54_321] = 7.0;
        let seg = segments(&Series::new("", x, y), 200);
        assert_eq!(seg.len(), 1);
        assert!(seg[0].len() <= 800, "{}", seg[0].len());
        assert!(seg[0].contains(&(54_321.0, 7.0)));
        assert!(seg[0].windows(2).all(|w| w[0].0 < w[1].0));
        assert_eq!(seg[0].last(), Some(&((n - 1) as f64, 0.0)));
    }
}
