//! Reading models (file or preset), rendering errors for people, writing outputs atomically.

use std::fmt;
use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};

use jounce::model::presets;
use jounce::Model;

/// An error for the terminal: already rendered text.
#[derive(Debug)]
pub struct CliError(pub String);

impl fmt::Display for CliError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.0.trim_end())
    }
}

impl CliError {
    pub fn new(msg: impl Into<String>) -> Self {
        CliError(msg.into())
    }
}

/// A model together with where it came from.
pub struct LoadedModel {
    pub model: Model,
    /// Path of the file, if it came from one (never overwritten).
    pub path: Option<PathBuf>,
}

/// For frequency-domain commands: say on stderr that a nonlinear model is analysed through its
/// linearisation about the static equilibrium (stdout formats stay unchanged).
pub fn note_linearised(arg: &str, model: &Model) {
    if model.is_nonlinear() {
        let laws: Vec<String> = model
            .elements()
            .iter()
            .filter(|e| !e.law.is_linear())
            .map(|e| format!("{} ({})", e.name, e.law.describe()))
            .collect();
        eprintln!(
            "{arg}: note: nonlinear elements {}; this analysis uses the linearisation about the static equilibrium (`jounce simulate` evaluates the laws)",
            laws.join(", ")
        );
    }
}

/// Resolve MODEL: an existing file path, else a preset name.
pub fn load_model(arg: &str) -> Result<LoadedModel, CliError> {
    let path = Path::new(arg);
    if path.is_file() {
        let src = fs::read_to_string(path)
            .map_err(|e| CliError::new(format!("{arg}: error: cannot read the model file: {e}")))?;
        let mut model = Model::from_toml(&src).map_err(|e| CliError(e.render(arg, &src)))?;
        if model.name().is_empty() {
            let stem = path
                .file_stem()
                .map(|s| s.to_string_lossy().into_owned())
                .unwrap_or_default();
            model = model.with_name(stem);
        }
        return Ok(LoadedModel {
            model,
            path: Some(path.to_path_buf()),
        });
    }
    if let Some(result) = presets::load(arg) {
        let src = presets::source(arg).unwrap_or_default();
        let model = result.map_err(|e| CliError(e.render(&format!("preset:{arg}"), src)))?;
        return Ok(LoadedModel { model, path: None });
    }
    let hint = if path.exists() {
        format!("{arg}: error: this is not a regular file")
    } else if arg.ends_with(".toml") || arg.contains('/') {
        format!("{arg}: error: no such file")
    } else {
        format!(
            "{arg}: error: no model file or preset of that name\n  = help: presets: {}",
            presets::names().join(", ")
        )
    };
    Err(CliError(hint))
}

/// Write `content` to `out` atomically (temporary file in the same folder, then rename), or to
/// stdout when `out` is `None`. Refuses to overwrite the model file that was read.
pub fn write_output(
    out: Option<&Path>,
    content: &str,
    input: Option<&Path>,
) -> Result<(), CliError> {
    let Some(out) = out else {
        let mut stdout = std::io::stdout().lock();
        return match stdout
            .write_all(content.as_bytes())
            .and_then(|()| stdout.flush())
        {
            Ok(()) => Ok(()),
            // A closed pipe (e.g. `| head`) is not an error worth reporting.
            Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
            Err(e) => Err(CliError::new(format!(
                "error: cannot write to standard output: {e}"
            ))),
        };
    };
    write_atomically(out, input, |tmp| {
        let mut f = fs::File::create(tmp).map_err(|e| e.to_string())?;
        f.write_all(content.as_bytes()).map_err(|e| e.to_string())?;
        f.sync_all().map_err(|e| e.to_string())
    })
}

/// Create `out` atomically: `write` fills a temporary file in the same folder (same extension,
/// so format-sniffing writers work), which is then renamed over `out`. Refuses to overwrite the
/// model file that was read, and any file named by another argument of the command line (an
/// input profile, recording or `--road file:X`, or a second output such as `--plot` equal to
/// `--out`); writes through a symbolic link to its target (the link stays); removes the
/// temporary file on failure and on SIGINT/SIGTERM ([`TempGuard`]).
pub fn write_atomically(
    out: &Path,
    input: Option<&Path>,
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), CliError> {
    if let Some(input) = input {
        if same_file(out, input) {
            return Err(CliError::new(format!(
                "{}: error: refusing to overwrite the input model file\n  = help: choose another output path",
                out.display()
            )));
        }
    }
    let args: Vec<std::ffi::OsString> = std::env::args_os().skip(1).collect();
    refuse_named_twice(out, &args)?;
    let target = link_target(out);
    let out = target.as_path();
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = out
        .file_name()
        .ok_or_else(|| CliError::new(format!("{}: error: not a file path", out.display())))?;
    let ext = out
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    let tmp = dir.join(format!(
        ".{}.tmp-{}{ext}",
        name.to_string_lossy(),
        std::process::id()
    ));
    let guard = TempGuard::new(&tmp);
    // Creating the file first gives a plain reason (no such folder, permission denied) before
    // a writer wraps it in its own error chain.
    let result = fs::File::create(&tmp)
        .map(drop)
        .map_err(|e| {
            if dir.is_dir() {
                e.to_string()
            } else if dir.exists() {
                format!("{} is not a folder", dir.display())
            } else {
                format!("the folder {} does not exist", dir.display())
            }
        })
        .and_then(|()| write(&tmp))
        .and_then(|()| fs::rename(&tmp, out).map_err(|e| e.to_string()));
    drop(guard);
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        CliError::new(format!(
            "{}: error: cannot write output: {}",
            out.display(),
            plain_reason(&e)
        ))
    })
}

/// The operating system's message inside a writer's debug-formatted error chain
/// (`…IoError(Os { code: 28, kind: StorageFull, message: "No space left on device" })`), else
/// the text as it is.
fn plain_reason(e: &str) -> String {
    match e.split_once("message: \"") {
        Some((_, rest)) => rest.split('"').next().unwrap_or(rest).to_string(),
        None => e.to_string(),
    }
}

/// The path an output is written to: the final target of a symbolic link (so that the rename
/// replaces the file the link points to, not the link), else `out` itself.
fn link_target(out: &Path) -> PathBuf {
    let mut p = out.to_path_buf();
    for _ in 0..32 {
        match fs::symlink_metadata(&p) {
            Ok(m) if m.file_type().is_symlink() => match fs::read_link(&p) {
                Ok(t) if t.is_absolute() => p = t,
                Ok(t) => {
                    p = p.parent().map_or_else(|| t.clone(), |d| d.join(&t));
                }
                Err(_) => break,
            },
            _ => break,
        }
    }
    p
}

/// `p` made absolute and resolved (symbolic links followed) as far as it exists: a file not
/// yet written resolves through its folder.
fn resolved(p: &Path) -> Option<PathBuf> {
    if let Ok(c) = fs::canonicalize(p) {
        return Some(c);
    }
    let name = p.file_name()?;
    let dir = p.parent().filter(|d| !d.as_os_str().is_empty());
    let dir = fs::canonicalize(dir.unwrap_or(Path::new("."))).ok()?;
    Some(dir.join(name))
}

/// The paths an argument may name: itself, the value of `--flag=VALUE`, and a road or table
/// given as `file:PATH` / `table:PATH`.
fn named_paths(arg: &std::ffi::OsStr) -> Vec<PathBuf> {
    let s = arg.to_string_lossy();
    let mut v = vec![PathBuf::from(arg)];
    let value = s
        .strip_prefix("--")
        .and_then(|r| r.split_once('='))
        .map(|(_, v)| v)
        .unwrap_or(&s);
    for cand in [
        Some(value),
        value.strip_prefix("file:"),
        value.strip_prefix("table:"),
    ]
    .into_iter()
    .flatten()
    {
        v.push(PathBuf::from(cand));
    }
    v
}

/// Refuse to write `out` when more than one argument names it (the `--out` value is one; any
/// other is an input or a second output, which the write would destroy).
fn refuse_named_twice(out: &Path, args: &[std::ffi::OsString]) -> Result<(), CliError> {
    let Some(target) = resolved(&link_target(out)) else {
        return Ok(());
    };
    let naming: Vec<&std::ffi::OsString> = args
        .iter()
        .filter(|a| {
            named_paths(a)
                .iter()
                .any(|p| resolved(&link_target(p)).as_ref() == Some(&target))
        })
        .collect();
    if naming.len() > 1 {
        let list: Vec<String> = naming
            .iter()
            .map(|a| format!("`{}`", a.to_string_lossy()))
            .collect();
        return Err(CliError::new(format!(
            "{}: error: refusing to write this file: the command line names it {} times ({}), as an input or another output\n  = help: write the output to another path",
            out.display(),
            naming.len(),
            list.join(", ")
        )));
    }
    Ok(())
}

/// Removes a temporary output file if the process is interrupted (SIGINT, SIGTERM, SIGHUP)
/// while it is being written; dropping the guard forgets it (the write finished or failed and
/// cleaned up itself). SIGKILL cannot be caught: a `kill -9` during a write leaves the hidden
/// `.NAME.tmp-PID` file next to the output (the output itself is untouched or complete).
pub struct TempGuard {
    _private: (),
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
mod signals {
    use std::ffi::{c_char, c_int, CString};
    use std::sync::atomic::{AtomicPtr, Ordering};
    use std::sync::Once;

    /// The temporary file being written (a leaked C string), or null.
    pub static TEMP: AtomicPtr<c_char> = AtomicPtr::new(std::ptr::null_mut());
    static INSTALL: Once = Once::new();

    extern "C" fn on_signal(sig: c_int) {
        let p = TEMP.swap(std::ptr::null_mut(), Ordering::SeqCst);
        // SAFETY: unlink, signal and raise are async-signal-safe; `p` is a valid C string that
        // is never freed while set (it is taken out before being dropped).
        unsafe {
            if !p.is_null() {
                libc::unlink(p);
            }
            libc::signal(sig, libc::SIG_DFL);
            libc::raise(sig);
        }
    }

    pub fn install() {
        INSTALL.call_once(|| {
            for sig in [libc::SIGINT, libc::SIGTERM, libc::SIGHUP] {
                // SAFETY: installing a handler that only calls async-signal-safe functions.
                unsafe {
                    libc::signal(sig, on_signal as extern "C" fn(c_int) as libc::sighandler_t);
                }
            }
        });
    }

    pub fn set(path: &std::path::Path) {
        use std::os::unix::ffi::OsStrExt;
        let Ok(c) = CString::new(path.as_os_str().as_bytes()) else {
            return;
        };
        let old = TEMP.swap(c.into_raw(), Ordering::SeqCst);
        free(old);
    }

    pub fn clear() {
        free(TEMP.swap(std::ptr::null_mut(), Ordering::SeqCst));
    }

    fn free(p: *mut c_char) {
        if !p.is_null() {
            // SAFETY: `p` came from `CString::into_raw` and was taken out of TEMP.
            drop(unsafe { CString::from_raw(p) });
        }
    }
}

impl TempGuard {
    /// Watch `tmp` until the guard is dropped.
    pub fn new(tmp: &Path) -> Self {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        {
            signals::install();
            signals::set(tmp);
        }
        #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
        let _ = tmp;
        TempGuard { _private: () }
    }
}

impl Drop for TempGuard {
    fn drop(&mut self) {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        signals::clear();
    }
}

fn same_file(a: &Path, b: &Path) -> bool {
    match (fs::canonicalize(a), fs::canonicalize(b)) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// The command line with every value that looks like a negative number (`--speed -20m/s`,
/// `--range -0.1..0.1`) joined to its option (`--speed=-20m/s`), so that clap hands it to the
/// command, whose checks then say what is wrong with it (clap would read `-2…` as a flag and
/// suggest `-- -2`, which does not work for an option's value).
pub fn negative_values(
    cmd: &clap::Command,
    args: impl IntoIterator<Item = std::ffi::OsString>,
) -> Vec<std::ffi::OsString> {
    let args: Vec<std::ffi::OsString> = args.into_iter().collect();
    let mut out: Vec<std::ffi::OsString> = Vec::with_capacity(args.len());
    let mut sub = cmd;
    let mut i = 0;
    while i < args.len() {
        let a = args[i].to_string_lossy().into_owned();
        if let Some(s) = sub.find_subcommand(&a) {
            sub = s;
        }
        let next = args.get(i + 1).map(|n| n.to_string_lossy().into_owned());
        let negative = next.as_deref().is_some_and(|n| {
            let mut c = n.chars();
            c.next() == Some('-') && c.next().is_some_and(|d| d.is_ascii_digit() || d == '.')
        });
        let takes_value = a.strip_prefix("--").is_some_and(|long| {
            !long.contains('=')
                && sub
                    .get_arguments()
                    .any(|arg| arg.get_long() == Some(long) && arg.get_action().takes_values())
        });
        if negative && takes_value {
            out.push(format!("{a}={}", next.unwrap_or_default()).into());
            i += 2;
            continue;
        }
        out.push(args[i].clone());
        i += 1;
    }
    out
}

/// A plain text table with right-aligned numeric columns.
pub struct Table {
    header: Vec<String>,
    rows: Vec<Vec<String>>,
    left: Vec<bool>,
}

impl Table {
    pub fn new(header: &[&str], left_aligned: &[usize]) -> Self {
        Table {
            header: header.iter().map(|s| s.to_string()).collect(),
            rows: Vec::new(),
            left: (0..header.len())
                .map(|i| left_aligned.contains(&i))
                .collect(),
        }
    }

    pub fn row(&mut self, cells: Vec<String>) {
        self.rows.push(cells);
    }

    pub fn render(&self) -> String {
        let ncol = self.header.len();
        let mut width = vec![0; ncol];
        for r in std::iter::once(&self.header).chain(&self.rows) {
            for (i, c) in r.iter().enumerate().take(ncol) {
                width[i] = width[i].max(c.chars().count());
            }
        }
        let mut out = String::new();
        let line = |r: &Vec<String>, out: &mut String| {
            let cells: Vec<String> = (0..ncol)
                .map(|i| {
                    let c = r.get(i).map_or("", |s| s.as_str());
                    let pad = width[i] - c.chars().count();
                    if self.left[i] {
                        format!("{c}{}", " ".repeat(pad))
                    } else {
                        format!("{}{c}", " ".repeat(pad))
                    }
                })
                .collect();
            out.push_str(cells.join("  ").trim_end());
            out.push('\n');
        };
        line(&self.header, &mut out);
        let rule: Vec<String> = width.iter().map(|w| "-".repeat(*w)).collect();
        out.push_str(&rule.join("  "));
        out.push('\n');
        for r in &self.rows {
            line(r, &mut out);
        }
        out
    }
}

/// Render rows as CSV (header first).
pub fn csv_string(header: &[String], rows: &[Vec<String>]) -> Result<String, CliError> {
    let mut w = csv::Writer::from_writer(Vec::new());
    let err = |e: csv::Error| CliError::new(format!("error: cannot format CSV: {e}"));
    w.write_record(header).map_err(err)?;
    for r in rows {
        w.write_record(r).map_err(err)?;
    }
    let bytes = w
        .into_inner()
        .map_err(|e| CliError::new(format!("error: cannot format CSV: {e}")))?;
    Ok(String::from_utf8_lossy(&bytes).into_owned())
}

/// The text of an input file, with the CLI's message if it cannot be read (a file that is not
/// UTF-8 is located: line and column of the first invalid byte).
pub fn read_text(path: &Path) -> Result<String, CliError> {
    let bytes = fs::read(path)
        .map_err(|e| CliError::new(format!("{}: error: cannot read: {e}", path.display())))?;
    String::from_utf8(bytes).map_err(|e| {
        let good = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = good.iter().filter(|&&b| b == b'\n').count() + 1;
        let col = good.len() - good.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1) + 1;
        CliError::new(format!(
            "{}:{line}:{col}: error: the file is not UTF-8 text (invalid byte 0x{:02x})\n  = help: save it as UTF-8 (or plain ASCII)",
            path.display(),
            e.as_bytes()[good.len()]
        ))
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("jounce-io-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&d);
        fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn an_output_named_by_another_argument_is_refused() {
        let d = scratch("named");
        let input = d.join("p.txt");
        fs::write(&input, "data").unwrap();
        let out = input.display().to_string();
        let os = |v: &[&str]| -> Vec<std::ffi::OsString> { v.iter().map(|s| s.into()).collect() };
        // The input itself, `--out=`, and a `file:` road all name it.
        for args in [
            os(&["road", "psd", &out, "--out", &out]),
            os(&["road", "psd", &out, &format!("--out={out}")]),
            os(&[
                "simulate",
                "q",
                "--road",
                &format!("file:{out}"),
                "--out",
                &out,
            ]),
        ] {
            let e = refuse_named_twice(&input, &args).unwrap_err();
            assert!(e.0.contains("names it 2 times"), "{}", e.0);
        }
        // A different output is fine, and so is a name given once.
        assert!(refuse_named_twice(
            &d.join("o.csv"),
            &os(&["road", "psd", &out, "--out", "o.csv"])
        )
        .is_ok());
        assert_eq!(fs::read_to_string(&input).unwrap(), "data");
        fs::remove_dir_all(&d).unwrap();
    }

    #[cfg(unix)]
    #[test]
    fn an_output_through_a_symlink_writes_its_target() {
        let d = scratch("link");
        let target = d.join("real.csv");
        fs::write(&target, "old").unwrap();
        let link = d.join("link.csv");
        std::os::unix::fs::symlink("real.csv", &link).unwrap();
        write_atomically(&link, None, |tmp| {
            fs::write(tmp, "new").map_err(|e| e.to_string())
        })
        .unwrap();
        assert!(fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink());
        assert_eq!(fs::read_to_string(&target).unwrap(), "new");
        // Nothing else is left in the folder (no temporary file).
        assert_eq!(fs::read_dir(&d).unwrap().count(), 2);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_failed_write_leaves_no_temporary_file_and_says_why() {
        let d = scratch("fail");
        let out = d.join("o.png");
        let e = write_atomically(&out, None, |_| {
            Err("backend error: ImageError(IoError(Os { code: 28, kind: StorageFull, message: \"No space left on device\" }))".into())
        })
        .unwrap_err();
        assert!(
            e.0.ends_with("cannot write output: No space left on device"),
            "{}",
            e.0
        );
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        let e = write_atomically(&d.join("no/o.csv"), None, |_| Ok(())).unwrap_err();
        assert!(e.0.contains("does not exist"), "{}", e.0);
        fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn negative_looking_values_are_joined_to_their_option() {
        let cmd = clap::Command::new("j").subcommand(
            clap::Command::new("sim")
                .arg(clap::Arg::new("speed").long("speed"))
                .arg(
                    clap::Arg::new("quiet")
                        .long("quiet")
                        .action(clap::ArgAction::SetTrue),
                ),
        );
        let args = |v: &[&str]| -> Vec<std::ffi::OsString> { v.iter().map(|s| s.into()).collect() };
        assert_eq!(
            negative_values(&cmd, args(&["j", "sim", "--speed", "-20m/s", "--quiet"])),
            args(&["j", "sim", "--speed=-20m/s", "--quiet"])
        );
        // A flag without a value and a non-numeric value are left alone.
        assert_eq!(
            negative_values(&cmd, args(&["j", "sim", "--quiet", "-2", "--speed", "-x"])),
            args(&["j", "sim", "--quiet", "-2", "--speed", "-x"])
        );
    }
}
