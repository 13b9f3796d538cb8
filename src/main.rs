//! The `pathtrack` binary: a thin shell over [`pathtrack::cli`].

fn main() -> std::process::ExitCode {
    pathtrack::cli::main()
}
