//! `replay --verify`: re-run the learner from the header's parameters and seeds, feeding the
//! recorded inputs and arm outcomes at the recorded points, and compare every decision.
//!
//! The reader checks that every line is an event in order; here each recomputed step's encoding
//! is compared byte for byte with the recorded line, and only a line that differs (or was
//! written by another version) is parsed and compared field by field.

use super::arm_shadow::ArmShadow;
use super::encoding::StepEncoder;
use super::reader::{Content, ReadError, SessionReader, parse_event};
use super::sanity::{check_arm_state, check_header};
use super::{EndReason, EndRecord, Event, Header, StepFailed, escape_controls, shown};
use crate::arm::ArmKind;
use crate::session::{HumanPresses, Input, Session, StepOutcome, StepRef};
use crate::timing::{CreditRule, TimedStep, Timeline};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// A verification that reproduced every recorded step.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct VerifyReport {
    pub steps: u64,
    pub inputs: u64,
    /// Moves the arm did not complete: failed pushes (`step-failed`) and failed routine moves
    /// (`arm-fault`), counted as `autoplay --headless` counts its failed moves.
    pub failed_moves: u64,
    pub episodes: u32,
    /// The file stops without an `end` event (a crash, a kill, a header with no steps): the
    /// outcome is "identical but incomplete".
    pub incomplete: bool,
    /// The line number of a cut-off last line that was left out.
    pub truncated_line: Option<u64>,
}

/// Why a session does not verify: [`VerifyError::Mismatch`] is a well-formed file the learner
/// does not reproduce ("different"); every other variant means it is not a valid session.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error("{} is damaged: the header's parameters cannot make a run: {message}", shown(.path))]
    Config { path: PathBuf, message: String },
    /// `episode` and `step` are 1-based, as people count.
    #[error("{}, line {line} (episode {episode}, step {step}): {what}", shown(.path))]
    Mismatch {
        path: PathBuf,
        line: u64,
        episode: u32,
        step: u32,
        what: String,
    },
}

impl VerifyError {
    /// The file is a valid session that the learner does not reproduce.
    pub fn is_difference(&self) -> bool {
        matches!(self, VerifyError::Mismatch { .. })
    }
}

/// Verify one session file.
pub fn verify(path: &Path) -> Result<VerifyReport, VerifyError> {
    replay(path, None, &mut |_| {}).map(|replayed| replayed.report)
}

/// A recorded session rebuilt by the re-simulation `--verify` runs: the learner exactly as it
/// stood after the file's last event, ready to go on.
#[derive(Debug)]
pub struct Rebuilt {
    pub header: Header,
    pub session: Session,
    pub report: VerifyReport,
    /// Every event line but the `end`, each with its newline: a continued file starts with
    /// them, so that it verifies and replays on its own.
    pub events: Vec<u8>,
    /// The steps a label still to come can be credited to, and the latest time recorded (ms):
    /// a continued session's time goes on from there.
    pub timeline: Timeline,
    pub latest_ms: u64,
    /// The last step the file holds, as it was taken: a continued console shows it.
    pub last: Option<StepOutcome>,
}

/// Rebuild the session a file recorded; the file must verify (a truncated last line is left
/// out, as `--verify` leaves it out). A file cut between a step and its `arm` event (a full
/// disk, a crash) is rebuilt without that step: the continuation takes it again, so that it
/// holds every step with its arm event and verifies.
pub fn rebuild(path: &Path) -> Result<Rebuilt, VerifyError> {
    let mut events = Vec::new();
    let mut keep = |line: &[u8]| {
        events.extend_from_slice(line);
        events.push(b'\n');
    };
    let mut replayed = replay(path, None, &mut keep)?;
    if let Some(line) = replayed.arm_due {
        events.clear();
        let mut keep = |line: &[u8]| {
            events.extend_from_slice(line);
            events.push(b'\n');
        };
        replayed = replay(path, Some(line), &mut keep)?;
    }
    Ok(Rebuilt {
        header: replayed.header,
        session: replayed.session,
        report: replayed.report,
        events,
        timeline: replayed.timeline,
        latest_ms: replayed.latest_ms,
        last: replayed.last,
    })
}

/// A file re-run to where it stops (or to the line it was asked to stop before).
struct Replayed {
    header: Header,
    session: Session,
    report: VerifyReport,
    /// The line of a last step whose `arm` event the file does not hold.
    arm_due: Option<u64>,
    timeline: Timeline,
    latest_ms: u64,
    last: Option<StepOutcome>,
}

/// Re-run the file's session up to (not including) line `stop_before`, handing every event
/// line but the `end` to `keep` once it is checked.
fn replay(
    path: &Path,
    stop_before: Option<u64>,
    keep: &mut dyn FnMut(&[u8]),
) -> Result<Replayed, VerifyError> {
    let mut reader = SessionReader::open(path)?;
    let mut session =
        Session::new(reader.header().config.clone()).map_err(|e| VerifyError::Config {
            path: path.into(),
            message: escape_controls(&e.to_string()).into_owned(),
        })?;
    // A simulated human's presses are in the file as a person's are.
    session.set_human_presses(HumanPresses::Recorded);
    let damaged = |line: u64, what: String| {
        VerifyError::Read(ReadError::Damaged {
            path: path.into(),
            line,
            what: escape_controls(&what).into_owned(),
        })
    };
    let calibration = check_header(reader.header()).map_err(|what| damaged(1, what))?;
    // A simulated arm is moved again as the driver moved it, and its states compared; a
    // real arm's are checked for sanity only.
    let mut shadow = match (reader.header().arm.kind, &calibration) {
        (ArmKind::Sim, Some(cal)) => ArmShadow::new(cal.clone(), session.cell()),
        _ => None,
    };
    // Where the last step left the cup: an `arm` event's tool must be over it.
    let mut cup = session.cell();
    let mut encoder = StepEncoder::default();
    let credit = reader.header().config.profile.credit;
    let mut timeline = Timeline::new(credit);
    let mut last = None;
    // The step whose arm event is still to come, and after it the cup routine.
    let mut pending_routine: Option<StepOutcome> = None;
    // A step without its time (an older file) is placed at the latest time known.
    let mut clock = 0;
    // The latest step's end: a failed decision was made then (a virtual pace stands still
    // while the arm recovers).
    let mut ended = 0;
    let mut report = VerifyReport {
        steps: 0,
        inputs: 0,
        failed_moves: 0,
        episodes: 0,
        incomplete: true,
        truncated_line: None,
    };
    // At the session's position: the step about to be taken, 1-based.
    let mismatch = |s: &Session, line: u64, what: String| VerifyError::Mismatch {
        path: path.into(),
        line,
        episode: s.episode() + 1,
        step: s.step_in_episode() + 1,
        what: escape_controls(&what).into_owned(),
    };
    while let Some(raw) = reader.next_line() {
        let raw = raw?;
        let line = raw.line;
        if stop_before.is_some_and(|stop| line >= stop) {
            return Ok(Replayed {
                header: reader.header().clone(),
                session,
                report,
                arm_due: None,
                latest_ms: reader.sequence().latest_time().unwrap_or(0),
                timeline,
                last,
            });
        }
        match &raw.content {
            Content::Step { .. } | Content::Event(Event::Step(_)) => {
                let time = match &raw.content {
                    Content::Step { time, .. } => *time,
                    Content::Event(Event::Step(s)) => s.time,
                    _ => None,
                };
                // Times are given, not recomputed (the reader checked their order).
                clock = time.map_or(clock, |t| t.start);
                session.set_clock(clock);
                let Some(&(mut out)) = session.step() else {
                    return Err(mismatch(
                        &session,
                        line,
                        "the file has more steps than the run's episodes allow".into(),
                    ));
                };
                out.time = time;
                ended = time.map_or(clock, |t| t.end);
                timeline.push(timed_step(&out, clock));
                let out = &out;
                let recorded = match &raw.content {
                    Content::Event(Event::Step(recorded)) => Some(*recorded),
                    _ if encoder.is_encoding_of(out, raw.bytes) => None,
                    _ => match parse_event(path, line, raw.bytes)? {
                        Event::Step(recorded) => Some(recorded),
                        _ => unreachable!("the reader took it for a step"),
                    },
                };
                if let Some(recorded) = recorded
                    && recorded != *out
                {
                    return Err(VerifyError::Mismatch {
                        path: path.into(),
                        line,
                        episode: out.decision.situation.episode + 1,
                        step: out.decision.situation.step + 1,
                        what: escape_controls(&first_difference(&recorded, out)).into_owned(),
                    });
                }
                if let Some(arm) = shadow.as_mut()
                    && arm.step(session.grid(), out).is_none()
                {
                    shadow = None;
                }
                pending_routine = Some(*out);
                cup = out.next;
                last = Some(*out);
                report.steps += 1;
                report.episodes = session.summaries().len() as u32;
            }
            Content::Event(Event::Input(recorded)) => {
                let recorded = *recorded;
                let credited = match (recorded.input, credit) {
                    (Input::Label { .. }, CreditRule::DelayWindow { .. }) => {
                        let Some(pressed) = recorded.pressed else {
                            return Err(mismatch(
                                &session,
                                line,
                                format!("a label without its press time under {credit} credit"),
                            ));
                        };
                        Some(timeline.credited(credit, pressed, None).ok_or_else(|| {
                            mismatch(
                                &session,
                                line,
                                format!(
                                    "a label pressed at {pressed} ms, when no step was on screen in its {credit} window"
                                ),
                            )
                        })?)
                    }
                    _ => None,
                };
                let mut applied =
                    session
                        .apply_credited(recorded.input, credited)
                        .map_err(|e| {
                            mismatch(
                                &session,
                                line,
                                format!("the recorded input could not be applied: {e}"),
                            )
                        })?;
                applied.pressed = recorded.pressed;
                if applied != recorded {
                    return Err(mismatch(
                        &session,
                        line,
                        first_difference(&recorded, &applied),
                    ));
                }
                report.inputs += 1;
            }
            Content::Event(Event::StepFailed(StepFailed { decision, .. })) => {
                let decision = *decision;
                session.set_clock(ended);
                let Some(d) = session.decide().copied() else {
                    return Err(mismatch(
                        &session,
                        line,
                        "a failed step after the run finished".into(),
                    ));
                };
                if d != decision {
                    return Err(mismatch(&session, line, first_difference(&decision, &d)));
                }
                session.abandon_pending();
                report.failed_moves += 1;
                // The driver's recovery depends on where the move stopped.
                shadow = None;
            }
            Content::Event(Event::End(end)) => {
                check_end(&session, end).map_err(|what| mismatch(&session, line, what))?;
                report.incomplete = false;
                continue;
            }
            Content::Event(Event::ArmFault(_)) => {
                report.failed_moves += 1;
                shadow = None;
            }
            // Arm states are checked for sanity and, for a simulated arm, against its
            // re-simulation (the reader checked their place).
            Content::Event(Event::Arm(record)) => {
                check_arm_state(record, calibration.as_ref(), cup)
                    .map_err(|what| damaged(line, what))?;
                if let Some(arm) = shadow.as_mut() {
                    arm.compare(record).map_err(|what| damaged(line, what))?;
                    // The cup routine after an episode's last step follows its arm event.
                    if let Some(out) = pending_routine.take()
                        && arm
                            .episode_end(&out, session.is_finished(), session.grid().start())
                            .is_none()
                    {
                        shadow = None;
                    }
                }
            }
            // Speed changes are given; unknown kinds come from newer minor versions.
            Content::Event(Event::Speed(_)) | Content::Unknown => {}
        }
        keep(raw.bytes);
    }
    report.truncated_line = reader.truncated();
    Ok(Replayed {
        header: reader.header().clone(),
        session,
        arm_due: reader.sequence().arm_due(),
        report,
        timeline,
        latest_ms: reader.sequence().latest_time().unwrap_or(0),
        last,
    })
}

/// A committed step as the credit rule sees it, on screen from `start` ms.
pub fn timed_step(out: &StepOutcome, start: u64) -> TimedStep {
    let d = &out.decision;
    TimedStep {
        target: StepRef {
            index: out.index,
            cell: d.situation.cell,
            action: d.chosen,
        },
        episode: d.situation.episode,
        step: d.situation.step,
        start,
    }
}

/// The end event's totals against the run's (the reader checked its step count).
fn check_end(session: &Session, end: &EndRecord) -> Result<(), String> {
    let episodes = session.summaries().len() as u32;
    if end.reason == EndReason::Finished && !session.is_finished() {
        return Err(format!(
            "the end event says every episode ran, but the run has {episodes} of the header's \
             {} episodes (config.episodes)",
            session.config().episodes
        ));
    }
    if end.episodes != episodes {
        return Err(format!(
            "the end event counts {} episodes, the run finished {episodes}",
            end.episodes
        ));
    }
    if end.labels != session.labels_given() {
        return Err(format!(
            "the end event counts {} labels, the run was given {}",
            end.labels,
            session.labels_given()
        ));
    }
    Ok(())
}

/// The first field where two values differ, as `path: recorded X, recomputed Y`.
pub fn first_difference<T: Serialize>(recorded: &T, recomputed: &T) -> String {
    let a = serde_json::to_value(recorded).unwrap_or_default();
    let b = serde_json::to_value(recomputed).unwrap_or_default();
    diff(&a, &b, String::new()).unwrap_or_else(|| "the values differ".into())
}

fn diff(a: &serde_json::Value, b: &serde_json::Value, path: String) -> Option<String> {
    use serde_json::Value;
    let field = |k: &str| {
        if path.is_empty() {
            k.to_owned()
        } else {
            format!("{path}.{k}")
        }
    };
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                match y.get(k) {
                    Some(vb) => {
                        if let Some(d) = diff(va, vb, field(k)) {
                            return Some(d);
                        }
                    }
                    None => {
                        return Some(format!("{}: recorded {va}, recomputed nothing", field(k)));
                    }
                }
            }
            y.iter()
                .find(|(k, _)| !x.contains_key(*k))
                .map(|(k, vb)| format!("{}: recorded nothing, recomputed {vb}", field(k)))
        }
        (Value::Array(x), Value::Array(y)) if x.len() == y.len() => x
            .iter()
            .zip(y)
            .enumerate()
            .find_map(|(i, (va, vb))| diff(va, vb, format!("{path}[{i}]"))),
        _ if a == b => None,
        _ => Some(format!("{path}: recorded {a}, recomputed {b}")),
    }
}
