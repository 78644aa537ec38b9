//! Designed experiments.
