//! Protocols: drive the engine the way an instrument would and return plain data.

pub mod saos;
