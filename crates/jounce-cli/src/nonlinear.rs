//! `jounce sweep-sine`, `jounce hb` and `jounce duffing`: nonlinear frequency response (issue 15).

use std::path::PathBuf;
use std::sync::Arc;

use clap::Args;
use jounce::study::duffing::DuffingRequest;
use jounce::study::hb::HbRequest;
use jounce::study::sweep_sine::{SweepForcing, SweepSineRequest, SweepSineResult};

use crate::io::{load_model, CliError};
use crate::plot;
use crate::{write, Output};

/// A number with an optional unit suffix (`0.5`, `0.5Hz`, `50s`).
fn number(text: &str, unit: &str, flag: &str) -> Result<f64, CliError> {
    text.trim()
        .trim_end_matches(unit)
        .trim()
        .parse::<f64>()
        .map_err(|_| CliError::new(format!("error: {flag}: `{text}` is not a number ({unit})")))
}

fn forcing(force: &Option<String>, road: &Option<String>) -> Result<SweepForcing, CliError> {
    let (text, flag) = match (force, road) {
        (Some(f), None) => (f, "--force"),
        (None, Some(r)) => (r, "--road"),
        _ => {
            return Err(CliError::new(
                "error: give --force BODY.DOF=AMPLITUDE or --road sine:amplitude=…\n  = help: e.g. --force body.z=500N, or --road sine:amplitude=2cm,speed=20m/s,right=0.8",
            ))
        }
    };
    text.parse::<SweepForcing>()
        .map_err(|e| write::fail(&e, None, &[("force", flag), ("road", flag)]))
}

const FLAGS: &[(&str, &str)] = &[
    ("force", "--force"),
    ("road", "--road"),
    ("outputs", "--output"),
    ("max_step", "--max-step"),
];

/// `jounce sweep-sine`.
#[derive(Args)]
pub struct SweepSineArgs {
    /// Model file or preset name.
    pub model: String,
    /// Harmonic force `BODY.DOF=AMPLITUDE` (or `BODY.POINT:z=…`), e.g. body.z=500N.
    #[arg(long, conflicts_with = "road")]
    pub force: Option<String>,
    /// Sinusoidal road `sine:amplitude=A[,speed=V][,right=K]` (speed for the wheelbase delay,
    /// default 20 m/s; right track K× the left).
    #[arg(long)]
    pub road: Option<String>,
    /// Lowest frequency, Hz.
    #[arg(long)]
    pub from: String,
    /// Highest frequency, Hz.
    #[arg(long)]
    pub to: String,
    /// Frequency step, Hz.
    #[arg(long)]
    pub step: String,
    /// Dwell per step, s (rounded to whole periods).
    #[arg(long, default_value = "50")]
    pub dwell: String,
    /// Start of each dwell not measured, s (default half the dwell).
    #[arg(long)]
    pub settle: Option<String>,
    /// up, down or both (in parallel).
    #[arg(long, default_value = "both", value_parser = ["up", "down", "both"])]
    pub direction: String,
    /// Output channels (default every DOF).
    #[arg(long = "output", num_args = 1.., value_delimiter = ',')]
    pub outputs: Vec<String>,
    /// Largest RK4 step, s.
    #[arg(long, default_value = "0.001")]
    pub dt: String,
    /// Harmonics measured per output.
    #[arg(long, default_value_t = 3)]
    pub harmonics: usize,
    /// Continue an earlier sweep (its JSON output) from where it stopped.
    #[arg(long)]
    pub resume: Option<PathBuf>,
    /// Plot the amplitudes, up and down in one plot, the jumps marked (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub output: Output,
}

fn resume(path: &PathBuf) -> Result<SweepSineResult, CliError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::new(format!("error: --resume {}: {e}", path.display())))?;
    let v: serde_json::Value = serde_json::from_str(&text).map_err(|e| {
        CliError::new(format!(
            "error: --resume {}: not a sweep-sine JSON output: {e}",
            path.display()
        ))
    })?;
    let curve = |key: &str| -> Result<Option<_>, CliError> {
        match v.get(key) {
            None | Some(serde_json::Value::Null) => Ok(None),
            Some(c) => serde_json::from_value(c.clone()).map(Some).map_err(|e| {
                CliError::new(format!(
                    "error: --resume {}: `{key}` is not a sweep direction: {e}",
                    path.display()
                ))
            }),
        }
    };
    Ok(SweepSineResult {
        model: String::new(),
        up: curve("up")?,
        down: curve("down")?,
        jumps: vec![],
        non_periodic: vec![],
        dwell_s: 0.0,
        dt_s: 0.0,
    })
}

/// Run `jounce sweep-sine`.
pub fn sweep_sine(a: &SweepSineArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let model = &loaded.model;
    let mut req = SweepSineRequest::new(
        forcing(&a.force, &a.road)?,
        number(&a.from, "Hz", "--from")?,
        number(&a.to, "Hz", "--to")?,
        number(&a.step, "Hz", "--step")?,
    );
    req.dwell = number(&a.dwell, "s", "--dwell")?;
    req.settle = a
        .settle
        .as_deref()
        .map(|s| number(s, "s", "--settle"))
        .transpose()?;
    req.direction = a
        .direction
        .parse()
        .map_err(|e| write::fail(&e, None, FLAGS))?;
    req.outputs = a.outputs.clone();
    req.dt = number(&a.dt, "s", "--dt")?;
    req.harmonics = a.harmonics;
    if let Some(p) = &a.resume {
        req.resume = Some(resume(p)?);
    }
    let per_direction = req.grid().len() as u64;
    let total = per_direction * if a.direction == "both" { 2 } else { 1 };
    let bar = std::io::IsTerminal::is_terminal(&std::io::stderr()).then(|| {
        let style = indicatif::ProgressStyle::with_template(
            "{spinner} sweeping [{bar:40}] {pos}/{len} steps {elapsed} (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar());
        indicatif::ProgressBar::new(total).with_style(style)
    });
    if let Some(b) = bar.clone() {
        req.observer = Some(Arc::new(move |p| {
            b.inc(1);
            b.set_message(format!("{} {:.4} Hz", p.direction.name(), p.frequency_hz));
        }));
    }
    let r = req.run(model);
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let r = r.map_err(|e| write::fail(&e, Some(&a.model), FLAGS))?;
    if let Some(p) = &a.plot {
        let (spec, curves) = jounce_plot::nonlinear::sweep_sine(&r);
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    a.output.write(&r, false, loaded.path.as_deref(), |t| {
        format!("{}\n\n{}", write::described(&t[1]), write::text(&t[0]))
    })
}

/// `jounce hb`.
#[derive(Args)]
pub struct HbArgs {
    /// Model file or preset name.
    pub model: String,
    /// Harmonic force `BODY.DOF=AMPLITUDE`, e.g. body.z=500N.
    #[arg(long, conflicts_with = "road")]
    pub force: Option<String>,
    /// Sinusoidal road `sine:amplitude=A[,speed=V][,right=K]`.
    #[arg(long)]
    pub road: Option<String>,
    /// Start frequency, Hz.
    #[arg(long)]
    pub from: String,
    /// End frequency, Hz.
    #[arg(long)]
    pub to: String,
    /// Harmonics H.
    #[arg(long, default_value_t = 5)]
    pub harmonics: usize,
    /// AFT samples per period (0: automatic).
    #[arg(long, default_value_t = 0)]
    pub samples: usize,
    /// Output channels (default every DOF).
    #[arg(long = "output", num_args = 1.., value_delimiter = ',')]
    pub outputs: Vec<String>,
    /// Largest continuation step, fraction of the frequency range.
    #[arg(long, default_value_t = 0.01)]
    pub max_step: f64,
    /// Skip the Floquet stability.
    #[arg(long)]
    pub no_stability: bool,
    /// Also run H + 2 harmonics and state the change.
    #[arg(long)]
    pub check_convergence: bool,
    /// Plot the amplitudes against frequency, stable and unstable branches in their own colours,
    /// the folds marked (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub output: Output,
}

/// Run `jounce hb`.
pub fn hb(a: &HbArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let mut req = HbRequest::new(
        forcing(&a.force, &a.road)?,
        number(&a.from, "Hz", "--from")?,
        number(&a.to, "Hz", "--to")?,
    );
    req.harmonics = a.harmonics;
    req.samples = a.samples;
    req.outputs = a.outputs.clone();
    req.max_step = a.max_step;
    req.stability = !a.no_stability;
    req.convergence_check = a.check_convergence;
    let r = req
        .run(&loaded.model)
        .map_err(|e| write::fail(&e, Some(&a.model), FLAGS))?;
    if let Some(p) = &a.plot {
        let (spec, curves) = jounce_plot::nonlinear::hb(&r);
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    a.output.write(&r, false, loaded.path.as_deref(), |t| {
        format!("{}\n\n{}", write::described(&t[1]), write::text(&t[0]))
    })
}

/// `jounce duffing`.
#[derive(Args)]
pub struct DuffingArgs {
    /// Damping γ (ẍ + 2γẋ + Ω²x + εx³ = f(t)), 1/s.
    #[arg(long, default_value_t = 0.1)]
    pub gamma: f64,
    /// Natural frequency Ω, rad/s.
    #[arg(long, default_value_t = 1.0)]
    pub omega: f64,
    /// Nonlinearity ε.
    #[arg(long, default_value_t = 0.6, allow_negative_numbers = true)]
    pub epsilon: f64,
    /// The pulse: cosine:a=…,duration=…, sine:…, exp:a=…, step[:amplitude=…], joined by +.
    #[arg(long)]
    pub pulse: String,
    /// Ultraspherical indices λ (> −1/2), comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "0,0.5")]
    pub lambda: Vec<f64>,
    /// Simulated time, s.
    #[arg(long, default_value_t = 20.0)]
    pub duration: f64,
    /// Step, s.
    #[arg(long, default_value_t = 1e-3)]
    pub dt: f64,
    /// ε values for the difference-against-ε table, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub epsilon_scan: Vec<f64>,
    /// Plot the RK4 and approximate responses against time, or with --epsilon-scan the
    /// differences against ε (.svg or .png).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    #[command(flatten)]
    pub output: Output,
}

/// Run `jounce duffing`.
pub fn duffing(a: &DuffingArgs) -> Result<(), CliError> {
    let req = DuffingRequest {
        gamma: a.gamma,
        omega: a.omega,
        epsilon: a.epsilon,
        pulse: a.pulse.clone(),
        lambdas: a.lambda.clone(),
        duration: a.duration,
        dt: a.dt,
        epsilon_scan: a.epsilon_scan.clone(),
    };
    let r = req.run().map_err(|e| {
        write::fail(
            &e,
            None,
            &[("lambda", "--lambda"), ("epsilon_scan", "--epsilon-scan")],
        )
    })?;
    if let Some(p) = &a.plot {
        let (spec, curves) = jounce_plot::nonlinear::duffing(&r);
        plot::write(p, &spec, &curves, None)?;
    }
    a.output.write(&r, false, None, |t| {
        format!("{}\n\n{}", write::described(&t[1]), write::text(&t[0]))
    })
}
