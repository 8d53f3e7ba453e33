//! The `amps-lab` command: the teaching console and its headless companions.

use amps_lab::cli::UsageError;
use amps_lab::live::{LiveArgs, Mode};
use clap::{Parser, Subcommand};
use std::io::Write as _;
use std::process::ExitCode;

/// Teach a robot arm by reinforcement learning with human feedback when the human is not
/// always watching: AMPS, Best Action and Similarity on a Kinova Gen3 cup-pushing task.
///
/// With no subcommand: `teach` on the simulated Gen3.
#[derive(Debug, Parser)]
#[command(name = "amps-lab", version, about, propagate_version = true)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

/// `autoplay`: the teacher labels on an attention schedule.
#[derive(Debug, clap::Args)]
struct AutoplayArgs {
    #[command(flatten)]
    live: LiveArgs,
    /// No screen: run to the end and print one line per episode (a simulated arm runs
    /// instantly, a real one in real time).
    #[arg(long)]
    headless: bool,
    #[cfg(feature = "tui")]
    #[command(flatten)]
    console: amps_lab::tui::ConsoleArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Teach live from the keyboard (the default with no subcommand).
    #[cfg(feature = "tui")]
    Teach(amps_lab::tui::TeachArgs),
    /// Watch a scripted teacher label on an attention schedule, at a speed you set
    /// (or --headless).
    Autoplay(AutoplayArgs),
    /// Run batch experiments headless: the paper's table and figure, and beyond.
    Experiment(amps_lab::cmd::experiment::ExperimentArgs),
    /// Ablations and sweeps in one command: factors over profile fields and run parameters.
    Sweep(amps_lab::cmd::sweep::SweepArgs),
    /// One-way ANOVA, Welch, Levene, Tukey HSD and Games–Howell on any CSV.
    Stats(amps_lab::stats::StatsArgs),
    /// Play a recorded session back in the console, or verify it with --verify.
    Replay(amps_lab::record::cli::ReplayArgs),
    /// List the recorded sessions in a folder.
    Sessions(amps_lab::record::cli::SessionsArgs),
    /// Calibration checks: joint angles and tool pose of a cell, or forward kinematics.
    Arm(amps_lab::arm::cli::ArmArgs),
    /// Serve the simulated Gen3 over the Kortex protocol (loopback by default).
    #[command(name = "gen3-serve")]
    Gen3Serve(amps_lab::kortex::server::ServeArgs),
}

fn autoplay(a: AutoplayArgs) -> anyhow::Result<()> {
    #[cfg(feature = "tui")]
    if !a.headless {
        return amps_lab::tui::run(Mode::Autoplay, &a.live, &a.console);
    }
    let driver = a.live.driver(Mode::Autoplay, || {
        amps_lab::live::prompt_password(&a.live.arm)
    })?;
    amps_lab::live::run_headless(driver)
}

fn run(cli: Cli) -> anyhow::Result<()> {
    match cli.command {
        #[cfg(feature = "tui")]
        Some(Command::Teach(a)) => amps_lab::tui::run(Mode::Teach, &a.live, &a.console),
        #[cfg(feature = "tui")]
        None => {
            let a = amps_lab::tui::TeachArgs::default();
            amps_lab::tui::run(Mode::Teach, &a.live, &a.console)
        }
        #[cfg(not(feature = "tui"))]
        None => Err(UsageError::new(
            "this build has no console (built without the `tui` feature); see --help",
        )
        .into()),
        Some(Command::Autoplay(a)) => autoplay(a),
        Some(Command::Experiment(a)) => amps_lab::cmd::experiment::run(a),
        Some(Command::Sweep(a)) => amps_lab::cmd::sweep::run(a),
        Some(Command::Stats(a)) => amps_lab::stats::run(a),
        Some(Command::Replay(a)) if a.verify => amps_lab::record::cli::run_verify(&a),
        #[cfg(feature = "tui")]
        Some(Command::Replay(a)) => amps_lab::tui::run_replay(&a),
        #[cfg(not(feature = "tui"))]
        Some(Command::Replay(_)) => Err(UsageError::new(
            "this build has no console (built without the `tui` feature); use --verify",
        )
        .into()),
        Some(Command::Sessions(a)) => amps_lab::record::cli::run_sessions(&a),
        Some(Command::Arm(a)) => amps_lab::arm::cli::run(a),
        Some(Command::Gen3Serve(a)) => amps_lab::kortex::server::run(a),
    }
}

fn is_broken_pipe(e: &anyhow::Error) -> bool {
    e.chain().any(|c| {
        c.downcast_ref::<std::io::Error>()
            .is_some_and(|io| io.kind() == std::io::ErrorKind::BrokenPipe)
    })
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        // A closed pipe (`amps-lab … | head`) is the reader's choice, not a failure.
        Err(e) if is_broken_pipe(&e) => ExitCode::SUCCESS,
        Err(e) => {
            // stderr may be a terminal that hung up: report if we can, never panic.
            let _ = writeln!(std::io::stderr(), "amps-lab: {e:#}");
            if e.downcast_ref::<UsageError>().is_some() {
                ExitCode::from(2)
            } else {
                ExitCode::FAILURE
            }
        }
    }
}
