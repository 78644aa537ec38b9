//! Arachis: a discrete element simulator for peanut processing machinery.
pub mod doe;
