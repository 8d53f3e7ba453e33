//! The step loop every mode drives: live teaching, autoplay, replay verification, batch
//! experiments and a real arm all call [`Session::decide`] / [`Session::commit`] (or
//! [`Session::step`]) and [`Session::apply`]. Operator inputs arrive as data; randomness comes
//! from the run's own named streams; nothing here reads a clock.

mod config;
mod input;
mod records;
mod trail;

pub use crate::timing::StepRef;
pub use config::{AttentionControl, ConfigError, SessionConfig};
pub use input::{Applied, Input, InputError, KeyLabel, LabelSourceName};
pub use records::{EpisodeDiagnostics, EpisodeSummary, StepOutcome};
pub use trail::Trail;

use crate::feedback::{FeedbackTables, LabelValue};
use crate::human::SimulatedHuman;
use crate::learner::{Decision, Learner, Situation};
use crate::rng::RunStreams;
use crate::rng::{Stream, StreamRng};
use crate::task::{Action, Cell, Grid};
use crate::teacher::oracle_verdict;
use crate::teacher::{LabelSource, Labels, StepView, Teacher};
use crate::timing::{TimedStep, rounded_ms};

use std::sync::Arc;

/// Virtual time: step `index` starts `index × 1000/speed` ms into the run, rounded.
#[derive(Debug, Clone, Copy, PartialEq)]
struct VirtualPace {
    step_ms: f64,
    /// `step_ms` when it is a whole number of ms (the usual speeds: 0.5, 1, 2, 4, 8 steps/s),
    /// else 0.
    whole_ms: u64,
    /// The steps before which the integer product is the rounded float one (its value below
    /// 2⁵³), worked out once rather than by a division at every step.
    whole_below: u64,
}

impl VirtualPace {
    fn new(speed: f64) -> VirtualPace {
        let step_ms = 1000.0 / speed;
        let whole = step_ms.fract() == 0.0 && (1.0..=4_294_967_296.0).contains(&step_ms);
        let whole_ms = if whole { step_ms as u64 } else { 0 };
        VirtualPace {
            step_ms,
            whole_ms,
            whole_below: (1u64 << 53).checked_div(whole_ms).unwrap_or(0),
        }
    }

    /// When step `index` starts, ms. By one integer product when steps last whole ms: the
    /// rounded float product equals it while it is below 2⁵³, and a simulated human asks at
    /// every step.
    #[inline]
    fn start_of(self, index: u64) -> u64 {
        if index < self.whole_below {
            index * self.whole_ms
        } else {
            rounded_ms(index as f64 * self.step_ms)
        }
    }
}

/// Who carries out the simulated human's presses.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum HumanPresses {
    /// The session, on the steps the credit rule gives them (batch runs: nothing records them).
    #[default]
    Applied,
    /// A driver, which takes them ([`Session::take_human_presses`]) and applies and records
    /// them as it does a person's key presses.
    Handed,
    /// Nobody: a recording's input events stand in for them (`--verify`, `recredit`). The human
    /// still runs, so that its attention is what it was.
    Recorded,
}

/// What an episode adds up as it runs, for its summary and diagnostics.
#[derive(Debug, Clone, Default)]
struct EpisodeTally {
    ret: f64,
    /// Steps taken attending.
    attended: u32,
    /// Verdict labels given.
    labels: u32,
    diagnostics: EpisodeDiagnostics,
}

/// One learning run and its step loop.
#[derive(Debug, Clone)]
pub struct Session {
    config: SessionConfig,
    grid: Grid,
    learner: Learner,
    streams: RunStreams,
    teacher: Teacher,
    /// The teacher labels unattended steps too (the profile's label timing for this teacher).
    labels_unattended: bool,
    episode: u32,
    step: u32,
    cell: Cell,
    tau: f64,
    /// The operator's attention (operator control), or an override for this episode.
    attention_override: Option<bool>,
    /// Attention used by the last decision, for display between steps.
    attending_now: bool,
    /// Whether `outcome.decision` holds a decision not yet committed.
    pending: bool,
    /// The schedule's attention for this episode, looked up once per episode.
    episode_attention: bool,
    /// The per-step attention probability, if the schedule is per step.
    per_step_attention: Option<f64>,
    /// The last committed step's cell and action (its index is `index − 1`).
    last_pair: (Cell, Action),
    /// The last committed step's episode and step within it, 0-based.
    last_place: (u32, u32),
    /// Key labels still in force, oldest first: what undo takes back.
    key_labels: Vec<KeyLabel>,
    /// The step being decided and then committed, in place: the hot loop copies nothing. Its
    /// fields other than the decision are the last committed step's until the next commit.
    outcome: StepOutcome,
    index: u64,
    /// The episode in progress, added up; taken (and so reset) when it ends.
    tally: EpisodeTally,
    summaries: Vec<EpisodeSummary>,
    /// Kept only for live sessions (`track_trail`): batch runs have no one to show it to.
    trail: Option<Trail>,
    /// Fault restarts of the current episode (each begins a new attempt, steps from 1 again).
    restarts: u32,
    /// The simulated human teacher's state, when it teaches (boxed: most runs have none).
    human: Option<Box<SimulatedHuman>>,
    /// Virtual time, at the config's speed.
    pace: VirtualPace,
    /// The time given by whoever drives the session ([`Session::set_clock`]), ms; `None`: the
    /// virtual time of the step count.
    clock: Option<u64>,
    human_presses: HumanPresses,
    diagnostics: Vec<EpisodeDiagnostics>,
}

impl Session {
    pub fn new(config: SessionConfig) -> Result<Session, ConfigError> {
        Self::sharing(config, None)
    }

    /// [`Session::new`] reading `tables` where they fit (the runs of an experiment share the
    /// first run's: [`Session::tables`]).
    pub fn sharing(
        config: SessionConfig,
        tables: Option<&Arc<FeedbackTables>>,
    ) -> Result<Session, ConfigError> {
        config.validate()?;
        let grid = Grid::new(config.grid)?.with_wall_bumps(config.profile.wall_bumps);
        let learner = Learner::sharing(grid, config.profile.clone(), config.algorithm, tables);
        let teacher = if config.algorithm.uses_labels() {
            config.profile.teacher
        } else {
            Teacher::None
        };
        let human = match teacher {
            Teacher::SimulatedHuman(model) => Some(Box::new(SimulatedHuman::new(
                model,
                config.profile.credit,
                StreamRng::new(config.seed, config.run, Stream::Human),
            ))),
            _ => None,
        };
        let attention_override = match config.attention_control {
            AttentionControl::Operator => Some(config.profile.attention.attends_episode(0)),
            AttentionControl::Schedule => None,
        };
        let mut s = Session {
            streams: RunStreams::new(config.seed, config.run),
            labels_unattended: config.profile.label_timing.labels_unattended(teacher),
            tau: config.profile.tau,
            grid,
            learner,
            teacher,
            episode: 0,
            step: 0,
            cell: grid.start(),
            attention_override,
            attending_now: false,
            pending: false,
            episode_attention: config.profile.attention.attends_episode(0),
            per_step_attention: config.profile.attention.per_step(),
            last_pair: (grid.start(), Action::Up),
            last_place: (0, 0),
            key_labels: Vec::new(),
            outcome: StepOutcome::default(),
            index: 0,
            tally: EpisodeTally::default(),
            summaries: Vec::with_capacity(config.episodes.min(1024) as usize),
            trail: None,
            restarts: 0,
            human,
            pace: VirtualPace::new(config.speed),
            clock: None,
            human_presses: HumanPresses::Applied,
            diagnostics: Vec::with_capacity(config.episodes.min(1024) as usize),
            config,
        };
        s.attending_now = s.episode_attention;
        Ok(s)
    }

    pub fn config(&self) -> &SessionConfig {
        &self.config
    }
    pub fn grid(&self) -> Grid {
        self.grid
    }
    pub fn learner(&self) -> &Learner {
        &self.learner
    }
    /// The tables of this session's grid and profile, for other runs of them to share.
    pub fn tables(&self) -> &Arc<FeedbackTables> {
        self.learner.memory().tables()
    }
    pub fn teacher(&self) -> Teacher {
        self.teacher
    }
    /// The cup's cell.
    pub fn cell(&self) -> Cell {
        self.cell
    }
    /// 0-based episode (equal to the episode count once finished).
    pub fn episode(&self) -> u32 {
        self.episode
    }
    /// 0-based step within the episode.
    pub fn step_in_episode(&self) -> u32 {
        self.step
    }
    /// The current episode's attempt, 1-based: a fault restart (`Input::RestartEpisode`)
    /// begins the episode again under the same number, its steps counted from the first again.
    pub fn attempt(&self) -> u32 {
        self.restarts + 1
    }
    /// Steps committed so far.
    pub fn steps_taken(&self) -> u64 {
        self.index
    }
    pub fn tau(&self) -> f64 {
        self.tau
    }
    /// Run `more` episodes beyond the configured ones (a resumed session extended).
    pub fn extend_episodes(&mut self, more: u32) {
        self.config.episodes = self.config.episodes.saturating_add(more);
    }
    pub fn is_finished(&self) -> bool {
        self.episode >= self.config.episodes
    }
    pub fn pending(&self) -> Option<&Decision> {
        self.pending.then_some(&self.outcome.decision)
    }
    pub fn last_step(&self) -> Option<StepRef> {
        let (cell, action) = self.last_pair;
        self.index.checked_sub(1).map(|index| StepRef {
            index,
            cell,
            action,
        })
    }
    /// The last committed step's episode and step within it (0-based), if any step was taken.
    pub fn last_place(&self) -> Option<(u32, u32)> {
        (self.index > 0).then_some(self.last_place)
    }
    /// The key label an undo would take back.
    pub fn last_key_label(&self) -> Option<&KeyLabel> {
        self.key_labels.last()
    }
    pub fn summaries(&self) -> &[EpisodeSummary] {
        &self.summaries
    }
    /// Keep the current episode's trail from now on (live sessions show it).
    pub fn track_trail(&mut self) {
        let mut trail = Trail::new(self.grid.start());
        // Mid-episode (a resumed session) the trail starts at the cup's cell.
        if self.cell != self.grid.start() {
            trail.push(self.cell);
        }
        self.trail = Some(trail);
    }
    /// The current episode's cells, start first, if [`Session::track_trail`] was called.
    pub fn trail(&self) -> &[Cell] {
        self.trail.as_ref().map_or(&[], Trail::cells)
    }
    /// The last ended episode's cells, its last cell included (see [`Trail::ended`]).
    pub fn ended_trail(&self) -> &[Cell] {
        self.trail.as_ref().map_or(&[], Trail::ended)
    }
    /// The diagnostics of each finished episode, in step with [`Session::summaries`].
    pub fn diagnostics(&self) -> &[EpisodeDiagnostics] {
        &self.diagnostics
    }
    /// The finished episodes' summaries and diagnostics, taken out of the session without a
    /// copy (batch runs keep them past the session).
    pub fn into_records(self) -> (Vec<EpisodeSummary>, Vec<EpisodeDiagnostics>) {
        (self.summaries, self.diagnostics)
    }
    /// Whether the teacher is attending now (for the next step). Per-step schedules decide at
    /// each step; between steps this shows the last step's draw.
    pub fn attending(&self) -> bool {
        if let Some(h) = &self.human {
            return h.attending();
        }
        match (self.attention_override, self.per_step_attention) {
            (Some(on), _) => on,
            (None, Some(_)) => self.attending_now,
            (None, None) => self.episode_attention,
        }
    }
    /// Who carries out the simulated human's presses from now on.
    pub fn set_human_presses(&mut self, who: HumanPresses) {
        self.human_presses = who;
    }

    /// The session's time is `ms` from now on, until set again: the next step comes on screen
    /// then, for the simulated human (a driver's clock, or a recording's times).
    pub fn set_clock(&mut self, ms: u64) {
        self.clock = Some(ms);
    }

    /// Now, ms: the clock given, else the virtual time of the next step.
    fn now_ms(&self) -> u64 {
        self.clock.unwrap_or_else(|| self.pace.start_of(self.index))
    }

    /// The simulated human's presses made by now, each with its time (ms), in press order, for
    /// a driver to apply as key presses ([`HumanPresses::Handed`]).
    pub fn take_human_presses(&mut self, press: impl FnMut(u64, LabelValue)) {
        let now = self.now_ms();
        if let Some(h) = self.human.as_deref_mut() {
            h.take_presses_until(now, press);
        }
    }

    /// Verdict labels given so far.
    pub fn labels_given(&self) -> u64 {
        self.learner.memory().labels()
    }

    /// Choose the next action (idempotent until [`Session::commit`]): a driver with an arm
    /// decides, moves the arm, and commits when the move completes.
    #[inline(always)]
    pub fn decide(&mut self) -> Option<&Decision> {
        if self.is_finished() {
            return None;
        }
        if !self.pending {
            let attending = match (
                self.human_turn(),
                self.attention_override,
                self.per_step_attention,
            ) {
                (Some(watching), _, _) => watching,
                (None, Some(on), _) => on,
                (None, None, Some(p)) => self.streams.attention.uniform() < p,
                (None, None, None) => self.episode_attention,
            };
            self.attending_now = attending;
            let situation = Situation {
                episode: self.episode,
                step: self.step,
                cell: self.cell,
                attending,
                tau: self.tau,
            };
            self.learner
                .decide_into(&mut self.outcome.decision, situation, &mut self.streams);
            self.pending = true;
        }
        Some(&self.outcome.decision)
    }

    /// Carry out the pending decision (deciding first if needed): move the cup, update Q, let
    /// the teacher label, and close the episode if it ended. `None` once finished.
    pub fn commit(&mut self) -> Option<&StepOutcome> {
        self.decide()?;
        self.pending = false;
        let d = &self.outcome.decision;
        let (cell, action, attending) = (d.situation.cell, d.chosen, d.situation.attending);
        self.last_place = (d.situation.episode, d.situation.step);
        debug_assert!(
            d.available.contains(action),
            "decisions choose available actions"
        );
        self.tally.diagnostics.count_decision(d);
        // The clamp only with wall bumps: a branch that never changes within a run.
        let next = if self.grid.wall_bumps {
            self.grid.push(cell, action)
        } else {
            cell.moved(action)
        };
        let reward = self.grid.reward(next);
        let (q_before, q_after) = self.learner.update(cell, action, next, reward);

        let mut labels = Labels::default();
        // Only a teacher with a label source of its own judges here: a person's and the
        // simulated human's labels come as presses.
        if (attending || self.labels_unattended)
            && let Some(source) = self.teacher.source()
        {
            let memory = self.learner.memory();
            let view = StepView {
                cell,
                action,
                next,
                q_before,
                q_after,
                seen: memory.seen(cell).contains(action),
                good: memory.good(cell).contains(action),
            };
            labels = self
                .teacher
                .judge(self.grid, &view, &mut self.streams.teacher);
            let mut verdicts = 0;
            for v in labels.iter() {
                self.learner.memory_mut().record(cell, action, v);
                verdicts += u32::from(v.is_verdict());
            }
            self.tally.labels += verdicts;
            self.tally.diagnostics.count_labels(source, verdicts);
        }

        let index = self.index;
        if let Some(h) = self.human.as_deref_mut() {
            // `now_ms`, from the fields (the human is borrowed).
            let now = self.clock.unwrap_or_else(|| self.pace.start_of(index));
            let d = &self.outcome.decision;
            let step = TimedStep {
                target: StepRef {
                    index,
                    cell,
                    action,
                },
                episode: d.situation.episode,
                step: d.situation.step,
                start: now,
            };
            h.saw(step, attending, oracle_verdict(self.grid, cell, next));
        }
        self.index += 1;
        self.last_pair = (cell, action);
        self.tally.ret += reward;
        self.tally.attended += u32::from(attending);
        self.step += 1;
        self.cell = next;
        let reached = next == self.grid.goal();
        // Written only when an episode ends: most steps store just "none".
        self.outcome.episode_end = None;
        if reached || self.step >= self.config.max_steps {
            self.outcome.episode_end = Some(self.end_episode(reached));
        }
        let label_source = if labels.is_empty() {
            None
        } else {
            self.teacher.source()
        };
        let o = &mut self.outcome;
        o.index = index;
        o.next = next;
        o.reward = reward;
        o.q_before = q_before;
        o.q_after = q_after;
        o.label_source = label_source;
        o.labels = labels;
        if let Some(trail) = self.trail.as_mut() {
            trail.step(o);
        }
        Some(&self.outcome)
    }

    /// The simulated human's turn before a decision, in virtual time: its presses made by now
    /// land on the steps the credit rule gives them; whether it watches now. `None` without one.
    #[inline]
    fn human_turn(&mut self) -> Option<bool> {
        let h = self.human.as_deref_mut()?;
        // `now_ms` from the fields (the human is borrowed), and only when a human teaches: the
        // oracle's steps never pay for the clock.
        let now = self.clock.unwrap_or_else(|| self.pace.start_of(self.index));
        let (learner, tally) = (&mut self.learner, &mut self.tally);
        match self.human_presses {
            HumanPresses::Applied => h.presses_until(now, |step, value| {
                let t = step.target;
                learner.memory_mut().record(t.cell, t.action, value);
                tally.labels += 1;
                tally.diagnostics.count_labels(LabelSource::Key, 1);
            }),
            // The driver took them before this decision.
            HumanPresses::Handed => {}
            HumanPresses::Recorded => h.take_presses_until(now, |_, _| {}),
        }
        Some(h.attending_at(now))
    }

    /// Drop the pending decision without carrying it out (the arm failed to execute it). The
    /// random draws it used stay consumed, so a replay that abandons at the same point agrees.
    pub fn abandon_pending(&mut self) -> Option<Decision> {
        std::mem::take(&mut self.pending).then_some(self.outcome.decision)
    }

    /// Decide and commit in one go (batch runs, arms that complete instantly).
    pub fn step(&mut self) -> Option<&StepOutcome> {
        self.commit()
    }

    fn end_episode(&mut self, reached: bool) -> EpisodeSummary {
        let p = &self.config.profile;
        let tally = std::mem::take(&mut self.tally);
        let summary = EpisodeSummary {
            episode: self.episode,
            attended: tally.attended > 0,
            attended_steps: tally.attended,
            steps: self.step,
            reached,
            ret: tally.ret + if reached { 0.0 } else { p.timeout_penalty },
            score: if reached {
                self.config.max_steps - self.step
            } else {
                0
            },
            labels: tally.labels,
        };
        self.summaries.push(summary);
        self.diagnostics.push(tally.diagnostics);
        self.episode += 1;
        self.restarts = 0;
        self.episode_attention = self.config.profile.attention.attends_episode(self.episode);
        self.tau = (self.tau * p.tau_decay).max(p.tau_min);
        self.reset_episode_state();
        if self.config.attention_control == AttentionControl::Schedule {
            self.attention_override = None;
        }
        summary
    }

    fn reset_episode_state(&mut self) {
        self.step = 0;
        self.cell = self.grid.start();
        self.tally = EpisodeTally::default();
    }

    /// Apply an operator input between steps; a label lands on the step just taken.
    pub fn apply(&mut self, input: Input) -> Result<Applied, InputError> {
        self.apply_credited(input, None)
    }

    /// [`Session::apply`], with a label landing on `credited` (a step a credit rule chose
    /// from the press's time) instead of the step just taken.
    pub fn apply_credited(
        &mut self,
        input: Input,
        credited: Option<TimedStep>,
    ) -> Result<Applied, InputError> {
        if self.pending {
            return Err(InputError::StepPending);
        }
        if self.is_finished() {
            return Err(InputError::Finished);
        }
        let mut applied = Applied {
            input,
            target: None,
            attending: false,
            attention_turned_on: false,
            pressed: None,
        };
        match input {
            Input::Label { value, source } => {
                if source != LabelSource::Key {
                    return Err(InputError::NotAnInputSource(LabelSourceName(source)));
                }
                let (target, episode, step) = match credited {
                    Some(c) => (c.target, c.episode, c.step),
                    None => {
                        let (episode, step) = self.last_place;
                        let target = self.last_step().ok_or(InputError::NothingToLabel)?;
                        (target, episode, step)
                    }
                };
                if !self.attending() {
                    self.attention_override = Some(true);
                    applied.attention_turned_on = true;
                }
                self.learner
                    .memory_mut()
                    .record(target.cell, target.action, value);
                let verdicts = u32::from(value.is_verdict());
                self.tally.labels += verdicts;
                self.tally
                    .diagnostics
                    .count_labels(LabelSource::Key, verdicts);
                applied.target = Some(target);
                self.key_labels.push(KeyLabel {
                    target,
                    value,
                    episode,
                    step,
                    given_in: self.episode,
                });
            }
            Input::LabelUndone => {
                let label = self.key_labels.pop().ok_or(InputError::NothingToUndo)?;
                let t = label.target;
                self.learner
                    .memory_mut()
                    .retract(t.cell, t.action, label.value);
                if label.given_in == self.episode {
                    self.tally.labels = self.tally.labels.saturating_sub(1);
                }
                applied.target = Some(t);
            }
            Input::Attention { on } => self.attention_override = Some(on),
            Input::RestartEpisode => {
                self.reset_episode_state();
                self.restarts += 1;
            }
            Input::Teacher { teacher } => {
                teacher.validate().map_err(|_| InputError::InvalidTeacher)?;
                if self.config.algorithm.uses_labels() {
                    self.teacher = teacher;
                    self.labels_unattended =
                        self.config.profile.label_timing.labels_unattended(teacher);
                }
            }
        }
        applied.attending = self.attending();
        self.attending_now = applied.attending;
        if let Some(trail) = self.trail.as_mut() {
            trail.input(&applied);
        }
        Ok(applied)
    }

    /// Run to the end with no inputs (batch experiments).
    pub fn run_to_end(&mut self) -> &[EpisodeSummary] {
        while self.step().is_some() {}
        &self.summaries
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attention::AttentionSchedule;
    use crate::feedback::LabelValue;
    use crate::learner::Algorithm;
    use crate::profile::Profile;
    use crate::profile::ProfileName;

    fn session(profile: ProfileName, algorithm: Algorithm, seed: u64) -> Session {
        let mut c = SessionConfig::new(profile.profile(), algorithm);
        c.seed = seed;
        Session::new(c).unwrap()
    }

    #[test]
    fn virtual_time_by_integers_is_the_rounded_product() {
        // Recorded runs hold these times, so the integer path must change none of them.
        for speed in [
            0.5,
            1.0,
            2.0,
            3.0,
            4.0,
            7.0,
            8.0,
            1000.0,
            0.001,
            3e-7,
            f64::INFINITY,
        ] {
            let pace = VirtualPace::new(speed);
            let step_ms = 1000.0 / speed;
            for index in [
                0,
                1,
                2,
                3,
                999,
                123_456_789,
                1 << 40,
                (1 << 53) / 250,
                u64::MAX / 3,
            ] {
                assert_eq!(
                    pace.start_of(index),
                    rounded_ms(index as f64 * step_ms),
                    "{speed}/s, step {index}"
                );
            }
        }
        assert_eq!(VirtualPace::new(2.0).whole_ms, 500);
        assert_eq!(VirtualPace::new(3.0).whole_ms, 0);
    }

    #[test]
    fn a_run_sharing_another_runs_tables_is_the_run_on_its_own() {
        for profile in ProfileName::ALL {
            let mut other = SessionConfig::new(profile.profile(), Algorithm::Amps);
            let donor = Session::new(other.clone()).unwrap();
            other.grid = 9;
            let misfit = Session::new(other).unwrap();
            for algorithm in Algorithm::ALL {
                let mut c = SessionConfig::new(profile.profile(), algorithm);
                c.run = 5;
                let mut alone = Session::new(c.clone()).unwrap();
                alone.run_to_end();
                for tables in [donor.tables(), misfit.tables()] {
                    let mut shared = Session::sharing(c.clone(), Some(tables)).unwrap();
                    shared.run_to_end();
                    assert_eq!(
                        shared.summaries(),
                        alone.summaries(),
                        "{profile} {algorithm}"
                    );
                    assert_eq!(
                        shared.learner().q_row(Cell::new(3, 3)),
                        alone.learner().q_row(Cell::new(3, 3))
                    );
                }
                // Tables of another grid are not taken.
                let shared = Session::sharing(c, Some(misfit.tables())).unwrap();
                assert!(!Arc::ptr_eq(shared.tables(), misfit.tables()));
                assert!(Arc::ptr_eq(
                    Session::sharing(
                        SessionConfig::new(profile.profile(), algorithm),
                        Some(donor.tables())
                    )
                    .unwrap()
                    .tables(),
                    donor.tables()
                ));
            }
        }
    }

    #[test]
    fn a_run_has_fifty_episodes_with_consistent_metrics() {
        for profile in ProfileName::ALL {
            for algorithm in Algorithm::ALL {
                let mut s = session(profile, algorithm, 3);
                let summaries = s.run_to_end().to_vec();
                assert_eq!(summaries.len(), 50);
                for e in &summaries {
                    assert!(e.steps >= 1 && e.steps <= 40);
                    if e.reached {
                        assert!(e.steps >= 12, "no path is shorter than 12");
                        assert_eq!(e.score, 40 - e.steps);
                        assert_eq!(e.ret, -(e.steps as f64 - 1.0) + 10.0);
                    } else {
                        assert_eq!((e.steps, e.score), (40, 0));
                        assert_eq!(e.ret, -40.0);
                    }
                }
                assert!(s.step().is_none());
            }
        }
    }

    #[test]
    fn same_seed_same_run_and_other_seed_other_run() {
        let a = session(ProfileName::Paper, Algorithm::Similarity, 11)
            .run_to_end()
            .to_vec();
        let b = session(ProfileName::Paper, Algorithm::Similarity, 11)
            .run_to_end()
            .to_vec();
        let c = session(ProfileName::Paper, Algorithm::Similarity, 12)
            .run_to_end()
            .to_vec();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn the_oracle_labels_only_attended_steps_and_q_learning_gets_none() {
        let mut s = session(ProfileName::Paper, Algorithm::Amps, 1);
        let e = s.run_to_end().to_vec();
        for x in &e {
            assert_eq!(x.attended, matches!(x.episode, 0..=4 | 20..=25));
            assert_eq!(x.labels > 0, x.attended, "episode {}", x.episode);
        }
        let mut q = session(ProfileName::Paper, Algorithm::QLearning, 1);
        q.run_to_end();
        assert_eq!(q.labels_given(), 0);
    }

    #[test]
    fn inputs_apply_between_steps_only() {
        let mut c = SessionConfig::new(Profile::paper(), Algorithm::Amps);
        c.profile.teacher = Teacher::Human;
        c.profile.attention = AttentionSchedule::never();
        c.attention_control = AttentionControl::Operator;
        let mut s = Session::new(c).unwrap();
        let key = |value| Input::Label {
            value,
            source: LabelSource::Key,
        };
        assert_eq!(
            s.apply(key(LabelValue::Good)),
            Err(InputError::NothingToLabel)
        );
        assert!(!s.attending());
        s.decide();
        assert_eq!(
            s.apply(Input::Attention { on: true }),
            Err(InputError::StepPending)
        );
        let out = *s.commit().unwrap();
        // Human teacher: no automatic labels.
        assert!(out.labels.is_empty());
        // A label while unattended turns attention on and lands on the step just taken.
        let applied = s.apply(key(LabelValue::Bad)).unwrap();
        assert!(applied.attention_turned_on && applied.attending);
        assert_eq!(applied.target.unwrap().action, out.decision.chosen);
        assert_eq!(
            s.learner()
                .memory()
                .delta(out.decision.situation.cell, out.decision.chosen),
            -1
        );
        assert_eq!(s.labels_given(), 1);
        let d = *s.decide().unwrap();
        assert!(d.situation.attending);
        s.commit();
        s.apply(Input::Attention { on: false }).unwrap();
        assert!(!s.decide().unwrap().situation.attending);
        s.commit();
        assert_eq!(s.attempt(), 1);
        s.apply(Input::RestartEpisode).unwrap();
        assert_eq!((s.cell(), s.step_in_episode()), (Cell::new(0, 0), 0));
        assert_eq!(s.attempt(), 2, "the same episode, a second attempt");
        assert!(matches!(
            s.apply(Input::Label {
                value: LabelValue::Good,
                source: LabelSource::Oracle
            }),
            Err(InputError::NotAnInputSource(_))
        ));
    }

    #[test]
    fn undo_takes_back_the_latest_key_label_and_its_count() {
        let mut c = SessionConfig::new(Profile::paper(), Algorithm::Amps);
        c.profile.teacher = Teacher::Human;
        c.attention_control = AttentionControl::Operator;
        let mut s = Session::new(c).unwrap();
        assert_eq!(s.apply(Input::LabelUndone), Err(InputError::NothingToUndo));
        let first = *s.step().unwrap();
        let key = |value| Input::Label {
            value,
            source: LabelSource::Key,
        };
        s.apply(key(LabelValue::Good)).unwrap();
        let second = *s.step().unwrap();
        s.apply(key(LabelValue::Bad)).unwrap();
        assert_eq!(
            s.last_key_label().map(|l| (l.episode, l.step)),
            Some((0, 1))
        );
        let undone = s.apply(Input::LabelUndone).unwrap();
        assert_eq!(undone.target.unwrap().index, second.index);
        let memory = s.learner().memory();
        assert_eq!(
            memory.delta(second.decision.situation.cell, second.decision.chosen),
            0
        );
        assert_eq!(
            memory.delta(first.decision.situation.cell, first.decision.chosen),
            1
        );
        assert_eq!(s.labels_given(), 1);
        let undone = s.apply(Input::LabelUndone).unwrap();
        assert_eq!(undone.target.unwrap().index, first.index);
        assert_eq!(s.labels_given(), 0);
        assert_eq!(s.apply(Input::LabelUndone), Err(InputError::NothingToUndo));
        while s.step().is_some_and(|o| o.episode_end.is_none()) {}
        assert_eq!(s.summaries()[0].labels, 0, "undone labels do not count");
    }

    #[test]
    fn tau_decays_per_episode_in_paper_and_stays_in_seed_code() {
        let mut s = session(ProfileName::Paper, Algorithm::Amps, 0);
        s.run_to_end();
        assert!((s.tau() - 0.5 * 0.99f64.powi(50)).abs() < 1e-12);
        let mut s = session(ProfileName::SeedCode, Algorithm::Amps, 0);
        s.run_to_end();
        assert_eq!(s.tau(), 0.5);
    }

    #[test]
    fn bad_configs_are_rejected() {
        let mut c = SessionConfig::new(Profile::paper(), Algorithm::Amps);
        c.grid = 1;
        assert!(matches!(Session::new(c.clone()), Err(ConfigError::Task(_))));
        c.grid = 7;
        c.max_steps = 0;
        assert!(Session::new(c.clone()).is_err());
        c.max_steps = 40;
        c.episodes = 0;
        assert!(Session::new(c).is_err());
    }
}
