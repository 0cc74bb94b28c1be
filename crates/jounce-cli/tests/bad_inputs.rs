//! The bad-input corpus (`tests/bad_inputs/cases.txt`, issue 12): every case is run in a scratch
//! copy of `tests/bad_inputs/` and must exit with status 1 or 2 (a refusal, never a panic or a
//! signal), say its key phrase on stderr, and leave every file as it was (inputs unchanged, no
//! output or hidden temporary file created).

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

const CORPUS: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/bad_inputs");

/// Every file under `dir` (relative path → bytes).
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                let rel = p.strip_prefix(dir).unwrap().to_path_buf();
                out.insert(rel, fs::read(&p).unwrap());
            }
        }
    }
    out
}

/// The cases: (line number, arguments, phrase).
fn cases() -> Vec<(usize, Vec<String>, String)> {
    let text = fs::read_to_string(Path::new(CORPUS).join("cases.txt")).unwrap();
    text.lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'))
        .map(|(i, l)| {
            let (args, phrase) = l
                .split_once(" | ")
                .unwrap_or_else(|| panic!("cases.txt:{}: no ` | PHRASE`", i + 1));
            let args = args.split_whitespace().map(str::to_string).collect();
            (i + 1, args, phrase.trim().to_string())
        })
        .collect()
}

#[test]
fn every_bad_input_is_refused_with_its_message_and_changes_nothing() {
    let cases = cases();
    assert!(cases.len() >= 60, "the corpus has {} cases", cases.len());
    let commands: std::collections::BTreeSet<&str> =
        cases.iter().map(|(_, a, _)| a[0].as_str()).collect();
    for c in [
        "comfort",
        "simulate",
        "frf",
        "sweep-speed",
        "random",
        "element-curve",
        "statics",
        "matrices",
        "check",
        "modes",
        "weighting",
        "road",
    ] {
        assert!(commands.contains(c), "no case for `{c}`");
    }
    let scratch = std::env::temp_dir().join(format!("jounce-bad-inputs-{}", std::process::id()));
    let _ = fs::remove_dir_all(&scratch);
    fs::create_dir_all(&scratch).unwrap();
    for (name, bytes) in snapshot(Path::new(CORPUS)) {
        let p = scratch.join(&name);
        fs::create_dir_all(p.parent().unwrap()).unwrap();
        fs::write(p, bytes).unwrap();
    }
    let before = snapshot(&scratch);
    let mut failures = Vec::new();
    for (line, args, phrase) in &cases {
        let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
            .args(args)
            .current_dir(&scratch)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        let code = out.status.code();
        let mut why = Vec::new();
        if !matches!(code, Some(1) | Some(2)) {
            why.push(format!("exit status {code:?}"));
        }
        if !err.contains(phrase.as_str()) {
            why.push(format!("stderr lacks `{phrase}`"));
        }
        if err.contains("panicked") || err.contains("RUST_BACKTRACE") {
            why.push("panicked".into());
        }
        let after = snapshot(&scratch);
        if after != before {
            let changed: Vec<String> = after
                .keys()
                .chain(before.keys())
                .filter(|k| after.get(*k) != before.get(*k))
                .map(|k| k.display().to_string())
                .collect();
            why.push(format!("files changed: {}", changed.join(", ")));
            // Restore, so one failure does not cascade.
            for k in &changed {
                let p = scratch.join(k);
                match before.get(Path::new(k)) {
                    Some(b) => fs::write(&p, b).unwrap(),
                    None => {
                        let _ = fs::remove_file(&p);
                    }
                }
            }
        }
        if !why.is_empty() {
            failures.push(format!(
                "cases.txt:{line}: `{}`: {}\n    stderr: {}",
                args.join(" "),
                why.join("; "),
                err.trim()
            ));
        }
    }
    let _ = fs::remove_dir_all(&scratch);
    assert!(
        failures.is_empty(),
        "{} of {} cases failed:\n{}",
        failures.len(),
        cases.len(),
        failures.join("\n")
    );
}

/// SIGTERM while `--out` is being written removes the temporary file (and the process dies of
/// the signal, exit status 143 in a shell); the output is not created. The test watches the
/// folder for the hidden `.NAME.tmp-PID` file and sends the signal as soon as it appears.
#[cfg(target_os = "linux")]
#[test]
fn an_interrupted_write_leaves_no_temporary_file() {
    use std::os::unix::process::ExitStatusExt;
    let dir = std::env::temp_dir().join(format!("jounce-sigterm-{}", std::process::id()));
    let _ = fs::remove_dir_all(&dir);
    fs::create_dir_all(&dir).unwrap();
    let mut child = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["road", "synth", "--psd", "iso8608:C", "--length", "50000m"])
        .args(["--dx", "0.05m", "--out", "big.csv"])
        .current_dir(&dir)
        .spawn()
        .unwrap();
    let tmp_exists = || {
        fs::read_dir(&dir).unwrap().any(|e| {
            e.unwrap()
                .file_name()
                .to_string_lossy()
                .starts_with(".big.csv.tmp")
        })
    };
    let mut signalled = false;
    for _ in 0..60_000 {
        if tmp_exists() {
            let pid = child.id().to_string();
            Command::new("kill").args(["-TERM", &pid]).status().unwrap();
            signalled = true;
            break;
        }
        if child.try_wait().unwrap().is_some() {
            break;
        }
        std::thread::sleep(std::time::Duration::from_millis(1));
    }
    let status = child.wait().unwrap();
    let left: Vec<String> = fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    let _ = fs::remove_dir_all(&dir);
    if signalled && status.signal() == Some(15) {
        assert!(left.is_empty(), "left behind: {left:?}");
    } else {
        // The write finished before the signal landed: then it must be complete and alone.
        assert!(
            status.success() || status.signal() == Some(15),
            "{status:?}"
        );
        assert!(
            left.iter().all(|f| !f.contains(".tmp")),
            "left behind: {left:?}"
        );
    }
}
