//! `spectrum`: dump eigenvalues (and on request eigenvectors and matrices) of the Galerkin blocks.
fn main() {
    std::process::exit(sonine::cli::main_spectrum(std::env::args_os()));
}
