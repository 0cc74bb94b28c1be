//! Sinusoidal road swept through speed.
