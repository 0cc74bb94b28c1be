//! A recording file mapped into memory (Linux with glibc; elsewhere `None`, and the caller reads
//! the file): `jounce comfort` hands the library the mapped bytes instead of copying the file
//! through a read buffer, and gives back the pages the reader has passed, so that the resident
//! memory stays flat in the file's length.
//!
//! Through `libc` (already a dependency for `mallopt`), not a mapping crate: one `mmap`, one
//! `madvise` per release, one `munmap`. As with any mapped input, a file truncated by another
//! process while it is read ends the process with SIGBUS instead of an I/O error.

use std::fs::File;

/// A read-only private mapping of a whole regular file.
pub struct Mapped {
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    ptr: *mut libc::c_void,
    len: usize,
    /// Bytes before this offset have been released (a multiple of the page size).
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    released: std::cell::Cell<usize>,
}

impl Mapped {
    /// The mapping of `file`, or `None` (not a regular file, empty, or the mapping refused: then
    /// read it instead).
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    pub fn of(file: &File) -> Option<Mapped> {
        use std::os::fd::AsRawFd;
        let meta = file.metadata().ok()?;
        let len = usize::try_from(meta.len()).ok()?;
        if !meta.is_file() || len == 0 {
            return None;
        }
        // SAFETY: a fresh read-only private mapping of `len` bytes of an open file; the kernel
        // picks the address. Checked for MAP_FAILED below.
        let ptr = unsafe {
            libc::mmap(
                std::ptr::null_mut(),
                len,
                libc::PROT_READ,
                libc::MAP_PRIVATE,
                file.as_raw_fd(),
                0,
            )
        };
        if ptr == libc::MAP_FAILED {
            return None;
        }
        Some(Mapped {
            ptr,
            len,
            released: std::cell::Cell::new(0),
        })
    }

    /// Without a mapping here: always `None` (the caller reads the file).
    #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
    pub fn of(_: &File) -> Option<Mapped> {
        None
    }

    /// The file's bytes.
    pub fn bytes(&self) -> &[u8] {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        // SAFETY: `ptr` maps `len` readable bytes for the life of `self`; the mapping is private
        // and read-only, so no Rust code writes it (another process shortening the file is the
        // SIGBUS of the module's note, not a change of these bytes).
        unsafe {
            std::slice::from_raw_parts(self.ptr.cast::<u8>(), self.len)
        }
        #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
        {
            let _ = self.len;
            &[]
        }
    }

    /// The pages wholly before byte `offset` are no longer read: give them back (they stay in
    /// the page cache; the process' resident memory no longer counts them). Reading them again
    /// would map them again, with the same contents.
    pub fn release_before(&self, offset: u64) {
        #[cfg(all(target_os = "linux", target_env = "gnu"))]
        {
            // SAFETY: `sysconf` has no preconditions.
            let page = usize::try_from(unsafe { libc::sysconf(libc::_SC_PAGESIZE) })
                .unwrap_or(4096)
                .max(1);
            let upto = (usize::try_from(offset).unwrap_or(usize::MAX).min(self.len) / page) * page;
            let from = self.released.get();
            if upto > from {
                // SAFETY: `[from, upto)` lies inside the mapping and is page-aligned; dropping
                // the pages of a private, unwritten file mapping keeps its contents (a later
                // read faults them in again from the file).
                unsafe {
                    libc::madvise(
                        self.ptr.cast::<u8>().add(from).cast(),
                        upto - from,
                        libc::MADV_DONTNEED,
                    );
                }
                self.released.set(upto);
            }
        }
        #[cfg(not(all(target_os = "linux", target_env = "gnu")))]
        let _ = offset;
    }
}

#[cfg(all(target_os = "linux", target_env = "gnu"))]
impl Drop for Mapped {
    fn drop(&mut self) {
        // SAFETY: the mapping made in `of`, unmapped once; no slice of it outlives `self`.
        unsafe {
            libc::munmap(self.ptr, self.len);
        }
    }
}
