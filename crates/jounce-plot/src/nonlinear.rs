//! Plots of the nonlinear studies' results (stepped-sine sweep, harmonic balance, the Duffing
//! pulse study): the curves and the figure's labels, for every front end to draw with
//! [`crate::svg`] / [`crate::png_file`].

use std::collections::BTreeMap;

use jounce::study::duffing::DuffingResult;
use jounce::study::hb::HbResult;
use jounce::study::sweep_sine::SweepSineResult;

use crate::{Curve, PlotSpec};

/// The plot of a stepped-sine sweep (`sweep-sine --plot`): per output, the up and the down amplitudes against the step
/// frequency, and each jump drawn over its step in a colour of its own.
pub fn sweep_sine(r: &SweepSineResult) -> (PlotSpec, Vec<Curve>) {
    let mut curves = Vec::new();
    for (dir, c) in [("up", &r.up), ("down", &r.down)] {
        let Some(c) = c else { continue };
        for (name, o) in &c.outputs {
            curves.push(
                Curve::new(
                    format!("{name} {dir}"),
                    c.frequency_hz.clone(),
                    o.amplitude.clone(),
                )
                .with_unit(&o.unit),
            );
        }
    }
    let units: BTreeMap<&str, &str> = (r.up.iter().chain(&r.down))
        .flat_map(|c| c.outputs.iter().map(|(n, o)| (n.as_str(), o.unit.as_str())))
        .collect();
    // One jump curve per direction and unit, so each jump is drawn in its channel's panel.
    type Segments = (Vec<f64>, Vec<f64>);
    let mut jumps: BTreeMap<(&str, &str), Segments> = BTreeMap::new();
    for j in &r.jumps {
        let unit = units.get(j.channel.as_str()).copied().unwrap_or("");
        let (x, y) = jumps.entry((j.direction, unit)).or_default();
        x.extend([j.frequency_hz, j.to_hz, f64::NAN]);
        y.extend([j.from_amplitude, j.to_amplitude, f64::NAN]);
    }
    for ((dir, unit), (x, y)) in jumps {
        let sign = if dir == "up" { "↑" } else { "↓" };
        curves.push(Curve::new(format!("jumps {sign} ({dir})"), x, y).with_unit(unit));
    }
    let spec = PlotSpec::new(
        format!("{}: stepped-sine sweep, max |y| per step", r.model),
        "frequency (Hz)",
        "amplitude",
        (false, false),
    );
    (spec, curves)
}

/// The plot of a harmonic-balance branch (`hb --plot`): per output, the amplitude over a period against frequency, the stable and
/// the unstable parts of the branch as two curves (sharing their end points), the folds as short
/// vertical marks.
pub fn hb(r: &HbResult) -> (PlotSpec, Vec<Curve>) {
    let f = &r.frequency_hz;
    let n = f.len();
    let mut curves = Vec::new();
    for (name, o) in &r.outputs {
        let a = &o.amplitude;
        if r.stable.len() != n {
            curves.push(Curve::new(name.clone(), f.clone(), a.clone()).with_unit(&o.unit));
            continue;
        }
        let part = |want: bool| -> Vec<f64> {
            (0..n)
                .map(|i| {
                    let on = r.stable[i] == want || (i > 0 && r.stable[i - 1] == want);
                    if on {
                        a[i]
                    } else {
                        f64::NAN
                    }
                })
                .collect()
        };
        curves.push(Curve::new(format!("{name} stable"), f.clone(), part(true)).with_unit(&o.unit));
        if r.stable.iter().any(|s| !s) {
            curves.push(
                Curve::new(format!("{name} unstable"), f.clone(), part(false)).with_unit(&o.unit),
            );
        }
        // A fold's amplitude: the point nearest its frequency among those where the stability
        // changes (a fold of a forced branch turns it stable ↔ unstable), else among all.
        let turns: Vec<usize> = (1..n).filter(|&i| r.stable[i] != r.stable[i - 1]).collect();
        let (mut x, mut y) = (Vec::new(), Vec::new());
        for fold in &r.folds {
            let near = |i: &usize| (f[*i] - fold.frequency_hz).abs();
            let at = if turns.is_empty() {
                (0..n).min_by(|i, j| near(i).total_cmp(&near(j)))
            } else {
                turns
                    .iter()
                    .copied()
                    .min_by(|i, j| near(i).total_cmp(&near(j)))
            };
            if let Some(i) = at {
                x.extend([fold.frequency_hz, fold.frequency_hz, f64::NAN]);
                y.extend([0.85 * a[i], 1.15 * a[i], f64::NAN]);
            }
        }
        if !x.is_empty() {
            curves.push(Curve::new(format!("{name} folds"), x, y).with_unit(&o.unit));
        }
    }
    let spec = PlotSpec::new(
        format!(
            "{}: harmonic balance, H = {}, max |y| over a period",
            r.model, r.harmonics
        ),
        "frequency (Hz)",
        "amplitude",
        (false, false),
    );
    (spec, curves)
}

/// The plot of the Duffing study (`duffing --plot`): the RK4 solution, the linear pulse response, the perturbation
/// solution and the ultraspherical approximations against time; with `--epsilon-scan`, each λ's
/// difference from RK4 against ε (log scale).
pub fn duffing(r: &DuffingResult) -> (PlotSpec, Vec<Curve>) {
    let p = &r.responses;
    let (spec, curves) = if r.epsilon_scan.is_empty() {
        let t = &p.time;
        let mut curves = vec![
            Curve::new("RK4", t.clone(), p.rk4.clone()).with_unit("m"),
            Curve::new("linear pulse response", t.clone(), p.linear.clone()).with_unit("m"),
            Curve::new("perturbation F + εx₁", t.clone(), p.perturbation.clone()).with_unit("m"),
        ];
        for (l, x) in p.lambdas.iter().zip(&p.approximate) {
            curves.push(
                Curve::new(format!("ultraspherical λ = {l}"), t.clone(), x.clone()).with_unit("m"),
            );
        }
        let spec = PlotSpec::new(
            "Duffing pulse response: RK4 and the ultraspherical approximation".into(),
            "time (s)",
            "x",
            (false, false),
        );
        (spec, curves)
    } else {
        let mut lambdas: Vec<f64> = Vec::new();
        for d in &r.epsilon_scan {
            if !lambdas.contains(&d.lambda) {
                lambdas.push(d.lambda);
            }
        }
        let curves = lambdas
            .iter()
            .map(|&l| {
                let (x, y) = r
                    .epsilon_scan
                    .iter()
                    .filter(|d| d.lambda == l)
                    .map(|d| (d.epsilon, d.relative_max_difference))
                    .unzip();
                Curve::new(format!("λ = {l}"), x, y).with_unit("1")
            })
            .collect();
        let spec = PlotSpec::new(
            "Duffing: max |approximate − RK4| / max |RK4| against ε".into(),
            "ε",
            "relative difference",
            (false, true),
        );
        (spec, curves)
    };
    (spec, curves)
}

#[cfg(test)]
mod tests {
    use jounce::nonlinear::stepped::{DirectionCurve, OutputCurve};
    use jounce::study::sweep_sine::ChannelJump;

    use super::*;

    fn curve(amplitudes: &[(&str, &str, Vec<f64>)], f: Vec<f64>) -> DirectionCurve {
        DirectionCurve {
            periodic: vec![true; f.len()],
            periods_measured: vec![5; f.len()],
            frequency_hz: f,
            outputs: amplitudes
                .iter()
                .map(|(name, unit, a)| {
                    let out = OutputCurve {
                        unit: unit.to_string(),
                        amplitude: a.clone(),
                        harmonic_amplitude: Vec::new(),
                        phase_rad: vec![0.0; a.len()],
                        mean: vec![0.0; a.len()],
                        poincare_spread: vec![0.0; a.len()],
                    };
                    (name.to_string(), out)
                })
                .collect(),
            final_state: Vec::new(),
        }
    }

    fn jump(direction: &'static str, channel: &str, f: (f64, f64), a: (f64, f64)) -> ChannelJump {
        ChannelJump {
            direction,
            frequency_hz: f.0,
            to_hz: f.1,
            channel: channel.into(),
            from_amplitude: a.0,
            to_amplitude: a.1,
        }
    }

    /// A sweep with a channel in m and one in rad: each jump is drawn in its own channel's unit
    /// (so on that channel's panel), one jump curve per direction and unit, each jump a segment
    /// from the step before to the step after, then a gap.
    #[test]
    fn jumps_of_mixed_units_go_to_their_channels_panels() {
        let f = vec![1.0, 1.1, 1.2];
        let up = curve(
            &[
                ("body.z", "m", vec![0.01, 0.03, 0.01]),
                ("body.ry", "rad", vec![0.001, 0.004, 0.002]),
            ],
            f.clone(),
        );
        let down = curve(&[("body.z", "m", vec![0.01, 0.02, 0.01])], f);
        let r = SweepSineResult {
            model: "car".into(),
            up: Some(up),
            down: Some(down),
            jumps: vec![
                jump("up", "body.z", (1.0, 1.1), (0.01, 0.03)),
                jump("up", "body.ry", (1.1, 1.2), (0.004, 0.002)),
                jump("down", "body.z", (1.2, 1.1), (0.01, 0.02)),
            ],
            non_periodic: Vec::new(),
            dwell_s: 50.0,
            dt_s: 1e-3,
        };
        let (spec, curves) = sweep_sine(&r);
        assert_eq!(spec.x_label, "frequency (Hz)");
        let by = |label: &str| {
            curves
                .iter()
                .find(|c| c.label == label)
                .unwrap_or_else(|| panic!("no curve {label}"))
        };
        assert_eq!(by("body.z up").unit, "m");
        assert_eq!(by("body.ry up").unit, "rad");
        assert_eq!(by("body.z down").y, vec![0.01, 0.02, 0.01]);
        let up_m: Vec<_> = curves
            .iter()
            .filter(|c| c.label.starts_with("jumps ↑") && c.unit == "m")
            .collect();
        let up_rad: Vec<_> = curves
            .iter()
            .filter(|c| c.label.starts_with("jumps ↑") && c.unit == "rad")
            .collect();
        assert_eq!((up_m.len(), up_rad.len()), (1, 1));
        assert_eq!(&up_m[0].x[..2], &[1.0, 1.1]);
        assert_eq!(&up_m[0].y[..2], &[0.01, 0.03]);
        assert!(up_m[0].x[2].is_nan() && up_m[0].y.len() == 3);
        assert_eq!(&up_rad[0].y[..2], &[0.004, 0.002]);
        let down_m = curves
            .iter()
            .filter(|c| c.label.starts_with("jumps ↓"))
            .map(|c| c.unit.as_str())
            .collect::<Vec<_>>();
        assert_eq!(down_m, ["m"]);
        // And it draws.
        let svg = crate::svg(&spec, &curves).unwrap();
        assert!(svg.contains("amplitude (rad)") && svg.contains("amplitude (m)"));
    }
}
