//! repose: parse, call, print `Error: ...`, exit 1. Nothing else.

use clap::Parser;

fn main() {
    let cli = repose::cli::Cli::parse();
    if let Err(e) = repose::cli::app::main(cli) {
        eprintln!("Error: {e:#}");
        std::process::exit(1);
    }
}
