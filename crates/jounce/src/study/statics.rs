//! Static equilibrium under gravity and the characteristic curves of element laws.
