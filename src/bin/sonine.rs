//! `sonine`: the main command line (subcommands spectrum, transport, hcs, converge, bench-accuracy, profile).
#[path = "../cli/mod.rs"]
mod cli;

fn main() {
    std::process::exit(cli::main(std::env::args_os()));
}
