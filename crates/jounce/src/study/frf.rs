//! Frequency response of channels to the road, a contact or a force; parameter families; the sinusoidal-road speed sweep.
