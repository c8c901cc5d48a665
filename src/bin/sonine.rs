//! `sonine`: the main command line, a thin entry point over the library's `cli` module
//! (subcommands spectrum, transport, converge, bench-accuracy, hcs, profile, modes, dsmc).

fn main() {
    std::process::exit(sonine::cli::main_sonine(std::env::args_os()));
}
