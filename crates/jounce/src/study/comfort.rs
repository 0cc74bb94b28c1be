//! Comfort of a recording (ISO 2631-1, streamed) and of a model on a road (sine sweep or random road vs speed), and the weighting curves.
