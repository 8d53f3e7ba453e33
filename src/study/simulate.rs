//! `study simulate`: every participant of a protocol played by a simulated person, written as
//! the participants' folders a real study leaves, so that `study analyze` reads both alike.
//!
//! The simulated person (crate::human) watches each step, judges some, and presses after a
//! delay; its presses reach the session as key labels with their press times, exactly as a
//! participant's keys do, so the files hold reaction times. While a distractor task is on
//! screen it cannot watch: the program turns attention off when the task appears and on when
//! it is answered (recorded as attention inputs, as the participant's run records them), the
//! person judges none of the steps shown meanwhile, and a press that falls due then is lost
//! (the keys are answering the task). Everything runs in virtual time (the session's speed),
//! and every draw comes from the participant's own named streams, so the folders are
//! byte-identical on any machine and any number of threads.

use super::distractor::{DistractorTasks, Task};
use super::folder::{
    FolderError, PROTOCOL_COPY, RunCondition, Simulated, Tables, complete, write_new,
};
use super::{Condition, Protocol, neutral_name};
use crate::attention::AttentionSchedule;
use crate::driver::{Driver, Phase};
use crate::human::{HumanModel, SimulatedHuman};
use crate::label::LabelValue;
use crate::profile::{Profile, split_assignment};
use crate::record::verify::timed_step;
use crate::record::writer::Recorder;
use crate::record::{ArmInfo, EndReason, Header};
use crate::rng::{Stream, StreamRng};
use crate::session::{AttentionControl, Input, Session, SessionConfig};
use crate::teacher::{LabelSource, Teacher, oracle_verdict};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// A simulated participant answers a distractor task after 1.5 s plus an exponentially long
/// time of mean 1.5 s (3 s on average), right with this probability and off by one otherwise.
const ANSWER_MIN_MS: f64 = 1500.0;
const ANSWER_EXTRA_MEAN_MS: f64 = 1500.0;
const ANSWER_ACCURACY: f64 = 0.9;

/// A simulated session's header time: its time is virtual and starts at 0, so its creation is
/// the epoch (and the files do not depend on when they were made).
const VIRTUAL_CREATED: &str = "1970-01-01T00:00:00Z";

/// Why a study could not be run or read.
#[derive(Debug, thiserror::Error)]
pub enum SimulateError {
    #[error(transparent)]
    Folder(#[from] FolderError),
    #[error("condition \"{condition}\": {message}")]
    Condition { condition: String, message: String },
    #[error("{}: {message}", .path.display())]
    Recording { path: PathBuf, message: String },
}

/// The session a participant teaches one condition in: the paper's profile with the
/// condition's settings, a person at the keys, attention measured (on until a distractor).
pub fn condition_config(
    condition: &Condition,
    seed: u64,
    run: u64,
) -> Result<SessionConfig, SimulateError> {
    let bad = |message: String| SimulateError::Condition {
        condition: condition.id.clone(),
        message,
    };
    let mut config = SessionConfig::new(Profile::paper(), condition.algorithm);
    config.episodes = condition.episodes;
    for assignment in &condition.set {
        let (field, value) = split_assignment(assignment).map_err(|e| bad(e.to_string()))?;
        if matches!(field, "teacher" | "attention" | "algorithm") {
            return Err(bad(format!(
                "`set` cannot give {field}: the participant teaches, attention is measured, and the algorithm is the condition's"
            )));
        }
        config.set(field, value).map_err(|e| bad(e.to_string()))?;
    }
    config.seed = seed;
    config.run = run;
    config.profile.teacher = Teacher::Human;
    config.profile.attention = AttentionSchedule::always();
    config.attention_control = AttentionControl::Operator;
    config.validate().map_err(|e| bad(e.to_string()))?;
    Ok(config)
}

/// The run index of participant `number`'s condition `index` (0-based): P07's second
/// condition is run 701, so every session of a study draws from its own streams.
pub fn run_index(number: u32, index: usize) -> u64 {
    u64::from(number) * 100 + index as u64
}

/// The distractor tasks of one participant, appearing on schedule and answered by the
/// simulated person.
struct Distractor {
    tasks: DistractorTasks,
    current: Option<Task>,
    done: Vec<Task>,
}

impl Distractor {
    /// Advance to `t` ms; whether a task is on screen then.
    fn at(&mut self, t: u64) -> bool {
        if self.current.as_ref().is_some_and(|c| c.answered_ms <= t) {
            self.done.extend(self.current.take());
        }
        if self.current.is_none()
            && let Some(shown) = self.tasks.due(t)
        {
            let rng = self.tasks.rng();
            let wait = ANSWER_MIN_MS - ANSWER_EXTRA_MEAN_MS * libm::log(1.0 - rng.uniform());
            let answer = if rng.uniform() < ANSWER_ACCURACY {
                shown.expected
            } else if rng.coin() {
                shown.expected + 1
            } else {
                shown.expected - 1
            };
            self.current = Some(shown.answered(t + wait.round() as u64, Some(answer)));
        }
        self.current.is_some()
    }
}

/// What one simulated condition left: its session file's name and its distractor tasks.
struct ConditionRun {
    session: String,
    tasks: Vec<Task>,
}

/// Teach one condition as the simulated person into `dir/session`.
fn run_condition(
    config: SessionConfig,
    model: HumanModel,
    distractor: &mut Distractor,
    dir: &Path,
    session: String,
) -> Result<ConditionRun, SimulateError> {
    let path = dir.join(&session);
    let recording = |message: String| SimulateError::Recording {
        path: path.clone(),
        message,
    };
    let mut header = Header::new(
        crate::live::Mode::Teach.as_str(),
        config.clone(),
        ArmInfo::new(crate::arm::ArmKind::None),
    );
    header.created = VIRTUAL_CREATED.to_owned();
    let recorder = Recorder::create(&path, &header).map_err(|e| recording(e.to_string()))?;
    let human_rng = StreamRng::new(config.seed, config.run, Stream::Human);
    let mut human = SimulatedHuman::new(model, config.profile.credit, human_rng);
    let (grid, speed) = (
        crate::task::Grid::new(config.grid).map_err(|e| recording(e.to_string()))?,
        config.speed,
    );
    let mut driver = Driver::new(
        Session::new(config).map_err(|e| recording(e.to_string()))?,
        None,
        Some(recorder),
    );
    driver.set_virtual_pace(speed);
    let mut polled: Option<u64> = None;
    let mut attending = true;
    let mut presses = Vec::new();
    loop {
        // Everything between the last step and the next, millisecond by millisecond (the
        // person's times are whole milliseconds): the distractor's coming and going, and the
        // presses made, each queued at its moment.
        let now = driver.now_ms();
        let from = polled.map_or(0, |p| p + 1);
        for t in from..=now {
            let busy = distractor.at(t);
            if busy == attending {
                attending = !busy;
                driver.queue_at(Input::Attention { on: attending }, t);
            }
            human.presses_until(t, |_, value| presses.push(value));
            for value in presses.drain(..) {
                if !busy {
                    driver.queue_at(
                        Input::Label {
                            value,
                            source: LabelSource::Key,
                        },
                        t,
                    );
                }
            }
        }
        polled = Some(now);
        driver.tick(Duration::ZERO, 1);
        if *driver.phase() == Phase::Finished {
            break;
        }
        if let Some(out) = driver.last_outcome().filter(|o| o.time.is_some()) {
            let start = out.time.map_or(0, |t| t.start);
            let step = timed_step(out, start);
            let watching = human.attending_at(start) && out.decision.situation.attending;
            let truth: LabelValue = oracle_verdict(grid, out.decision.situation.cell, out.next);
            human.saw(step, watching, truth);
        }
    }
    let status = driver
        .finish(EndReason::Finished)
        .ok_or_else(|| recording("nothing was recorded".into()))?;
    if let Some(e) = status.error {
        return Err(recording(e));
    }
    // A task still on screen when the condition ended is cut short there.
    let end = driver.now_ms();
    distractor
        .done
        .extend(distractor.current.take().map(|mut t| {
            t.answered_ms = t.answered_ms.min(end);
            t
        }));
    Ok(ConditionRun {
        session,
        tasks: std::mem::take(&mut distractor.done),
    })
}

/// What `study simulate` needs beyond the protocol.
#[derive(Debug, Clone)]
pub struct SimulateOptions {
    pub participants: u32,
    /// The simulated person; its own `lapses` come on top of the distractor's (away-s = 0:
    /// it looks away only for the distractor).
    pub teacher: HumanModel,
    pub seed: u64,
}

/// The simulated person `study simulate` uses without `--teacher`: the default person of
/// crate::human, who looks away only when a distractor takes its eyes.
pub fn default_teacher() -> HumanModel {
    let mut model = HumanModel::default();
    model.lapses.away_s = 0.0;
    model
}

/// Simulate participant `number` into `dir/P..` (a folder that must not exist yet).
pub fn simulate_participant(
    protocol: &Protocol,
    protocol_text: &[u8],
    number: u32,
    options: &SimulateOptions,
    dir: &Path,
) -> Result<PathBuf, SimulateError> {
    let id = super::participant_id(number);
    let folder = dir.join(&id);
    std::fs::create_dir(&folder).map_err(|source| FolderError::Io {
        path: folder.clone(),
        source,
    })?;
    write_new(&folder, PROTOCOL_COPY, protocol_text)?;
    let mut distractor = Distractor {
        tasks: DistractorTasks::new(
            protocol.distractor,
            StreamRng::new(options.seed, u64::from(number), Stream::Distractor),
        ),
        current: None,
        done: Vec::new(),
    };
    let mut conditions = Vec::new();
    let mut runs = Vec::new();
    for (position, index) in protocol.order_for(number).into_iter().enumerate() {
        let condition = &protocol.conditions[index];
        let config = condition_config(condition, options.seed, run_index(number, index))?;
        let session = format!("{}-{}.jsonl", position + 1, condition.id);
        distractor.tasks.start_condition();
        let run = run_condition(config, options.teacher, &mut distractor, &folder, session)?;
        conditions.push(RunCondition {
            position: position + 1,
            name: neutral_name(position),
            condition: condition.id.clone(),
            session: run.session.clone(),
            skipped: false,
        });
        runs.push((position + 1, condition.id.as_str(), run));
    }
    let tasks: Vec<(usize, &str, &Task)> = runs
        .iter()
        .flat_map(|(p, c, run)| run.tasks.iter().map(move |t| (*p, *c, t)))
        .collect();
    let simulated = Simulated {
        teacher: Teacher::SimulatedHuman(options.teacher),
        seed: options.seed,
        not_simulated: vec![
            "questionnaire answers".to_owned(),
            "preference ranking".to_owned(),
        ],
    };
    let tables = Tables {
        conditions: &conditions,
        tasks: &tasks,
        answers: &[],
        ranking: &[],
    };
    complete(&folder, &protocol.name, number, Some(simulated), tables)?;
    Ok(folder)
}

/// Simulate every participant into `dir`, in parallel; the folders do not depend on the
/// number of threads. Returns them in participant order.
pub fn simulate(
    protocol: &Protocol,
    protocol_text: &[u8],
    options: &SimulateOptions,
    dir: &Path,
) -> Result<Vec<PathBuf>, SimulateError> {
    std::fs::create_dir_all(dir).map_err(|source| FolderError::Io {
        path: dir.into(),
        source,
    })?;
    // Refused before any participant runs, so that a refusal leaves nothing half made.
    for number in 1..=options.participants {
        let folder = dir.join(super::participant_id(number));
        if std::fs::symlink_metadata(&folder).is_ok() {
            return Err(FolderError::Io {
                path: folder,
                source: std::io::ErrorKind::AlreadyExists.into(),
            }
            .into());
        }
    }
    (1..=options.participants)
        .into_par_iter()
        .map(|number| simulate_participant(protocol, protocol_text, number, options, dir))
        .collect()
}
