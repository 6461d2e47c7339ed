//! The command-line front end: each subcommand is one file.

pub mod bench;
pub mod sweep;
pub mod taylor_green;
