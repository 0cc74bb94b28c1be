//! The README's "A short tour" runs as written from a scratch directory with `jounce` on the
//! PATH: every command of its code block, in order (later commands read the files earlier ones
//! write). Keeps the README true.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The commands of the tour's code block: continuation lines joined, comments dropped.
fn tour_commands(readme: &str) -> Vec<String> {
    let tour = readme
        .split("## A short tour")
        .nth(1)
        .expect("README has a tour section");
    let block = tour
        .split("```sh\n")
        .nth(1)
        .and_then(|b| b.split("```").next())
        .expect("the tour has a sh code block");
    let mut commands = Vec::new();
    let mut current = String::new();
    for line in block.lines() {
        if line.trim_start().starts_with('#') {
            continue;
        }
        // A comment after a command starts at whitespace + `#`.
        let code = match line.find(" #") {
            Some(i) => &line[..i],
            None => line,
        }
        .trim_end();
        if let Some(head) = code.strip_suffix('\\') {
            current.push_str(head);
            current.push(' ');
            continue;
        }
        current.push_str(code);
        if !current.trim().is_empty() {
            commands.push(current.split_whitespace().collect::<Vec<_>>().join(" "));
        }
        current.clear();
    }
    commands
}

/// A scratch directory, removed when dropped.
struct Scratch(PathBuf);

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn the_parser_joins_continuations_and_drops_comments() {
    let readme = "## A short tour\n\n```sh\n# a comment\njounce a   # why\njounce b \\\n       --c d\n\n```\n";
    assert_eq!(tour_commands(readme), ["jounce a", "jounce b --c d"]);
}

#[test]
fn every_readme_tour_command_runs_from_a_scratch_directory() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let commands = tour_commands(&readme);
    assert!(commands.len() >= 25, "tour block not found: {commands:?}");
    let dir = Scratch(std::env::temp_dir().join(format!("jounce-tour-{}", std::process::id())));
    std::fs::create_dir_all(&dir.0).unwrap();
    let bin = Path::new(env!("CARGO_BIN_EXE_jounce")).parent().unwrap();
    let path = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    for c in &commands {
        assert!(c.starts_with("jounce "), "not a jounce command: {c}");
        let out = Command::new("sh")
            .args(["-c", c])
            .current_dir(&dir.0)
            .env("PATH", &path)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "`{c}` failed in a scratch directory:\n{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    // The files the tour writes and reads back are there.
    for f in [
        "car.toml",
        "road.csv",
        "recording.csv",
        "psd.png",
        "spring.svg",
    ] {
        assert!(dir.0.join(f).is_file(), "{f} not written");
    }
}

#[test]
fn an_unknown_sample_profile_lists_the_samples() {
    let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["road", "iri", "sample:measured-9"])
        .output()
        .unwrap();
    let err = String::from_utf8(out.stderr).unwrap();
    assert!(!out.status.success());
    assert!(
        err.contains("no sample profile `measured-9`") && err.contains("measured-1, measured-2"),
        "{err}"
    );
}
