//! Live sessions — teaching and autoplay — built the same way whatever shows them: the
//! session, the arm (`sim`, `none`, or a real Gen3 at `kortex://…`), and the recorder, put
//! together into a [`Driver`]. The console and the headless autoplay are thin layers on top.

use crate::arm::Arm;
use crate::arm::calibration::Calibration;
use crate::arm::sim::{FaultRates, SimArm, SimConfig};
use crate::attention::AttentionSchedule;
use crate::cli::UsageError;
use crate::driver::{ArmTime, Driver, Phase};
use crate::kortex::arm::{KortexAddress, KortexArm, KortexOptions, password_from_env};
use crate::learner::Algorithm;
use crate::profile::Profile;
use crate::record::writer::{Recorder, create_in};
use crate::record::{ArmInfo, EndReason, Header};
use crate::session::{AttentionControl, Session, SessionConfig};
use crate::task::Grid;
use crate::teacher::Teacher;
use anyhow::Context as _;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// How the session is run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// A person labels with keys and toggles attention.
    Teach,
    /// The teacher labels on an attention schedule.
    Autoplay,
}

impl Mode {
    /// As recorded in session headers.
    pub const fn as_str(self) -> &'static str {
        match self {
            Mode::Teach => "teach",
            Mode::Autoplay => "autoplay",
        }
    }
    /// As the status bar shows it.
    pub const fn name(self) -> &'static str {
        match self {
            Mode::Teach => "TEACH",
            Mode::Autoplay => "AUTOPLAY",
        }
    }
}

/// The options `teach` and `autoplay` share.
#[derive(Debug, Clone, clap::Args)]
pub struct LiveArgs {
    /// `paper`, `seed-code`, or a TOML profile file.
    #[arg(long, default_value = "paper")]
    pub profile: String,
    /// q-learning, policy-shaping, amps, best-action or similarity.
    #[arg(long, default_value = "amps")]
    pub algorithm: Algorithm,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Grid side length.
    #[arg(long, default_value_t = 7)]
    pub grid: u16,
    #[arg(long, default_value_t = 50)]
    pub episodes: u32,
    #[arg(long, default_value_t = 40)]
    pub max_steps: u32,
    /// Autoplay's teacher: oracle, noisy-oracle[:C], seed-rule, none (default: the profile's).
    /// In `teach` the teacher is you.
    #[arg(long)]
    pub teacher: Option<Teacher>,
    /// paper, seed-code, always, never, p=PROB or 0-based episode ranges (default: the
    /// profile's). In `teach` it only sets whether attention starts on.
    #[arg(long)]
    pub attention: Option<AttentionSchedule>,
    /// `sim` (the simulated Gen3), `none`, or `kortex://[USER@]HOST[:PORT]` for a real Gen3
    /// (password from KORTEX_PASSWORD or a prompt).
    #[arg(long, default_value = "sim")]
    pub arm: String,
    /// Cell length on the table, metres.
    #[arg(long, default_value_t = 0.03)]
    pub cell_length: f64,
    /// Real Gen3: take the tool's current position as cell (0,0).
    #[arg(long)]
    pub calibrate_here: bool,
    /// Simulated faults: probabilities of a missed grip and of an aborted move, e.g. 0.05,0.02.
    #[arg(long, value_delimiter = ',', num_args = 2, value_names = ["MISS", "ABORT"])]
    pub sim_faults: Option<Vec<f64>>,
    /// Session file to record into (default: a new, dated file in --sessions-dir).
    #[arg(long, conflicts_with = "no_record")]
    pub record: Option<PathBuf>,
    /// Do not record.
    #[arg(long)]
    pub no_record: bool,
    /// Where recordings go by default.
    #[arg(long, default_value = "sessions")]
    pub sessions_dir: PathBuf,
}

/// The arm a `--arm` value names.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ArmSpec {
    None,
    Sim,
    Kortex(KortexAddress),
}

impl std::str::FromStr for ArmSpec {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "sim" => Ok(ArmSpec::Sim),
            "none" => Ok(ArmSpec::None),
            _ if s.starts_with("kortex://") => s
                .parse()
                .map(ArmSpec::Kortex)
                .map_err(|e| format!("--arm {s}: {e}")),
            _ => Err(format!(
                "unknown arm '{s}' (expected sim, none, or kortex://[USER@]HOST[:PORT])"
            )),
        }
    }
}

impl LiveArgs {
    /// The session's parameters.
    pub fn config(&self, mode: Mode) -> anyhow::Result<SessionConfig> {
        let profile = Profile::load(&self.profile).map_err(|e| UsageError::new(e.to_string()))?;
        let teacher = match mode {
            Mode::Teach => Teacher::Human,
            Mode::Autoplay => self.teacher.unwrap_or(profile.teacher),
        };
        if mode == Mode::Autoplay && teacher == Teacher::Human {
            return Err(UsageError::new(
                "autoplay needs an automatic teacher (oracle, noisy-oracle, seed-rule, none)",
            )
            .into());
        }
        let config = SessionConfig {
            attention: self
                .attention
                .clone()
                .unwrap_or_else(|| profile.attention.clone()),
            attention_control: match mode {
                Mode::Teach => AttentionControl::Operator,
                Mode::Autoplay => AttentionControl::Schedule,
            },
            algorithm: self.algorithm,
            grid: self.grid,
            episodes: self.episodes,
            max_steps: self.max_steps,
            teacher,
            seed: self.seed,
            run: 0,
            profile,
        };
        config
            .validate()
            .map_err(|e| UsageError::new(e.to_string()))?;
        Ok(config)
    }

    /// Build the driver: open the arm, start the recording. `password` is asked only for a
    /// real arm without `KORTEX_PASSWORD`.
    pub fn driver(
        &self,
        mode: Mode,
        password: impl FnOnce() -> anyhow::Result<String>,
    ) -> anyhow::Result<Driver> {
        let config = self.config(mode)?;
        let spec: ArmSpec = self.arm.parse().map_err(UsageError::new)?;
        let grid = Grid::new(config.grid)?;
        let (arm, info): (Option<Box<dyn Arm>>, ArmInfo) = match spec {
            ArmSpec::None => (
                None,
                ArmInfo {
                    kind: "none".into(),
                    address: None,
                    calibration: None,
                },
            ),
            ArmSpec::Sim => {
                let calibration = Calibration::centred_with(config.grid, self.cell_length, 0.05)
                    .map_err(|e| {
                        UsageError::new(format!("--cell-length {}: {e}", self.cell_length))
                    })?;
                let mut sim = SimConfig::new(calibration.clone());
                sim.seed = crate::rng::stream_seed(config.seed, 0, crate::rng::Stream::Faults);
                if let Some(f) = &self.sim_faults {
                    sim.faults = FaultRates {
                        missed_grip: f[0],
                        abort: f[1],
                    };
                }
                let arm = SimArm::new(sim)
                    .map_err(|e| UsageError::new(format!("the simulated arm: {e}")))?;
                let info = ArmInfo {
                    kind: "sim".into(),
                    address: None,
                    calibration: serde_json::to_value(&calibration).ok(),
                };
                (Some(Box::new(arm)), info)
            }
            ArmSpec::Kortex(address) => {
                let password = match password_from_env() {
                    Some(p) => p,
                    None => password()?,
                };
                let mut options = KortexOptions::new(grid)?;
                options.calibration =
                    Calibration::centred_with(config.grid, self.cell_length, 0.05)?;
                let shown = format!("{}:{}", address.host, address.port);
                let mut arm = KortexArm::connect(address, &password, options)
                    .with_context(|| format!("cannot connect to the Gen3 at {shown}"))?;
                if self.calibrate_here {
                    arm.calibrate_here()?;
                }
                let info = ArmInfo {
                    kind: "kortex".into(),
                    address: Some(shown),
                    calibration: serde_json::to_value(arm.calibration()).ok(),
                };
                (Some(Box::new(arm)), info)
            }
        };
        let recorder = self.recorder(mode, &config, info)?;
        let session = Session::new(config)?;
        Ok(Driver::new(session, arm, recorder))
    }

    fn recorder(
        &self,
        mode: Mode,
        config: &SessionConfig,
        arm: ArmInfo,
    ) -> anyhow::Result<Option<Recorder>> {
        if self.no_record {
            return Ok(None);
        }
        let header = Header::new(mode.as_str(), config.clone(), arm);
        let recorder = match &self.record {
            Some(path) => Recorder::create(path, &header)?,
            None => create_in(&self.sessions_dir, &header)?,
        };
        Ok(Some(recorder))
    }
}

/// Ask for the Gen3's password on the terminal without echoing it.
pub fn prompt_password(address: &str) -> anyhow::Result<String> {
    rpassword::prompt_password(format!("Password for the Gen3 at {address}: "))
        .context("cannot read the password")
}

/// `autoplay --headless`: the same driver with no screen; one line per episode. A simulated
/// arm runs instantly; a real one in real time.
pub fn run_headless(mut driver: Driver) -> anyhow::Result<()> {
    let stop = Arc::new(AtomicBool::new(false));
    for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
        signal_hook::flag::register(sig, Arc::clone(&stop))
            .context("cannot install signal handlers")?;
    }
    if driver.arm_kind() == "sim" {
        driver.set_arm_time(ArmTime::Instant);
    }
    driver.set_auto_recover(true);
    let mut last = Instant::now();
    let mut episodes = 0;
    let reason = loop {
        if stop.load(Ordering::Relaxed) {
            break EndReason::Interrupted;
        }
        let now = Instant::now();
        driver.tick(now - last, u32::MAX);
        last = now;
        for e in &driver.session().summaries()[episodes..] {
            println!(
                "episode {:>3}  {}  steps {:>2}  score {:>2}  labels {:>3}{}",
                e.episode,
                if e.reached { "reached" } else { "timeout" },
                e.steps,
                e.score,
                e.labels,
                if e.attended { "  (attended)" } else { "" }
            );
        }
        episodes = driver.session().summaries().len();
        match driver.phase() {
            Phase::Finished => break EndReason::Finished,
            Phase::Moving { .. } | Phase::Waiting { .. } => {
                std::thread::sleep(Duration::from_millis(5))
            }
            Phase::Faulted { fault } => {
                tracing::warn!(%fault, "waiting to recover");
                std::thread::sleep(Duration::from_millis(50));
            }
            Phase::Ready => {}
        }
    };
    if let Some(status) = driver.finish(reason) {
        match status.error {
            Some(e) => eprintln!("amps-lab: {e}"),
            None => println!(
                "recorded {} events to {}",
                status.events,
                status.path.display()
            ),
        }
    }
    Ok(())
}
