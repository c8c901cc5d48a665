//! `sonine`: main CLI (subcommands spectrum, transport, hcs, converge, bench-accuracy).
fn main() {
    std::process::exit(sonine::cli::main_sonine(std::env::args_os()));
}
