//! Parallel iteration with the `parallel` feature, the same iteration in sequence without it.
//!
//! Call sites import [`prelude`] and write rayon's `into_par_iter()` / `par_iter()`: with the
//! feature these are rayon's, without it they are the std iterators `into_iter()` / `iter()`,
//! and `map` / `collect` resolve to `Iterator`'s. The parallel code of the crate gives the same
//! bits whatever the number of threads (every item is computed alone, from its own random
//! stream, and results are collected in item order), so the sequential build gives the same
//! bits as well.

/// The traits behind `into_par_iter()` and `par_iter()`: rayon's or the sequential ones.
pub(crate) mod prelude {
    #[cfg(feature = "parallel")]
    pub(crate) use rayon::iter::{IntoParallelIterator, IntoParallelRefIterator, ParallelIterator};

    #[cfg(not(feature = "parallel"))]
    pub(crate) use super::sequential::{IntoParallelIterator, IntoParallelRefIterator};
}

#[cfg(not(feature = "parallel"))]
mod sequential {
    /// `into_par_iter()` without rayon: `into_iter()`.
    pub(crate) trait IntoParallelIterator: IntoIterator + Sized {
        /// The items in order, on the calling thread.
        fn into_par_iter(self) -> Self::IntoIter {
            self.into_iter()
        }
    }

    impl<I: IntoIterator> IntoParallelIterator for I {}

    /// `par_iter()` without rayon: `iter()`.
    pub(crate) trait IntoParallelRefIterator<'a> {
        /// The iterator over references.
        type Iter: Iterator;
        /// The items by reference in order, on the calling thread.
        fn par_iter(&'a self) -> Self::Iter;
    }

    impl<'a, I: 'a + ?Sized> IntoParallelRefIterator<'a> for I
    where
        &'a I: IntoIterator,
    {
        type Iter = <&'a I as IntoIterator>::IntoIter;

        fn par_iter(&'a self) -> Self::Iter {
            self.into_iter()
        }
    }
}
