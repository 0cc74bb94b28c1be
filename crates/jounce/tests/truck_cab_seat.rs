//! The suspended cab and seat example (`examples/truck-cab-seat.toml`, issue 19): its undamped
//! modes against the generalised eigenproblem `K φ = ω² M φ` of the 8×8 M and K written out here
//! by hand from the file's numbers (vertical springs between points: deflection gradient `+1`
//! on the lower body's z and `−(x − x_cg)` on its pitch, the opposite on the upper body's),
//! solved with faer's symmetric eigensolver on `M^{-1/2} K M^{-1/2}` — not on the assembled
//! model.

use std::f64::consts::PI;

use faer::{Mat, Side};
use jounce::Model;

const TRUCK: &str = include_str!("../../../examples/truck-cab-seat.toml");

// DOF order of the file: axle_f.z, axle_r.z, frame.z, frame.pitch, cab.z, cab.pitch, seat.z,
// driver.z.
const AF: usize = 0;
const AR: usize = 1;
const FZ: usize = 2;
const FP: usize = 3;
const CZ: usize = 4;
const CP: usize = 5;
const SZ: usize = 6;
const DZ: usize = 7;

/// Gradient of the vertical motion of a point at `x` on a body with heave `z` and pitch `p`
/// DOFs and its CG at `xcg`: `u_z = z − (x − x_cg)·θ` (positive pitch lowers the nose).
fn point(g: &mut [f64; 8], z: usize, p: Option<usize>, x: f64, xcg: f64, sign: f64) {
    g[z] += sign;
    if let Some(p) = p {
        g[p] -= sign * (x - xcg);
    }
}

#[test]
fn truck_cab_seat_modes_equal_the_hand_written_eigenproblem() {
    let m = Model::from_toml(TRUCK).unwrap_or_else(|e| panic!("{}", e.render("truck", TRUCK)));
    assert_eq!(
        m.dof_names(),
        [
            "axle_f.z",
            "axle_r.z",
            "frame.z",
            "frame.pitch",
            "cab.z",
            "cab.pitch",
            "seat.z",
            "driver.z"
        ]
    );
    let mass = [600.0, 1000.0, 6000.0, 40000.0, 1200.0, 1500.0, 30.0, 75.0];
    let (xf, xc) = (-2.5, -0.2);
    let mut k = [[0.0f64; 8]; 8];
    let mut add = |rate: f64, g: [f64; 8]| {
        for i in 0..8 {
            for j in 0..8 {
                k[i][j] += rate * g[i] * g[j];
            }
        }
    };
    // Tyres (road → axle).
    for (axle, rate) in [(AF, 2000e3), (AR, 4000e3)] {
        let mut g = [0.0; 8];
        g[axle] = -1.0;
        add(rate, g);
    }
    // Leaf springs: axle → frame point.
    for (axle, x, rate) in [(AF, 0.0, 600e3), (AR, -4.5, 1200e3)] {
        let mut g = [0.0; 8];
        g[axle] = 1.0;
        point(&mut g, FZ, Some(FP), x, xf, -1.0);
        add(rate, g);
    }
    // Cab mounts (two front, two rear): frame point → cab point at the same x.
    for (x, rate) in [(0.4, 150e3), (0.4, 150e3), (-1.0, 60e3), (-1.0, 60e3)] {
        let mut g = [0.0; 8];
        point(&mut g, FZ, Some(FP), x, xf, 1.0);
        point(&mut g, CZ, Some(CP), x, xc, -1.0);
        add(rate, g);
    }
    // Seat suspension: cab floor at x = −0.5 → seat; cushion: seat → driver.
    let mut g = [0.0; 8];
    point(&mut g, CZ, Some(CP), -0.5, xc, 1.0);
    g[SZ] = -1.0;
    add(12e3, g);
    let mut g = [0.0; 8];
    g[SZ] = 1.0;
    g[DZ] = -1.0;
    add(60e3, g);
    // The assembled K and M equal the hand-written ones (a check of the reading, not the answer).
    for i in 0..8 {
        assert!((m.mass()[(i, i)] - mass[i]).abs() < 1e-9 * mass[i]);
        for j in 0..8 {
            let scale = k[i][i].abs().max(k[j][j].abs());
            assert!(
                (m.stiffness()[(i, j)] - k[i][j]).abs() < 1e-9 * scale,
                "K[{i}][{j}] {} vs {}",
                m.stiffness()[(i, j)],
                k[i][j]
            );
        }
    }
    // ω² from the symmetric problem M^{-1/2} K M^{-1/2}.
    let a = Mat::<f64>::from_fn(8, 8, |i, j| k[i][j] / (mass[i] * mass[j]).sqrt());
    let w2 = a.self_adjoint_eigenvalues(Side::Lower).unwrap();
    let mut want: Vec<f64> = w2.iter().map(|x| x.sqrt() / (2.0 * PI)).collect();
    want.sort_by(f64::total_cmp);
    let modes = jounce::modal::modes(&m).unwrap();
    let mut got: Vec<f64> = modes.modes.iter().map(|md| md.undamped_hz).collect();
    got.sort_by(f64::total_cmp);
    assert_eq!(got.len(), 8);
    for (g, w) in got.iter().zip(&want) {
        assert!((g - w).abs() < 1e-6 * w, "{g} Hz vs {w} Hz (all: {want:?})");
    }
}
