//! Measured road profiles shipped in the library, like the presets, so that examples and the
//! command line (`jounce road iri sample:measured-1`) run anywhere. The text is the profile file
//! as measured (read it with [`crate::road::profile::ProfileData::parse`]).
//!
//! Both are from the public repository `michalsorel/iri` (MIT License, Copyright (c) 2023 Michal
//! Šorel, Filip Šroubek), sample data of Šroubek et al. (2021), doi 10.1007/s42947-021-00097-z;
//! `tests/data/profiles/` in the jounce repository holds the files with their licence.
//!
//! ```
//! use jounce::road::{profile::ProfileData, samples};
//!
//! let text = samples::text("measured-1").unwrap();
//! let data = ProfileData::parse(text).unwrap();
//! assert_eq!(data.spacing(), Some(0.25));
//! ```

/// (name, description, text) of every sample profile.
const SAMPLES: &[(&str, &str, &str)] = &[
    (
        "measured-1",
        "measured longitudinal profile, distance and absolute elevation (m), uniform 0.25 m spacing, 478-1022 m",
        include_str!("../../../../tests/data/profiles/measured_profile_1.txt"),
    ),
    (
        "measured-2",
        "the same road resampled at irregular positions (needs resampling onto a grid)",
        include_str!("../../../../tests/data/profiles/measured_profile_2.txt"),
    ),
];

/// Names of the sample profiles.
pub fn names() -> Vec<&'static str> {
    SAMPLES.iter().map(|(n, _, _)| *n).collect()
}

/// One-line description of a sample profile.
pub fn description(name: &str) -> Option<&'static str> {
    SAMPLES.iter().find(|s| s.0 == name).map(|s| s.1)
}

/// The text of a sample profile (two columns: distance, elevation; no header).
pub fn text(name: &str) -> Option<&'static str> {
    SAMPLES.iter().find(|s| s.0 == name).map(|s| s.2)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::road::profile::ProfileData;

    #[test]
    fn samples_parse_as_their_descriptions_say() {
        assert_eq!(names(), ["measured-1", "measured-2"]);
        // measured-1: uniform 0.25 m from 478 m to 1022 m, absolute elevations near 583 m.
        let one = ProfileData::parse(text("measured-1").unwrap()).unwrap();
        assert_eq!(one.spacing(), Some(0.25));
        let u = one.uniform(None).unwrap();
        assert_eq!((u.x[0], u.length()), (478.0, 1022.0 - 478.0));
        assert!(u.tracks[0].1.iter().all(|z| (582.0..585.0).contains(z)));
        // measured-2: the same road at irregular positions.
        let two = ProfileData::parse(text("measured-2").unwrap()).unwrap();
        assert_eq!(two.spacing(), None);
        assert!(text("measured-3").is_none() && description("measured-3").is_none());
    }
}
