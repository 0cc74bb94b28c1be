//! Line plots of jounce results, SVG and PNG (plotters, with a vendored font so that text renders
//! the same on every machine). Shared by the front ends: the CLI writes them to files, the HTML
//! report inlines the SVG. Rendering only: where the bytes go is the caller's business.
//!
//! What a figure looks like, whatever the study:
//! - curves of different units never share an axis: one panel per unit, stacked, each labelled
//!   with its unit ([`Curve::unit`]);
//! - the legend sits in its own column right of the panels, so it never covers data;
//! - logarithmic axes span the meaningful data (a lone 1e-16 at 0 km/h does not stretch the axis
//!   over ten decades) and are labelled at decades in engineering notation (`10e-9`, `1e-6`);
//! - an optional phase panel under the magnitudes, unwrapped.
//!
//! Besides the line plots: the Campbell diagram of an order-tracking result ([`Campbell`]).

mod axis;
mod campbell;
pub mod nonlinear;

use std::path::Path;
use std::sync::Once;

use jounce::study::{Column, Table};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::FontStyle;

use axis::Axis;
pub use axis::{log_range, tick_label, ticks, Ticks};
pub use campbell::{campbell_png_file, campbell_svg, Campbell, ModeMark, Ray, MAX_RADIUS};

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The font is compiled in, so this cannot fail at run time unless the file is corrupt;
        // a failure would show as missing text, never as a crash.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// One curve.
#[derive(Debug, Clone, PartialEq)]
pub struct Curve {
    /// Legend text.
    pub label: String,
    /// Unit of `y` (`m/m`, `(m/s²)²/Hz`); curves of different units go to different panels.
    /// Empty: the unit of the figure's y label.
    pub unit: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates; a non-finite one is a gap in the line.
    pub y: Vec<f64>,
    /// Phase in degrees at each x, drawn in the phase panel when the spec asks for one.
    pub phase_deg: Option<Vec<f64>>,
}

impl Curve {
    /// A curve without unit or phase.
    pub fn new(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>) -> Self {
        Curve {
            label: label.into(),
            unit: String::new(),
            x,
            y,
            phase_deg: None,
        }
    }

    /// The same curve with the unit of its ordinates.
    pub fn with_unit(mut self, unit: impl Into<String>) -> Self {
        self.unit = unit.into();
        self
    }
}

/// The curves of a table's [`jounce::study::PlotHint`]: one per y column against the x column,
/// with `label` of the column as the legend and the column's unit; none without a hint.
pub fn curves(t: &Table, label: impl Fn(&Column) -> String) -> Vec<Curve> {
    let Some(h) = &t.plot else { return Vec::new() };
    let x = t.column(&h.x).and_then(Column::reals).unwrap_or_default();
    (h.y.iter().filter_map(|n| t.column(n)))
        .map(|c| Curve::new(label(c), x.clone(), c.reals().unwrap_or_default()).with_unit(&c.unit))
        .collect()
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct PlotSpec {
    /// Title above the panels.
    pub title: String,
    /// x-axis label with its unit, `frequency (Hz)`.
    pub x_label: String,
    /// y-axis quantity. With one unit among the curves this is the axis label (the unit is
    /// appended when the label has none); with several, each panel reads `quantity (unit)`.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// A phase panel under the magnitudes (curves with `phase_deg`).
    pub phase_panel: bool,
}

impl PlotSpec {
    /// Title, axis labels and scales (`log`: x, y); no phase panel.
    pub fn new(title: String, x_label: &str, y_label: &str, log: (bool, bool)) -> Self {
        PlotSpec {
            title,
            x_label: x_label.to_string(),
            y_label: y_label.to_string(),
            log_x: log.0,
            log_y: log.1,
            phase_panel: false,
        }
    }

    /// The scales of a table's plot hint (linear without one).
    pub fn scales(t: &Table) -> (bool, bool) {
        let hint = t.plot.as_ref();
        hint.map_or((false, false), |h| (h.log_x, h.log_y))
    }
}

/// The curve colours (matplotlib's tab10), as 0xRRGGBB.
const PALETTE: [u32; 10] = [
    0x1f77b4, 0xff7f0e, 0x2ca02c, 0xd62728, 0x9467bd, 0x8c564b, 0xe377c2, 0x7f7f7f, 0xbcbd22,
    0x17becf,
];

fn colour(i: usize) -> RGBColor {
    let rgb = PALETTE[i % PALETTE.len()];
    RGBColor((rgb >> 16) as u8, (rgb >> 8) as u8, rgb as u8)
}

/// Most legend entries drawn; the rest are counted.
const MAX_LEGEND: usize = 24;
/// Longest legend text, in characters.
const MAX_LABEL: usize = 44;

/// The panels of a figure: indices of the curves of each distinct unit, in order of appearance.
fn panels(curves: &[Curve]) -> Vec<(String, Vec<usize>)> {
    let mut out: Vec<(String, Vec<usize>)> = Vec::new();
    for (i, c) in curves.iter().enumerate() {
        match out.iter_mut().find(|(u, _)| *u == c.unit) {
            Some((_, v)) => v.push(i),
            None => out.push((c.unit.clone(), vec![i])),
        }
    }
    if out.is_empty() {
        out.push((String::new(), Vec::new()));
    }
    out
}

/// The y label of a panel of unit `unit` (see [`PlotSpec::y_label`]).
fn panel_label(spec: &PlotSpec, unit: &str, several: bool) -> String {
    let base = spec.y_label.trim();
    if unit.is_empty() {
        return base.to_string();
    }
    let quantity = match (several, base.rfind(" (")) {
        (true, Some(i)) if base.ends_with(')') => &base[..i],
        _ => base,
    };
    if !several && base.ends_with(')') {
        base.to_string()
    } else if quantity.is_empty() {
        unit.to_string()
    } else {
        format!("{quantity} ({unit})")
    }
}

fn legend_text(label: &str) -> String {
    if label.chars().count() <= MAX_LABEL {
        label.to_string()
    } else {
        let head: String = label.chars().take(MAX_LABEL - 1).collect();
        format!("{head}…")
    }
}

/// Pixel size of a figure and the width of its legend column.
fn layout(spec: &PlotSpec, curves: &[Curve]) -> ((u32, u32), u32, u32) {
    let n_panels = panels(curves).len() as u32;
    let panel_h = if n_panels == 1 { 560 } else { 380 };
    let phase_h = if spec.phase_panel { 300 } else { 0 };
    let longest = (curves.iter().take(MAX_LEGEND))
        .map(|c| legend_text(&c.label).chars().count())
        .max()
        .unwrap_or(0) as u32;
    let legend_w = if curves.is_empty() {
        0
    } else {
        (longest * 8 + 56).clamp(150, 400)
    };
    let height = 50 + n_panels * panel_h + phase_h;
    ((900 + legend_w, height), legend_w, panel_h)
}

/// The x or y range of some values on a linear axis, padded by 5 %.
fn linear_range(v: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for x in v.filter(|x| x.is_finite()) {
        (lo, hi) = (lo.min(x), hi.max(x));
    }
    if !lo.is_finite() {
        (0.0, 1.0)
    } else if hi == lo {
        let d = if lo == 0.0 { 1.0 } else { 0.1 * lo.abs() };
        (lo - d, hi + d)
    } else {
        let pad = 0.05 * (hi - lo);
        (lo - pad, hi + pad)
    }
}

fn range(v: Vec<f64>, log: bool) -> (f64, f64) {
    if log {
        log_range(&v)
    } else {
        linear_range(v.into_iter())
    }
}

type Err<DB> = DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>;

/// One panel: the curves `which` on axes `(x0, x1)`, `(y0, y1)`.
#[allow(clippy::too_many_arguments)]
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    spec: &PlotSpec,
    curves: &[Curve],
    which: &[usize],
    xr: (f64, f64),
    yr: (f64, f64),
    log_y: bool,
    y_label: &str,
    series: &dyn Fn(&Curve) -> Vec<(f64, f64)>,
) -> Result<(), Err<DB>>
where
    DB::ErrorType: 'static,
{
    let font = ("sans-serif", 16).into_font();
    let xt = ticks(xr, spec.log_x);
    let yt = ticks(yr, log_y);
    let mut b = ChartBuilder::on(area);
    b.margin(12).x_label_area_size(48).y_label_area_size(84);
    let mut chart = b.build_cartesian_2d(
        Axis::new(xr, spec.log_x, xt.clone()),
        Axis::new(yr, log_y, yt.clone()),
    )?;
    chart
        .configure_mesh()
        .x_desc(spec.x_label.as_str())
        .y_desc(y_label)
        .label_style(font.clone())
        .axis_desc_style(font.clone())
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240))
        .x_label_formatter(&|v| tick_label(*v, xt.step))
        .y_label_formatter(&|v| tick_label(*v, yt.step))
        .draw()?;
    for &i in which {
        let style = colour(i).stroke_width(2);
        // A non-finite ordinate is a gap: the line stops there and starts again after it.
        let points = series(&curves[i]);
        for run in points.split(|(_, y)| !y.is_finite()) {
            if !run.is_empty() {
                chart.draw_series(LineSeries::new(run.iter().copied(), style))?;
            }
        }
    }
    Ok(())
}

/// The legend column: a coloured line and the label of each curve, top to bottom.
fn legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    curves: &[Curve],
) -> Result<(), Err<DB>> {
    let font = ("sans-serif", 14).into_font().color(&BLACK);
    let (x, mut y) = (8, 24);
    for (i, c) in curves.iter().enumerate().take(MAX_LEGEND) {
        let style = colour(i).stroke_width(3);
        area.draw(&PathElement::new(vec![(x, y), (x + 26, y)], style))?;
        area.draw(&Text::new(
            legend_text(&c.label),
            (x + 34, y - 8),
            font.clone(),
        ))?;
        y += 22;
    }
    if curves.len() > MAX_LEGEND {
        let more = format!("… {} more", curves.len() - MAX_LEGEND);
        area.draw(&Text::new(more, (x + 34, y - 8), font))?;
    }
    Ok(())
}

fn draw<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    spec: &PlotSpec,
    curves: &[Curve],
) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: Err<DB>| x.to_string();
    let (_, legend_w, panel_h) = layout(spec, curves);
    root.fill(&WHITE).map_err(e)?;
    let body = root
        .titled(&spec.title, ("sans-serif", 20).into_font())
        .map_err(e)?;
    let (w, _) = body.dim_in_pixel();
    let (plots, key) = body.split_horizontally(w - legend_w);
    if legend_w > 0 {
        legend(&key, curves).map_err(e)?;
    }
    let groups = panels(curves);
    let several = groups.len() > 1;
    let ok_x = |x: f64| x.is_finite() && (!spec.log_x || x > 0.0);
    let xr = range(
        curves.iter().flat_map(|c| c.x.iter().copied()).collect(),
        spec.log_x,
    );
    let mut rest = plots;
    for (unit, which) in &groups {
        let (area, below) = rest.split_vertically(panel_h);
        rest = below;
        let ys: Vec<f64> = (which.iter())
            .flat_map(|&i| curves[i].x.iter().zip(&curves[i].y))
            .filter(|(x, _)| ok_x(**x))
            .map(|(_, y)| *y)
            .collect();
        let yr = range(ys, spec.log_y);
        // Points that cannot be drawn (a non-finite value, a value ≤ 0 on a log axis) are gaps.
        let mag = |c: &Curve| -> Vec<(f64, f64)> {
            (c.x.iter().zip(&c.y))
                .map(|(x, y)| match (ok_x(*x), y.is_finite(), spec.log_y) {
                    (true, true, false) => (*x, *y),
                    (true, true, true) if *y > 0.0 => (*x, y.max(yr.0)),
                    _ => (f64::NAN, f64::NAN),
                })
                .collect()
        };
        let label = panel_label(spec, unit, several);
        panel(&area, spec, curves, which, xr, yr, spec.log_y, &label, &mag).map_err(e)?;
    }
    if spec.phase_panel {
        let unwrapped: Vec<Vec<f64>> = curves
            .iter()
            .map(|c| c.phase_deg.as_deref().map(unwrap_deg).unwrap_or_default())
            .collect();
        let pr = linear_range(unwrapped.iter().flatten().copied());
        let with_phase: Vec<usize> = (0..curves.len())
            .filter(|&i| !unwrapped[i].is_empty())
            .collect();
        let ph = |c: &Curve| -> Vec<(f64, f64)> {
            let i = curves.iter().position(|x| std::ptr::eq(x, c)).unwrap_or(0);
            (c.x.iter().zip(&unwrapped[i]))
                .filter(|(x, _)| ok_x(**x))
                .map(|(x, y)| (*x, *y))
                .collect()
        };
        let label = "phase (deg)";
        panel(&rest, spec, curves, &with_phase, xr, pr, false, label, &ph).map_err(e)?;
    }
    root.present().map_err(e)?;
    Ok(())
}

/// Unwrap a phase curve (degrees) so it does not jump by 360°.
fn unwrap_deg(p: &[f64]) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::with_capacity(p.len());
    let mut offset = 0.0;
    for &x in p {
        match out.last().map(|last| x + offset - last) {
            Some(d) if d > 180.0 => offset -= 360.0,
            Some(d) if d < -180.0 => offset += 360.0,
            _ => {}
        }
        out.push(x + offset);
    }
    out
}

/// The plot as an SVG document.
pub fn svg(spec: &PlotSpec, curves: &[Curve]) -> Result<String, String> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, layout(spec, curves).0).into_drawing_area();
        draw(root, spec, curves)?;
    }
    Ok(svg)
}

/// Render the plot as a PNG into the file `path` (created or truncated). Callers that want an
/// atomic write pass a temporary path and rename it.
pub fn png_file(path: &Path, spec: &PlotSpec, curves: &[Curve]) -> Result<(), String> {
    register_font();
    draw(
        BitMapBackend::new(path, layout(spec, curves).0).into_drawing_area(),
        spec,
        curves,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(y: &str) -> PlotSpec {
        PlotSpec::new("t".into(), "frequency (Hz)", y, (true, true))
    }

    #[test]
    fn one_panel_per_unit_with_the_unit_in_its_label() {
        let c = |u: &str| Curve::new("a", vec![1.0], vec![1.0]).with_unit(u);
        let curves = [c("m/m"), c("1/m"), c("m/m")];
        let p = panels(&curves);
        assert_eq!(p.len(), 2);
        assert_eq!(p[0], ("m/m".to_string(), vec![0, 2]));
        assert_eq!(p[1], ("1/m".to_string(), vec![1]));
        assert_eq!(panel_label(&spec("gain"), "1/m", true), "gain (1/m)");
        // A label that carries a unit keeps it when alone, drops it for a per-unit panel.
        assert_eq!(
            panel_label(&spec("PSD (m²/Hz)"), "m²/Hz", false),
            "PSD (m²/Hz)"
        );
        assert_eq!(
            panel_label(&spec("gain (see legend)"), "m/m", true),
            "gain (m/m)"
        );
        assert_eq!(panel_label(&spec("gain"), "m/m", false), "gain (m/m)");
        assert_eq!(panel_label(&spec("gain"), "", false), "gain");
    }

    #[test]
    fn unwrapping_removes_360_degree_jumps() {
        let u = unwrap_deg(&[170.0, -170.0, -150.0, 170.0]);
        assert_eq!(u, vec![170.0, 190.0, 210.0, 170.0]);
    }
}
