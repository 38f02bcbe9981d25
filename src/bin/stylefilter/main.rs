//! The native command line: a thin door into the same core the browser uses.
//! Only this binary touches the file system and the clock.

#[cfg(not(target_arch = "wasm32"))]
mod bench;
#[cfg(not(target_arch = "wasm32"))]
mod cli;
#[cfg(not(target_arch = "wasm32"))]
mod collect;
#[cfg(not(target_arch = "wasm32"))]
mod inspect;
#[cfg(not(target_arch = "wasm32"))]
mod learning;
#[cfg(not(target_arch = "wasm32"))]
mod shaping_args;
#[cfg(not(target_arch = "wasm32"))]
mod share_cmd;
#[cfg(not(target_arch = "wasm32"))]
mod study_cmd;

#[cfg(not(target_arch = "wasm32"))]
fn main() -> std::process::ExitCode {
    cli::main()
}

// The CLI is native-only; `cargo test --target wasm32-unknown-unknown` still
// compiles every target, so give it an empty entry point there.
#[cfg(target_arch = "wasm32")]
fn main() {}
