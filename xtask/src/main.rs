//! `cargo xtask`: the project's own commands (codegen, validate, bench, tune, measure, test,
//! demo).

mod bench_check;
mod codegen;
mod measure;
mod peers;
mod presets;
mod provision;
mod test;
mod tune;
mod validate;

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::{Command, ExitCode};

#[derive(Parser)]
#[command(about = "Project tasks: codegen, validate, bench, tune, measure, test, demo")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Write the curated shader set into shaders/ (WGSL, SPIR-V, manifest.json).
    Codegen {
        /// Regenerate in memory and fail, naming each stale file, if shaders/ differs.
        #[arg(long)]
        check: bool,
    },
    /// Run the whole variant space through naga and spirv-val.
    Validate {
        /// Also write a JSON report here.
        #[arg(long)]
        json: Option<PathBuf>,
    },
    /// Benchmark none, SSDO-A, B and C on the default scene at 1280x720 (runs `ssdo bench`);
    /// `cargo xtask bench -- sat` sweeps the SAT space instead.
    Bench {
        /// Instead: every preset at 320x180 as a paired ratio to the yardstick, held to
        /// docs/measurements/baseline.json (fails naming each preset grown by more than 1.5x).
        #[arg(long)]
        check: bool,
        /// With --check: record this run as the new baseline instead of checking against it.
        #[arg(long, requires = "check")]
        update: bool,
        /// Extra arguments for `ssdo bench` (e.g. `--size 1920x1080`, or `sat --sizes 640x360`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// The test command: provision lavapipe and spirv-val, check shaders/, validate the space,
    /// run every test with an adapter required; at the end, each step's time, the ten slowest
    /// tests and the peak memory.
    Test {
        /// Extra arguments for `cargo test`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// The README's sweep: the exhaustive front of the training scenes at 320x180, then the
    /// other strategies with a quarter of its evaluations, and their hypervolumes.
    Tune {
        /// Extra arguments for every `ssdo tune` (e.g. `--adapter NAME`).
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
    /// Regenerate docs/measurements.md: run a fixed list of `ssdo` commands (bench on cornell
    /// at 1280x720, the SAT sweep, compare at 320x180), each writing its JSON to
    /// docs/measurements/NAME.json with its date and adapter, then render the page from every
    /// JSON there.
    Measure {
        /// Render docs/measurements.md from the JSON files already there; run nothing.
        #[arg(long)]
        render_only: bool,
        /// Run only the commands whose name contains this (e.g. `compare`), then render all.
        #[arg(long)]
        only: Option<String>,
    },
    /// The main job: provision a driver, then run `ssdo demo` on the built-in default input.
    Demo {
        /// Extra arguments for `ssdo demo`.
        #[arg(trailing_var_arg = true, allow_hyphen_values = true)]
        args: Vec<String>,
    },
}

/// The workspace root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives in the workspace")
        .to_path_buf()
}

fn cargo() -> Command {
    let mut c = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    c.current_dir(root());
    // Mesa's window-system code complains on every device open without it; compute needs none.
    if std::env::var_os("XDG_RUNTIME_DIR").is_none() {
        c.env("XDG_RUNTIME_DIR", std::env::temp_dir());
    }
    c
}

fn run(mut c: Command, what: &str) -> Result<(), String> {
    eprintln!("xtask: {what}");
    let status = c.status().map_err(|e| format!("{what}: {e}"))?;
    if status.success() {
        Ok(())
    } else {
        Err(format!("{what} failed ({status})"))
    }
}

fn ssdo(args: &[&str], extra: &[String]) -> Command {
    let mut c = cargo();
    c.args(["run", "--quiet", "-p", "ssdo-cli", "--bin", "ssdo", "--"])
        .args(args)
        .args(extra);
    c
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let result = match cli.task {
        Task::Codegen { check } => {
            provision::ensure(false, true).and_then(|()| codegen::run(check))
        }
        Task::Validate { json } => {
            provision::ensure(false, true).and_then(|()| validate::run(json.as_deref()))
        }
        Task::Bench {
            check: true,
            update,
            args,
        } => provision::ensure(true, false).and_then(|()| bench_check::run(update, &args)),
        Task::Bench { args, .. } => provision::ensure(true, false).and_then(|()| {
            run(
                ssdo(&["bench"], &args),
                "ssdo bench (methods; `-- sat` sweeps the SAT space)",
            )
        }),
        Task::Test { args } => provision::ensure(true, true).and_then(|()| test::run(&args)),
        Task::Tune { args } => provision::ensure(true, true).and_then(|()| tune::run(&args)),
        Task::Measure { render_only, only } => if render_only {
            Ok(())
        } else {
            provision::ensure(true, false)
        }
        .and_then(|()| measure::run(render_only, only.as_deref())),
        Task::Demo { args } => provision::ensure(true, false).and_then(|()| {
            provision::try_spirv_val();
            run(ssdo(&["demo"], &args), "ssdo demo")
        }),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("xtask: error: {e}");
            ExitCode::FAILURE
        }
    }
}
