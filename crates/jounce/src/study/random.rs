//! Response of channels to a random road at a speed (spectral method, two tracks).
