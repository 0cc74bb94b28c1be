//! Every file in `tests/malformed/` must be rejected with one clear message at the right place.
//!
//! The first line of each file is `# expect: LINE:COL: text`: the error must start with
//! `FILE:LINE:COL: error:` and contain `text`; the process must exit non-zero without panicking.

use std::path::Path;
use std::process::Command;

#[test]
fn malformed_models_are_rejected_with_located_messages() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/malformed");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .expect("corpus folder")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    files.sort();
    assert!(files.len() >= 12, "corpus has only {} files", files.len());
    for f in &files {
        let src = std::fs::read_to_string(f).unwrap();
        let expect = src
            .lines()
            .next()
            .and_then(|l| l.strip_prefix("# expect: "))
            .unwrap_or_else(|| {
                panic!(
                    "{}: first line must be `# expect: LINE:COL: text`",
                    f.display()
                )
            });
        let (place, text) = expect.split_at(expect.find(": ").unwrap());
        let text = &text[2..];
        let name = f.to_str().unwrap();
        for cmd in ["check", "modes", "channels", "matrices"] {
            let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
                .args([cmd, name])
                .output()
                .unwrap();
            let stderr = String::from_utf8_lossy(&out.stderr);
            assert!(
                !out.status.success(),
                "{name}: `{cmd}` accepted a malformed model"
            );
            assert!(!stderr.contains("panicked"), "{name}: panic: {stderr}");
            let first = stderr.lines().next().unwrap_or("");
            let want = format!("{name}:{place}: error: ");
            assert!(
                first.starts_with(&want),
                "{name}: expected `{want}…`, got:\n{stderr}"
            );
            assert!(
                first.contains(text),
                "{name}: expected `{text}` in:\n{stderr}"
            );
            assert!(out.stdout.is_empty(), "{name}: wrote to stdout on error");
        }
    }
}

#[test]
fn unknown_model_names_list_the_presets() {
    let out = Command::new(env!("CARGO_BIN_EXE_jounce"))
        .args(["modes", "no-such-car"])
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(stderr.contains("no model file or preset"), "{stderr}");
    assert!(stderr.contains("full-car-10dof"), "{stderr}");
}
