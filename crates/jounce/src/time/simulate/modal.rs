//! The blocked modal path of the exact method: outputs linear in the state computed from the
//! recorded modal states by one matrix product per block.

use super::super::integrators::{Exact, SimError, Stats};
use super::super::system::System;
use super::{recorded, SimResult, SimSpec};

/// Recorded samples per block of the modal fast path (fewer when each sample spans many steps:
/// a block holds at most `MODAL_STEPS` steps of inputs, unless one sample needs more).
const MODAL_BLOCK: usize = 512;
const MODAL_STEPS: usize = 1 << 16;

/// The exact method in real modal coordinates ([`ModalForm`](crate::time::modal_exact::ModalForm))
/// for outputs linear in the state: the inputs of a block of steps are sampled first, the
/// block-diagonal recurrence runs over them, and the recorded modal states become the outputs
/// by one product with `C·T`. Same results as the dense step to rounding (tested).
#[allow(clippy::too_many_arguments)]
pub(super) fn simulate_modal(
    sys: &mut System,
    mut exact: Exact,
    spec: &SimSpec,
    rows: &[(f64, Vec<f64>)],
    units: Vec<String>,
    x0: &[f64],
    stability: Option<f64>,
    progress: &mut dyn FnMut(f64),
) -> Result<SimResult, SimError> {
    let every = (spec.output_dt / spec.dt).round().max(1.0) as usize;
    let samples = (spec.duration / spec.output_dt + 1e-9).floor() as usize + 1;
    let m = exact.n_inputs();
    let form = exact.modal_form().expect("checked by the caller").clone();
    let sp = form.len();
    let np = rows.len();
    // Outputs = (recorded modal states, one row per sample) · (C·T)ᵀ, a small matrix product.
    let ct = faer::Mat::<f64>::from_fn(sp, np, {
        let r: Vec<Vec<f64>> = rows.iter().map(|(_, c)| form.output_row(c)).collect();
        move |j, p| r[p][j]
    });
    let mut z = vec![0.0; sp];
    form.to_modal(x0, &mut z);
    let mut time = Vec::with_capacity(samples);
    let mut values: Vec<Vec<f64>> = (0..np).map(|_| Vec::with_capacity(samples)).collect();
    // Sample 0: the initial state.
    for (p, ((c0, _), v)) in rows.iter().zip(values.iter_mut()).enumerate() {
        v.push(c0 + (0..sp).map(|j| ct[(j, p)] * z[j]).sum::<f64>());
    }
    time.push(0.0);
    let block = (MODAL_STEPS / every).clamp(1, MODAL_BLOCK);
    let mut u = vec![0.0; (block * every + 1) * m];
    let mut zs = vec![0.0; sp * block];
    let mut y = faer::Mat::<f64>::zeros(block, np);
    exact.fill_inputs(sys, 0, &mut u[..m]);
    let mut done = 1;
    let mut step: u64 = 0;
    while done < samples {
        let nb = (samples - done).min(block);
        let steps = nb * every;
        // Row 0 holds the inputs at the block's start (the last row of the previous block).
        if m > 0 {
            if step > 0 {
                // Every block but the last is full, so its end row is the buffer's last.
                let last = u.len() - m;
                u.copy_within(last.., 0);
            }
            exact.fill_inputs(sys, step + 1, &mut u[m..(steps + 1) * m]);
        }
        form.run(&mut z, &u, steps, every, &mut zs);
        if !z.iter().all(|v| v.is_finite()) {
            return Err(SimError::Diverged((done + nb - 1) as f64 * spec.output_dt));
        }
        let zb = faer::MatRef::from_row_major_slice(&zs[..nb * sp], nb, sp);
        faer::linalg::matmul::matmul(
            y.as_mut().subrows_mut(0, nb),
            faer::Accum::Replace,
            zb,
            ct.as_ref(),
            1.0,
            faer::Par::Seq,
        );
        for (p, ((c0, _), v)) in rows.iter().zip(values.iter_mut()).enumerate() {
            let col = y
                .col(p)
                .try_as_col_major()
                .expect("owned matrix")
                .as_slice();
            v.extend(col[..nb].iter().map(|x| x + c0));
        }
        time.extend((done..done + nb).map(|k| k as f64 * spec.output_dt));
        done += nb;
        step += steps as u64;
        progress(done as f64 / samples as f64);
    }
    let integrator = Stats {
        steps: step,
        rejected: 0,
    };
    Ok(SimResult {
        events: Vec::new(),
        integrator,
        evaluations: sys.evaluations(),
        stability_limit: stability,
        ..recorded(spec, time, values, units)
    })
}
