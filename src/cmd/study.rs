//! `amps-lab study …`: user studies. `plan` prints which order of the conditions each
//! participant meets, under the neutral names they see; `simulate` runs the whole protocol
//! with simulated participants; `analyze` checks participants' folders and tests the
//! conditions (and their order) within subjects.

use super::UsageError;
use crate::human::HumanModel;
use crate::study::simulate::{SimulateOptions, default_teacher};
use crate::study::{Protocol, neutral_name, participant_id};
use crate::teacher::Teacher;
use anyhow::Context as _;
use std::io::Write as _;
use std::path::PathBuf;

/// Run a within-subject user study (docs/study.md).
#[derive(Debug, clap::Args)]
pub struct StudyArgs {
    #[command(subcommand)]
    pub command: StudyCommand,
}

#[derive(Debug, clap::Subcommand)]
pub enum StudyCommand {
    /// Take one participant through the protocol in the participant view: instructions,
    /// practice, each condition under its neutral name with the distractor, the
    /// questionnaires, a ranking; their folder is what `study analyze` reads.
    #[cfg(feature = "tui")]
    Run(RunArgs),
    /// The counterbalanced order of conditions for each participant, for the experimenter's
    /// sheet (participants see only the neutral names).
    Plan(PlanArgs),
    /// Run the protocol headless with simulated participants, write their folders, and
    /// analyse them: the effects a study of N people can expect.
    Simulate(SimulateArgs),
    /// Check every participant's folder against its manifest and test the conditions within
    /// subjects (RM-ANOVA with Greenhouse–Geisser, Friedman, pairwise t and Wilcoxon with
    /// Holm), with the order effect beside them; CSV and JSON into DIR/analysis.
    Analyze(AnalyzeArgs),
}

#[cfg(feature = "tui")]
#[derive(Debug, clap::Args)]
pub struct RunArgs {
    /// The protocol file (TOML).
    pub protocol: PathBuf,
    /// The participant's pseudonym, P01, P02, … (its number picks their order of
    /// conditions). Never a name.
    #[arg(long, value_name = "ID")]
    pub participant: String,
    /// Go on with a participant whose folder is not complete, at the first condition not
    /// finished (one interrupted mid-way starts again).
    #[arg(long)]
    pub resume: bool,
    /// The study's folder, one subfolder per participant [default: study-NAME].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// The study's seed: participant p's conditions draw from it and p (as in `simulate`).
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// `sim` (the simulated Gen3), `none`, or `kortex://[USER@]HOST[:PORT]` for a real Gen3
    /// (its password from KORTEX_PASSWORD: the participant's screen asks for none)
    /// [default: sim].
    #[arg(long, value_name = "A", default_value = "sim")]
    pub arm: String,
    /// Colour theme: default, light, high-contrast, colour-blind, monochrome, or a .toml
    /// path [default: default, or the config file's `theme`]. `NO_COLOR` forces monochrome.
    #[arg(long, value_name = "NAME|PATH")]
    pub theme: Option<String>,
    /// The log file [default: $XDG_STATE_HOME/amps-lab/amps-lab.log].
    #[arg(long, value_name = "PATH")]
    pub log: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct SimulateArgs {
    /// The protocol file (TOML).
    pub protocol: PathBuf,
    /// How many simulated participants, numbered P01, P02, …
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(2..=MAX_PARTICIPANTS))]
    pub participants: u32,
    /// The simulated person, as a TOML file of `teacher={kind="simulated-human", …}`'s fields
    /// (docs/credit.md); default: the default person, who looks away only for the distractor.
    #[arg(long, value_name = "FILE")]
    pub teacher: Option<PathBuf>,
    /// The study's seed: participant p's streams are drawn from it and p.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Where the participants' folders go (they must not exist yet) [default: study-NAME].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    #[command(flatten)]
    pub threads: super::args::ThreadArgs,
}

#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// The study's folder: one folder per participant, each with its manifest.json.
    pub dir: PathBuf,
    /// Where the tables go [default: DIR/analysis].
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
}

#[derive(Debug, clap::Args)]
pub struct PlanArgs {
    /// The protocol file (TOML).
    pub protocol: PathBuf,
    /// How many participants to plan for, numbered P01, P02, …
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u32).range(1..=MAX_PARTICIPANTS))]
    pub participants: u32,
    /// One JSON object instead of the table.
    #[arg(long)]
    pub json: bool,
}

/// Participants at most in one plan: far past any lab study, and a table that still prints.
const MAX_PARTICIPANTS: i64 = 10_000;

pub fn run(args: StudyArgs) -> anyhow::Result<()> {
    match args.command {
        #[cfg(feature = "tui")]
        StudyCommand::Run(a) => RunConsole::new(&a, || {
            super::require_terminal(
                "study run",
                "a participant needs the console; `study simulate` runs a study headless",
            )
        })?
        .run(),
        StudyCommand::Plan(a) => plan(&a),
        StudyCommand::Simulate(a) => simulate(&a),
        StudyCommand::Analyze(a) => analyze(&a.dir, a.out.as_deref()).map(drop),
    }
}

/// `study run`, resolved before the terminal is taken: the protocol checked, the folder
/// opened (or refused), the arm named.
#[cfg(feature = "tui")]
#[derive(Debug)]
pub struct RunConsole {
    pub study: crate::tui::study::StudyConsole,
    pub options: crate::tui::ConsoleOptions,
}

#[cfg(feature = "tui")]
impl RunConsole {
    /// Everything checked, then `ready` (whether there is a terminal), then the folder made.
    pub fn new(
        args: &RunArgs,
        ready: impl FnOnce() -> anyhow::Result<()>,
    ) -> anyhow::Result<RunConsole> {
        use crate::live::{ArmSpec, LiveOptions, Recording};
        use crate::study::participant::ParticipantFolder;
        let usage = |e: &dyn std::fmt::Display| UsageError::new(e.to_string());
        let protocol = Protocol::read(&args.protocol).map_err(|e| usage(&e))?;
        for c in protocol
            .conditions
            .iter()
            .chain(protocol.practice().as_ref())
        {
            crate::study::simulate::condition_config(c, 0, 0).map_err(|e| usage(&e))?;
        }
        let arm: ArmSpec = args.arm.parse().map_err(|e| {
            UsageError::new(format!(
                "--arm {}: {e} (expected sim, none, or kortex://[USER@]HOST[:PORT])",
                args.arm
            ))
        })?;
        if matches!(arm, ArmSpec::Kortex(_))
            && crate::kortex::address::password_from_env().is_none()
        {
            return Err(UsageError::new(
                "a study on a real Gen3 takes its password from KORTEX_PASSWORD: the participant's screen asks for none",
            )
            .into());
        }
        let console = super::args::ConsoleArgs {
            theme: args.theme.clone(),
            log: args.log.clone(),
            ..Default::default()
        };
        // The speed is each condition's; the console's options give the theme and the log.
        let options = console.options(&super::config::UserConfig::load()?, 1.0)?;
        let text = std::fs::read(&args.protocol)?;
        let out = args
            .out
            .clone()
            .unwrap_or_else(|| PathBuf::from(format!("study-{}", protocol.name)));
        ParticipantFolder::check(&text, &out, &args.participant, args.resume)
            .map_err(|e| usage(&e))?;
        ready()?;
        let folder =
            ParticipantFolder::open(&protocol, &text, &out, &args.participant, args.resume)?;
        let make_driver = Box::new(
            move |config: crate::session::SessionConfig, file: Option<&std::path::Path>| {
                let live = LiveOptions {
                    arm: arm.clone(),
                    cell_length: crate::arm::calibration::DEFAULT_CELL_LENGTH,
                    calibrate_here: false,
                    sim_faults: crate::arm::sim::FaultRates::default(),
                    recording: file.map_or(Recording::Off, |f| Recording::File(f.to_owned())),
                };
                crate::live::build_driver(crate::live::Mode::Teach, config, &live, |_| {
                    Err(std::io::Error::other("KORTEX_PASSWORD is not set"))
                })
                .map_err(|e| e.to_string())
            },
        );
        Ok(RunConsole {
            study: crate::tui::study::StudyConsole::new(
                protocol,
                folder,
                args.seed,
                options.theme.clone(),
                make_driver,
            ),
            options,
        })
    }

    /// Run the participant's study on the terminal, then say how it ended.
    pub fn run(self) -> anyhow::Result<()> {
        use crate::tui::study::Ended;
        let dir = self.study.folder().dir().to_owned();
        let (ended, result) = crate::tui::run_study(self.study, &self.options);
        let mut err = std::io::stderr();
        match ended {
            Ended::Complete(dir) => {
                let _ = writeln!(
                    err,
                    "{} is complete; `amps-lab study analyze {}` reads the study",
                    dir.display(),
                    dir.parent()
                        .map_or_else(String::new, |p| p.display().to_string())
                );
                result?;
                Ok(())
            }
            Ended::Stopped(at) => {
                result?;
                anyhow::bail!(
                    "the study of {} stopped at {at}; run the same command with --resume to go on",
                    dir.display()
                )
            }
            Ended::Failed(why) => anyhow::bail!("the study of {} failed: {why}", dir.display()),
        }
    }
}

/// The simulated person a `--teacher` file describes.
fn read_teacher(path: &std::path::Path) -> anyhow::Result<HumanModel> {
    let text = crate::files::read_text(path, 1 << 20)
        .map_err(|e| UsageError::new(format!("cannot read {}: {e}", path.display())))?;
    let teacher: Teacher =
        toml::from_str(&text).map_err(|e| UsageError::new(format!("{}: {e}", path.display())))?;
    match teacher {
        Teacher::SimulatedHuman(model) => {
            model
                .validate()
                .map_err(|e| UsageError::new(format!("{}: {e}", path.display())))?;
            Ok(model)
        }
        other => Err(UsageError::new(format!(
            "{}: a simulated study needs kind = \"simulated-human\", not {other}",
            path.display()
        ))
        .into()),
    }
}

fn simulate(args: &SimulateArgs) -> anyhow::Result<()> {
    let protocol = Protocol::read(&args.protocol).map_err(|e| UsageError::new(e.to_string()))?;
    let text = std::fs::read(&args.protocol)?;
    let teacher = match &args.teacher {
        Some(path) => read_teacher(path)?,
        None => default_teacher(),
    };
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("study-{}", protocol.name)));
    let options = SimulateOptions {
        participants: args.participants,
        teacher,
        seed: args.seed,
    };
    for c in &protocol.conditions {
        crate::study::simulate::condition_config(c, 0, 0)
            .map_err(|e| UsageError::new(e.to_string()))?;
    }
    let folders = args
        .threads
        .pool()?
        .install(|| crate::study::simulate::simulate(&protocol, &text, &options, &out))?;
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "simulated {} participants of \"{}\" into {} (teacher: {}); questionnaires and preferences are not simulated",
        folders.len(),
        protocol.name,
        out.display(),
        Teacher::SimulatedHuman(teacher)
    )?;
    drop(stdout);
    let analysis = analyze(&out, None)?;
    power(&analysis, &out.join("analysis"), args.seed)
}

/// Resamples per measure for the power a simulated study prints.
const POWER_DRAWS: u32 = 1000;

/// The power of a study of this many participants, per measure, by resampling the simulated
/// ones (StudyAnalysis::resampled_power); printed and written as `power.csv`.
fn power(
    analysis: &crate::study::analyze::StudyAnalysis,
    out: &std::path::Path,
    seed: u64,
) -> anyhow::Result<()> {
    let power = analysis.resampled_power(POWER_DRAWS, 0.05, seed);
    let n = analysis.participants.len();
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(["measure", "participants", "resamples", "alpha", "power"])?;
    let mut line = Vec::new();
    for (m, p) in analysis.measures.iter().zip(&power) {
        let shown = p.map_or_else(|| "-".to_owned(), |p| format!("{p:.2}"));
        let cell = p.map_or_else(String::new, |p| p.to_string());
        w.write_record([
            m.measure.as_str(),
            &n.to_string(),
            &POWER_DRAWS.to_string(),
            "0.05",
            &cell,
        ])?;
        if p.is_some() {
            line.push(format!("{} {shown}", m.measure));
        }
    }
    let path = out.join("power.csv");
    std::fs::write(&path, w.into_inner()?)
        .with_context(|| format!("cannot write {}", path.display()))?;
    writeln!(
        std::io::stdout().lock(),
        "power with {n} participants (share of {POWER_DRAWS} resamples of them whose RM-ANOVA p < .05): {}; {}",
        line.join(", "),
        path.display()
    )?;
    Ok(())
}

fn analyze(
    dir: &std::path::Path,
    out: Option<&std::path::Path>,
) -> anyhow::Result<crate::study::analyze::StudyAnalysis> {
    let analysis = crate::study::analyze::analyze(dir)?;
    let out = out.map_or_else(|| dir.join("analysis"), std::path::Path::to_path_buf);
    let written = analysis.write(&out)?;
    let mut stdout = std::io::stdout().lock();
    writeln!(
        stdout,
        "study \"{}\": {} participants{}, conditions {}",
        analysis.study,
        analysis.participants.len(),
        match analysis.simulated {
            0 => String::new(),
            n if n == analysis.participants.len() => " (simulated)".to_owned(),
            n => format!(" ({n} simulated)"),
        },
        analysis.conditions.join(", ")
    )?;
    let width = analysis
        .conditions
        .iter()
        .map(|c| c.chars().count())
        .max()
        .unwrap_or(0)
        .max(10);
    let mut head = format!("{:<22}", "measure");
    for c in &analysis.conditions {
        head.push_str(&format!(" {c:>width$}"));
    }
    writeln!(
        stdout,
        "{head}  {:>10} {:>10} {:>10}",
        "RM-ANOVA p", "Friedman p", "order p"
    )?;
    let p = |v: Option<f64>| v.map_or_else(|| "-".to_owned(), |v| format!("{v:.4}"));
    for m in &analysis.measures {
        let mut line = format!("{:<22}", m.measure);
        for l in &m.by_condition.levels {
            line.push_str(&format!(" {:>width$}", p(l.mean)));
        }
        writeln!(
            stdout,
            "{line}  {:>10} {:>10} {:>10}",
            p(m.by_condition.rm_anova.as_ref().map(|a| a.gg_p)),
            p(m.by_condition.friedman.as_ref().map(|f| f.p)),
            p(m.by_position.rm_anova.as_ref().map(|a| a.gg_p)),
        )?;
    }
    writeln!(
        stdout,
        "RM-ANOVA p is Greenhouse–Geisser corrected; order p is the RM-ANOVA across positions. \
         Tables and figures: {}",
        written
            .iter()
            .map(|w| w.display().to_string())
            .collect::<Vec<_>>()
            .join(", ")
    )?;
    Ok(analysis)
}

fn plan(args: &PlanArgs) -> anyhow::Result<()> {
    let protocol = Protocol::read(&args.protocol).map_err(|e| UsageError::new(e.to_string()))?;
    let n = protocol.conditions.len();
    let block = protocol.counterbalance.block(n);
    let orders: Vec<(String, Vec<&str>)> = (1..=args.participants)
        .map(|p| {
            let ids = protocol
                .order_for(p)
                .into_iter()
                .map(|c| protocol.conditions[c].id.as_str())
                .collect();
            (participant_id(p), ids)
        })
        .collect();
    let mut out = crate::cmd::output::stdout();
    if args.json {
        let value = serde_json::json!({
            "study": protocol.name,
            "counterbalance": protocol.counterbalance.name(),
            "block": block,
            "names": (0..n).map(neutral_name).collect::<Vec<_>>(),
            "participants": orders.iter().map(|(id, o)| serde_json::json!({"id": id, "order": o})).collect::<Vec<_>>(),
        });
        writeln!(out, "{value}")?;
        return Ok(());
    }
    writeln!(
        out,
        "study \"{}\": {n} conditions, counterbalanced by {}; a balanced block is {block} participants",
        protocol.name,
        protocol.counterbalance.name()
    )?;
    let width = protocol
        .conditions
        .iter()
        .map(|c| c.id.chars().count())
        .max()
        .unwrap_or(0)
        .max("Robot A".len());
    let row = |first: &str, cells: &mut dyn Iterator<Item = String>| {
        let mut line = format!("{first:<12}");
        for cell in cells {
            line.push_str(&format!("  {cell:<width$}"));
        }
        line.trim_end().to_owned()
    };
    writeln!(out, "{}", row("participant", &mut (0..n).map(neutral_name)))?;
    for (id, order) in &orders {
        writeln!(
            out,
            "{}",
            row(id, &mut order.iter().map(|c| (*c).to_owned()))
        )?;
    }
    let complete = args.participants as usize / block;
    let left = args.participants as usize % block;
    if left == 0 {
        writeln!(
            out,
            "{} participants: {complete} complete block{}, every condition in every position equally often",
            args.participants,
            if complete == 1 { "" } else { "s" }
        )?;
    } else {
        writeln!(
            out,
            "{} participants is not a multiple of {block}: positions are balanced over the first {} only",
            args.participants,
            complete * block
        )?;
    }
    Ok(())
}
