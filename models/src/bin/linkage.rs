//! The `linkage` command-line program; see [`models::cli`].

fn main() -> std::process::ExitCode {
    models::cli::main()
}
