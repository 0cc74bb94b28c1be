//! One function per subcommand: arguments to a library study, the result to a writer.

use std::io::Write;
use std::path::Path;

use serde::{Serialize, Serializer};

use jounce::model::presets;
use jounce::model::state_space::StateSpace;
use jounce::study::matrices::{ChannelRows, Channels, Matrices, ModelSummary, Presets};
use jounce::study::modes::{self, ModesResult};
use jounce::study::Table;

use crate::io::{load_model, write_atomically, write_output, CliError};
use crate::{write, Format, ModelArgs, Output};

pub fn presets(o: &Output) -> Result<(), CliError> {
    if o.format == Format::Json {
        let text = write::json(&Presets::all(), true, false)?;
        return write_output(o.out.as_deref(), &text, None);
    }
    let how = "\nPrint one with `jounce show NAME`; use it as MODEL in any command.\n";
    o.write(&Presets::all(), true, None, |t| write::text(&t[0]) + how)
}

pub fn show(name: &str) -> Result<(), CliError> {
    match presets::source(name) {
        Some(src) => write_output(None, src, None),
        None => Err(CliError::new(format!(
            "error: no preset named `{name}`\n  = help: presets: {}",
            presets::names().join(", ")
        ))),
    }
}

/// Validate a model: every problem of a file at once (`Model::problems`), or the summary and
/// any warnings (ill-conditioning, implausible static deflections).
pub fn check(arg: &str) -> Result<(), CliError> {
    let loaded = match load_model(arg) {
        Ok(l) => l,
        Err(first) => {
            // A file that fails: list all of its problems, not only the first.
            let Ok(src) = std::fs::read_to_string(arg) else {
                return Err(first);
            };
            let all = jounce::Model::problems(&src);
            if all.len() <= 1 {
                return Err(first);
            }
            let text: Vec<String> = all.iter().map(|e| e.render(arg, &src)).collect();
            let n = all.len();
            return Err(CliError(format!("{}{arg}: {n} problems", text.concat())));
        }
    };
    let s = ModelSummary::of(&loaded.model);
    let mut text = format!(
        "{arg}: ok — {} bodies, {} DOFs, {} road contacts, {} elements, {} channels\n",
        s.bodies, s.dofs, s.contacts, s.elements, s.channels
    );
    for w in loaded.model.warnings() {
        text.push_str(&format!("{arg}: warning: {w}\n"));
    }
    write_output(None, &text, None)
}

/// `jounce modes`: a model, where the result goes, and the cut-off.
#[derive(clap::Args)]
pub struct ModesArgs {
    #[command(flatten)]
    pub model: ModelArgs,
    /// Only the modes whose undamped natural frequency is at most this (e.g. `20`, `20Hz`,
    /// `1.5kHz`): on a large model much faster than all of them, with the same values.
    #[arg(long, value_name = "FREQUENCY")]
    pub below: Option<String>,
}

pub fn modes(args: &ModesArgs) -> Result<(), CliError> {
    let a = &args.model;
    let below_hz = match &args.below {
        Some(text) => Some(
            jounce::units::parse_quantity(text, jounce::units::Dimension::Frequency)
                .map_err(|e| CliError::new(format!("error: --below: {e}")))?,
        ),
        None => None,
    };
    let loaded = crate::frf::linearised(&a.model)?;
    let r = modes::ModesRequest { below_hz }
        .run(&loaded.model)
        .map_err(|e| write::fail(&e, Some(&a.model), &[]))?;
    a.output
        .write(&r, true, loaded.path.as_deref(), |t| modes_text(&r, &t[0]))
}

/// The modes table, the energy matrix (DOF × mode) and the corner estimates.
fn modes_text(r: &ModesResult, modes: &Table) -> String {
    let m = &r.modal;
    let damping = match m.proportional_damping {
        true => "proportional (real modes)",
        false => "non-proportional (complex modes; shapes below are undamped)",
    };
    let (dofs, n) = (m.dofs.len(), m.modes.len());
    let mut s = format!(
        "{}: {dofs} DOFs, {n} modes; damping is {damping}\n\n",
        r.model
    );
    let mut t = modes.clone();
    t.columns.truncate(6);
    let peak =
        |i: usize| (m.modes[i].energy_fractions.iter().cloned()).fold(f64::NEG_INFINITY, f64::max);
    s += &write::text_with(&t, |name, i, cell| match name {
        "dominant_dof" => format!("{cell} ({:.0} %)", 100.0 * peak(i)),
        _ => cell,
    });

    s.push_str("\nKinetic energy per DOF, % of each undamped mode:\n");
    let header: Vec<String> = std::iter::once("DOF".into())
        .chain((1..=n).map(|i| i.to_string()))
        .collect();
    let rows = m.dofs.iter().enumerate().map(|(d, name)| {
        let cells = m.modes.iter().map(|x| match 100.0 * x.energy_fractions[d] {
            v if v.abs() < 0.05 => ".".into(),
            v => format!("{v:.1}"),
        });
        std::iter::once(name.clone()).chain(cells).collect()
    });
    s += &write::table(&header.join("|"), &[0], rows);
    if !r.corners.is_empty() {
        s.push_str(
            "\nCorner estimates (ride rate RR = ks·kt/(ks+kt), fn = √(RR·g/W)/2π, W = static sprung load):\n",
        );
        let header = "tire|ks N/m|kt N/m|RR N/m|W N|static defl. mm|ride Hz|rigid-tire Hz|wheel hop Hz|2-DOF exact Hz";
        s += &write::table(
            header,
            &[0],
            r.corners.iter().map(|c| {
                vec![
                    c.tire.clone(),
                    format!("{:.0}", c.suspension_rate_n_per_m),
                    format!("{:.0}", c.tire_rate_n_per_m),
                    format!("{:.1}", c.ride_rate_n_per_m),
                    format!("{:.1}", c.sprung_load_n),
                    format!("{:.1}", 1000.0 * c.static_deflection_m),
                    format!("{:.3}", c.ride_hz),
                    format!("{:.3}", c.suspension_only_hz),
                    format!("{:.2}", c.wheel_hop_hz),
                    format!("{:.3} / {:.2}", c.quarter_car_hz[0], c.quarter_car_hz[1]),
                ]
            }),
        );
    }
    s
}

pub fn channels(a: &ModelArgs) -> Result<(), CliError> {
    let loaded = load_model(&a.model)?;
    let c = Channels::of(&loaded.model);
    a.output
        .write(&c, true, loaded.path.as_deref(), |t| write::text(&t[0]))
}

pub fn matrices(arg: &str, format: Format, out: Option<&Path>) -> Result<(), CliError> {
    if format != Format::Json {
        return Err(CliError::new(
            "error: `jounce matrices` writes JSON only\n  = help: use --format json",
        ));
    }
    let loaded = load_model(arg)?;
    let (m, ss) =
        Matrices::without_channels(&loaded.model).map_err(|e| write::fail(&e, Some(arg), &[]))?;
    // Streamed: the export of a 1,000-DOF model is hundreds of MB of text; building it as one
    // `serde_json::Value` and then one string took 2.8 GB, and holding every channel's dense
    // rows another 800 MB (W6's 1,000-DOF ladder), so each channel's rows are made as they are
    // written. `SortedMatrices` writes the same bytes (keys sorted, pretty, final newline) as
    // `write::json(&Matrices::of(model), true, true)`.
    let sorted = SortedMatrices {
        m: &m,
        channels: ChannelSource::Lazy(loaded.model.channels(), &ss),
    };
    let write = |w: &mut dyn Write| -> std::io::Result<()> {
        let mut w = std::io::BufWriter::with_capacity(1 << 16, w);
        serde_json::to_writer_pretty(&mut w, &sorted)?;
        w.write_all(b"\n")?;
        w.flush()
    };
    match out {
        None => match write(&mut std::io::stdout().lock()) {
            Ok(()) => Ok(()),
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            Err(e) => Err(CliError::new(format!(
                "error: cannot write to standard output: {e}"
            ))),
        },
        Some(out) => write_atomically(out, loaded.path.as_deref(), |tmp| {
            let mut f = std::fs::File::create(tmp).map_err(|e| e.to_string())?;
            write(&mut f).map_err(|e| e.to_string())?;
            f.sync_all().map_err(|e| e.to_string())
        }),
    }
}

/// [`Matrices`] serialised with every object's keys in alphabetical order (what
/// `serde_json::to_value` gives), field by field, so nothing larger than one channel's rows is
/// ever held as a `serde_json::Value`.
struct SortedMatrices<'a> {
    m: &'a Matrices,
    channels: ChannelSource<'a>,
}

/// Where the channels' rows come from: made one at a time from the state space, or the ones
/// [`Matrices::of`] holds.
enum ChannelSource<'a> {
    Lazy(&'a [jounce::model::Channel], &'a StateSpace),
    #[cfg(test)]
    Held,
}

impl Serialize for SortedMatrices<'_> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::{Error, SerializeMap, SerializeSeq};
        let m = self.m;
        struct Lazy<'b>(&'b [jounce::model::Channel], &'b StateSpace);
        impl Serialize for Lazy<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut seq = s.serialize_seq(Some(self.0.len()))?;
                for c in self.0 {
                    let rows = ChannelRows::of(self.1, c);
                    seq.serialize_element(&serde_json::to_value(&rows).map_err(S::Error::custom)?)?;
                }
                seq.end()
            }
        }
        struct Each<'b, T>(&'b [T]);
        impl<T: Serialize> Serialize for Each<'_, T> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let mut seq = s.serialize_seq(Some(self.0.len()))?;
                for x in self.0 {
                    seq.serialize_element(&serde_json::to_value(x).map_err(S::Error::custom)?)?;
                }
                seq.end()
            }
        }
        struct StateSpaceMap<'b>(&'b jounce::study::matrices::StateSpaceRows);
        impl Serialize for StateSpaceMap<'_> {
            fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
                let r = self.0;
                let mut map = s.serialize_map(Some(4))?;
                map.serialize_entry("a", &r.a)?;
                map.serialize_entry("b", &r.b)?;
                map.serialize_entry("inputs", &r.inputs)?;
                map.serialize_entry("states", &r.states)?;
                map.end()
            }
        }
        let mut map = s.serialize_map(Some(13))?;
        match self.channels {
            ChannelSource::Lazy(channels, ss) => {
                map.serialize_entry("channels", &Lazy(channels, ss))?
            }
            #[cfg(test)]
            ChannelSource::Held => map.serialize_entry("channels", &Each(&m.channels))?,
        }
        map.serialize_entry("contacts", &Each(&m.contacts))?;
        map.serialize_entry("damping", &m.damping)?;
        map.serialize_entry("dofs", &m.dofs)?;
        map.serialize_entry("equation", &m.equation)?;
        map.serialize_entry("gravity_m_per_s2", &m.gravity_m_per_s2)?;
        map.serialize_entry("mass", &m.mass)?;
        map.serialize_entry("model", &m.model)?;
        map.serialize_entry("road_damping", &m.road_damping)?;
        map.serialize_entry("road_stiffness", &m.road_stiffness)?;
        map.serialize_entry("state_space", &StateSpaceMap(&m.state_space))?;
        map.serialize_entry("stiffness", &m.stiffness)?;
        map.serialize_entry("units", &m.units)?;
        map.end()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The streamed export is byte for byte the sorted, pretty JSON of the whole result (a field
    /// added to `Matrices` but not to `SortedMatrices` fails here), with the channels' rows
    /// held or made one at a time.
    #[test]
    fn streamed_matrices_equal_the_sorted_json() {
        for name in ["quarter-car", "full-car-10dof", "full-car-7dof-nonlinear"] {
            let model = presets::load(name).unwrap().unwrap();
            let m = Matrices::of(&model).unwrap();
            let whole = write::json(&m, true, true).unwrap();
            let held = SortedMatrices {
                m: &m,
                channels: ChannelSource::Held,
            };
            let streamed = serde_json::to_string_pretty(&held).unwrap() + "\n";
            assert_eq!(streamed, whole, "{name}");
            let (bare, ss) = Matrices::without_channels(&model).unwrap();
            assert!(bare.channels.is_empty());
            let lazy = SortedMatrices {
                m: &bare,
                channels: ChannelSource::Lazy(model.channels(), &ss),
            };
            let streamed = serde_json::to_string_pretty(&lazy).unwrap() + "\n";
            assert_eq!(streamed, whole, "{name} (rows made while writing)");
        }
    }
}
