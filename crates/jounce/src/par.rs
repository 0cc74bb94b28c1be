//! Thread-level parallelism, in one place (as `linalg::simd` is for the vector units). With the
//! default cargo feature `parallel` this is rayon; without it (`--no-default-features`) the same
//! calls run sequentially on std iterators, in order. Work is always split into the same fixed
//! chunks, each computed by the same code, so results are identical either way.

#[cfg(feature = "parallel")]
pub(crate) mod prelude {
    pub(crate) use rayon::prelude::*;
}

/// Threads the work is spread over (rayon's pool; 1 without the `parallel` feature).
pub(crate) fn current_num_threads() -> usize {
    #[cfg(feature = "parallel")]
    {
        rayon::current_num_threads()
    }
    #[cfg(not(feature = "parallel"))]
    {
        1
    }
}

/// The subset of rayon's iterator API the library uses, on std iterators.
#[cfg(not(feature = "parallel"))]
pub(crate) mod prelude {
    /// `into_par_iter()`: the sequential iterator.
    pub(crate) trait IntoParallelIterator: IntoIterator + Sized {
        fn into_par_iter(self) -> Self::IntoIter {
            self.into_iter()
        }
    }
    impl<I: IntoIterator> IntoParallelIterator for I {}

    /// `par_iter()`, `par_iter_mut()`, `par_chunks()` of a slice.
    pub(crate) trait ParallelSlice<T> {
        fn par_iter(&self) -> std::slice::Iter<'_, T>;
        fn par_iter_mut(&mut self) -> std::slice::IterMut<'_, T>;
        fn par_chunks(&self, size: usize) -> std::slice::Chunks<'_, T>;
    }
    impl<T> ParallelSlice<T> for [T] {
        fn par_iter(&self) -> std::slice::Iter<'_, T> {
            self.iter()
        }
        fn par_iter_mut(&mut self) -> std::slice::IterMut<'_, T> {
            self.iter_mut()
        }
        fn par_chunks(&self, size: usize) -> std::slice::Chunks<'_, T> {
            self.chunks(size)
        }
    }

    /// rayon's adaptors that have no std counterpart: `with_min_len` (a scheduling hint, so
    /// nothing to do) and `for_each_init` (one scratch value for the whole, sequential, run).
    pub(crate) trait ParallelIterator: Iterator + Sized {
        fn with_min_len(self, _min: usize) -> Self {
            self
        }
        fn for_each_init<T>(self, init: impl Fn() -> T, op: impl Fn(&mut T, Self::Item)) {
            let mut scratch = init();
            for item in self {
                op(&mut scratch, item);
            }
        }
    }
    impl<I: Iterator> ParallelIterator for I {}
}

/// Matrices of at least this dimension are decomposed by faer on all of rayon's threads
/// ([`faer_par`]); below, on the calling thread. Measured on the 2-core W6 machine
/// (BENCHMARKS.md, "`modes` on two threads"): faer's general eigen-decomposition of the
/// state matrix on two threads was 25–30 % slower than on one at 1,000–1,200, even at 1,600,
/// 10 % faster at 2,000 and 5 % at 4,000; the symmetric solve and the products gain from
/// 2,000 on.
pub(crate) const FAER_PARALLEL_MIN_DIM: usize = 1600;

/// The parallelism for one of faer's dense decompositions (or products) of dimension `dim`:
/// `Par::rayon(0)` (rayon's pool, created once for the process) from
/// [`FAER_PARALLEL_MIN_DIM`] on when there is more than one thread, `Par::Seq` otherwise and
/// always without the `parallel` feature. The many small problems of the frequency and time
/// paths (10–100 DOFs) therefore never reach rayon from faer.
pub(crate) fn faer_par(dim: usize) -> faer::Par {
    faer_sequential_by_default();
    // Never true without `parallel` (one thread).
    let large = dim >= FAER_PARALLEL_MIN_DIM && current_num_threads() > 1;
    #[cfg(feature = "parallel")]
    if large {
        return faer::Par::rayon(0);
    }
    #[cfg(not(feature = "parallel"))]
    let _ = large;
    faer::Par::Seq
}

/// faer's calls that take no `Par` (`&a * &b`, `llt`, `partial_piv_lu`, `eigen`, …) read faer's
/// global parallelism, which is `Par::rayon(0)` as soon as faer's `rayon` feature is on (it is,
/// with `parallel`, for the large decompositions of [`faer_par`]). jounce sets it to `Par::Seq`
/// once, the first time a model is assembled or a parallelism is chosen, so that the small
/// problems solved in the frequency and time hot paths (often inside rayon's own workers) stay
/// on the calling thread, as they were before; the large ones pass [`faer_par`] explicitly.
/// An application that wants faer's default back for its own calls sets it after that
/// (`faer::set_global_parallelism`); jounce's large decompositions do not depend on it.
pub(crate) fn faer_sequential_by_default() {
    static ONCE: std::sync::Once = std::sync::Once::new();
    ONCE.call_once(|| faer::set_global_parallelism(faer::Par::Seq));
}
