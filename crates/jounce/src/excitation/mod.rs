//! Excitations other than the road: force pulses ([`pulses`]); tire/wheel nonuniformity,
//! driveline and engine orders are planned.

pub mod pulses;
