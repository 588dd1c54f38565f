//! The `mfde` command line. All work lives in the library; this file only turns errors
//! into a message and a non-zero exit code, never a backtrace.

fn main() -> std::process::ExitCode {
    mfde::cli::main()
}
