//! Road profiles: synthesis, PSD, ISO 8608 classification, IRI, deterministic shapes.
