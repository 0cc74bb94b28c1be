//! Picture test of the Campbell diagram: size, the rays drawn in their colours with markers that
//! swell where the amplitude peaks, the mode lines, labelled axes with units. The PNG is left in
//! the target folder (`CARGO_TARGET_TMPDIR/pictures/campbell.png`) to look at.

use std::f64::consts::PI;
use std::path::PathBuf;

use jounce_plot::{campbell_png_file, campbell_svg, Campbell, ModeMark, Ray};

const BLUE: [u8; 3] = [0x1f, 0x77, 0xb4];
const ORANGE: [u8; 3] = [0xff, 0x7f, 0x0e];

fn diagram() -> Campbell {
    // Orders 1 and 2 of a wheel on a 0.3 m radius, 10…160 km/h; amplitude a resonance at the
    // 10.5 Hz wheel hop (first order crosses it at 2π·0.3·10.5·3.6 = 71.3 km/h).
    let x: Vec<f64> = (0..=150).map(|i| 10.0 + i as f64).collect();
    let ray = |k: f64| {
        let f: Vec<f64> = x.iter().map(|v| k * v / 3.6 / (2.0 * PI * 0.3)).collect();
        let a = f
            .iter()
            .map(|f| {
                let r = f / 10.5;
                1.0 / ((1.0 - r * r).powi(2) + (0.1 * r).powi(2)).sqrt()
            })
            .collect();
        (f, a)
    };
    let (f1, a1) = ray(1.0);
    let (f2, a2) = ray(2.0);
    Campbell {
        title: "Campbell test".into(),
        x_label: "speed (km/h)".into(),
        x,
        rays: vec![
            Ray {
                label: "tire ×1".into(),
                frequency_hz: f1,
                amplitude: a1,
            },
            Ray {
                label: "tire ×2".into(),
                frequency_hz: f2,
                amplitude: a2,
            },
        ],
        modes: vec![
            ModeMark {
                label: "body.z".into(),
                frequency_hz: 1.1,
            },
            ModeMark {
                label: "wheel.z".into(),
                frequency_hz: 10.5,
            },
        ],
        amplitude_label: "|wheel.z| (m)".into(),
    }
}

fn texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let start = t.find('>')? + 1;
            let end = t.find("</text>")?;
            Some(t[start..end].to_string())
        })
        .collect()
}

#[test]
fn campbell_diagram_draws_rays_markers_modes_and_labels() {
    let c = diagram();
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("pictures");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("campbell.png");
    campbell_png_file(&path, &c).unwrap();
    let decoder = png::Decoder::new(std::fs::File::open(&path).unwrap());
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!((info.width, info.height), c.size());
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let (w, h) = (info.width, info.height);
    let px = |x: u32, y: u32| {
        let i = 3 * (y * w + x) as usize;
        [buf[i], buf[i + 1], buf[i + 2]]
    };
    let near =
        |p: [u8; 3], c: [u8; 3], tol: i32| (0..3).all(|k| (p[k] as i32 - c[k] as i32).abs() <= tol);
    let count = |c: [u8; 3], x0: u32, x1: u32, tol: i32| {
        (0..h)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| near(px(x, y), c, tol))
            .count()
    };
    // Pixels of a colour laid over white at 40…100 % (single and overlapping markers).
    let tinted = |c: [u8; 3], x0: u32, x1: u32| {
        let shades: Vec<[u8; 3]> = (8..=20)
            .map(|k| {
                let t = k as f64 / 20.0;
                c.map(|v| (t * v as f64 + (1.0 - t) * 255.0).round() as u8)
            })
            .collect();
        (0..h)
            .flat_map(|y| (x0..x1).map(move |x| (x, y)))
            .filter(|&(x, y)| shades.iter().any(|s| near(px(x, y), *s, 12)))
            .count()
    };
    // Plot area: 12 px margin and the 84 px y-label area on the left, 12 px margin on the
    // right of the 900 px plot column; x range 10…160 km/h padded by 3 %.
    let (xr0, xr1) = c.x_range();
    let col = |v: f64| (96.0 + (v - xr0) / (xr1 - xr0) * (900.0 - 12.0 - 96.0)) as u32;
    // Order 1 crosses wheel hop at 71.3 km/h, order 2 at 35.6 km/h: the markers are large
    // there and small at 150 km/h.
    for (colour, crossing) in [(BLUE, 71.3), (ORANGE, 35.6)] {
        let at = tinted(colour, col(crossing) - 15, col(crossing) + 15);
        let far = tinted(colour, col(135.0) - 15, col(135.0) + 15);
        assert!(at > 600, "{colour:?}: {at} marker pixels at the crossing");
        assert!(
            at > 4 * far.max(1),
            "{colour:?}: {at} at the crossing, {far} at 135 km/h"
        );
    }
    // The rays' lines in their full colours, across the plot.
    for colour in [BLUE, ORANGE] {
        assert!(count(colour, col(15.0), col(155.0), 12) > 100, "{colour:?}");
    }
    // The mode lines (dashed grey).
    assert!(count([90, 90, 90], col(20.0), col(150.0), 10) > 200);
    // Nothing drawn in the legend's colours outside the figure.
    assert!(px(w - 1, h - 1) == [255, 255, 255]);
    // Labels.
    let svg = campbell_svg(&c).unwrap();
    let t = texts(&svg);
    for want in [
        "speed (km/h)",
        "frequency (Hz)",
        "tire ×1",
        "tire ×2",
        "wheel.z 10.500 Hz",
        "body.z 1.100 Hz",
        "|wheel.z| (m)",
    ] {
        assert!(t.iter().any(|s| s.contains(want)), "no `{want}` in {t:?}");
    }
    // The frequency axis reaches past the second order's top (2 × 160 km/h → 47.2 Hz).
    let (_, top) = c.frequency_range();
    assert!((top - 1.05 * 2.0 * 160.0 / 3.6 / (2.0 * PI * 0.3)).abs() < 1e-9);
}

#[test]
fn marker_area_is_proportional_to_amplitude() {
    let c = diagram();
    let max = c.max_amplitude();
    assert!((c.radius(max) - jounce_plot::MAX_RADIUS).abs() < 1e-12);
    let r = c.radius(0.25 * max);
    assert!((r - 0.5 * jounce_plot::MAX_RADIUS).abs() < 1e-12);
    assert_eq!(c.radius(0.0), 1.5);
    assert_eq!(c.radius(f64::NAN), 1.5);
}

/// Modes closer than 4 % of the frequency axis share one label instead of overprinting.
#[test]
fn close_modes_share_a_label() {
    let mut c = diagram();
    c.modes.push(ModeMark {
        label: "body.pitch".into(),
        frequency_hz: 1.3,
    });
    let t = texts(&campbell_svg(&c).unwrap());
    assert!(
        t.iter()
            .any(|s| s.contains("body.z 1.100, body.pitch 1.300 Hz")),
        "{t:?}"
    );
    assert!(!t.iter().any(|s| s.starts_with("body.pitch")), "{t:?}");
    assert!(t.iter().any(|s| s.contains("wheel.z 10.500 Hz")), "{t:?}");
}
