//! Named ride gains.
