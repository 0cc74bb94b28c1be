//! The jounce ride report, rendered: a [`ReportResult`] (and the model file it was computed
//! from) → files, as `(relative path, bytes)`. Pure rendering: no I/O, no computation beyond
//! arranging the study results for people.
//!
//! `index.html` is self-contained (inline CSS and SVG, no script, no network), so it opens from
//! disk anywhere; `data/` holds every number: one JSON per section (the section's results as
//! the studies serialise them) and one CSV per table, at full precision; `model.toml` is the
//! model file used.

mod html;
mod schematic;

use jounce::study::comfort::ChannelComfort;
use jounce::study::report::{
    ComfortSection, FrfSection, ModelSection, NonlinearSection, RandomSection, ReportResult,
    Section,
};
use jounce::study::{Table, Tabular};
use jounce_plot::{Curve, PlotSpec};
use serde::Serialize;

use html::esc;

/// Rows of a table shown in the page (the CSV holds all).
const MAX_ROWS: usize = 60;

/// The files being produced and the page being written.
struct Out {
    files: Vec<(String, Vec<u8>)>,
}

impl Out {
    /// Add a table's CSV under `data/`, returning its path.
    fn csv(&mut self, t: &Table) -> String {
        let path = format!("data/{}.csv", file_stem(&t.name));
        let mut s = String::new();
        let row = |cells: Vec<String>| {
            cells
                .iter()
                .map(String::as_str)
                .map(csv_field)
                .collect::<Vec<_>>()
                .join(",")
                + "\n"
        };
        s += &row(t.columns.iter().map(|c| c.name.clone()).collect());
        for i in 0..t.n_rows() {
            s += &row(t.columns.iter().map(|c| c.csv_cell(i)).collect());
        }
        self.files.push((path.clone(), s.into_bytes()));
        path
    }

    /// A table in the page (and its CSV).
    fn table(&mut self, t: &Table) -> String {
        let path = self.csv(t);
        format!(
            "<h3>{}</h3>{}",
            esc(&capitalise(&t.description)),
            html::table(t, MAX_ROWS, &path)
        )
    }

    /// A section's JSON under `data/`, compact (these files are for programs; the pretty form
    /// doubled the report's size, 9 MB of the random section's 4,000-point PSDs alone).
    fn json(&mut self, name: &str, v: &impl Serialize) -> Result<String, String> {
        let path = format!("data/{name}.json");
        let text = serde_json::to_string(v).map_err(|e| format!("{name}: {e}"))?;
        self.files.push((path.clone(), text.into_bytes()));
        Ok(path)
    }
}

fn capitalise(s: &str) -> String {
    let mut c = s.chars();
    match c.next() {
        Some(f) => f.to_uppercase().collect::<String>() + c.as_str(),
        None => String::new(),
    }
}

/// A file name from a table name (letters, digits, `-`, `_`).
fn file_stem(s: &str) -> String {
    s.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One plot as an inline SVG figure.
fn plot(
    name: &str,
    title: &str,
    x: &str,
    y: &str,
    log: (bool, bool),
    curves: Vec<Curve>,
) -> Result<String, String> {
    let svg = jounce_plot::svg(&PlotSpec::new(title.to_string(), x, y, log), &curves)
        .map_err(|e| format!("plot `{name}`: {e}"))?;
    // The XML prolog is not allowed inside HTML.
    let svg = svg.trim_start_matches(|c| c != '<');
    let svg = match svg.strip_prefix("<?xml") {
        Some(rest) => rest.split_once("?>").map_or(rest, |(_, r)| r).trim_start(),
        None => svg,
    };
    Ok(format!(
        "<figure class=\"plot\" data-plot=\"{}\">{svg}<figcaption>{}</figcaption></figure>",
        esc(name),
        esc(title)
    ))
}

fn skipped(reason: &str) -> String {
    format!(
        "<div class=\"skipped\"><strong>Not computed for this model:</strong> {}</div>",
        esc(reason)
    )
}

fn method(text: &str) -> String {
    format!("<p class=\"method\">{}</p>", esc(text))
}

fn kmh(v: f64) -> String {
    format!("{:.0} km/h", v * 3.6)
}

/// Render the report: `index.html`, `model.toml` and `data/*` (JSON per section, CSV per
/// table). `model_toml` is the text of the model file the report was computed from.
pub fn render(r: &ReportResult, model_toml: &str) -> Result<Vec<(String, Vec<u8>)>, String> {
    let mut out = Out { files: Vec::new() };
    let mut body = String::new();
    let speeds: Vec<String> = r.speeds_m_per_s.iter().map(|v| kmh(*v)).collect();
    let sections: [(&str, &str, String); 7] = [
        ("model", "Model", model(&mut out, r, model_toml)?),
        ("modes", "Modes", modes(&mut out, r)?),
        ("frf", "Frequency response", frf(&mut out, r)?),
        ("random", "Random road", random(&mut out, r)?),
        ("comfort", "Comfort (ISO 2631)", comfort(&mut out, r)?),
        ("sweep", "Sinusoidal-road speed sweep", sweep(&mut out, r)?),
        ("nonlinear", "Nonlinear model", nonlinear(&mut out, r)?),
    ];
    let mut nav = String::new();
    for (id, title, content) in &sections {
        nav += &format!("<a href=\"#{id}\">{}</a>", esc(title));
        body += &format!(
            "<section id=\"{id}\"><h2>{}</h2>{content}</section>\n",
            esc(title)
        );
    }
    let page = format!(
        "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><meta name=\"viewport\" content=\"width=device-width, initial-scale=1\"><title>Ride report: {name}</title><style>{css}</style></head><body>\
<header><h1>Ride report: {name}</h1><p>{desc}</p><p>Random road {road} (independent tracks) at {speeds}; reference speed {vref}; comfort judged at {seats}.</p></header>\
<nav>{nav}</nav><main>{body}</main>\
<footer>Made by jounce {version}. Every number of this page, at full precision, is in the <code>data/</code> folder beside it (one JSON per section, one CSV per table); the model file is <a href=\"model.toml\">model.toml</a>.</footer></body></html>\n",
        name = esc(&r.model),
        css = html::CSS,
        desc = esc(&r.model_section.description),
        road = esc(&r.road),
        speeds = esc(&speeds.join(", ")),
        vref = esc(&kmh(r.reference_speed_m_per_s)),
        seats = esc(&r.seat_channels.join(", ")),
        version = env!("CARGO_PKG_VERSION"),
    );
    let mut files = vec![
        ("index.html".to_string(), page.into_bytes()),
        ("model.toml".to_string(), model_toml.as_bytes().to_vec()),
    ];
    files.append(&mut out.files);
    Ok(files)
}

fn model(out: &mut Out, r: &ReportResult, toml: &str) -> Result<String, String> {
    let m: &ModelSection = &r.model_section;
    out.json("model", m)?;
    let mut s = method(&format!(
        "The model as read from its file (SI units): bodies, elements and road contacts; the static equilibrium under gravity g = {} m/s² (Newton on the element laws, about which every frequency-domain section is computed); per corner the static sag and loads (suspension and tire in series, sprung weight shared by the static solution).",
        m.gravity_m_per_s2
    ));
    s += "<table class=\"kv\">";
    s += &format!("<tr><td>name</td><td>{}</td></tr>", esc(&m.name));
    s += &format!(
        "<tr><td>description</td><td>{}</td></tr>",
        esc(&m.description)
    );
    if let Some(src) = &m.source {
        s += &format!("<tr><td>source</td><td>{}</td></tr>", esc(src));
    }
    let mass: f64 = m.bodies.iter().map(|b| b.mass_kg).sum();
    s += &format!(
        "<tr><td>total mass</td><td>{mass} kg ({} bodies, {} elements, {} road contacts)</td></tr></table>",
        m.bodies.len(),
        m.elements.len(),
        m.contacts.len()
    );
    s += &format!(
        "<h3>Schematic</h3><figure class=\"schematic\" data-plot=\"schematic\">{}<figcaption>The model drawn from its geometry: bodies at their centres of gravity, points, elements between their ends, road contacts.</figcaption></figure>",
        schematic::svg(m)
    );
    let tables = m.tables();
    for t in &tables {
        s += &out.table(t);
    }
    if let Some(reason) = m.statics.skipped() {
        s += skipped(&format!("static equilibrium: {reason}")).as_str();
    }
    s += &format!(
        "<details><summary>The model file (TOML)</summary><pre class=\"toml\">{}</pre></details>",
        esc(toml)
    );
    Ok(s)
}

fn modes(out: &mut Out, r: &ReportResult) -> Result<String, String> {
    let mut s = method("Undamped modes from K·φ = ω²·M·φ (Cholesky of M, symmetric eigenproblem); damped frequencies and damping ratios from the eigenvalues of the state matrix, each paired with its undamped mode by MAC; the dominant DOF and the energy distribution are the kinetic-energy fractions of each DOF in the mode shape.");
    let m = match &r.modes {
        Section::Skipped { reason } => return Ok(s + &skipped(reason)),
        Section::Done { result } => result,
    };
    out.json("modes", m)?;
    let tables = m.tables();
    let t = &tables[0];
    // The modes table without the energy columns, then the energy distribution shaded.
    let mut main = t.clone();
    main.columns
        .retain(|c| !c.name.starts_with("energy_fraction:"));
    out.csv(t);
    s += &format!(
        "<h3>Natural frequencies, damping and dominant DOF</h3>{}",
        html::table(&main, MAX_ROWS, &format!("data/{}.csv", file_stem(&t.name)))
    );
    s += "<h3>Energy distribution per mode (kinetic-energy fraction of each DOF)</h3><div class=\"table-wrap\"><table class=\"data energy\" data-table=\"energy\"><thead><tr><th>mode</th><th>f (Hz)</th>";
    for d in &m.modal.dofs {
        s += &format!("<th>{}</th>", esc(d));
    }
    s += "</tr></thead><tbody>";
    for (i, mode) in m.modal.modes.iter().enumerate() {
        s += &format!(
            "<tr><td class=\"num\">{}</td><td class=\"num\">{:.3}</td>",
            i + 1,
            mode.undamped_hz
        );
        for e in &mode.energy_fractions {
            let alpha = e.clamp(0.0, 1.0);
            s += &format!(
                "<td class=\"num\" style=\"background:rgba(31,119,180,{alpha:.3})\">{e:.3}</td>"
            );
        }
        s += "</tr>";
    }
    s += "</tbody></table></div>";
    if tables.len() > 1 && tables[1].n_rows() > 0 {
        s += &out.table(&tables[1]);
    }
    Ok(s)
}

fn frf(out: &mut Out, r: &ReportResult) -> Result<String, String> {
    let mut s = method(&format!(
        "Frequency response by modal superposition (checked against the direct solve). Per corner, on the road under its own tire: isolation (sprung displacement / road), suspension travel (deflection / road) and road holding (dynamic tire load / static load, per metre of road). Seats: seat acceleration per metre of road on every contact at {} with the wheelbase delay, tracks in phase.",
        kmh(r.reference_speed_m_per_s)
    ));
    let f: &FrfSection = match &r.frf {
        Section::Skipped { reason } => return Ok(s + &skipped(reason)),
        Section::Done { result } => result,
    };
    out.json("frf", f)?;
    s += "<div class=\"grid\">";
    match &f.corners {
        Section::Done { result } => {
            for (gain, title, unit) in [
                ("isolation", "isolation per corner", "m/m"),
                ("travel", "suspension travel per corner", "m/m"),
                (
                    "tire-load",
                    "road holding: dynamic / static tire load",
                    "1/m",
                ),
            ] {
                let curves: Vec<Curve> = (result.outputs.iter())
                    .filter(|c| c.name.starts_with(&format!("{gain}:")))
                    .map(|c| {
                        Curve::new(
                            c.name.clone(),
                            result.frequency_hz.clone(),
                            c.magnitude.clone(),
                        )
                    })
                    .collect();
                s += &plot(
                    &format!("frf-{gain}"),
                    &format!("{}: {title}", r.model),
                    "frequency (Hz)",
                    &format!("|gain| ({unit})"),
                    (true, true),
                    curves,
                )?;
            }
        }
        Section::Skipped { reason } => s += &skipped(&format!("corner gains: {reason}")),
    }
    match &f.seats {
        Section::Done { result } => {
            let curves = (result.outputs.iter())
                .map(|c| {
                    Curve::new(
                        c.name.clone(),
                        result.frequency_hz.clone(),
                        c.magnitude.clone(),
                    )
                })
                .collect();
            s += &plot(
                "frf-seats",
                &format!(
                    "{}: seats, road at {}",
                    r.model,
                    kmh(r.reference_speed_m_per_s)
                ),
                "frequency (Hz)",
                "|acceleration / road| (m/s² per m)",
                (true, true),
                curves,
            )?;
        }
        Section::Skipped { reason } => s += &skipped(&format!("seats: {reason}")),
    }
    s += "</div>";
    for (part, res) in [("corners", f.corners.done()), ("seats", f.seats.done())] {
        let Some(res) = res else { continue };
        let mut t = res.tables();
        t[0].name = format!("frf_{part}");
        t[1].name = format!("frf_{part}_summary");
        out.csv(&t[0]);
        s += &out.table(&t[1]);
    }
    Ok(s)
}

fn random(out: &mut Out, r: &ReportResult) -> Result<String, String> {
    let mut s = method(&format!(
        "Response to the random road {} on independent left and right tracks (each with the road's elevation spectrum; the rear wheels see the front profile delayed by the wheelbase) by the spectral method S_y = H·S_road·Hᴴ over 0.05–100 Hz: RMS body and seat acceleration, ISO 2631-1 weighted a_w of the seats (from the comfort study, 0.5–80 Hz), the estimated VDV 1.4·a_w·T^¼, suspension travel against the travel to the nearer stop (if the model has stops) and the dynamic over the static tire load.",
        r.road
    ));
    let sec: &RandomSection = match &r.random {
        Section::Skipped { reason } => return Ok(s + &skipped(reason)),
        Section::Done { result } => result,
    };
    out.json("random", sec)?;
    let v: Vec<f64> = sec.speeds.iter().map(|x| x.speed_m_per_s * 3.6).collect();
    s += "<div class=\"grid\">";
    type Value = fn(&jounce::study::report::RandomRow) -> Option<f64>;
    let groups: [(&str, &str, &str, Value); 4] = [
        (
            "seat acceleration",
            "RMS seat acceleration",
            "RMS (m/s²)",
            |x| Some(x.rms),
        ),
        (
            "body acceleration",
            "RMS body acceleration",
            "RMS (m/s²)",
            |x| Some(x.rms),
        ),
        (
            "suspension travel",
            "RMS suspension travel",
            "RMS (m)",
            |x| Some(x.rms),
        ),
        (
            "tire load",
            "dynamic / static tire load (RMS)",
            "ratio (1)",
            |x| x.dynamic_over_static,
        ),
    ];
    for (q, title, ylabel, value) in groups {
        let mut channels: Vec<&str> = Vec::new();
        for row in sec.summary.iter().filter(|x| x.quantity == q) {
            if !channels.contains(&row.channel.as_str()) {
                channels.push(&row.channel);
            }
        }
        if channels.is_empty() {
            continue;
        }
        let curves = channels
            .iter()
            .map(|c| {
                let y = (sec.summary.iter())
                    .filter(|x| x.quantity == q && x.channel == *c)
                    .map(|x| value(x).unwrap_or(f64::NAN))
                    .collect();
                Curve::new(*c, v.clone(), y)
            })
            .collect();
        s += &plot(
            &format!("random-{}", q.replace(' ', "-")),
            &format!("{}: {title} on {}", r.model, r.road),
            "speed (km/h)",
            ylabel,
            (false, false),
            curves,
        )?;
    }
    if let Some(seat) = r.seat_channels.first() {
        let curves = (sec.speeds.iter())
            .filter_map(|sp| {
                let o = sp.response.outputs.iter().find(|o| &o.name == seat)?;
                Some(Curve::new(
                    kmh(sp.speed_m_per_s),
                    sp.response.frequency_hz.clone(),
                    o.psd.clone(),
                ))
            })
            .collect();
        s += &plot(
            "random-psd",
            &format!("{}: {seat} PSD on {}", r.model, r.road),
            "frequency (Hz)",
            "PSD ((m/s²)²/Hz)",
            (true, true),
            curves,
        )?;
    }
    s += "</div>";
    for t in sec.tables() {
        s += &out.table(&t);
    }
    for sp in &sec.speeds {
        let mut t = sp.response.tables().remove(0);
        t.name = format!("random_psd_{:.0}kmh", sp.speed_m_per_s * 3.6);
        out.csv(&t);
    }
    s += "<p class=\"csv\">PSDs of every channel at each speed: ";
    let links: Vec<String> = (sec.speeds.iter())
        .map(|sp| {
            let p = format!("data/random_psd_{:.0}kmh.csv", sp.speed_m_per_s * 3.6);
            format!("<a href=\"{p}\">{p}</a>")
        })
        .collect();
    s += &links.join(", ");
    s += "</p>";
    Ok(s)
}

fn comfort(out: &mut Out, r: &ReportResult) -> Result<String, String> {
    let mut s = method("ISO 2631-1 on the random road: the seat acceleration PSD weighted by Wk (vertical) gives a_w, read against the comfort reactions of Annex C and the health guidance caution zone of Annex B (eq. B.1) for the exposure; the estimated VDV is 1.4·a_w·T^¼. Absorbed power (Pradko & Lee) against speed, with the speed where it reaches 6 W. The one-third-octave band RMS at the reference speed against the ISO 2631:1985 fatigue-decreased-proficiency boundaries. On the sinusoidal road of the speed sweep: Janeway's criterion (ratio > 1 fails) and absorbed power per speed.");
    let c: &ComfortSection = match &r.comfort {
        Section::Skipped { reason } => return Ok(s + &skipped(reason)),
        Section::Done { result } => result,
    };
    out.json("comfort", c)?;
    // The verdict per seat at each speed, in words.
    s += &format!("<p>Exposure {:.1} h. ", c.exposure_s / 3600.0);
    for (name, cc) in &c.random.channels {
        if let ChannelComfort::Random(rc) = cc {
            s += &format!(
                "<span class=\"verdict\">{}</span>: 6 W of absorbed power {}. ",
                esc(name),
                rc.ride_limit_6w_km_per_h
                    .map_or("is not reached at these speeds".to_string(), |v| format!(
                        "at {v:.0} km/h"
                    ))
            );
        }
    }
    s += "</p>";
    let tables = c.tables();
    s += &out.table(&tables[0]);
    s += "<div class=\"grid\">";
    let mut aw = Vec::new();
    let mut power = Vec::new();
    for (name, cc) in &c.random.channels {
        if let ChannelComfort::Random(rc) = cc {
            let v: Vec<f64> = rc.speeds_m_per_s.iter().map(|x| x * 3.6).collect();
            aw.push(Curve::new(
                name.clone(),
                v.clone(),
                rc.per_speed.iter().map(|p| p.a_w).collect(),
            ));
            power.push(Curve::new(
                name.clone(),
                v,
                rc.per_speed.iter().map(|p| p.absorbed_power_w).collect(),
            ));
        }
    }
    if let Some(first) = power.first() {
        let x = first.x.clone();
        let n = x.len();
        power.push(Curve::new("6 W", x, vec![6.0; n]));
    }
    s += &plot(
        "comfort-aw",
        &format!("{}: weighted a_w on {}", r.model, r.road),
        "speed (km/h)",
        "a_w (m/s²)",
        (false, false),
        aw,
    )?;
    s += &plot(
        "comfort-power",
        &format!("{}: absorbed power on {}", r.model, r.road),
        "speed (km/h)",
        "absorbed power (W)",
        (false, false),
        power,
    )?;
    if let Some(b) = c.boundaries_table() {
        let curves = jounce_plot::curves(&b, |col| col.label.clone());
        s += &plot(
            "comfort-boundaries",
            &format!("{}: ISO 2631:1985 boundaries", r.model),
            "band centre frequency (Hz)",
            "acceleration RMS (m/s²)",
            (true, true),
            curves,
        )?;
    }
    match &c.sine {
        Section::Done { result } => {
            let mut jw = Vec::new();
            for (name, cc) in &result.channels {
                if let ChannelComfort::Sine(sc) = cc {
                    let pts: Vec<_> = sc.points.iter().filter(|p| p.janeway.is_some()).collect();
                    jw.push(Curve::new(
                        name.clone(),
                        pts.iter().map(|p| p.speed_m_per_s * 3.6).collect(),
                        pts.iter().map(|p| p.janeway.unwrap_or(f64::NAN)).collect(),
                    ));
                }
            }
            if let Some(first) = jw.first() {
                let x = first.x.clone();
                let n = x.len();
                jw.push(Curve::new("limit 1", x, vec![1.0; n]));
            }
            s += &plot(
                "comfort-janeway",
                &format!("{}: Janeway ratio, sinusoidal road", r.model),
                "speed (km/h)",
                "Janeway ratio (1)",
                (false, true),
                jw,
            )?;
        }
        Section::Skipped { reason } => s += &skipped(&format!("sinusoidal road: {reason}")),
    }
    s += "</div>";
    if let Some(result) = c.sine.done() {
        s += "<ul>";
        for (name, cc) in &result.channels {
            if let ChannelComfort::Sine(sc) = cc {
                let j = &sc.janeway_exceeded_speed_ranges;
                s += &format!(
                    "<li>{}: on the sinusoidal road Janeway's limit is exceeded {}; 6 W of absorbed power {}; 1985 FDP boundaries exceeded: {}</li>",
                    esc(name),
                    if j.is_empty() { "nowhere".into() } else { esc(&j.join(", ")) },
                    sc.ride_limit_6w_km_per_h
                        .map_or("not reached".into(), |v| format!("from {v:.0} km/h")),
                    if sc.fdp_exceeded_speed_ranges.is_empty() {
                        "none".to_string()
                    } else {
                        esc(&sc
                            .fdp_exceeded_speed_ranges
                            .iter()
                            .map(|(l, r)| format!("{l} at {}", r.join(", ")))
                            .collect::<Vec<_>>()
                            .join("; "))
                    }
                );
            }
        }
        s += &format!(
            "</ul><p class=\"csv\">The 1985 boundaries are {}.</p>",
            esc(c.status_1985)
        );
    }
    for t in &tables[1..] {
        out.csv(t);
    }
    let links: Vec<String> = tables[1..]
        .iter()
        .map(|t| {
            let p = format!("data/{}.csv", file_stem(&t.name));
            format!("<a href=\"{p}\">{p}</a>")
        })
        .collect();
    s += &format!("<p class=\"csv\">Per speed: {}</p>", links.join(", "));
    Ok(s)
}

fn sweep(out: &mut Out, r: &ReportResult) -> Result<String, String> {
    let mut s = method("The steady-state amplitude of every DOF on a sinusoidal road z = A·sin(2πx/λ) under all wheels (tracks in phase, rear wheels delayed by the wheelbase), swept through speed so that the excitation frequency is V/λ, by modal superposition, as in the 10-DOF papers (seeds S1/S4).");
    let sw = match &r.sweep {
        Section::Skipped { reason } => return Ok(s + &skipped(reason)),
        Section::Done { result } => result,
    };
    out.json("sweep", sw)?;
    let v: Vec<f64> = sw.sweep.speed_m_per_s.iter().map(|x| x * 3.6).collect();
    s += "<div class=\"grid\">";
    for (unit, title) in [("m", "translations"), ("rad", "rotations")] {
        let curves: Vec<Curve> = (sw.sweep.outputs.iter())
            .filter(|o| o.unit == unit)
            .map(|o| Curve::new(o.name.clone(), v.clone(), o.amplitude.clone()))
            .collect();
        if curves.is_empty() {
            continue;
        }
        s += &plot(
            &format!("sweep-{unit}"),
            &format!(
                "{}: {title}, λ = {} m, A = {} mm",
                r.model,
                sw.sweep.wavelength_m,
                sw.sweep.amplitude_m * 1e3
            ),
            "speed (km/h)",
            &format!("amplitude ({unit})"),
            (false, false),
            curves,
        )?;
    }
    s += "</div>";
    let t = sw.tables();
    out.csv(&t[0]);
    s += &out.table(&t[1]);
    Ok(s)
}

fn nonlinear(out: &mut Out, r: &ReportResult) -> Result<String, String> {
    let mut s = method("For a model with nonlinear element laws: the static equilibrium by Newton on the laws, the force–deflection curve of every nonlinear element (±100 mm about its static deflection, the static point marked in the tables), and a time-domain simulation over a bump (Dormand–Prince 5(4) with event location) listing where tires lift off and stops engage.");
    let n: &NonlinearSection = match &r.nonlinear {
        Section::Skipped { reason } => return Ok(s + &skipped(reason)),
        Section::Done { result } => result,
    };
    out.json("nonlinear", n)?;
    s += "<div class=\"grid\">";
    for c in &n.curves {
        s += &plot(
            &format!("curve-{}", c.element),
            &format!("{}: {}", c.element, c.law),
            "deflection (compression, m)",
            "force (N)",
            (false, false),
            vec![Curve::new(
                c.element.clone(),
                c.x().to_vec(),
                c.force_n.clone(),
            )],
        )?;
    }
    match &n.simulation {
        Section::Done { result } => {
            if let Some(run) = result.runs.first() {
                let rec = &run.record;
                let curves = (rec.names.iter().zip(&rec.values))
                    .filter(|(name, _)| name.ends_with(".load"))
                    .map(|(name, v)| Curve::new(name.clone(), rec.time.clone(), v.clone()))
                    .collect();
                s += &plot(
                    "bump-loads",
                    &format!(
                        "{}: tire loads over {} at {}",
                        r.model,
                        n.bump,
                        kmh(n.speed_m_per_s)
                    ),
                    "time (s)",
                    "tire load (N)",
                    (false, false),
                    curves,
                )?;
            }
        }
        Section::Skipped { reason } => s += &skipped(&format!("bump simulation: {reason}")),
    }
    s += "</div>";
    let tables = n.tables();
    for t in &tables {
        if t.name.starts_with("curve_") {
            out.csv(t);
        } else {
            s += &out.table(t);
        }
    }
    if let Some(sim) = n.simulation.done() {
        let mut series = sim.series();
        series.name = "bump_series".into();
        out.csv(&series);
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use jounce::frequency::FrequencyGrid;
    use jounce::study::report::ReportRequest;

    fn files(preset: &str) -> Vec<(String, Vec<u8>)> {
        let model = jounce::model::presets::load(preset).unwrap().unwrap();
        let mut req = ReportRequest::new(&model);
        req.speeds = vec![15.0, 30.0];
        req.options.random_grid = FrequencyGrid::Log {
            from: 0.05,
            to: 100.0,
            points: 200,
        };
        req.options.sweep.points = 30;
        let r = req.run().unwrap();
        render(&r, jounce::model::presets::source(preset).unwrap()).unwrap()
    }

    #[test]
    fn the_page_holds_every_section_with_valid_svg_and_the_data_beside_it() {
        let f = files("full-car-10dof");
        let get = |p: &str| f.iter().find(|x| x.0 == p).map(|x| &x.1);
        let page = String::from_utf8(get("index.html").unwrap().clone()).unwrap();
        for id in [
            "model",
            "modes",
            "frf",
            "random",
            "comfort",
            "sweep",
            "nonlinear",
        ] {
            assert!(page.contains(&format!("<section id=\"{id}\">")), "{id}");
        }
        // Linear model: the nonlinear section says so, visibly.
        assert!(page.contains("Not computed for this model"));
        // No network, no script.
        assert!(
            !page.contains("http://")
                || page.matches("http://").count()
                    == page.matches("xmlns=\"http://www.w3.org/2000/svg\"").count()
        );
        assert!(!page.contains("<script"));
        // Every inline SVG parses as XML, and each plot has text (axis labels).
        let mut n = 0;
        for (i, _) in page.match_indices("<svg") {
            let end = page[i..].find("</svg>").unwrap() + i + 6;
            let doc = roxmltree::Document::parse(&page[i..end]).unwrap();
            assert!(doc.descendants().filter(|d| d.has_tag_name("text")).count() > 3);
            n += 1;
        }
        assert!(n >= 10, "{n} SVGs");
        // The data: one JSON per computed section, the model file.
        for p in [
            "data/model.json",
            "data/modes.json",
            "data/frf.json",
            "data/random.json",
            "data/comfort.json",
            "data/sweep.json",
            "model.toml",
        ] {
            assert!(get(p).is_some(), "{p}");
        }
        assert!(get("data/nonlinear.json").is_none());
        // Every link of the page to data/ is a file.
        for (i, _) in page.match_indices("href=\"data/") {
            let rest = &page[i + 6..];
            let p = &rest[..rest.find('"').unwrap()];
            assert!(get(p).is_some(), "{p}");
        }
        // The modes CSV holds the modes study's frequencies at full precision.
        let model = jounce::model::presets::load("full-car-10dof")
            .unwrap()
            .unwrap();
        let m = jounce::study::modes::run(&model).unwrap();
        let csv = String::from_utf8(get("data/modes.csv").unwrap().clone()).unwrap();
        let line1: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
        assert_eq!(
            line1[1].parse::<f64>().unwrap(),
            m.modal.modes[0].undamped_hz
        );
    }

    #[test]
    fn a_nonlinear_model_gets_curves_and_a_bump() {
        let f = files("full-car-7dof-nonlinear");
        let page =
            String::from_utf8(f.iter().find(|x| x.0 == "index.html").unwrap().1.clone()).unwrap();
        assert!(page.contains("data-plot=\"bump-loads\""));
        assert!(page.contains("data-plot=\"curve-tire_fl\""));
        assert!(page.contains("lift-off"));
        assert!(f.iter().any(|x| x.0 == "data/bump_series.csv"));
    }

    #[test]
    fn csv_fields_are_quoted_when_needed() {
        assert_eq!(csv_field("a,b"), "\"a,b\"");
        assert_eq!(csv_field("say \"x\""), "\"say \"\"x\"\"\"");
        assert_eq!(csv_field("1.5"), "1.5");
        assert_eq!(html::esc("<a & 'b'>"), "&lt;a &amp; &#39;b&#39;&gt;");
    }
}
