//! The S3-style car of `examples/full-car-7dof-s3.toml` (issue 15): harmonic balance against
//! the time-domain stepped-sine sweep around the down sweep's jump at 1.90–1.92 Hz.
use jounce::study::sweep_sine::SweepForcing;
use jounce::Model;

fn car() -> Model {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../examples/full-car-7dof-s3.toml"
    ))
    .unwrap();
    Model::from_toml(&text).unwrap()
}

/// The S3-style car (`examples/full-car-7dof-s3.toml`, 20 mm road sine, right track 0.8×,
/// 20 m/s): the down sweep leaves the low branch where harmonic balance says that branch ends.
/// Two methods in the test: the fold of the branch continued from 2.2 Hz downwards by harmonic
/// balance (H = 3, Floquet stability), and the jump of a time-domain stepped-sine sweep (RK4 at
/// 1 ms, 0.02 Hz steps, 20 s dwell, the last 10 s measured) from 2.2 Hz down.
#[test]
fn the_down_sweep_jumps_within_one_step_of_the_hb_fold_of_the_s3_car() {
    use jounce::study::hb::HbRequest;
    use jounce::study::sweep_sine::{SweepDirection, SweepSineRequest};
    let m = car();
    let road: SweepForcing = "sine:amplitude=2cm,speed=20m/s,right=0.8".parse().unwrap();
    let mut hb = HbRequest::new(road.clone(), 2.2, 1.85);
    hb.harmonics = 3;
    hb.outputs = vec!["body.z".into()];
    let hb = hb.run(&m).unwrap();
    // One fold in the range: the low branch turns back (and goes on unstable).
    assert_eq!(hb.folds.len(), 1, "{:?}", hb.folds);
    let fold = hb.folds[0].frequency_hz;
    let at_fold = hb
        .frequency_hz
        .iter()
        .position(|f| (f - fold).abs() < 2e-3)
        .unwrap();
    assert!(hb.stable[..at_fold.saturating_sub(3)].iter().all(|s| *s));
    assert!(hb.stable[at_fold + 3..].iter().any(|s| !*s));
    let step = 0.02;
    let mut req = SweepSineRequest::new(road, 1.8, 2.2, step);
    req.direction = SweepDirection::Down;
    req.dwell = 20.0;
    req.settle = Some(10.0);
    req.outputs = vec!["body.z".into()];
    let sw = req.run(&m).unwrap();
    // One jump, upwards (onto the large-amplitude response), where the branch ends: the last
    // step on the low branch and the first off it bracket the fold.
    assert_eq!(sw.jumps.len(), 1, "{:?}", sw.jumps);
    let j = &sw.jumps[0];
    assert!(j.to_amplitude > 2.0 * j.from_amplitude, "{j:?}");
    assert!(
        j.to_hz <= fold && fold <= j.frequency_hz && (j.frequency_hz - fold) <= step,
        "jump {j:?}, fold {fold} Hz"
    );
    // On the low branch the two methods give the same max |body.z|: the sweep's steps from
    // 2.2 Hz to the jump against the HB curve interpolated there.
    let down = sw.down.as_ref().unwrap();
    let a_sw = &down.outputs["body.z"].amplitude;
    let a_hb = &hb.outputs["body.z"].amplitude;
    let mut worst = 0.0f64;
    for (f, a) in down.frequency_hz.iter().zip(a_sw) {
        if *f < j.frequency_hz - 1e-9 {
            break;
        }
        let k = (1..at_fold)
            .find(|&k| (hb.frequency_hz[k] - f) * (hb.frequency_hz[k - 1] - f) <= 0.0)
            .unwrap();
        let (f0, f1) = (hb.frequency_hz[k - 1], hb.frequency_hz[k]);
        let t = (f - f0) / (f1 - f0);
        let h = a_hb[k - 1] + t * (a_hb[k] - a_hb[k - 1]);
        let d = (a - h).abs() / h;
        // Away from the fold within 1 %; next to it within 2 % (the transient decays slowly
        // near a fold, so 10 s of settling leave the sweep slightly short of its steady state).
        assert!(
            d < if *f >= 2.0 { 0.01 } else { 0.02 },
            "{f} Hz: sweep {a} m, HB {h} m"
        );
        worst = worst.max(d);
    }
    assert!(worst > 0.0);
}
