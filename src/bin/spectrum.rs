//! `spectrum`: dump eigenvalues (and on request eigenvectors and matrices) of the Galerkin blocks;
//! a thin entry point over the library's `cli` module (the same arguments as `sonine spectrum`).

fn main() {
    std::process::exit(sonine::cli::main_spectrum(std::env::args_os()));
}
