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

/// A folder of output files written as one (a report): the files go into a hidden
/// `.NAME.tmp-PID` folder next to `out`, which is then renamed to `out`, so an error or a signal
/// leaves no partial folder and a previous one is replaced only after success.
pub struct Folder<'a> {
    /// The folder to create or replace.
    pub out: &'a Path,
    /// The file (inside the folder) that marks it as ours, and its text: an existing folder is
    /// replaced only when it holds this file.
    pub marker: (&'a str, &'a str),
    /// What wrote it, for messages ("report").
    pub kind: &'a str,
}

impl Folder<'_> {
    /// Refuse an `out` that is not a folder name, is a file or link, is a folder without the
    /// marker (someone else's), or holds `input` (the model file read).
    pub fn check(&self, input: Option<&Path>) -> Result<(), WriteError> {
        let out = self.out;
        let shown = out.display();
        let kind = self.kind;
        if out.file_name().is_none() {
            return Err(WriteError::new(format!(
                "{shown}: error: --out needs a folder name (not `.`, `..` or `/`)"
            )));
        }
        if out.exists() || out.is_symlink() {
            if out.is_symlink() || !out.is_dir() {
                return Err(WriteError::new(format!(
                    "{shown}: error: exists and is not a folder; the {kind} is a folder\n  = help: choose another --out"
                )));
            }
            let marker = self.marker.0;
            if !out.join(marker).is_file() {
                return Err(WriteError::new(format!(
                    "{shown}: error: the folder exists and is not a jounce {kind} (no {marker} file in it); refusing to replace it\n  = help: choose another --out, or remove the folder yourself"
                )));
            }
            if let (Some(m), Ok(o)) = (input, out.canonicalize()) {
                if m.canonicalize().is_ok_and(|m| m.starts_with(&o)) {
                    return Err(WriteError::new(format!(
                        "{shown}: error: the model file {} is inside the {kind} folder it would replace\n  = help: copy the model elsewhere or choose another --out",
                        m.display()
                    )));
                }
            }
        }
        Ok(())
    }

    /// Write `files` (paths relative to the folder, no `..`) and the marker, then put the folder
    /// in place. SIGINT/SIGTERM/SIGHUP arriving meanwhile are held until the folder is complete
    /// in place or cleaned up ([`HoldSignals`]), then take effect.
    pub fn write(&self, files: &[(String, Vec<u8>)]) -> Result<(), WriteError> {
        let out = self.out;
        let parent = match out.parent() {
            Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
            _ => PathBuf::from("."),
        };
        let name = out
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        let pid = std::process::id();
        let tmp = parent.join(format!(".{name}.tmp-{pid}"));
        let err = |what: &str, p: &Path, e: std::io::Error| {
            WriteError::new(format!("{}: error: cannot {what}: {e}", p.display()))
        };
        let _hold = HoldSignals::new();
        if tmp.exists() {
            fs::remove_dir_all(&tmp)
                .map_err(|e| err("remove a stale temporary folder", &tmp, e))?;
        }
        fs::create_dir(&tmp).map_err(|e| err("create the temporary folder", &tmp, e))?;
        let mut guard = DirGuard(Some(tmp.clone()));
        for (rel, bytes) in files {
            let rel = Path::new(rel);
            if rel.is_absolute() || rel.components().any(|c| c.as_os_str() == "..") {
                return Err(WriteError::new(format!(
                    "error: the {} holds an unsafe path {}",
                    self.kind,
                    rel.display()
                )));
            }
            let p = tmp.join(rel);
            if let Some(d) = p.parent() {
                fs::create_dir_all(d).map_err(|e| err("create the folder", d, e))?;
            }
            fs::write(&p, bytes).map_err(|e| err("write", &p, e))?;
        }
        let marker = tmp.join(self.marker.0);
        fs::write(&marker, self.marker.1).map_err(|e| err("write", &marker, e))?;
        if out.exists() {
            let old = parent.join(format!(".{name}.old-{pid}"));
            fs::rename(out, &old).map_err(|e| err("move the previous folder aside", out, e))?;
            if let Err(e) = fs::rename(&tmp, out) {
                let _ = fs::rename(&old, out);
                return Err(err("move the new folder into place", out, e));
            }
            guard.0 = Some(old);
        } else {
            fs::rename(&tmp, out).map_err(|e| err("move the new folder into place", out, e))?;
            guard.0 = None;
        }
        Ok(())
    }
}

/// Removes a folder when dropped, unless disarmed.
struct DirGuard(Option<PathBuf>);

impl Drop for DirGuard {
    fn drop(&mut self) {
        if let Some(p) = self.0.take() {
            let _ = fs::remove_dir_all(p);
        }
    }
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
    use std::sync::atomic::{AtomicI32, AtomicPtr, AtomicUsize, Ordering};
    use std::sync::Once;

    /// The temporary file being written (a leaked C string), or null.
    pub static TEMP: AtomicPtr<c_char> = AtomicPtr::new(std::ptr::null_mut());
    /// While non-zero (the number of live holds), a signal is recorded in PENDING instead of
    /// acted on (a folder being written).
    pub static HOLD: AtomicUsize = AtomicUsize::new(0);
    pub static PENDING: AtomicI32 = AtomicI32::new(0);
    static INSTALL: Once = Once::new();

    extern "C" fn on_signal(sig: c_int) {
        if HOLD.load(Ordering::SeqCst) > 0 {
            PENDING.store(sig, Ordering::SeqCst);
            return;
        }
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

    /// Start a hold.
    pub fn hold() {
        install();
        HOLD.fetch_add(1, Ordering::SeqCst);
    }

    /// End a hold: when it was the last, a signal that came meanwhile takes its default effect.
    pub fn release() {
        if HOLD.fetch_sub(1, Ordering::SeqCst) != 1 {
            return;
        }
        let sig = PENDING.swap(0, Ordering::SeqCst);
        if sig != 0 {
            // SAFETY: restoring the default action and re-raising the signal that was held.
            unsafe {
                libc::signal(sig, libc::SIG_DFL);
                libc::raise(sig);
            }
        }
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

/// Holds SIGINT, SIGTERM and SIGHUP while alive (they are recorded, not acted on) and lets a
/// held one take effect when dropped: for work that must finish or clean up as a whole, such as
/// writing a folder, which a signal handler cannot remove. Any thread may receive the signal;
/// the hold is process-wide. SIGKILL cannot be held.
pub struct HoldSignals {
    _private: (),
}

impl HoldSignals {
    /// Start holding.
    pub fn new() -> Self {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        signals::hold();
        HoldSignals { _private: () }
    }
}

impl Default for HoldSignals {
    fn default() -> Self {
        Self::new()
    }
}

impl Drop for HoldSignals {
    fn drop(&mut self) {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        signals::release();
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
    fn a_folder_is_written_whole_and_replaces_only_its_own_kind() {
        let d = scratch("folder");
        let out = d.join("rep");
        let f = Folder {
            out: &out,
            marker: (".mark", "ours\n"),
            kind: "report",
        };
        f.check(None).unwrap();
        f.write(&[
            ("a.txt".into(), b"1".to_vec()),
            ("data/b.txt".into(), b"2".to_vec()),
        ])
        .unwrap();
        assert_eq!(fs::read_to_string(out.join("data/b.txt")).unwrap(), "2");
        // A second write replaces it (marker present) and leaves no hidden folder behind.
        f.check(None).unwrap();
        f.write(&[("c.txt".into(), b"3".to_vec())]).unwrap();
        assert!(!out.join("a.txt").exists() && out.join("c.txt").exists());
        let hidden: Vec<_> = fs::read_dir(&d)
            .unwrap()
            .filter_map(|e| e.ok())
            .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
            .collect();
        assert!(hidden.is_empty(), "{hidden:?}");
        // An unsafe path fails and cleans up; the previous folder stays.
        let e = f.write(&[("../x".into(), vec![])]).unwrap_err();
        assert!(e.0.contains("unsafe path"), "{e}");
        assert!(out.join("c.txt").exists());
        // Someone else's folder is refused.
        let other = d.join("other");
        fs::create_dir(&other).unwrap();
        let g = Folder { out: &other, ..f };
        let e = g.check(None).unwrap_err();
        assert!(e.0.contains("not a jounce report"), "{e}");
        let _ = fs::remove_dir_all(&d);
    }

    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn a_held_signal_is_recorded_not_acted_on() {
        // A handled SIGHUP during a hold is recorded (the process survives it); the hold's end
        // would re-raise it, so the test takes it out before releasing.
        let hold = HoldSignals::new();
        // SAFETY: raising a signal whose handler is installed and only records it.
        unsafe { libc::raise(libc::SIGHUP) };
        let sig = signals::PENDING.swap(0, std::sync::atomic::Ordering::SeqCst);
        assert_eq!(sig, libc::SIGHUP);
        drop(hold);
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
