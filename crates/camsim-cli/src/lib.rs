//! The `camsim` command line ([`cli`]): clap flags mapped onto the [`camsim`] library and
//! [`camsim_lab`]. The binary (`src/main.rs`) only calls [`cli::main`].

#![warn(missing_docs)]

pub mod cli;
