//! `jounce excite`: order tracking of on-board sources (tire/wheel, driveline, engine) across a
//! speed range (the library's `study::excite`).

use std::path::PathBuf;

use clap::Args;
use jounce::excitation::powertrain::Powertrain;
use jounce::excitation::Source;
use jounce::frequency::Method;
use jounce::study::excite::{ExciteRequest, Phasing};
use jounce::study::simulate::{ComfortOptions, SimulateRequest, SimulateResult};
use jounce::study::Tabular;
use jounce::units::Dimension;

use crate::frf::{linearised, quantity};
use crate::io::CliError;
use crate::plot::{self, PlotSpec};
use crate::{write, ModelArgs};

/// Options of `jounce excite`.
#[derive(Args)]
pub struct ExciteArgs {
    /// Source (repeatable), e.g. `imbalance:wheel=wheel_fl,me=20g·cm`,
    /// `tire:corner=fl,orders=1..4`, `ujoint:angle=8deg,ratio=3.55`,
    /// `engine:cylinders=4,rpm=800..6000` (docs/excitation.md lists every key).
    #[arg(long = "source", required = true)]
    pub sources: Vec<String>,
    /// Vehicle speed range `A..B`, e.g. `20km/h..160km/h` or `5..40` (m/s).
    #[arg(long, default_value = "5..40")]
    pub speed: String,
    /// Number of speeds.
    #[arg(long, default_value_t = 141)]
    pub speeds: usize,
    /// Output channel (repeatable); see `jounce channels MODEL`. Default: every DOF.
    #[arg(long = "output")]
    pub outputs: Vec<String>,
    /// Response form of the outputs.
    #[arg(long, default_value = "as-named", value_parser = ["as-named", "velocity", "acceleration"])]
    pub form: String,
    /// Phase between sources: `worst` (the totals bound every phasing: per output, harmonics of
    /// different sources at one frequency add by magnitude), `inphase` (each source's phase=,
    /// default 0: all in phase, which cancels left/right roll) or `random:SEED`.
    #[arg(long, default_value = "worst")]
    pub phasing: String,
    /// Put the powertrain on mounts first: `on=BODY,mass=150kg[,ixx=8kg·m²][,at=X/Y/Z]
    /// [,fz=12Hz|kz=][,froll=10Hz|kroll=][,zeta=0.1|cz=][,split=yes|no]` (adds the body
    /// `powertrain` and the mounts `powertrain_mount_l`, `powertrain_mount_r`; see
    /// docs/excitation.md).
    #[arg(long)]
    pub powertrain: Option<String>,
    /// Simulate this long (e.g. `10s`) in the time domain with the sources running at the
    /// first speed of --speed (give one speed: `--speed 90km/h`), instead of order tracking;
    /// writes the simulation's statistics (and with --comfort ISO 2631 metrics).
    #[arg(long)]
    pub simulate: Option<String>,
    /// Channel recorded by --simulate (repeatable; e.g. `body.z.acc`). Default: every DOF.
    #[arg(long = "sim-output")]
    pub sim_outputs: Vec<String>,
    /// With --simulate: ISO 2631-1 metrics of the recorded acceleration channels.
    #[arg(long)]
    pub comfort: bool,
    /// With --comfort: start-up time left out of the metrics, e.g. 3s (default 0).
    #[arg(long)]
    pub comfort_skip: Option<String>,
    #[command(flatten)]
    pub m: ModelArgs,
    /// Plot to an .svg or .png file: a Campbell diagram (frequency against speed, the orders
    /// with markers sized by the first output's amplitude, the modes as lines; default) or the
    /// total RMS of each output against speed (`--plot-kind total`).
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// What `--plot` draws.
    #[arg(long, default_value = "campbell", value_parser = ["campbell", "total"])]
    pub plot_kind: String,
}

fn fail(e: &jounce::Error, arg: &str) -> CliError {
    let flags = [
        ("outputs", "--output"),
        ("sources", "--source"),
        ("speed_from", "--speed"),
        ("speed_to", "--speed"),
        ("speeds", "--speeds"),
        ("phasing", "--phasing"),
    ];
    write::fail(e, Some(arg), &flags)
}

pub fn run(args: &ExciteArgs) -> Result<(), CliError> {
    let loaded = linearised(&args.m.model)?;
    let arg = args.m.model.as_str();
    let mounted = match &args.powertrain {
        None => None,
        Some(s) => {
            let p = s.parse::<Powertrain>().map_err(|e| {
                CliError::new(format!("--powertrain {s}: {}", fail(&e.into(), arg).0))
            })?;
            Some(p.mount(&loaded.model).map_err(|e| {
                CliError::new(format!("--powertrain {s}: {}", fail(&e.into(), arg).0))
            })?)
        }
    };
    let model = mounted.as_ref().unwrap_or(&loaded.model);
    // One speed (`90km/h`) is the range V..V with one point.
    let (a, b) = match args.speed.split_once("..") {
        Some(ab) => ab,
        None if args.simulate.is_some() => (args.speed.as_str(), args.speed.as_str()),
        None => {
            return Err(CliError::new(format!(
                "error: --speed: `{}` is not a range A..B\n  = help: e.g. --speed 20km/h..160km/h",
                args.speed
            )))
        }
    };
    let sources = args
        .sources
        .iter()
        .map(|s| {
            s.parse::<Source>()
                .map_err(|e| CliError::new(format!("--source {s}: {}", fail(&e.into(), arg).0)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let request = ExciteRequest {
        sources,
        speed_from: quantity(a, Dimension::Speed, "speed")?,
        speed_to: quantity(b, Dimension::Speed, "speed")?,
        speeds: args.speeds,
        outputs: args.outputs.clone(),
        form: args.form.parse().map_err(|e| fail(&e, arg))?,
        phasing: args.phasing.parse::<Phasing>().map_err(|e| fail(&e, arg))?,
        method: Method::Auto,
    };
    if let Some(d) = &args.simulate {
        return simulate(args, &request, model, d, loaded.path.as_deref());
    }
    if args.comfort || args.comfort_skip.is_some() || !args.sim_outputs.is_empty() {
        return Err(CliError::new(
            "error: --comfort, --comfort-skip and --sim-output need --simulate",
        ));
    }
    let r = request.run(model).map_err(|e| fail(&e, arg))?;
    for n in &r.notes {
        eprintln!("note: {n}");
    }
    let tables = r.tables();
    if let (Some(p), "campbell") = (&args.plot, args.plot_kind.as_str()) {
        let c = jounce_plot::Campbell::of_excite(&r, 0);
        write_campbell(p, &c, loaded.path.as_deref())?;
    } else if let Some(p) = &args.plot {
        let curves = plot::curves(&tables[1], |c| c.label.clone());
        let title = format!("{} — on-board excitation, all orders", r.model);
        let scales = PlotSpec::scales(&tables[1]);
        let spec = PlotSpec::new(title, "speed (km/h)", "RMS", scales);
        plot::write(p, &spec, &curves, loaded.path.as_deref())?;
    }
    args.m.output.write(&r, false, loaded.path.as_deref(), |t| {
        format!("{}\n{}", write::described(&t[1]), write::described(&t[2]))
    })
}

/// A Campbell diagram to an .svg or .png file (atomic, the format from the extension).
fn write_campbell(
    path: &std::path::Path,
    c: &jounce_plot::Campbell,
    input: Option<&std::path::Path>,
) -> Result<(), CliError> {
    let ext = path.extension().map(|e| e.to_ascii_lowercase());
    let name = path.display();
    match ext.as_ref().and_then(|e| e.to_str()) {
        Some("svg") => {
            let svg = jounce_plot::campbell_svg(c)
                .map_err(|m| CliError::new(format!("{name}: error: cannot draw the plot: {m}")))?;
            crate::io::write_output(Some(path), &svg, input)
        }
        Some("png") => {
            crate::io::write_atomically(path, input, |tmp| jounce_plot::campbell_png_file(tmp, c))
        }
        _ => Err(CliError::new(format!(
            "{name}: error: the plot file must end in .svg or .png"
        ))),
    }
}

/// `--simulate`: the sources in the time domain at the first speed (the library's
/// `ExciteRequest::simulate`), with ISO 2631 comfort on request.
fn simulate(
    args: &ExciteArgs,
    request: &ExciteRequest,
    model: &jounce::Model,
    duration: &str,
    input: Option<&std::path::Path>,
) -> Result<(), CliError> {
    let arg = args.m.model.as_str();
    if !args.comfort && args.comfort_skip.is_some() {
        return Err(CliError::new("error: --comfort-skip needs --comfort"));
    }
    let mut sim = SimulateRequest::new(quantity(duration, Dimension::Time, "simulate")?);
    sim.outputs = args.sim_outputs.clone();
    if args.comfort {
        let skip = match &args.comfort_skip {
            Some(s) => quantity(s, Dimension::Time, "comfort-skip")?,
            None => 0.0,
        };
        sim.comfort = Some(ComfortOptions {
            weighting: None,
            skip,
        });
    }
    let run = request
        .simulate(model, request.speed_from, 0.0, &sim, &mut |_| {})
        .map_err(|e| fail(&e, arg))?;
    let r = SimulateResult {
        model: model.name().to_string(),
        note: None,
        runs: vec![run],
    };
    args.m.output.write(&r, false, input, |_| {
        let stats = r.statistics();
        let mut s = format!("{}\n\n{}", stats.description, write::text(&stats));
        if args.comfort {
            s.push_str("\nISO 2631-1 metrics of the simulated accelerations:\n");
            s.push_str(&write::text(&r.comfort()));
        }
        s
    })
}
