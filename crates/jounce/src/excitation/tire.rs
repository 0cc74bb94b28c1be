//! Tire/wheel excitation (seed S2): radial, tractive and lateral force variation by harmonic
//! order, wheel runout, and mass imbalance (static: a rotating force `m·e·ω²`; dynamic: a
//! rotating couple `U·ω²`).
//!
//! Order `k` acts at `k` times the wheel rotation frequency. Force variation amplitudes do not
//! depend on speed (S2: low-speed uniformity measurements hold at speed); by default the first
//! radial harmonic is [`DEFAULT_RADIAL_N`] and each next order is [`DEFAULT_DECAY`] times the one
//! before ("a decrease of about 30 percent per order"). A runout `r` adds `0.7·k_t·r` to the
//! first radial harmonic (S2: the tire masks about 30 % of the wheel's runout).

/// First-harmonic radial force variation when none is given, N (an assumption: a typical
/// passenger-car tyre/wheel assembly; give your own with `radial=`).
pub const DEFAULT_RADIAL_N: f64 = 100.0;

/// Ratio of each order's amplitude to the previous one's when none is given (S2: −30 % per order).
pub const DEFAULT_DECAY: f64 = 0.7;

/// Fraction of `runout × tire stiffness` that reaches the axle as first-order force (S2: 70 %).
pub const RUNOUT_TRANSMISSION: f64 = 0.7;

/// Amplitudes per order `orders`: the user's table when given (entry `i` for the `i`-th listed
/// order: `orders=2..3` with `10N/20N` gives order 2 = 10 N, order 3 = 20 N; the table must
/// have one entry per order, which the parser checks), else `first · decay^(k−1)` for order `k`
/// (`first` is the first-order amplitude, whichever orders are listed).
pub fn order_amplitudes(orders: &[u32], first: f64, decay: f64, table: &[f64]) -> Vec<f64> {
    orders
        .iter()
        .enumerate()
        .map(|(i, &k)| match table.get(i) {
            Some(a) => *a,
            None => first * decay.powi(k as i32 - 1),
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn amplitudes_fall_thirty_percent_per_order_or_follow_the_table() {
        let a = order_amplitudes(&[1, 2, 3], 100.0, 0.7, &[]);
        assert!((a[0] - 100.0).abs() < 1e-12 && (a[1] - 70.0).abs() < 1e-12);
        assert!((a[2] - 49.0).abs() < 1e-9);
        let t = order_amplitudes(&[2, 3], 100.0, 0.5, &[10.0, 20.0]);
        assert_eq!(t, vec![10.0, 20.0]);
        let d = order_amplitudes(&[2, 4], 100.0, 0.5, &[]);
        assert_eq!(d, vec![50.0, 12.5]);
    }
}
