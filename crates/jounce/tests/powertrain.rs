//! The powertrain on mounts (seed S2's engine rules), checked against hand-solved models:
//! the mount roll mode below idle firing isolates the firing torque, and the mount's vertical
//! mode near wheel hop absorbs body shake.

use std::f64::consts::PI;

use jounce::excitation::powertrain::Powertrain;
use jounce::frequency::c64;
use jounce::model::{presets, Dof, Model, ModelBuilder};
use jounce::study::excite::ExciteRequest;
use jounce::study::frf::Form;

/// Solve the complex system `a·x = b` by Gaussian elimination with partial pivoting.
fn solve(mut a: Vec<Vec<c64>>, mut b: Vec<c64>) -> Vec<c64> {
    let n = b.len();
    for i in 0..n {
        let p = (i..n)
            .max_by(|&r, &s| a[r][i].norm().total_cmp(&a[s][i].norm()))
            .unwrap();
        a.swap(i, p);
        b.swap(i, p);
        let (pivot, bi) = (a[i].clone(), b[i]);
        for r in i + 1..n {
            let f = a[r][i] / pivot[i];
            for (x, p) in a[r].iter_mut().zip(&pivot).skip(i) {
                *x -= f * p;
            }
            b[r] -= f * bi;
        }
    }
    let mut x = vec![c64::new(0.0, 0.0); n];
    for i in (0..n).rev() {
        let s: c64 = b[i]
            - (i + 1..n)
                .map(|c| a[i][c] * x[c])
                .fold(c64::new(0.0, 0.0), |acc, v| acc + v);
        x[i] = s / a[i][i];
    }
    x
}

fn engine(spec: &str) -> ExciteRequest {
    ExciteRequest {
        sources: vec![spec.parse().unwrap()],
        speed_from: 10.0,
        speed_to: 10.0,
        speeds: 1,
        outputs: vec![
            "powertrain_mount_l.force".into(),
            "powertrain_mount_r.force".into(),
        ],
        ..ExciteRequest::default()
    }
}

/// Transmitted torque `(F_l − F_r)·d` of harmonic `h` at each speed.
fn transmitted(r: &jounce::study::excite::ExciteResult, h: usize, d: f64) -> Vec<c64> {
    let o = &r.orders[h].outputs;
    (0..o[0].re.len())
        .map(|i| (c64::new(o[0].re[i], o[0].im[i]) - c64::new(o[1].re[i], o[1].im[i])) * d)
        .collect()
}

#[test]
fn roll_mount_at_10_hz_passes_a_third_of_the_20_hz_idle_firing_torque() {
    // S2: a four-cylinder four-stroke idling at 600 rpm fires at 20 Hz; a mount roll mode at
    // 10 Hz on a rigid support passes k/(k − J·ω²) = 1/(1 − (20/10)²) = −1/3 of the torque.
    let car = presets::load("quarter-car").unwrap().unwrap();
    let p: Powertrain = "on=ground,mass=150kg,ixx=8kg·m²,froll=10Hz,fz=14Hz,zeta=0"
        .parse()
        .unwrap();
    assert!((p.roll_rate - 8.0 * (20.0 * PI).powi(2)).abs() < 1e-9);
    let m = p.mount(&car).unwrap();
    assert_eq!(m.n_dofs(), car.n_dofs() + 2);
    let r = engine("engine:cylinders=4,rpm=600,torque=50N·m,on=powertrain")
        .run(&m)
        .unwrap();
    assert!((r.orders[0].frequency_hz[0] - 20.0).abs() < 1e-12);
    let t = transmitted(&r, 0, p.lever())[0];
    assert!((t.norm() - 50.0 / 3.0).abs() < 1e-9 * 50.0, "{t}");
    assert!(
        t.im.abs() < 1e-9 * 50.0,
        "undamped: in or out of phase, {t}"
    );
    // The vertical mounts carry no net force under a pure torque.
    let o = &r.orders[0].outputs;
    assert!((o[0].magnitude[0] - o[1].magnitude[0]).abs() < 1e-9 * o[0].magnitude[0]);
    // Below the mount mode the torque is passed nearly fully, amplified near it.
    for (rpm, want) in [(150.0, 1.0 / (1.0 - 0.25)), (270.0, 1.0 / (1.0 - 0.81))] {
        let r = engine(&format!(
            "engine:cylinders=4,rpm={rpm},torque=50N·m,on=powertrain"
        ))
        .run(&m)
        .unwrap();
        let t = transmitted(&r, 0, p.lever())[0];
        assert!((t.norm() / 50.0 - want).abs() < 1e-9, "{rpm}: {t}");
    }
}

#[test]
fn transmitted_torque_on_a_free_body_equals_the_two_dof_closed_form() {
    // A body (z, roll) on two springs and dampers at y = ±0.6 m; the powertrain on it; the
    // firing torque on the powertrain with its reaction on the body. Roll decouples from z by
    // symmetry: the 2-DOF roll system
    //   Jp·θp'' + cr·(θp' − θb') + kr·(θp − θb) = T
    //   Jb·θb'' + cb·θb' + kb·θb − cr·(θp' − θb') − kr·(θp − θb) = −T
    // with kb = 2·k·0.6², cb = 2·c·0.6², and the transmitted torque (kr + iω·cr)·(θp − θb).
    let (ms, jb, k, c, y) = (400.0, 60.0, 40e3, 1500.0, 0.6);
    let host = ModelBuilder::new("host")
        .body("body", ms)
        .dofs([Dof::Z, Dof::Roll])
        .ixx(jb)
        .point("l", [0.0, y, 0.0])
        .point("r", [0.0, -y, 0.0])
        .ground_point("gl", [0.0, y, 0.0])
        .ground_point("gr", [0.0, -y, 0.0])
        .spring_damper("sl", "ground.gl", "body.l", k, c)
        .spring_damper("sr", "ground.gr", "body.r", k, c)
        .build()
        .unwrap();
    let p: Powertrain = "on=body,mass=120kg,ixx=6kg·m²,froll=9Hz,fz=13Hz,zeta=0.12,split=no"
        .parse()
        .unwrap();
    let m = p.mount(&host).unwrap();
    let mut req = engine(
        "engine:cylinders=4,rpm=300..3000,torque=50N·m,harmonics=1..2,on=powertrain,reaction=body",
    );
    req.speeds = 28;
    req.speed_to = 20.0;
    let r = req.run(&m).unwrap();
    let d = p.lever();
    let (kr, cr) = (p.roll_rate, p.vertical_damping * d * d);
    let (kb, cb) = (2.0 * k * y * y, 2.0 * c * y * y);
    for (h, order) in r.orders.iter().enumerate() {
        let t = transmitted(&r, h, d);
        let amp = 50.0 * 0.5f64.powi(h as i32);
        for (i, f) in order.frequency_hz.iter().enumerate() {
            let w = 2.0 * PI * f;
            let z = |kk: f64, cc: f64| c64::new(kk, w * cc);
            let a = vec![
                vec![z(kr, cr) - w * w * p.ixx, -z(kr, cr)],
                vec![-z(kr, cr), z(kr + kb, cr + cb) - w * w * jb],
            ];
            let th = solve(a, vec![c64::new(amp, 0.0), c64::new(-amp, 0.0)]);
            let want = z(kr, cr) * (th[0] - th[1]);
            assert!(
                (t[i].norm() - want.norm()).abs() < 1e-9 * want.norm(),
                "order {h}, {f} Hz: {} vs {}",
                t[i].norm(),
                want.norm()
            );
        }
    }
}

/// The shake example (`examples/shake-car.toml`): wheel, the front of the body and the cabin
/// joined by a bending spring.
fn shake_car() -> Model {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/shake-car.toml"
    ))
    .unwrap();
    Model::from_toml(&text).unwrap()
}

/// Hand-written M, C, K of the shake car (DOFs wheel, front, cabin[, powertrain]) and the
/// cabin acceleration under a 100 N force at the wheel.
fn hand_cabin_acceleration(f: f64, mounted: Option<(f64, f64, f64)>) -> f64 {
    let (mu, kt, ks, cs) = (45.45, 176e3, 22e3, 1897.27);
    let (m1, m2, kb, cb) = (150.0, 304.5, 480e3, 400.0);
    let n = if mounted.is_some() { 4 } else { 3 };
    let w = 2.0 * PI * f;
    let mut a = vec![vec![c64::new(0.0, 0.0); n]; n];
    let mut link = |i: usize, j: Option<usize>, k: f64, c: f64| {
        let z = c64::new(k, w * c);
        a[i][i] += z;
        if let Some(j) = j {
            a[j][j] += z;
            a[i][j] -= z;
            a[j][i] -= z;
        }
    };
    link(0, None, kt, 0.0);
    link(0, Some(1), ks, cs);
    link(1, Some(2), kb, cb);
    let mut masses = vec![mu, m1, m2];
    if let Some((mp, kp, cp)) = mounted {
        link(1, Some(3), kp, cp);
        masses[1] -= mp;
        masses.push(mp);
    }
    for (i, m) in masses.iter().enumerate() {
        a[i][i] -= c64::new(w * w * m, 0.0);
    }
    let mut b = vec![c64::new(0.0, 0.0); n];
    b[0] = c64::new(100.0, 0.0);
    (w * w) * solve(a, b)[2].norm()
}

#[test]
fn powertrain_mounted_near_wheel_hop_absorbs_body_shake() {
    // S2: the powertrain's vertical mount resonance near front wheel hop damps the vertical
    // shake excited by the wheels. The shake car: its cabin on a bending spring to the front,
    // whose shake mode couples with wheel hop near 10.8 Hz. Rigid: the 65 kg powertrain is
    // part of the front's 150 kg; mounted: the same 65 kg on mounts at 10 Hz, ζ 0.15.
    let rigid = shake_car();
    let p: Powertrain = "on=front,mass=65kg,ixx=0,fz=10Hz,zeta=0.15"
        .parse()
        .unwrap();
    let mounted = p.mount(&rigid).unwrap();
    assert_eq!(mounted.n_dofs(), 4);
    let radius = 0.3;
    let (f0, f1, n) = (4.0, 20.0, 801);
    let req = ExciteRequest {
        sources: vec!["tire:corner=wheel,orders=1,radial=100N,radius=0.3m"
            .parse()
            .unwrap()],
        speed_from: 2.0 * PI * radius * f0,
        speed_to: 2.0 * PI * radius * f1,
        speeds: n,
        outputs: vec!["cabin.z".into()],
        form: Form::Acceleration,
        ..ExciteRequest::default()
    };
    let peak = |m: &Model, hand: Option<(f64, f64, f64)>| -> (f64, f64) {
        let r = req.run(m).unwrap();
        let o = &r.orders[0];
        let mut best = (0.0, 0.0);
        for (i, f) in o.frequency_hz.iter().enumerate() {
            let a = o.outputs[0].magnitude[i];
            let want = hand_cabin_acceleration(*f, hand);
            assert!((a - want).abs() < 1e-8 * want, "{f} Hz: {a} vs {want}");
            if a > best.0 {
                best = (a, *f);
            }
        }
        best
    };
    let kp = 65.0 * (2.0 * PI * 10.0f64).powi(2);
    let cp = 2.0 * 0.15 * (kp * 65.0f64).sqrt();
    assert!((p.vertical_rate - kp).abs() < 1e-9 * kp);
    assert!((p.vertical_damping - cp).abs() < 1e-9 * cp);
    let (a_rigid, f_rigid) = peak(&rigid, None);
    let (a_mounted, f_mounted) = peak(&mounted, Some((65.0, kp, cp)));
    // Hand values (the same M, C, K scanned at 0.02 Hz): rigid peak 3.40 m/s² at 10.79 Hz,
    // mounted 0.565 m/s² at 8.70 Hz: the shake peak falls by 83 %.
    assert!((f_rigid - 10.78).abs() < 0.03, "{f_rigid}");
    assert!((a_rigid - 3.397).abs() < 0.01, "{a_rigid}");
    assert!((f_mounted - 8.70).abs() < 0.03, "{f_mounted}");
    assert!((a_mounted - 0.565).abs() < 0.005, "{a_mounted}");
    assert!(a_mounted / a_rigid < 0.2);
}

#[test]
fn powertrain_spec_errors_name_the_key() {
    for (spec, field) in [
        ("mass=65kg", "powertrain.on"),
        ("on=body", "powertrain.mass"),
        ("on=body,mass=-1kg", "powertrain.mass"),
        ("on=body,mass=65kg,fz=10Hz,kz=1e5", "powertrain.kz"),
        ("on=body,mass=65kg,zeta=x", "powertrain.zeta"),
        ("on=body,mass=65kg,at=1/2", "powertrain.at"),
        ("on=body,mass=65kg,foo=1", "powertrain.foo"),
        ("on=body,mass=65kg,split=maybe", "powertrain.split"),
    ] {
        let e = spec.parse::<Powertrain>().unwrap_err();
        assert_eq!(e.field, field, "{spec}: {e:?}");
    }
    let car = presets::load("quarter-car").unwrap().unwrap();
    let e = "on=chassis,mass=65kg"
        .parse::<Powertrain>()
        .unwrap()
        .mount(&car)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("powertrain.on") && e.contains("no body `chassis`"),
        "{e}"
    );
    let e = "on=body,mass=600kg"
        .parse::<Powertrain>()
        .unwrap()
        .mount(&car)
        .unwrap_err()
        .to_string();
    assert!(e.contains("powertrain.mass"), "{e}");
    // The reaction must be another body with the rotation.
    let e = "engine:cylinders=4,rpm=600,on=powertrain,reaction=body"
        .parse::<jounce::excitation::Source>()
        .unwrap();
    let m = "on=body,mass=65kg"
        .parse::<Powertrain>()
        .unwrap()
        .mount(&car)
        .unwrap();
    let err = engine_err(&m, e);
    assert!(err.contains("source.reaction"), "{err}");
}

fn engine_err(m: &Model, s: jounce::excitation::Source) -> String {
    ExciteRequest {
        sources: vec![s],
        speeds: 1,
        ..ExciteRequest::default()
    }
    .run(m)
    .unwrap_err()
    .to_string()
}
