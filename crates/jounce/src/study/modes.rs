//! Modal analysis of a model: undamped and damped modes, energy fractions, corner ride estimates.
