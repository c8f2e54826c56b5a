//! The `gltf-pace` command-line tool: [`gltf_pace::cli::main`].

fn main() -> std::process::ExitCode {
    gltf_pace::cli::main()
}
