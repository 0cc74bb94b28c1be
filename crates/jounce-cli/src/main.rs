//! `jounce`: vehicle ride and vibration analysis from the command line.

mod comfort;
mod commands;
mod excite;
mod family;
mod frf;
mod io;
mod laws;
mod mapped;
mod nonlinear;
mod parquet_in;
mod parquet_out;
mod plot;
mod report;
mod road;
mod simulate;
mod weighting;
mod write;

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};

/// Vehicle ride and vibration analysis: models as data, modal analysis, matrices.
#[derive(Parser)]
#[command(name = "jounce", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// Output format.
#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Format {
    /// Aligned text for people.
    Table,
    /// JSON for programs.
    Json,
    /// Comma-separated values, units in the column names.
    Csv,
}

/// `--format` and `--out`, the same on every command that writes a result.
#[derive(Args)]
pub struct Output {
    /// Output format.
    #[arg(long, value_enum, default_value = "table")]
    pub format: Format,
    /// Write the result to this file (atomically) instead of standard output.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// A model and where its result goes.
#[derive(Args)]
pub struct ModelArgs {
    /// Model file or preset name.
    pub model: String,
    #[command(flatten)]
    pub output: Output,
}

#[derive(Subcommand)]
enum Command {
    /// List the built-in preset models.
    Presets(Output),
    /// Print a preset's model file, to copy and edit.
    Show {
        /// Preset name (see `jounce presets`).
        name: String,
    },
    /// Validate a model file (or preset) and summarise it.
    Check {
        /// Model file or preset name.
        model: String,
    },
    /// Natural frequencies, damping ratios and mode shapes; corner ride estimates.
    Modes(commands::ModesArgs),
    /// List the output channels of a model with their units.
    Channels(ModelArgs),
    /// Order tracking of on-board sources (tire/wheel, driveline, engine) across a speed range.
    Excite(Box<excite::ExciteArgs>),
    /// Frequency response of channels to the road, one contact or a force (modal superposition).
    Frf(Box<frf::FrfArgs>),
    /// Steady-state response to a sinusoidal road swept through speed (f = V/λ), with statistics.
    SweepSpeed(Box<frf::SweepArgs>),
    /// Road profiles: synthesis, PSD, ISO 8608 classification.
    #[command(subcommand)]
    Road(road::RoadCommand),
    /// RMS and PSD of channels on a random road at a speed (spectral method, two tracks).
    Random(Box<road::RandomArgs>),
    /// ISO 2631-1 metrics (a_w, VDV, MTVV, crest factor) of a measured acceleration recording, streamed.
    Comfort(Box<comfort::ComfortArgs>),
    /// Static equilibrium under gravity (Newton on the element laws): sag and load of every element.
    Statics(ModelArgs),
    /// Characteristic curve of an element: force vs deflection (at rest) or vs rate.
    ElementCurve(Box<laws::CurveArgs>),
    /// Time-domain simulation over a road at speed and/or force inputs (linear or nonlinear).
    Simulate(Box<simulate::SimulateArgs>),
    /// Frequency weighting of ISO 2631-1 / ISO 8041 (wk, wd, wf, wc, we, wj, wb, wm): magnitude and phase.
    Weighting(weighting::WeightingArgs),
    /// The ride report: every study of a model in one self-contained HTML page with plots, and
    /// every number in CSV/JSON beside it (default: full-car-10dof, ISO 8608 class C, 40–120 km/h).
    Report(Box<report::ReportArgs>),
    /// Stepped-sine sweep up and/or down (time domain, state carried): max |y|, harmonics, jumps.
    SweepSine(Box<nonlinear::SweepSineArgs>),
    /// Harmonic balance with continuation: periodic response, stability, folds.
    Hb(Box<nonlinear::HbArgs>),
    /// Duffing pulse responses: RK4 against the ultraspherical approximation.
    Duffing(Box<nonlinear::DuffingArgs>),
    /// Export M, C, K, the road-input matrices, the state-space form and the channel rows.
    Matrices {
        /// Model file or preset name.
        model: String,
        /// Only json is supported.
        #[arg(long, value_enum, default_value = "json")]
        format: Format,
        #[arg(long)]
        out: Option<PathBuf>,
    },
}

fn run(cli: Cli) -> Result<(), io::CliError> {
    match cli.command {
        Command::Presets(o) => commands::presets(&o),
        Command::Show { name } => commands::show(&name),
        Command::Check { model } => commands::check(&model),
        Command::Modes(a) => commands::modes(&a),
        Command::Channels(a) => commands::channels(&a),
        Command::Excite(args) => excite::run(&args),
        Command::Frf(args) => frf::run(&args),
        Command::SweepSpeed(args) => frf::sweep(&args),
        Command::Road(cmd) => road::run(&cmd),
        Command::Comfort(args) => comfort::run(&args),
        Command::Simulate(args) => simulate::run(&args),
        Command::SweepSine(args) => nonlinear::sweep_sine(&args),
        Command::Hb(args) => nonlinear::hb(&args),
        Command::Duffing(args) => nonlinear::duffing(&args),
        Command::Statics(a) => laws::statics(&a),
        Command::ElementCurve(args) => laws::element_curve(&args),
        Command::Weighting(a) => weighting::weighting(&a),
        Command::Random(args) => road::random(&args),
        Command::Report(args) => report::run(&args),
        Command::Matrices { model, format, out } => {
            commands::matrices(&model, format, out.as_deref())
        }
    }
}

/// glibc returns large freed blocks to the operating system (they are `mmap`ed, and the heap is
/// trimmed above 128 KiB), so every large result of a repeated computation (a `--vary` family,
/// a speed sweep, a benchmark loop) is page-faulted in again; on a virtual machine the faults of
/// a 16 MB result cost more than computing it. Serve blocks up to 32 MiB (glibc's largest
/// threshold) from the heap and keep up to 1 GiB of freed memory for re-use. Other platforms
/// keep their allocator's defaults.
fn tune_allocator() {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    // SAFETY: `mallopt` only changes allocator parameters; it is called before any thread
    // starts. A refused value leaves the default in place, which is harmless.
    unsafe {
        libc::mallopt(libc::M_MMAP_THRESHOLD, 32 << 20);
        libc::mallopt(libc::M_TRIM_THRESHOLD, 1 << 30);
    }
}

fn main() -> ExitCode {
    tune_allocator();
    let cli = Cli::parse_from(io::negative_values(
        &<Cli as clap::CommandFactory>::command(),
        std::env::args_os(),
    ));
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}
