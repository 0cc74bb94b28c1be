//! `jounce excite`: order tracking of on-board sources (tire/wheel, driveline, engine) across a
//! speed range (the library's `study::excite`).

use std::path::PathBuf;

use clap::Args;
use jounce::excitation::powertrain::Powertrain;
use jounce::excitation::Source;
use jounce::frequency::Method;
use jounce::study::excite::{ExciteRequest, Phasing};
use jounce::study::simulate::{ComfortOptions, SimulateRequest};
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
    /// Simulate this long (e.g. `10s`) in the time domain with the sources running at one speed
    /// (`--speed 90km/h`; a range is refused), instead of order tracking; the model as it is
    /// (nonlinear laws included). Writes the simulation's statistics (with --comfort the
    /// ISO 2631 metrics too: in CSV as columns of the statistics); --plot draws the recorded
    /// channels against time.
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
    // The order tracking uses the linearisation (said on stderr); a simulation runs the model
    // as it is, nonlinear laws included.
    let loaded = match args.simulate {
        None => linearised(&args.m.model)?,
        Some(_) => crate::io::load_model(&args.m.model)?,
    };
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
    if args.simulate.is_some() && a.trim() != b.trim() {
        return Err(CliError::new(format!(
            "error: --speed: --simulate runs at one speed, `{}` is a range\n  = help: give one speed, e.g. --speed 90km/h (one run per speed)",
            args.speed
        )));
    }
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
    let sim_fail = |e: &jounce::Error| {
        let flags = [
            ("duration", "--simulate"),
            ("outputs", "--sim-output"),
            ("sources", "--source"),
            ("speed", "--speed"),
            ("comfort.skip", "--comfort-skip"),
            ("skip", "--comfort-skip"),
        ];
        write::fail(e, Some(arg), &flags)
    };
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
    let r = request
        .simulate_result(model, request.speed_from, 0.0, &sim, &mut |_| {})
        .map_err(|e| sim_fail(&e))?;
    if let Some(p) = &args.plot {
        // The recorded channels against time, as `jounce simulate --plot` draws them.
        let series = r.series();
        let curves = plot::curves(&series, |c| c.label.clone());
        let title = format!(
            "{} — sources at {} m/s, {} simulation",
            r.model, request.speed_from, r.runs[0].record.method
        );
        let spec = PlotSpec::new(title, "time (s)", "response", PlotSpec::scales(&series));
        plot::write(p, &spec, &curves, input)?;
    }
    if let Some(n) = &r.note {
        eprintln!("note: {n}");
    }
    if args.comfort && matches!(args.m.output.format, crate::Format::Csv) {
        // One CSV: the statistics, with the comfort metrics of each acceleration channel in
        // columns of their own (empty for the other channels).
        let text = write::csv(&with_comfort(&r.statistics(), &r.comfort()))?;
        return crate::io::write_output(args.m.output.out.as_deref(), &text, input);
    }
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

/// `stats` (rows per variant and channel) with every column of `comfort` but the keys added,
/// matched on `variant` and `channel`; a channel without metrics gets empty cells.
fn with_comfort(
    stats: &jounce::study::Table,
    comfort: &jounce::study::Table,
) -> jounce::study::Table {
    use jounce::study::{Column, Values};
    let key = |t: &jounce::study::Table, i: usize| {
        let cell = |n: &str| t.column(n).map_or(String::new(), |c| c.csv_cell(i));
        (cell("variant"), cell("channel"))
    };
    let rows: Vec<Option<usize>> = (0..stats.n_rows())
        .map(|i| (0..comfort.n_rows()).find(|&j| key(comfort, j) == key(stats, i)))
        .collect();
    let mut out = stats.clone();
    for c in &comfort.columns {
        if c.name == "variant" || c.name == "channel" {
            continue;
        }
        let values = match &c.values {
            Values::Text(v) => Values::Text(
                rows.iter()
                    .map(|r| r.map_or(String::new(), |j| v[j].clone()))
                    .collect(),
            ),
            _ => {
                let v = c.reals().unwrap_or_default();
                Values::Optional(rows.iter().map(|r| r.map(|j| v[j])).collect())
            }
        };
        let name = match c.unit.as_str() {
            "" => c.name.clone(),
            u => format!("{} [{u}]", c.name),
        };
        out.columns.push(Column {
            name,
            label: c.label.clone(),
            unit: c.unit.clone(),
            display: c.display,
            values,
        });
    }
    out
}

/// `jounce simulate --source …`: the sources as an [`ExciteRequest`] at the run's one constant
/// speed (`None` without sources). The sources keep their own `phase=`. Without a road the
/// speed drives the sources only and is taken out of `sim` (which asks a speed for a road).
pub fn sources_for_simulate(
    specs: &[String],
    sim: &mut SimulateRequest,
    vary: bool,
    arg: &str,
) -> Result<Option<(ExciteRequest, f64)>, CliError> {
    if specs.is_empty() {
        return Ok(None);
    }
    if vary {
        return Err(CliError::new(
            "error: --source: not with --vary (one model per run with sources)\n  = help: run each variant's model file, or use `jounce excite --simulate`",
        ));
    }
    let v = match sim.speed {
        Some(jounce::study::simulate::SpeedSpec::Constant(v)) => v,
        _ => {
            return Err(CliError::new(
                "error: --source: the sources need one constant --speed\n  = help: e.g. --speed 90km/h (a speed ramp is not supported with sources)",
            ))
        }
    };
    let sources = specs
        .iter()
        .map(|s| {
            s.parse::<Source>()
                .map_err(|e| CliError::new(format!("--source {s}: {}", fail(&e.into(), arg).0)))
        })
        .collect::<Result<Vec<_>, _>>()?;
    let request = ExciteRequest {
        sources,
        speed_from: v,
        speed_to: v,
        speeds: 1,
        phasing: Phasing::InPhase,
        ..ExciteRequest::default()
    };
    if sim.road.is_none() {
        sim.speed = None;
    }
    Ok(Some((request, v)))
}
