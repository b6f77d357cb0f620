//! `dwt`: command-line front end of dwt-flutter.

mod cli;

use clap::Parser;
use cli::{Cli, Command};
use std::process::ExitCode;

/// A reader that closed our stdout (`dwt ... --json | head`) ends the program quietly, as a Unix tool does:
/// println! panics on a broken pipe, so the panic hook recognises that one panic and exits instead.
fn quiet_on_broken_pipe() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or("");
        if message.contains("failed printing to stdout") && message.contains("Broken pipe") {
            std::process::exit(0);
        }
        default(info);
    }));
}

fn main() -> ExitCode {
    quiet_on_broken_pipe();
    let cli = Cli::parse();
    cli::output::set_quiet(cli.quiet);
    let result = match &cli.command {
        Command::Demo(a) => cli::demo::run(a),
        Command::Sweep(a) => cli::sweep::run(a),
        Command::Rig(a) => cli::rig(a),
        Command::Fmu(a) => cli::fmu(a),
        Command::Cases { json } => cli::cases(*json),
        Command::Check(a) => cli::check(a),
        Command::Modes(a) => cli::modes::run(a),
        Command::Controller(a) => cli::controller::run(a),
        Command::Study(a) => cli::study::run(a),
        Command::Aero(a) => cli::aero::run(a),
        Command::Flutter(a) => cli::flutter::run(a),
        Command::Place(a) => cli::placement::run(a),
        Command::Loop(a) => cli::dwt_loop::run(a),
        Command::Test(a) => cli::test_campaign::run(a),
        Command::Identify(a) => cli::identify_csv::run(a),
        Command::AeroCoefficients(a) => cli::aero::coefficients(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("dwt: error: {}", one_line(&e));
            ExitCode::FAILURE
        }
    }
}

/// The error chain joined on one line, each cause once: a cause whose text its parent already
/// prints (an OS error inside "cannot read x: <error>") is not repeated.
fn one_line(e: &anyhow::Error) -> String {
    let mut out = String::new();
    for cause in e.chain() {
        let text = cause.to_string();
        if out.contains(&text) {
            continue;
        }
        if !out.is_empty() {
            out.push_str(": ");
        }
        out.push_str(&text);
    }
    out.replace('\n', " ")
}
