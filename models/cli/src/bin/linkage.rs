//! The `linkage` command-line program; see [`linkage_cli`].

fn main() -> std::process::ExitCode {
    linkage_cli::main()
}
