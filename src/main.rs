//! The `gltf-pace` command-line tool: parse, validate, hand over to the library.

mod cli;

fn main() -> std::process::ExitCode {
    cli::main()
}
