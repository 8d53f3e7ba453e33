//! `study run`: one participant taken through a protocol in the participant view — the
//! instructions, a practice block, each condition under its neutral name with the distractor
//! task on the protocol's schedule, the questionnaire after each, the final ranking and a
//! thank-you. A state machine fed presses and elapsed time like every console (no terminal,
//! no clock), so a script runs it in virtual time. What is done goes into the participant's
//! journal as it is done (crate::study::participant), so `--resume` goes on from there.
//!
//! The study's clock is each condition's session time, which stands still while the
//! experimenter pauses or the terminal is too small: no step starts, no arm moves, no
//! distractor task comes due, and response times exclude the pause.

use super::app::{App, Mode};
use super::keys::{Experimenter, Intent, Press};
use super::layout::{MIN_HEIGHT, MIN_WIDTH};
use super::options::ConsoleOptions;
use super::theme::Theme;
use crate::driver::{Driver, Phase};
use crate::record::writer::RecorderStatus;
use crate::rng::{Stream, StreamRng};
use crate::session::SessionConfig;
use crate::study::distractor::{DistractorTasks, Shown, Task};
use crate::study::folder::Answer;
use crate::study::participant::{Entry, Next, ParticipantFolder};
use crate::study::simulate::{condition_config, run_index};
use crate::study::{Condition, Protocol, neutral_name};
use std::path::{Path, PathBuf};
use std::time::Duration;

/// Builds a condition's driver: its session, the arm, and its recording into the file given
/// (none for the practice).
pub type DriverFactory = Box<dyn FnMut(SessionConfig, Option<&Path>) -> Result<Driver, String>>;

/// The run index of a participant's practice block (conditions are 0 to 25).
const PRACTICE_RUN: usize = 99;

/// The longest sum a participant can type.
const MAX_DIGITS: usize = 4;

/// A block the participant teaches.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Block {
    Practice,
    /// The condition in this position (0-based).
    Condition(usize),
}

/// A block under way.
#[derive(Debug)]
pub struct Teaching {
    pub block: Block,
    pub app: App,
    /// The distractor task on screen, if one is.
    pub task: Option<Shown>,
    /// What the participant has typed for it.
    pub typed: String,
    tasks_done: Vec<Task>,
}

/// Which screen the participant is on.
#[derive(Debug)]
pub enum Stage {
    /// The protocol's instructions (or, resumed, a welcome back).
    Welcome,
    /// Before a block: its name, and Enter starts it.
    Ready(Block),
    Teaching(Box<Teaching>),
    /// The questionnaire after the condition in `position` (0-based), item by item.
    Questions {
        position: usize,
        item: usize,
        choice: Option<u8>,
        answers: Vec<Answer>,
    },
    /// The final ranking: the positions picked so far, liked best first.
    Ranking {
        picked: Vec<usize>,
    },
    Thanks,
}

/// How the study ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Ended {
    /// Everything done and the folder closed with its manifest.
    Complete(PathBuf),
    /// Stopped before the end (the experimenter's abort, a signal): `--resume` goes on at
    /// what this says.
    Stopped(String),
    /// Something failed (the arm could not start, the disk is full): why.
    Failed(String),
}

/// One participant's study in the console.
pub struct StudyConsole {
    protocol: Protocol,
    folder: ParticipantFolder,
    seed: u64,
    pub theme: Theme,
    make_driver: DriverFactory,
    pub stage: Stage,
    /// The experimenter paused the study.
    pub held: bool,
    size: (u16, u16),
    ended: Option<Ended>,
    tasks: DistractorTasks,
}

impl std::fmt::Debug for StudyConsole {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StudyConsole")
            .field("participant", &self.folder.dir())
            .field("stage", &self.stage)
            .field("held", &self.held)
            .finish_non_exhaustive()
    }
}

impl StudyConsole {
    /// A participant's study on an open folder: it starts at the instructions (or, resumed,
    /// at a welcome back before the first thing not done).
    pub fn new(
        protocol: Protocol,
        folder: ParticipantFolder,
        seed: u64,
        theme: Theme,
        make_driver: DriverFactory,
    ) -> StudyConsole {
        let rng = StreamRng::new(seed, u64::from(folder.number()), Stream::Distractor);
        StudyConsole {
            tasks: DistractorTasks::new(protocol.distractor, rng),
            protocol,
            folder,
            seed,
            theme,
            make_driver,
            stage: Stage::Welcome,
            held: false,
            size: (MIN_WIDTH, MIN_HEIGHT),
            ended: None,
        }
    }

    pub fn protocol(&self) -> &Protocol {
        &self.protocol
    }
    pub fn folder(&self) -> &ParticipantFolder {
        &self.folder
    }
    /// How the study ended, once it has.
    pub fn ended(&self) -> Option<&Ended> {
        self.ended.as_ref()
    }
    /// The terminal is below the console's minimum: nothing runs until it grows.
    pub fn too_small(&self) -> bool {
        self.size.0 < MIN_WIDTH || self.size.1 < MIN_HEIGHT
    }
    /// What the participant calls a block.
    pub fn block_name(block: Block) -> String {
        match block {
            Block::Practice => "Practice robot".to_owned(),
            Block::Condition(p) => neutral_name(p),
        }
    }
    /// The condition in `position` (0-based) of this participant's order.
    pub fn condition_at(&self, position: usize) -> &Condition {
        &self.protocol.conditions[self.folder.order()[position]]
    }

    fn fail(&mut self, why: impl std::fmt::Display) {
        self.ended.get_or_insert(Ended::Failed(why.to_string()));
    }

    /// Go on to the first thing not done.
    fn advance(&mut self) {
        self.stage = match self.folder.next() {
            Next::Practice => Stage::Ready(Block::Practice),
            Next::Condition(p) => Stage::Ready(Block::Condition(p)),
            Next::Questionnaire(position) => Stage::Questions {
                position,
                item: 0,
                choice: None,
                answers: Vec::new(),
            },
            Next::Preference => Stage::Ranking { picked: Vec::new() },
            Next::Close => match self.folder.close(&self.protocol) {
                Ok(_) => Stage::Thanks,
                Err(e) => return self.fail(e),
            },
        };
    }

    fn record(&mut self, entry: Entry) -> bool {
        match self.folder.record(entry) {
            Ok(()) => true,
            Err(e) => {
                self.fail(e);
                false
            }
        }
    }

    /// Start a block: its session (recorded for a condition), the participant view, and
    /// the distractor's schedule from its start.
    fn start(&mut self, block: Block) {
        let (condition, run, file) = match block {
            Block::Practice => {
                let practice = self.protocol.practice().expect("a practice block is due");
                (
                    practice,
                    run_index(self.folder.number(), PRACTICE_RUN),
                    None,
                )
            }
            Block::Condition(p) => {
                let index = self.folder.order()[p];
                let file = match self.folder.session_file(&self.protocol, p) {
                    Ok(f) => f,
                    Err(e) => return self.fail(e),
                };
                (
                    self.protocol.conditions[index].clone(),
                    run_index(self.folder.number(), index),
                    Some(file),
                )
            }
        };
        let config = match condition_config(&condition, self.seed, run) {
            Ok(c) => c,
            Err(e) => return self.fail(e),
        };
        let speed = config.speed;
        let driver = match (self.make_driver)(config, file.as_deref()) {
            Ok(d) => d,
            Err(e) => return self.fail(e),
        };
        let options = ConsoleOptions {
            participant: true,
            ..ConsoleOptions::new(speed, self.theme.clone())
        };
        let mut app = App::new(Mode::Teach, driver, &options).in_study(Self::block_name(block));
        app.resize(self.size.0, self.size.1);
        app.hold(self.held);
        self.tasks.start_condition();
        self.stage = Stage::Teaching(Box::new(Teaching {
            block,
            app,
            task: None,
            typed: String::new(),
            tasks_done: Vec::new(),
        }));
    }

    /// End the block under way (its last episode ran, or the experimenter skipped the rest):
    /// close its session and note it done.
    fn end_block(&mut self, skipped: bool) {
        let Stage::Teaching(teaching) = std::mem::replace(&mut self.stage, Stage::Welcome) else {
            return;
        };
        let Teaching {
            block,
            mut app,
            task,
            mut tasks_done,
            ..
        } = *teaching;
        let now = app.driver().now_ms();
        // A task on screen when the block ends is cut short there, unanswered.
        tasks_done.extend(task.map(|t| t.answered(now, None)));
        if let Some(e) = closed_with_error(app.finish(false)) {
            return self.fail(e);
        }
        let entry = match block {
            Block::Practice => Entry::Practice,
            Block::Condition(p) => Entry::Condition {
                position: p + 1,
                condition: self.condition_at(p).id.clone(),
                skipped,
                tasks: tasks_done,
            },
        };
        if self.record(entry) {
            self.advance();
        }
    }

    /// Stop the study here (the experimenter's abort, a signal, a terminal gone): a block
    /// under way has its session closed as interrupted and starts again on `--resume`.
    pub fn stop(&mut self) {
        if self.ended.is_some() {
            return;
        }
        let at = match &mut self.stage {
            Stage::Teaching(t) => {
                let name = Self::block_name(t.block);
                if let Some(e) = closed_with_error(t.app.finish(true)) {
                    return self.fail(e);
                }
                format!("{name} (it starts again from its beginning)")
            }
            Stage::Ready(b) => Self::block_name(*b),
            Stage::Questions { position, .. } => {
                format!("the questions about {}", neutral_name(*position))
            }
            Stage::Ranking { .. } => "the ranking".to_owned(),
            Stage::Welcome => "the start".to_owned(),
            Stage::Thanks => {
                self.ended = Some(Ended::Complete(self.folder.dir().to_owned()));
                return;
            }
        };
        self.ended = Some(Ended::Stopped(at));
    }

    fn experimenter(&mut self, key: Experimenter) {
        match key {
            Experimenter::Pause => {
                self.held = !self.held;
                if let Stage::Teaching(t) = &mut self.stage {
                    t.app.hold(self.held);
                }
            }
            Experimenter::Skip => {
                if matches!(self.stage, Stage::Teaching(_)) {
                    self.end_block(true);
                }
            }
            Experimenter::Recover => {
                if let Stage::Teaching(t) = &mut self.stage {
                    t.app.apply(Intent::Recover);
                }
            }
            Experimenter::Abort => self.stop(),
        }
    }

    /// A key the participant pressed on the screen they are on.
    fn participant_key(&mut self, press: Press) {
        let questions = self.protocol.questions.len();
        let n = self.folder.order().len();
        match &mut self.stage {
            Stage::Welcome => {
                if press == Press::Enter {
                    self.advance();
                }
            }
            Stage::Ready(block) => {
                if press == Press::Enter {
                    let block = *block;
                    self.start(block);
                }
            }
            Stage::Teaching(t) => match (t.task, press) {
                (Some(_), Press::Char(c)) if c.is_ascii_digit() && t.typed.len() < MAX_DIGITS => {
                    t.typed.push(c);
                }
                (Some(_), Press::Backspace) => {
                    t.typed.pop();
                }
                (Some(shown), Press::Enter) if !t.typed.is_empty() => {
                    let answer = t.typed.parse().ok();
                    let now = t.app.driver().now_ms();
                    t.tasks_done.push(shown.answered(now, answer));
                    t.task = None;
                    t.typed.clear();
                    t.app.measure_attention(true);
                }
                // While the task is on screen the keys are the task's.
                (Some(_), _) => {}
                (None, Press::Intent(Intent::LabelGood | Intent::LabelBad | Intent::Undo)) => {
                    t.app.press(press);
                }
                (None, _) => {}
            },
            Stage::Questions {
                position,
                item,
                choice,
                answers,
            } => {
                let points = self.protocol.questions[*item].points;
                let middle = points.div_ceil(2);
                match press {
                    Press::Char(c) if points <= 9 && c.is_ascii_digit() => {
                        let v = c as u8 - b'0';
                        if (1..=points).contains(&v) {
                            *choice = Some(v);
                        }
                    }
                    Press::Left | Press::Char('h') => {
                        *choice = Some(choice.map_or(middle, |c| c.saturating_sub(1).max(1)));
                    }
                    Press::Right | Press::Char('l') => {
                        *choice = Some(choice.map_or(middle, |c| (c + 1).min(points)));
                    }
                    Press::Backspace if *item > 0 => {
                        *item -= 1;
                        *choice = answers.pop().map(|a| a.answer);
                    }
                    Press::Enter => {
                        if let Some(answer) = choice.take() {
                            answers.push(Answer {
                                condition: self.protocol.conditions[self.folder.order()[*position]]
                                    .id
                                    .clone(),
                                question: self.protocol.questions[*item].id.clone(),
                                answer,
                            });
                            *item += 1;
                            if *item == questions {
                                let entry = Entry::Questionnaire {
                                    position: *position + 1,
                                    answers: std::mem::take(answers),
                                };
                                if self.record(entry) {
                                    self.advance();
                                }
                            }
                        }
                    }
                    _ => {}
                }
            }
            Stage::Ranking { picked } => match press {
                Press::Char(c) if picked.len() + 1 < n => {
                    let p = usize::from((c.to_ascii_uppercase() as u8).wrapping_sub(b'A'));
                    if p < n && !picked.contains(&p) {
                        picked.push(p);
                    }
                }
                Press::Backspace => {
                    picked.pop();
                }
                Press::Enter if picked.len() + 1 >= n => {
                    let mut order = picked.clone();
                    order.extend((0..n).filter(|p| !picked.contains(p)));
                    let ranking = order
                        .iter()
                        .map(|&p| self.protocol.conditions[self.folder.order()[p]].id.clone())
                        .collect();
                    if self.record(Entry::Preference { ranking }) {
                        self.advance();
                    }
                }
                _ => {}
            },
            Stage::Thanks => {
                if press == Press::Enter {
                    self.ended = Some(Ended::Complete(self.folder.dir().to_owned()));
                }
            }
        }
    }

    /// Let `elapsed` pass: the block under way runs (unless held or too small), the
    /// distractor comes on schedule, and a block whose last episode ran ends.
    fn advance_time(&mut self, elapsed: Duration) {
        let running = !self.held && !self.too_small();
        let Stage::Teaching(t) = &mut self.stage else {
            return;
        };
        t.app.tick(if running { elapsed } else { Duration::ZERO });
        if running && t.task.is_none() {
            let now = t.app.driver().now_ms();
            if let Some(shown) = self.tasks.due(now) {
                t.task = Some(shown);
                t.app.measure_attention(false);
            }
        }
        if *t.app.driver().phase() == Phase::Finished {
            self.end_block(false);
        }
    }
}

/// The error a closed recording ended with, if any (a full disk).
fn closed_with_error(status: Option<RecorderStatus>) -> Option<String> {
    status.and_then(|s| {
        s.error
            .map(|e| format!("the recording {} stopped: {e}", s.path.display()))
    })
}

/// What the event loop asks of a study (its `Screen` is in `event_loop.rs`, beside the live
/// console's and replay's, so that the drawing, which reads this state, is not imported here).
impl StudyConsole {
    pub fn press(&mut self, press: Press) {
        if let Press::Experimenter(key) = press {
            self.experimenter(key);
        } else if !self.held && !self.too_small() {
            self.participant_key(press);
        }
    }
    pub fn resize(&mut self, width: u16, height: u16) {
        self.size = (width, height);
        if let Stage::Teaching(t) = &mut self.stage {
            t.app.resize(width, height);
        }
    }
    pub fn click(&mut self, x: u16, y: u16) {
        if let Stage::Teaching(t) = &mut self.stage
            && t.task.is_none()
            && !self.held
        {
            t.app.click(x, y);
        }
    }
    pub fn should_quit(&self) -> bool {
        self.ended.is_some()
    }
    pub fn tick(&mut self, elapsed: Duration) {
        self.advance_time(elapsed);
    }
    pub fn wants_more(&self) -> bool {
        matches!(&self.stage, Stage::Teaching(t) if t.app.wants_more() && !self.held)
    }
}
