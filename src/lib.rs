//! rheo: a numerical rheometer built on incompressible SPH.
//!
//! One way through: experiment file → validated config (`config`) → experiment runner
//! (`experiment`, `runner`) → engine (`engine`, force models in `physics`, scenes in `scenes`)
//! → protocols' observables and measurements (`protocols`) → checks and costs (`results`) →
//! tables, plots, summaries (`output`) → report (`report`). Studies (`studies`) call the same
//! runner; the command line (`cli`) only parses, prints and writes.

pub mod cli;
pub mod config;
pub mod engine;
pub mod experiment;
pub mod output;
pub mod physics;
pub mod protocols;
pub mod provenance;
pub mod report;
pub mod results;
pub mod runner;
pub mod scenes;
pub mod studies;
