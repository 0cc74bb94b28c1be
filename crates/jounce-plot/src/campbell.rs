//! Campbell (waterfall) diagram of an order-tracking result: frequency against speed, each
//! harmonic order a ray (its frequency at each speed) with markers whose area grows with the
//! response amplitude there, the model's modes as dashed horizontal lines labelled with their
//! frequency. Where a ray crosses a mode the markers swell: a resonance crossing.

use std::path::Path;

use plotters::coord::Shift;
use plotters::prelude::*;

use crate::axis::Axis;
use crate::{colour, legend_text, register_font, tick_label, ticks, Err, MAX_LEGEND};

/// One harmonic order against speed.
#[derive(Debug, Clone, PartialEq)]
pub struct Ray {
    /// Legend text (`tire fl ×2`).
    pub label: String,
    /// Frequency at each speed, Hz.
    pub frequency_hz: Vec<f64>,
    /// Response amplitude at each speed (unit [`Campbell::amplitude_label`]).
    pub amplitude: Vec<f64>,
}

/// A mode line.
#[derive(Debug, Clone, PartialEq)]
pub struct ModeMark {
    /// Label drawn beside the line (`wheel.z`).
    pub label: String,
    /// Frequency, Hz.
    pub frequency_hz: f64,
}

/// What a Campbell diagram shows.
#[derive(Debug, Clone, PartialEq)]
pub struct Campbell {
    /// Title.
    pub title: String,
    /// x-axis label with its unit (`speed (km/h)`).
    pub x_label: String,
    /// Abscissae (speeds, in the unit of `x_label`).
    pub x: Vec<f64>,
    /// The orders.
    pub rays: Vec<Ray>,
    /// The modes.
    pub modes: Vec<ModeMark>,
    /// What the marker size shows, with its unit (`|body.z| (m)`).
    pub amplitude_label: String,
}

/// Largest marker radius, px (at the largest amplitude of the figure).
pub const MAX_RADIUS: f64 = 12.0;
/// Figure size without the legend, px.
const PLOT: (u32, u32) = (900, 600);

impl Campbell {
    /// The diagram of an order-tracking result: speeds in km/h, every order's frequency, the
    /// amplitude of output `output` as the marker size, the model's modes labelled with their
    /// dominant DOF.
    pub fn of_excite(r: &jounce::study::excite::ExciteResult, output: usize) -> Campbell {
        let (name, unit) = r
            .orders
            .first()
            .and_then(|t| t.outputs.get(output))
            .map(|o| (o.name.clone(), o.unit.clone()))
            .unwrap_or_default();
        Campbell {
            title: format!("{} — Campbell diagram, {name}", r.model),
            x_label: "speed (km/h)".into(),
            x: r.speed_mps.iter().map(|v| v * 3.6).collect(),
            rays: r
                .orders
                .iter()
                .map(|t| Ray {
                    label: t.label.clone(),
                    frequency_hz: t.frequency_hz.clone(),
                    amplitude: t
                        .outputs
                        .get(output)
                        .map(|o| o.magnitude.clone())
                        .unwrap_or_default(),
                })
                .collect(),
            modes: r
                .modes
                .iter()
                .map(|m| ModeMark {
                    label: m.dominant_dof.clone(),
                    frequency_hz: m.frequency_hz,
                })
                .collect(),
            amplitude_label: format!("|{name}| ({unit})"),
        }
    }

    /// The frequency range drawn: 0 to 5 % above the highest ray or mode (mode lines beyond
    /// every ray by more than half the figure are left out, so a 300 Hz mode does not squash
    /// 10–20 Hz rays).
    pub fn frequency_range(&self) -> (f64, f64) {
        let top_ray = self
            .rays
            .iter()
            .flat_map(|r| r.frequency_hz.iter().copied())
            .filter(|f| f.is_finite())
            .fold(0.0f64, f64::max);
        let top = self
            .modes
            .iter()
            .map(|m| m.frequency_hz)
            .filter(|f| f.is_finite() && (top_ray == 0.0 || *f <= 1.5 * top_ray))
            .fold(top_ray, f64::max);
        (0.0, if top > 0.0 { 1.05 * top } else { 1.0 })
    }

    /// The x range drawn (the speeds, padded by 3 %).
    pub fn x_range(&self) -> (f64, f64) {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for x in self.x.iter().filter(|x| x.is_finite()) {
            (lo, hi) = (lo.min(*x), hi.max(*x));
        }
        if !lo.is_finite() {
            return (0.0, 1.0);
        }
        let pad = if hi > lo { 0.03 * (hi - lo) } else { 1.0 };
        (lo - pad, hi + pad)
    }

    /// The largest amplitude of any ray (the marker scale).
    pub fn max_amplitude(&self) -> f64 {
        self.rays
            .iter()
            .flat_map(|r| r.amplitude.iter().copied())
            .filter(|a| a.is_finite())
            .fold(0.0, f64::max)
    }

    /// Marker radius of an amplitude, px: area proportional to the amplitude, at least 1.5 px.
    pub fn radius(&self, amplitude: f64) -> f64 {
        let max = self.max_amplitude();
        if max > 0.0 && amplitude.is_finite() {
            (MAX_RADIUS * (amplitude.max(0.0) / max).sqrt()).max(1.5)
        } else {
            1.5
        }
    }

    fn legend_width(&self) -> u32 {
        let longest = (self.rays.iter().take(MAX_LEGEND))
            .map(|r| legend_text(&r.label).chars().count())
            .chain([self.amplitude_label.chars().count() + 4])
            .max()
            .unwrap_or(0) as u32;
        (longest * 8 + 56).clamp(180, 420)
    }

    /// Pixel size of the figure.
    pub fn size(&self) -> (u32, u32) {
        (PLOT.0 + self.legend_width(), PLOT.1 + 50)
    }
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &Campbell) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: Err<DB>| x.to_string();
    root.fill(&WHITE).map_err(e)?;
    let body = root
        .titled(&c.title, ("sans-serif", 20).into_font())
        .map_err(e)?;
    let (w, _) = body.dim_in_pixel();
    let (plot, key) = body.split_horizontally(w - c.legend_width());
    let font = ("sans-serif", 16).into_font();
    let (xr, yr) = (c.x_range(), c.frequency_range());
    let (xt, yt) = (ticks(xr, false), ticks(yr, false));
    let mut b = ChartBuilder::on(&plot);
    b.margin(12).x_label_area_size(48).y_label_area_size(84);
    let mut chart = b
        .build_cartesian_2d(
            Axis::new(xr, false, xt.clone()),
            Axis::new(yr, false, yt.clone()),
        )
        .map_err(e)?;
    chart
        .configure_mesh()
        .x_desc(c.x_label.as_str())
        .y_desc("frequency (Hz)")
        .label_style(font.clone())
        .axis_desc_style(font.clone())
        .bold_line_style(RGBColor(215, 215, 215))
        .light_line_style(RGBColor(240, 240, 240))
        .x_label_formatter(&|v| tick_label(*v, xt.step))
        .y_label_formatter(&|v| tick_label(*v, yt.step))
        .draw()
        .map_err(e)?;
    // Modes: dashed grey lines across the plot, labelled at the right end.
    let grey = RGBColor(90, 90, 90);
    // Modes closer than 4 % of the axis share one label (`body.z 1.05, body.roll 0.83 Hz`, at the
    // lowest of them); a label closer than that to the previous one on the left goes to the
    // right, so neighbours never overprint.
    let mut shown: Vec<&ModeMark> = c.modes.iter().filter(|m| m.frequency_hz <= yr.1).collect();
    shown.sort_by(|a, b| a.frequency_hz.total_cmp(&b.frequency_hz));
    let gap = 0.04 * (yr.1 - yr.0);
    let mut groups: Vec<(f64, Vec<&ModeMark>)> = Vec::new();
    for m in &shown {
        match groups.last_mut() {
            Some((f0, g)) if m.frequency_hz - *f0 < gap => g.push(m),
            _ => groups.push((m.frequency_hz, vec![m])),
        }
    }
    for m in &shown {
        let f = m.frequency_hz;
        let n = 60;
        for k in (0..n).step_by(2) {
            let x0 = xr.0 + (xr.1 - xr.0) * k as f64 / n as f64;
            let x1 = xr.0 + (xr.1 - xr.0) * (k + 1) as f64 / n as f64;
            chart
                .draw_series(LineSeries::new([(x0, f), (x1, f)], grey.stroke_width(1)))
                .map_err(e)?;
        }
    }
    let (mut last_left, mut last_right) = (f64::NEG_INFINITY, f64::NEG_INFINITY);
    for (f, g) in &groups {
        let text = g
            .iter()
            .map(|m| format!("{} {:.3}", m.label, m.frequency_hz))
            .collect::<Vec<_>>()
            .join(", ")
            + " Hz";
        let at = if f - last_left >= gap {
            last_left = *f;
            xr.0 + 0.01 * (xr.1 - xr.0)
        } else if f - last_right >= gap {
            last_right = *f;
            xr.0 + 0.55 * (xr.1 - xr.0)
        } else {
            continue;
        };
        chart
            .draw_series([Text::new(
                text,
                (at, *f),
                ("sans-serif", 13).into_font().color(&grey),
            )])
            .map_err(e)?;
    }
    // Rays: a thin line and the amplitude markers.
    for (i, r) in c.rays.iter().enumerate() {
        let col = colour(i);
        let pts: Vec<(f64, f64)> = (c.x.iter().zip(&r.frequency_hz))
            .filter(|(x, f)| x.is_finite() && f.is_finite())
            .map(|(x, f)| (*x, *f))
            .collect();
        chart
            .draw_series(LineSeries::new(pts, col.stroke_width(1)))
            .map_err(e)?;
        let marks = (c.x.iter().zip(&r.frequency_hz).zip(&r.amplitude))
            .filter(|((x, f), _)| x.is_finite() && f.is_finite() && **f <= yr.1)
            .map(|((x, f), a)| {
                Circle::new(
                    (*x, *f),
                    c.radius(*a).round() as i32,
                    col.mix(0.55).filled(),
                )
            });
        chart.draw_series(marks).map_err(e)?;
    }
    // Legend: each order's colour, then the marker scale.
    let lfont = ("sans-serif", 14).into_font().color(&BLACK);
    let (x, mut y) = (8, 24);
    for (i, r) in c.rays.iter().enumerate().take(MAX_LEGEND) {
        key.draw(&Circle::new((x + 8, y), 6, colour(i).filled()))
            .map_err(e)?;
        key.draw(&Text::new(
            legend_text(&r.label),
            (x + 34, y - 8),
            lfont.clone(),
        ))
        .map_err(e)?;
        y += 22;
    }
    if c.rays.len() > MAX_LEGEND {
        let more = format!("… {} more", c.rays.len() - MAX_LEGEND);
        key.draw(&Text::new(more, (x + 34, y - 8), lfont.clone()))
            .map_err(e)?;
        y += 22;
    }
    y += 16;
    key.draw(&Text::new("marker area ∝", (x, y - 8), lfont.clone()))
        .map_err(e)?;
    y += 20;
    key.draw(&Text::new(
        c.amplitude_label.clone(),
        (x, y - 8),
        lfont.clone(),
    ))
    .map_err(e)?;
    y += 26;
    let max = c.max_amplitude();
    key.draw(&Circle::new(
        (x + 14, y),
        MAX_RADIUS as i32,
        BLACK.mix(0.35).filled(),
    ))
    .map_err(e)?;
    key.draw(&Text::new(
        format!("= {}", three_digits(max)),
        (x + 34, y - 8),
        lfont,
    ))
    .map_err(e)?;
    root.present().map_err(e)?;
    Ok(())
}

/// A value to three significant digits (`10.0`, `0.00123`, `1.23e-6`).
fn three_digits(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 || !a.is_finite() {
        return tick_label(v, 0.0);
    }
    if (1e-3..1e5).contains(&a) {
        let d = (2 - a.log10().floor() as i32).max(0) as usize;
        format!("{v:.d$}")
    } else {
        format!("{v:.2e}")
    }
}

/// The Campbell diagram as an SVG document.
pub fn campbell_svg(c: &Campbell) -> Result<String, String> {
    register_font();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, c.size()).into_drawing_area();
        draw(root, c)?;
    }
    Ok(svg)
}

/// Render the Campbell diagram as a PNG into the file `path` (created or truncated).
pub fn campbell_png_file(path: &Path, c: &Campbell) -> Result<(), String> {
    register_font();
    draw(BitMapBackend::new(path, c.size()).into_drawing_area(), c)
}
