//! pile: interactive singulation of objects from a pile.
#![forbid(unsafe_code)]

pub mod observation;
pub mod perception;
