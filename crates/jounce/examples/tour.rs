//! The README tour in Rust: each step is one typed request from `jounce::study`, one call, a
//! short labelled result. `cargo run --release -p jounce --example tour` (CI runs it).
//!
//! Sizes are modest (a 20 s simulation, 50 speeds) so that a debug build runs it in seconds.

use std::error::Error;

use jounce::frequency::FrequencyGrid;
use jounce::model::{presets, Model};
use jounce::road::profile::{ProfileData, UniformProfile};
use jounce::road::samples;
use jounce::study::comfort::{
    evaluate_recording, parse_speeds, ChannelComfort as ModelChannel, ModelComfortRequest,
    RecordingRequest,
};
use jounce::study::frf::{FrfRequest, Given};
use jounce::study::random::RandomRequest;
use jounce::study::road::{ClassifyRequest, IriRequest, SynthRequest};
use jounce::study::simulate::{ComfortOptions, SimulateRequest};
use jounce::study::sweep::SpeedSweepRequest;
use jounce::study::{matrices::Matrices, modes, statics::statics};
use jounce::units::Dimension;

type Res<T = ()> = Result<T, Box<dyn Error>>;

/// A built-in model by name.
fn preset(name: &str) -> Res<Model> {
    Ok(presets::load(name).ok_or(format!("no preset {name}"))??)
}

fn main() -> Res {
    let quarter = preset("quarter-car")?;
    let full = preset("full-car-10dof")?;

    println!("== modes (quarter-car)");
    for (i, m) in modes::run(&quarter)?.modal.modes.iter().enumerate() {
        let zeta = m.damping_ratio.unwrap_or(f64::NAN);
        println!(
            "  mode {}: {:.3} Hz undamped, ζ = {zeta:.3}, {}",
            i + 1,
            m.undamped_hz,
            m.dominant_dof
        );
    }

    println!("== matrices and statics");
    let mx = Matrices::of(&full)?;
    println!("  full-car-10dof: M, C, K are {0}×{0}", mx.mass.len());
    // The repository's nonlinear quarter car: spring and damper tables, stops, tire lift-off.
    let nonlinear = Model::from_toml(include_str!("../../../examples/quarter-car-nonlinear.toml"))?;
    for e in statics(&nonlinear)?.elements {
        println!(
            "  {}: sag {:.4} m, load {:.1} N",
            e.name, e.deflection_m, e.force_n
        );
    }

    println!("== frf with a family (quarter-car body.z to the road)");
    let r = FrfRequest {
        outputs: vec!["body.z".into()],
        grid: FrequencyGrid::Log {
            from: 0.5,
            to: 20.0,
            points: 400,
        },
        family: Some("damping-ratio=0.1,0.3,0.5".parse()?),
        ..FrfRequest::default()
    }
    .run(&quarter)?;
    for c in &r.outputs {
        let (k, peak) = argmax(&c.magnitude);
        let f = r.frequency_hz[k];
        println!("  {}: peak {peak:.2} {} at {f:.2} Hz", c.name, c.unit);
    }

    println!("== sweep-speed (full-car-10dof, 4.5 m / 50 mm sine road)");
    let s = SpeedSweepRequest {
        outputs: vec!["seat_driver.z.acc".into()],
        points: 201,
        from: 0.0,
        ..SpeedSweepRequest::default()
    }
    .run(&full)?;
    let (k, a) = argmax(&s.sweep.outputs[0].amplitude);
    let v = s.sweep.speed_m_per_s[k] * 3.6;
    println!("  seat_driver.z.acc: largest amplitude {a:.2} m/s² at {v:.0} km/h");

    println!("== random road (full-car-10dof, ISO 8608 C at 80 km/h)");
    let rr = RandomRequest {
        outputs: vec!["seat_driver.z.acc".into()],
        ..RandomRequest::default()
    }
    .run(&full)?;
    println!("  seat_driver.z.acc: RMS {:.3} m/s²", rr.outputs[0].rms);

    println!("== road: synth, classify, IRI");
    let road: UniformProfile = SynthRequest {
        length: 1000.0,
        seed: 7,
        ..SynthRequest::default()
    }
    .run()?
    .into();
    let class = ClassifyRequest.run(&road)?;
    println!("  synthesised ISO 8608 C road: class {}", class.class);
    let iri = IriRequest { segment: None }.run(&road)?;
    println!("  its IRI: {:.2} m/km", iri.iri_m_per_km);
    let text = samples::text("measured-1").ok_or("no sample")?;
    let measured = ProfileData::parse(text)?.uniform(None)?;
    let iri = IriRequest { segment: None }.run(&measured)?;
    println!("  sample:measured-1: IRI {:.2} m/km", iri.iri_m_per_km);

    println!("== simulate, nonlinear with events (quarter-car-nonlinear over a 12 cm bump)");
    let mut req = SimulateRequest::new(3.0);
    req.road = Some("bump:half-sine,height=12cm,length=0.6m,at=2m".parse()?);
    req.speed = Some("40km/h".parse()?);
    req.method = "dopri5".parse()?;
    req.outputs = vec!["body.z.acc".into(), "tire.load".into()];
    let sim = req.run(&nonlinear, &mut |_| {})?;
    let run = &sim.runs[0];
    let load = &run.record.stats[1];
    println!("  tire.load {:.0} … {:.0} N", load.min, load.max);
    for e in &run.events {
        let element = e.element.as_deref().unwrap_or("-");
        println!("  event at {:.4} s: {element} {}", e.time, e.kind);
    }

    println!("== comfort of a recording (a seeded simulation written as CSV text)");
    let mut req = SimulateRequest::new(20.0);
    req.road = Some("iso8608:C".parse()?);
    req.speed = Some("80km/h".parse()?);
    req.seed = 7;
    req.outputs = vec!["seat_driver.z.acc".into()];
    req.comfort = Some(ComfortOptions::default());
    let sim = req.run(&full, &mut |_| {})?;
    let rec = &sim.runs[0].record;
    let mut csv = String::from("time_s,z\n");
    for (t, a) in rec.time.iter().zip(&rec.values[0]) {
        csv += &format!("{t},{a}\n");
    }
    let c = evaluate_recording(csv.as_bytes(), &RecordingRequest::default(), &mut |_| {})?;
    let m = &c.axes[0].metrics;
    println!(
        "  recording: a_w {:.3} m/s², VDV {:.3} m/s^1.75, crest factor {:.2}",
        m.a_w, m.vdv, m.crest_factor
    );
    let own = &sim.runs[0].comfort[0].metrics;
    println!(
        "  (the simulation's own ISO 2631-1: a_w {:.3} m/s²)",
        own.a_w
    );

    println!("== comfort of a model (quarter-car on ISO 8608 C, 20…200 km/h)");
    let mc = ModelComfortRequest {
        channels: vec!["body.z.acc".into()],
        road: "iso8608:C".parse()?,
        speeds: parse_speeds("20km/h..200km/h", 10)?,
        weighting: None,
    }
    .run(&quarter)?;
    if let (name, ModelChannel::Random(c)) = &mc.channels[0] {
        for (v, p) in c.speeds_m_per_s.iter().zip(&c.per_speed) {
            println!("  {name} at {:.0} km/h: a_w {:.3} m/s²", v * 3.6, p.a_w);
        }
    }

    // A frequency-response input at a speed, the way the CLI's --speed reads it.
    let at = Given::parse("72km/h", Dimension::Speed)?;
    let r = FrfRequest {
        outputs: vec!["seat_driver.z.acc".into()],
        speed: Some(at),
        grid: FrequencyGrid::Explicit(vec![1.0]),
        ..FrfRequest::default()
    }
    .run(&full)?;
    println!("== frf at one frequency");
    let c = &r.outputs[0];
    println!(
        "  {} at 1 Hz ({}): {:.3} {}",
        c.name, r.input, c.magnitude[0], c.unit
    );
    Ok(())
}

/// Index and value of the largest element.
fn argmax(v: &[f64]) -> (usize, f64) {
    v.iter().copied().enumerate().fold(
        (0, f64::NEG_INFINITY),
        |b, (i, x)| if x > b.1 { (i, x) } else { b },
    )
}
