//! Time-domain simulation of a model over a road and/or force inputs, with statistics, events and comfort.
