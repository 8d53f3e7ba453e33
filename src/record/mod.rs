//! Session files: JSON Lines, a header then one event per line, written and flushed as things
//! happen so a crash loses at most the event being written. The format is documented in
//! `sessions/README.md`.
//!
//! Versioning: `version` is `MAJOR.MINOR`, parsed strictly. A reader accepts any minor version
//! of its major (unknown fields and unknown event kinds are ignored) and refuses another major.

mod arm_shadow;
pub mod content;
pub mod encoding;
pub mod index;
pub mod lines;
pub mod listing;
pub mod reader;
pub mod recredit;
pub mod sanity;
pub mod sequence;
pub mod verify;
pub mod writer;

use crate::arm::{ArmFault, ArmState};
use crate::learner::Decision;
use crate::session::{Applied, SessionConfig, StepOutcome};
use serde::{Deserialize, Serialize};

/// The `format` field of every session header.
pub const FORMAT: &str = "amps-lab-session";
/// The major version this build writes and reads.
pub const MAJOR: u32 = 1;
/// The minor version this build writes. 1.1 adds the `label-undone` input and the header's
/// `parent` of a resumed session; 1.2 adds time (a step's `time`, an input's `pressed`, the
/// `speed` event) and the profile's `credit`. An older file means what it always meant
/// (docs/conventions.md).
pub const MINOR: u32 = 2;

/// The first line of a session file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    pub format: String,
    /// `MAJOR.MINOR`.
    pub version: String,
    /// `amps-lab X.Y.Z`.
    pub program: String,
    /// `teach` or `autoplay`.
    pub mode: String,
    /// UTC, RFC 3339.
    pub created: String,
    /// Profile, every parameter, algorithm, teacher, attention, seed and run.
    pub config: SessionConfig,
    pub arm: ArmInfo,
    /// The session this one continues (`--resume`), whose events it starts with.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub parent: Option<ParentLink>,
    /// The session this one re-reads under another credit rule (`recredit`, 1.2).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub recredited: Option<RecreditedFrom>,
}

/// Where a re-credited session came from: the same steps' times and presses, read under the
/// header's `credit` instead of this one.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RecreditedFrom {
    /// The source's file name.
    pub file: String,
    /// The source header's `created`.
    pub created: String,
    /// The rule the source was recorded under.
    pub credit: crate::timing::CreditRule,
}

/// Where a continued session came from: its events up to `steps` are the parent's.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ParentLink {
    /// The parent's file name (in the same folder, as recorded).
    pub file: String,
    /// The parent header's `created`.
    pub created: String,
    /// Steps the parent had recorded.
    pub steps: u64,
    /// Episodes the parent finished (with `steps`, what it actually ran; an episode it stopped
    /// in is not counted).
    pub episodes: u32,
}

/// The arm a session ran on. Never holds a credential.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmInfo {
    pub kind: crate::arm::ArmKind,
    /// Host and port for a real arm (no user, no password).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub address: Option<String>,
    /// The grid's placement on the table, as the arm driver describes it.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<serde_json::Value>,
}

impl ArmInfo {
    /// An arm of this kind, with no address and no calibration yet.
    pub fn new(kind: crate::arm::ArmKind) -> Self {
        ArmInfo {
            kind,
            address: None,
            calibration: None,
        }
    }
}

impl Header {
    pub fn new(mode: &str, config: SessionConfig, arm: ArmInfo) -> Header {
        Header {
            format: FORMAT.into(),
            version: format!("{MAJOR}.{MINOR}"),
            program: format!("amps-lab {}", env!("CARGO_PKG_VERSION")),
            mode: mode.into(),
            created: utc_timestamp(std::time::SystemTime::now()),
            config,
            arm,
            parent: None,
            recredited: None,
        }
    }
}

/// Why a session ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EndReason {
    /// Every episode was run.
    Finished,
    /// The operator quit.
    Quit,
    /// Ctrl-C, SIGTERM, a hang-up, or a terminal that stopped answering.
    Interrupted,
}

/// One event line.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "event", rename_all = "kebab-case")]
pub enum Event {
    /// A committed step with its whole decision and outcome (and the episode's end, if it ended).
    Step(StepOutcome),
    /// An operator input as applied (labels carry the step they apply to).
    Input(Applied),
    StepFailed(StepFailed),
    Arm(ArmRecord),
    ArmFault(ArmFaultRecord),
    Speed(SpeedRecord),
    End(EndRecord),
}

/// The speed in force from `time` on (1.2): the console's, each time it changes, or the
/// virtual pace of a run without a screen, once at its start.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SpeedRecord {
    /// Steps committed before it.
    pub steps: u64,
    /// Ms since the session's start.
    pub time: u64,
    /// Steps per second; `null` for as fast as the learner goes.
    pub rate: Option<f64>,
}

/// The arm could not carry out a decision; the decision was abandoned.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StepFailed {
    /// Steps committed before it.
    pub steps: u64,
    pub decision: Decision,
    pub fault: ArmFault,
}

/// The arm's state after a step (for replay; verification takes it as given).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmRecord {
    pub steps: u64,
    pub state: ArmState,
}

/// An arm fault outside a push (during the cup routine, or a lost connection between steps).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ArmFaultRecord {
    pub steps: u64,
    pub fault: ArmFault,
}

/// The last line of a complete session.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct EndRecord {
    pub reason: EndReason,
    pub steps: u64,
    pub episodes: u32,
    pub labels: u64,
}

/// Append `event` as one line to `buf`.
pub fn encode(event: &Event, buf: &mut Vec<u8>) {
    serde_json::to_writer(&mut *buf, event).expect("events serialize to JSON");
    buf.push(b'\n');
}

/// `text` with its control characters (C0, DEL, C1: what a terminal acts on) written as
/// escapes, for anything that prints what a file holds.
pub fn escape_controls(text: &str) -> std::borrow::Cow<'_, str> {
    if !text.chars().any(char::is_control) {
        return std::borrow::Cow::Borrowed(text);
    }
    let mut out = String::with_capacity(text.len() + 8);
    for c in text.chars() {
        match c {
            '\n' => out.push_str("\\n"),
            '\r' => out.push_str("\\r"),
            '\t' => out.push_str("\\t"),
            c if c.is_control() => out.push_str(&format!("\\u{{{:x}}}", u32::from(c))),
            c => out.push(c),
        }
    }
    std::borrow::Cow::Owned(out)
}

/// A path for a message: lossy UTF-8 with control characters escaped.
pub fn shown(path: &std::path::Path) -> String {
    escape_controls(&path.to_string_lossy()).into_owned()
}

/// RFC 3339 UTC with seconds, from the system clock (headers and file names only — nothing a
/// result depends on).
pub fn utc_timestamp(t: std::time::SystemTime) -> String {
    let secs = t
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    let (days, rem) = (secs / 86_400, secs % 86_400);
    let (y, m, d) = civil_from_days(days as i64);
    format!(
        "{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// Howard Hinnant's days-to-civil conversion.
fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + i64::from(m <= 2), m, d)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::time::{Duration, UNIX_EPOCH};

    #[test]
    fn control_characters_are_escaped_and_other_text_kept() {
        assert_eq!(
            escape_controls("\u{1b}]0;pwned\u{7}\u{1b}[2J"),
            "\\u{1b}]0;pwned\\u{7}\\u{1b}[2J"
        );
        assert_eq!(escape_controls("a\nb\tc\rd"), "a\\nb\\tc\\rd");
        // DEL and the C1 CSI (U+009B) act on terminals too.
        assert_eq!(escape_controls("\u{7f}\u{9b}"), "\\u{7f}\\u{9b}");
        assert!(matches!(
            escape_controls("paper-amps é 7×7"),
            std::borrow::Cow::Borrowed("paper-amps é 7×7")
        ));
    }

    #[test]
    fn timestamps_are_rfc3339_utc() {
        assert_eq!(utc_timestamp(UNIX_EPOCH), "1970-01-01T00:00:00Z");
        assert_eq!(
            utc_timestamp(UNIX_EPOCH + Duration::from_secs(1_796_610_896)),
            "2026-12-07T02:34:56Z"
        );
        assert_eq!(
            utc_timestamp(UNIX_EPOCH + Duration::from_secs(951_782_400)),
            "2000-02-29T00:00:00Z"
        );
    }
}
