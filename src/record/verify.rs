//! `replay --verify`: re-run the learner from the header's parameters and seeds, feeding the
//! recorded inputs and arm outcomes at the recorded points, and compare every decision.
//!
//! The fast path re-encodes each recomputed step and compares bytes with the recorded line;
//! only a line that differs (or was written by another version) is parsed and compared field
//! by field.

use super::reader::{ReadError, SessionReader, parse_event};
use super::{Event, encode_step};
use crate::session::{ConfigError, Session};
use serde::Serialize;
use std::path::Path;

/// The outcome of a verification that ran to the end.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct VerifyReport {
    pub steps: u64,
    pub inputs: u64,
    pub failed_steps: u64,
    pub episodes: u32,
    /// The file ended without an `end` event (a crash or a kill).
    pub incomplete: bool,
    /// The line number of a truncated last line that was skipped.
    pub truncated_line: Option<u64>,
}

/// Why a session does not verify.
#[derive(Debug, thiserror::Error)]
pub enum VerifyError {
    #[error(transparent)]
    Read(#[from] ReadError),
    #[error("the header's parameters cannot make a run: {0}")]
    Config(#[from] ConfigError),
    #[error(
        "line {line} (step {step}, episode {episode}, step {in_episode} of the episode): {what}"
    )]
    Mismatch {
        line: u64,
        step: u64,
        episode: u32,
        in_episode: u32,
        what: String,
    },
}

/// Verify one session file.
pub fn verify(path: &Path) -> Result<VerifyReport, VerifyError> {
    let mut reader = SessionReader::open(path)?;
    let mut session = Session::new(reader.header().config.clone())?;
    let mut report = VerifyReport {
        steps: 0,
        inputs: 0,
        failed_steps: 0,
        episodes: 0,
        incomplete: true,
        truncated_line: None,
    };
    let mut buf = Vec::with_capacity(1024);
    let mismatch = |s: &Session, line: u64, what: String| VerifyError::Mismatch {
        line,
        step: s.steps_taken(),
        episode: s.episode(),
        in_episode: s.step_in_episode(),
        what,
    };
    while let Some(raw) = reader.next_line() {
        let raw = raw?;
        let line = raw.line;
        match raw.kind() {
            Some(b"step") => {
                let Some(out) = session.step() else {
                    return Err(mismatch(
                        &session,
                        line,
                        "the file has more steps than the run's episodes allow".into(),
                    ));
                };
                buf.clear();
                encode_step(out, &mut buf);
                let out = *out;
                if buf[..buf.len() - 1] != *raw.bytes {
                    let bytes = raw.bytes.to_vec();
                    let recorded = parse_event(reader.path(), line, &bytes)?;
                    if recorded != Event::Step(out) {
                        return Err(mismatch_at(
                            &out.index,
                            &out.decision,
                            line,
                            first_difference(&recorded, &Event::Step(out)),
                        ));
                    }
                }
                report.steps += 1;
                report.episodes += u32::from(session.summaries().len() as u32 > report.episodes);
            }
            Some(b"input") => {
                let bytes = raw.bytes.to_vec();
                let Event::Input(recorded) = parse_event(reader.path(), line, &bytes)? else {
                    unreachable!("kind checked")
                };
                let applied = session.apply(recorded.input).map_err(|e| {
                    mismatch(
                        &session,
                        line,
                        format!("the recorded input could not be applied: {e}"),
                    )
                })?;
                if applied != recorded {
                    return Err(mismatch(
                        &session,
                        line,
                        first_difference(&Event::Input(recorded), &Event::Input(applied)),
                    ));
                }
                report.inputs += 1;
            }
            Some(b"step-failed") => {
                let bytes = raw.bytes.to_vec();
                let Event::StepFailed(super::StepFailed { decision, .. }) =
                    parse_event(reader.path(), line, &bytes)?
                else {
                    unreachable!("kind checked")
                };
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
                report.failed_steps += 1;
            }
            Some(b"end") => {
                let bytes = raw.bytes.to_vec();
                if let Event::End(super::EndRecord { steps, .. }) =
                    parse_event(reader.path(), line, &bytes)?
                    && steps != session.steps_taken()
                {
                    return Err(mismatch(
                        &session,
                        line,
                        format!(
                            "the end event counts {steps} steps, the file has {}",
                            session.steps_taken()
                        ),
                    ));
                }
                report.incomplete = false;
                break;
            }
            // Arm states and faults are given, not recomputed; unknown kinds come from newer
            // minor versions.
            _ => {}
        }
    }
    report.truncated_line = reader.truncated();
    Ok(report)
}

fn mismatch_at(index: &u64, d: &crate::learner::Decision, line: u64, what: String) -> VerifyError {
    VerifyError::Mismatch {
        line,
        step: *index,
        episode: d.episode,
        in_episode: d.step,
        what,
    }
}

/// The first field where two values differ, as `path: recorded X, recomputed Y`.
pub fn first_difference<T: Serialize>(recorded: &T, recomputed: &T) -> String {
    let a = serde_json::to_value(recorded).unwrap_or_default();
    let b = serde_json::to_value(recomputed).unwrap_or_default();
    diff(&a, &b, String::new()).unwrap_or_else(|| "the values differ".into())
}

fn diff(a: &serde_json::Value, b: &serde_json::Value, path: String) -> Option<String> {
    use serde_json::Value;
    match (a, b) {
        (Value::Object(x), Value::Object(y)) => {
            for (k, va) in x {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                match y.get(k) {
                    Some(vb) => {
                        if let Some(d) = diff(va, vb, p) {
                            return Some(d);
                        }
                    }
                    None => return Some(format!("{p}: recorded {va}, recomputed nothing")),
                }
            }
            y.iter().find(|(k, _)| !x.contains_key(*k)).map(|(k, vb)| {
                let p = if path.is_empty() {
                    k.clone()
                } else {
                    format!("{path}.{k}")
                };
                format!("{p}: recorded nothing, recomputed {vb}")
            })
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
