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
