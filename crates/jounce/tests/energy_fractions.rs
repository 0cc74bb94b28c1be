//! Modal kinetic-energy fractions of a model with joints (issue 19): the semitrailer's fifth
//! wheel makes the reduced mass matrix non-diagonal, where `φᵢ(Mφ)ᵢ` gave fractions below 0 and
//! above 100 %. They are now taken from each body's own motion: each within 0…1, summing to 1.

use jounce::modal::modes;
use jounce::Model;

const SEMITRAILER: &str = include_str!("../../../examples/semitrailer.toml");

#[test]
fn semitrailer_energy_fractions_are_fractions() {
    let m = Model::from_toml(SEMITRAILER).unwrap();
    assert!(!m.eliminated_dofs().is_empty(), "the example has a joint");
    let n = m.n_dofs();
    for mode in modes(&m).unwrap().modes {
        let e = &mode.energy_fractions;
        let sum: f64 = e.iter().sum();
        assert!(
            (sum - 1.0).abs() < 1e-12,
            "{} Hz: sum {sum}",
            mode.undamped_hz
        );
        for (d, x) in m.dof_names().iter().zip(e) {
            assert!(
                (-1e-12..=1.0 + 1e-12).contains(x),
                "{} Hz: {d} has {x}",
                mode.undamped_hz
            );
        }
        // The bodies' kinetic energies in full coordinates (through the `body.dof` channels,
        // which map the reduced DOFs to each body's motion) add up to φᵀMφ.
        let phi = &mode.shape;
        let mut full = 0.0;
        for b in m.bodies() {
            let motion: Vec<f64> = b
                .dofs
                .iter()
                .map(|d| {
                    let ch = m.channel(&format!("{}.{}", b.name, d)).unwrap();
                    ch.form.q.iter().zip(phi).map(|(a, p)| a * p).sum()
                })
                .collect();
            for (k, d) in b.dofs.iter().enumerate() {
                if d.is_rotation() {
                    for (l, d2) in b.dofs.iter().enumerate() {
                        if d2.is_rotation() {
                            full +=
                                motion[k] * b.inertia[d.index() - 3][d2.index() - 3] * motion[l];
                        }
                    }
                } else {
                    full += b.mass * motion[k] * motion[k];
                }
            }
        }
        let mut reduced = 0.0;
        for i in 0..n {
            for j in 0..n {
                reduced += phi[i] * m.mass()[(i, j)] * phi[j];
            }
        }
        assert!(
            (full - reduced).abs() < 1e-9 * reduced,
            "{} Hz: {full} vs {reduced}",
            mode.undamped_hz
        );
    }
}
