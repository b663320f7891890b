//! The `ridelab` command line: thin glue over the library (argument parsing in `cli`, all
//! computation in `ridelab`). Exit codes: 0 success, 2 bad input, 1 internal failure.

mod cli;

use std::process::ExitCode;

use clap::Parser;

/// A sweep realises thousands of small models a second; glibc's malloc took about a third of
/// that time and serialised the two threads (1 000 designs: 100 ms → 60 ms on 2 cores).
#[global_allocator]
static ALLOCATOR: cli::alloc::Refusing = cli::alloc::Refusing;

fn main() -> ExitCode {
    // Parallelism lives in ridelab's own loops (frequency chunks, sweep designs); faer's threads
    // are asked for explicitly only where one factorisation is large (lti::hessenberg).
    faer::set_global_parallelism(faer::Par::Seq);
    let args = match cli::Cli::try_parse() {
        Ok(a) => a,
        Err(e) if !e.use_stderr() => {
            // --help and --version
            let _ = e.print();
            return ExitCode::SUCCESS;
        }
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            let _ = e.print(); // bare `ridelab`: the help, as a usage error
            return ExitCode::from(2);
        }
        Err(e) => {
            eprintln!(
                "ridelab: {} (see '{}')",
                ridelab::error::printable(&one_line(&e.render().to_string())),
                help_command()
            );
            return ExitCode::from(2);
        }
    };
    // A panic is a defect, but it must not hang or print a backtrace at the user: the hook
    // says what and where in one line (capturing a backtrace allocates, and a process out of
    // memory can deadlock in it), the unwinding drops every temporary file, and the exit
    // code is 1.
    std::panic::set_hook(Box::new(|info| {
        let what = info
            .payload()
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| info.payload().downcast_ref::<String>().cloned())
            .unwrap_or_default();
        let at = info
            .location()
            .map(|l| format!(" at {}:{}", l.file(), l.line()))
            .unwrap_or_default();
        let cause = if what.contains("AllocError") {
            "out of memory: a buffer could not be allocated (make the request smaller, or give \
             the run more memory); "
        } else {
            ""
        };
        eprintln!(
            "ridelab: internal error: {cause}{}{at} (please report it)",
            ridelab::error::printable(&one_line(&what))
        );
    }));
    let outcome = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| cli::run(args)));
    let Ok(outcome) = outcome else {
        return ExitCode::from(1);
    };
    match outcome {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            let hint = match &e {
                ridelab::Error::UnknownChannel { .. } => {
                    " (see 'ridelab channels' for the names)".to_string()
                }
                ridelab::Error::InvalidArgument { .. } | ridelab::Error::UnknownDesign { .. } => {
                    format!(" (see '{}')", help_command())
                }
                _ => String::new(),
            };
            eprintln!(
                "ridelab: error: {}{hint}",
                ridelab::error::printable(&ridelab::error::short_numbers(&cli::flags::as_flags(
                    &e.to_string()
                )))
            );
            ExitCode::from(if e.is_user_error() { 2 } else { 1 })
        }
    }
}

/// clap's multi-line message as one line (without the usage and help hints).
fn one_line(rendered: &str) -> String {
    let parts: Vec<&str> = rendered
        .lines()
        .map(str::trim)
        .filter(|l| {
            !l.is_empty() && !l.starts_with("For more information") && !l.starts_with("Usage:")
        })
        .collect();
    parts.join(" ")
}

/// `ridelab SUBCOMMAND --help` for the subcommand on the command line, else `ridelab --help`.
fn help_command() -> String {
    use clap::CommandFactory;
    let named = std::env::args().nth(1).filter(|a| {
        cli::Cli::command()
            .get_subcommands()
            .any(|c| c.get_name() == a)
    });
    match named {
        Some(sub) => format!("ridelab {sub} --help"),
        None => "ridelab --help".into(),
    }
}
