//! Picture tests: every kind of figure rendered to PNG and SVG and checked as a picture — its
//! size, a plot area that is not blank, each curve drawn in its colour where the data are (and
//! not under the legend), tick labels and axis labels present. The PNGs are left in the target
//! folder (`CARGO_TARGET_TMPDIR/pictures/`) to look at.

use std::path::PathBuf;

use jounce_plot::{png_file, svg, Curve, PlotSpec};

struct Picture {
    width: u32,
    height: u32,
    rgb: Vec<u8>,
}

impl Picture {
    fn pixel(&self, x: u32, y: u32) -> [u8; 3] {
        let i = 3 * (y * self.width + x) as usize;
        [self.rgb[i], self.rgb[i + 1], self.rgb[i + 2]]
    }

    /// Pixels within `tol` of `colour` in the columns `x0..x1`.
    fn count(&self, colour: [u8; 3], x0: u32, x1: u32, tol: i32) -> usize {
        let near = |p: [u8; 3]| (0..3).all(|k| (p[k] as i32 - colour[k] as i32).abs() <= tol);
        (0..self.height)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| near(self.pixel(x, y)))
            .count()
    }
}

fn render(name: &str, spec: &PlotSpec, curves: &[Curve]) -> (Picture, String) {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pictures");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(format!("{name}.png"));
    png_file(&path, spec, curves).unwrap();
    let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{name}");
    buf.truncate(info.buffer_size());
    let pic = Picture {
        width: info.width,
        height: info.height,
        rgb: buf,
    };
    (pic, svg(spec, curves).unwrap())
}

const BLUE: [u8; 3] = [0x1f, 0x77, 0xb4];
const ORANGE: [u8; 3] = [0xff, 0x7f, 0x0e];
const GREEN: [u8; 3] = [0x2c, 0xa0, 0x2c];

fn geomspace(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| a * (b / a).powf(i as f64 / (n - 1) as f64))
        .collect()
}

/// |H| of a 1-DOF base-excited oscillator (fn = 1.2 Hz, ζ = 0.25) and its phase in degrees.
fn transmissibility(f: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let (fnat, z) = (1.2, 0.25);
    f.iter()
        .map(|&f| {
            let r = f / fnat;
            let (re, im) = (1.0 - r * r, 2.0 * z * r);
            let num = (1.0 + im * im).sqrt();
            let mag = num / (re * re + im * im).sqrt();
            let ph = im.atan2(1.0) - im.atan2(re);
            (mag, ph.to_degrees())
        })
        .unzip()
}

/// The contents of the SVG's text elements.
fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = &t[t.find('>')? + 1..];
            Some(body[..body.find("</text>")?].trim().to_string())
        })
        .collect()
}

/// Width of the legend column for these curves (the layout rule: 8 px a character + 56, in
/// 150…400).
fn legend_width(curves: &[Curve]) -> u32 {
    let longest = curves
        .iter()
        .map(|c| c.label.chars().count())
        .max()
        .unwrap() as u32;
    (longest * 8 + 56).clamp(150, 400)
}

fn has(t: &[String], want: &str) -> bool {
    t.iter().any(|x| x == want)
}

#[test]
fn frequency_response_with_two_units_and_phase() {
    let f = geomspace(0.1, 30.0, 400);
    let (mag, ph) = transmissibility(&f);
    let travel: Vec<f64> = f.iter().zip(&mag).map(|(f, m)| m * f / 1.2).collect();
    let load: Vec<f64> = mag.iter().map(|m| 2e4 * m).collect();
    let mut curves = vec![
        Curve::new("isolation", f.clone(), mag).with_unit("m/m"),
        Curve::new("travel", f.clone(), travel).with_unit("m/m"),
        Curve::new("tire load", f.clone(), load).with_unit("N/m"),
    ];
    for c in &mut curves {
        c.phase_deg = Some(ph.clone());
    }
    let mut spec = PlotSpec::new("ride gains".into(), "frequency (Hz)", "gain", (true, true));
    spec.phase_panel = true;
    let (pic, svg) = render("frf_units_phase", &spec, &curves);
    let lw = legend_width(&curves);
    assert_eq!(pic.width, 900 + lw);
    // Two magnitude panels of 380 px and a phase panel of 300 under a 50 px title.
    assert_eq!(pic.height, 50 + 2 * 380 + 300);
    let plot_right = pic.width - lw;
    for (colour, what) in [
        (BLUE, "isolation"),
        (ORANGE, "travel"),
        (GREEN, "tire load"),
    ] {
        let in_plot = pic.count(colour, 0, plot_right, 40);
        let in_legend = pic.count(colour, plot_right, pic.width, 40);
        assert!(in_plot > 500, "{what}: {in_plot} px in the panels");
        // The legend holds only the 26 × 3 px swatch: no data under it.
        assert!(
            in_legend > 20 && in_legend < 200,
            "{what}: {in_legend} px in the legend"
        );
    }
    let t = texts(&svg);
    for want in [
        "gain (m/m)",
        "gain (N/m)",
        "phase (deg)",
        "frequency (Hz)",
        "0.1",
        "1",
        "10",
        "isolation",
        "tire load",
        "ride gains",
    ] {
        assert!(has(&t, want), "no text `{want}` in {t:?}");
    }
    assert!(!t.iter().any(|x| x.contains("see legend")), "{t:?}");
}

#[test]
fn time_history_on_linear_axes() {
    let t: Vec<f64> = (0..=600).map(|i| i as f64 * 0.01).collect();
    let y = |z: f64| -> Vec<f64> {
        let wd = 2.0 * std::f64::consts::PI * 1.2 * (1.0 - z * z).sqrt();
        (t.iter())
            .map(|t| 0.1 * (1.0 - (-z * 7.54 * t).exp() * (wd * t).cos()))
            .collect()
    };
    let curves = [
        Curve::new("ζ = 0.1", t.clone(), y(0.1)).with_unit("m"),
        Curve::new("ζ = 0.5", t.clone(), y(0.5)).with_unit("m"),
    ];
    let spec = PlotSpec::new("step".into(), "time (s)", "body.z", (false, false));
    let (pic, svg) = render("time_linear", &spec, &curves);
    assert_eq!(pic.height, 50 + 560);
    let plot_right = pic.width - legend_width(&curves);
    assert!(pic.count(BLUE, 0, plot_right, 40) > 500);
    assert!(pic.count(ORANGE, 0, plot_right, 40) > 500);
    let t = texts(&svg);
    for want in ["body.z (m)", "time (s)", "0", "2", "4", "6", "0.1"] {
        assert!(has(&t, want), "no text `{want}` in {t:?}");
    }
}

#[test]
fn speed_sweep_with_a_zero_speed_point_keeps_its_decades() {
    let v: Vec<f64> = (0..=200).map(|i| i as f64).collect();
    let mut a: Vec<f64> = (v.iter())
        .map(|v| 17.6 * (-(v - 35.0).powi(2) / 300.0).exp() + 0.8)
        .collect();
    a[0] = 4.8e-16;
    let curves = [Curve::new("seat acceleration", v, a).with_unit("m/s²")];
    let spec = PlotSpec::new("sweep".into(), "speed (km/h)", "amplitude", (false, true));
    let (_, svg) = render("sweep_semilog", &spec, &curves);
    let t = texts(&svg);
    assert!(has(&t, "10"), "no tick above 1 in {t:?}");
    assert!(has(&t, "1"), "{t:?}");
    // The axis spans the data, not the 1e-16 point (no tick at or below 1e-9).
    assert!(
        !t.iter()
            .any(|x| x.ends_with("e-9") || x.ends_with("e-12") || x.ends_with("e-15")),
        "{t:?}"
    );
    assert!(has(&t, "amplitude (m/s²)"), "{t:?}");
}

#[test]
fn tiny_values_on_a_log_axis_are_labelled_not_zero() {
    let f = geomspace(0.5, 50.0, 200);
    let psd: Vec<f64> = f.iter().map(|f| 1e-7 * f.powi(-2)).collect();
    let curves = [Curve::new("road", f, psd).with_unit("m²/Hz")];
    let spec = PlotSpec::new("psd".into(), "frequency (Hz)", "PSD", (true, true));
    let (pic, svg) = render("psd_tiny", &spec, &curves);
    let plot_right = pic.width - legend_width(&curves);
    assert!(pic.count(BLUE, 0, plot_right, 40) > 300);
    let t = texts(&svg);
    for want in ["100e-9", "1e-9", "100e-12"] {
        assert!(has(&t, want), "no tick `{want}` in {t:?}");
    }
    assert!(!has(&t, "0"), "a log axis labelled 0: {t:?}");
}

#[test]
fn an_empty_figure_still_renders_with_axes() {
    let spec = PlotSpec::new("nothing".into(), "x (m)", "y (m)", (false, false));
    let (pic, svg) = render("empty", &spec, &[]);
    assert_eq!((pic.width, pic.height), (900, 610));
    assert!(has(&texts(&svg), "x (m)"));
}

/// A non-finite ordinate (or abscissa) is a gap: the line stops there and starts again, so a
/// curve with two gaps is drawn as three lines and no line joins the points around a gap.
#[test]
fn a_non_finite_value_breaks_the_line() {
    let spec = PlotSpec::new("gaps".into(), "x (s)", "y", (false, false));
    let lines = |y: Vec<f64>| {
        let x = (0..y.len()).map(|i| i as f64).collect();
        let s = svg(&spec, &[Curve::new("c", x, y).with_unit("m")]).unwrap();
        s.matches("<polyline").count()
    };
    let whole = lines(vec![0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0]);
    let gapped = lines(vec![0.0, 1.0, f64::NAN, 1.0, 0.0, f64::INFINITY, 2.0]);
    assert_eq!(
        gapped,
        whole + 2,
        "{whole} lines whole, {gapped} with two gaps"
    );
    let mut x: Vec<f64> = (0..7).map(|i| i as f64).collect();
    x[3] = f64::NAN;
    let s = svg(
        &spec,
        &[Curve::new("c", x, vec![0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0]).with_unit("m")],
    )
    .unwrap();
    assert_eq!(s.matches("<polyline").count(), whole + 1);
}
