//! rheo: a numerical rheometer built on incompressible SPH.

pub mod cli;
pub mod config;
pub mod engine;
pub mod output;
pub mod physics;
pub mod protocols;
pub mod provenance;
pub mod report;
pub mod scenes;
