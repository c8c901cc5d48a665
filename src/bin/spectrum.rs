//! `spectrum`: dump eigenvalues (and on request eigenvectors and matrices) of the Galerkin blocks.
#[path = "../cli/mod.rs"]
mod cli;

fn main() {
    std::process::exit(cli::main(std::env::args_os()));
}
