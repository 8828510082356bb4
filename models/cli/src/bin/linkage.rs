//! The `linkage` command-line program over the models file; see [`linkage_cli`].

fn main() -> std::process::ExitCode {
    linkage_cli::main(models::for_each_model)
}
