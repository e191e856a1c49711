//! The `modalkit` command-line program: argument parsing and printing around the library.

mod cli;

fn main() {
    std::process::exit(cli::main());
}
