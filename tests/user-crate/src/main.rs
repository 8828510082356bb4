//! The `linkage` program over this crate's own models (`user-linkage --model hoekens-linkage
//! study`, `simulate`, `export mjcf`, ...).

fn main() -> std::process::ExitCode {
    linkage_cli::main(linkage_user_crate::for_each_model)
}
