//! `jounce excite`: order tracking of on-board sources (tire/wheel, driveline, engine) across a
//! speed range (the library's `study::excite`).

use std::path::PathBuf;

use clap::Args;
use jounce::excitation::Source;
use jounce::frequency::Method;
use jounce::study::excite::{ExciteRequest, Phasing};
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
    /// Phase between sources: `worst` (each source's phase=, default all in phase) or
    /// `random:SEED`.
    #[arg(long, default_value = "worst")]
    pub phasing: String,
    #[command(flatten)]
    pub m: ModelArgs,
    /// Plot the total RMS of each output against speed to an .svg or .png file.
    #[arg(long)]
    pub plot: Option<PathBuf>,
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
    let model = &loaded.model;
    let arg = args.m.model.as_str();
    let (a, b) = args.speed.split_once("..").ok_or_else(|| {
        CliError::new(format!(
            "error: --speed: `{}` is not a range A..B\n  = help: e.g. --speed 20km/h..160km/h",
            args.speed
        ))
    })?;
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
    let r = request.run(model).map_err(|e| fail(&e, arg))?;
    let tables = r.tables();
    if let Some(p) = &args.plot {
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
