//! `rheo`: run rheometry experiments on ISPH fluids.

fn main() -> std::process::ExitCode {
    rheo::cli::main()
}
