//! `mujoco-train`: the harness's command line (see `deoc::cli`).
fn main() -> std::process::ExitCode {
    deoc::cli::main()
}
