//! The `ridelab` command line: thin glue over the library (argument parsing in `cli`, all
//! computation in `ridelab`). Exit codes: 0 success, 2 bad input, 1 internal failure.

mod cli;

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let args = cli::Cli::parse();
    match cli::run(args) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("ridelab: error: {e}");
            ExitCode::from(if e.is_user_error() { 2 } else { 1 })
        }
    }
}
