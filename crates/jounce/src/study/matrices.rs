//! The model's channels and its matrices (M, C, K, Kᵤ, Cᵤ, the state-space form) as data.
