//! File output for jounce's front ends (the CLI now; the report and the served explorer next),
//! with the promises of `docs/reliability.md`: an output is written atomically (a temporary file
//! in the same folder, then a rename), never over an input (the model file read, or any file
//! another argument names: a profile, a recording, `--road file:X`, a second output), through a
//! symbolic link to its target (the link stays), and the temporary file is removed on failure
//! and on SIGINT/SIGTERM/SIGHUP. The core library does no I/O; this is where front ends share it.

use std::ffi::{OsStr, OsString};
use std::fmt;
use std::fs;
use std::path::{Path, PathBuf};

/// Why an output was not written: the whole message for people (`PATH: error: …` and the fix).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct WriteError(pub String);

impl WriteError {
    fn new(msg: impl Into<String>) -> Self {
        WriteError(msg.into())
    }
}

impl fmt::Display for WriteError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for WriteError {}

/// Create `out` atomically: `write` fills a temporary file in the same folder (same extension,
/// so format-sniffing writers work), which is then renamed over `out`. Refuses to overwrite the
/// model file that was read, and any file named by another argument of the command line (an
/// input profile, recording or `--road file:X`, or a second output such as `--plot` equal to
/// `--out`); writes through a symbolic link to its target (the link stays); removes the
/// temporary file on failure and on SIGINT/SIGTERM ([`TempGuard`]).
pub fn write_atomically(
    out: &Path,
    input: Option<&Path>,
    args: &[OsString],
    write: impl FnOnce(&Path) -> Result<(), String>,
) -> Result<(), WriteError> {
    if let Some(input) = input {
        if same_file(out, input) {
            return Err(WriteError::new(format!(
                "{}: error: refusing to overwrite the input model file\n  = help: choose another output path",
                out.display()
            )));
        }
    }
    refuse_named_twice(out, args)?;
    let target = link_target(out);
    let out = target.as_path();
    let dir = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = out
        .file_name()
        .ok_or_else(|| WriteError::new(format!("{}: error: not a file path", out.display())))?;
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
        WriteError::new(format!(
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
fn named_paths(arg: &OsStr) -> Vec<PathBuf> {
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
fn refuse_named_twice(out: &Path, args: &[OsString]) -> Result<(), WriteError> {
    let Some(target) = resolved(&link_target(out)) else {
        return Ok(());
    };
    let naming: Vec<&OsString> = args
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
        return Err(WriteError::new(format!(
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
        write_atomically(&link, None, &[], |tmp| {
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
        let e = write_atomically(&out, None, &[], |_| {
            Err("backend error: ImageError(IoError(Os { code: 28, kind: StorageFull, message: \"No space left on device\" }))".into())
        })
        .unwrap_err();
        assert!(
            e.0.ends_with("cannot write output: No space left on device"),
            "{}",
            e.0
        );
        assert_eq!(fs::read_dir(&d).unwrap().count(), 0);
        let e = write_atomically(&d.join("no/o.csv"), None, &[], |_| Ok(())).unwrap_err();
        assert!(e.0.contains("does not exist"), "{}", e.0);
        fs::remove_dir_all(&d).unwrap();
    }
}
