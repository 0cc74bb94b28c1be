//! `jounce-fuzz`: structure-aware mutation fuzzing of jounce's parsers.
//!
//! Each target feeds mutated inputs to a parser inside `catch_unwind` and fails on the first
//! panic (the input is written to `--crashes DIR` for reproduction). The harness is feedback
//! driven by outcomes: an input whose result is new (accepted, or an error message not seen
//! before, with numbers masked) joins the corpus and is mutated further, so mutations walk into
//! the validation rules rather than staying at the first syntax error.
//!
//! ```text
//! jounce-fuzz model --iterations 1000000 --seed 1
//! jounce-fuzz all --seconds 5          # the CI smoke
//! ```

mod mutate;
mod targets;

use std::collections::HashSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;
use std::time::{Duration, Instant};

use rand::rngs::ChaCha8Rng;
use rand::{RngExt, SeedableRng};

struct Options {
    targets: Vec<String>,
    iterations: u64,
    seconds: Option<f64>,
    seed: u64,
    crashes: PathBuf,
}

fn usage() -> String {
    format!(
        "usage: jounce-fuzz TARGET|all [--iterations N] [--seconds S] [--seed N] [--crashes DIR]\n  targets: {}",
        targets::names().join(", ")
    )
}

fn parse_args() -> Result<Options, String> {
    let mut args = std::env::args().skip(1);
    let target = args.next().ok_or_else(usage)?;
    let targets = if target == "all" {
        targets::names().iter().map(|s| s.to_string()).collect()
    } else if targets::names().contains(&target.as_str()) {
        vec![target]
    } else {
        return Err(format!("unknown target `{target}`\n{}", usage()));
    };
    let mut o = Options {
        targets,
        iterations: u64::MAX,
        seconds: None,
        seed: 1,
        crashes: PathBuf::from("fuzz-crashes"),
    };
    while let Some(flag) = args.next() {
        let value = args.next().ok_or_else(|| format!("{flag} needs a value"))?;
        let bad = || format!("{flag}: `{value}` is not a number");
        match flag.as_str() {
            "--iterations" => o.iterations = value.parse::<f64>().map_err(|_| bad())? as u64,
            "--seconds" => o.seconds = Some(value.parse().map_err(|_| bad())?),
            "--seed" => o.seed = value.parse().map_err(|_| bad())?,
            "--crashes" => o.crashes = PathBuf::from(value),
            _ => return Err(format!("unknown option {flag}\n{}", usage())),
        }
    }
    if o.iterations == u64::MAX && o.seconds.is_none() {
        o.iterations = 100_000;
    }
    Ok(o)
}

/// The first line of the error text with digits and quoted input masked, so `line 12` and
/// `line 13`, or `` unknown unit `kx` `` and `` unknown unit `ky` ``, count as one outcome.
fn outcome_class(outcome: &str) -> String {
    let line = outcome.lines().next().unwrap_or("");
    // Drop the `file:line:col: ` place of a rendered model error.
    let line = line.split_once(" error: ").map_or(line, |(_, m)| m);
    let mut s = String::with_capacity(line.len().min(160));
    let mut quote: Option<char> = None;
    for c in line.chars().take(160) {
        match quote {
            Some(q) if c == q => {
                quote = None;
                s.push(c);
            }
            Some(_) => {}
            None if c == '`' || c == '"' => {
                quote = Some(c);
                s.push(c);
            }
            None => s.push(if c.is_ascii_digit() { '#' } else { c }),
        }
    }
    s
}

struct Report {
    executions: u64,
    accepted: u64,
    outcomes: usize,
    corpus: usize,
    elapsed: Duration,
}

fn run_target(name: &str, o: &Options) -> Result<Report, String> {
    let target = targets::get(name).expect("known target");
    let mut corpus: Vec<Vec<u8>> = target.seeds();
    let mut seen: HashSet<String> = HashSet::new();
    let mut rng = ChaCha8Rng::seed_from_u64(o.seed);
    let start = Instant::now();
    let deadline = o.seconds.map(Duration::from_secs_f64);
    let (mut executions, mut accepted) = (0u64, 0u64);
    while executions < o.iterations {
        if executions % 256 == 0 && deadline.is_some_and(|d| start.elapsed() >= d) {
            break;
        }
        let parent = &corpus[rng.random_range(0..corpus.len())];
        let input = mutate::mutate(parent, &mut rng);
        let result = catch_unwind(AssertUnwindSafe(|| (target.run)(&input)));
        executions += 1;
        match result {
            Ok(outcome) => {
                if outcome.is_none() {
                    accepted += 1;
                }
                let class = outcome.map_or_else(|| "ok".to_string(), |e| outcome_class(&e));
                if seen.insert(class) && corpus.len() < 4096 {
                    corpus.push(input);
                }
            }
            Err(_) => {
                std::fs::create_dir_all(&o.crashes).map_err(|e| e.to_string())?;
                let path = o.crashes.join(format!("{name}-{executions}.txt"));
                std::fs::write(&path, &input).map_err(|e| e.to_string())?;
                return Err(format!(
                    "{name}: panic after {executions} executions; input written to {}",
                    path.display()
                ));
            }
        }
    }
    Ok(Report {
        executions,
        accepted,
        outcomes: seen.len(),
        corpus: corpus.len(),
        elapsed: start.elapsed(),
    })
}

fn main() -> std::process::ExitCode {
    let o = match parse_args() {
        Ok(o) => o,
        Err(e) => {
            eprintln!("error: {e}");
            return std::process::ExitCode::FAILURE;
        }
    };
    // Panics are the findings: keep their messages, but one line each.
    std::panic::set_hook(Box::new(|info| eprintln!("panic: {info}")));
    let mut failed = false;
    for name in &o.targets {
        match run_target(name, &o) {
            Ok(r) => println!(
                "{name}: {} executions in {:.1} s ({:.0}/s), no panic; {} accepted, {} distinct outcomes, corpus {}",
                r.executions,
                r.elapsed.as_secs_f64(),
                r.executions as f64 / r.elapsed.as_secs_f64().max(1e-9),
                r.accepted,
                r.outcomes,
                r.corpus
            ),
            Err(e) => {
                eprintln!("{e}");
                failed = true;
            }
        }
    }
    if failed {
        std::process::ExitCode::FAILURE
    } else {
        std::process::ExitCode::SUCCESS
    }
}

#[cfg(test)]
mod tests {
    use super::outcome_class;

    #[test]
    fn outcome_classes_ignore_places_numbers_and_quoted_input() {
        assert_eq!(
            outcome_class("f.toml:3:7: error: unknown unit `kx` in \"3 kx\"\n  |"),
            outcome_class("f.toml:9:1: error: unknown unit `ky` in \"4 ky\"")
        );
        assert_ne!(
            outcome_class("mass must be positive"),
            outcome_class("no bodies")
        );
    }
}
