//! User studies: a protocol file names the conditions a participant teaches under and how their
//! order is counterbalanced across participants. Every participant sees the conditions under
//! neutral names in the order their number gives ("Robot A" is whatever comes first for them),
//! so neither the algorithm nor a fixed order can bias what people do.

pub mod analyze;
pub mod distractor;
pub mod folder;
pub mod order;
pub mod participant;
pub mod simulate;

use crate::learner::Algorithm;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub use order::{Counterbalance, balanced_latin_square};

/// A study protocol, as written in `PROTOCOL.toml` (docs/study.md).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Protocol {
    /// The study's name, carried into every output.
    pub name: String,
    /// How the conditions' order varies across participants.
    #[serde(default)]
    pub counterbalance: Counterbalance,
    /// What the participant reads before the first condition.
    #[serde(default)]
    pub instructions: String,
    /// Episodes of the practice block a participant teaches before the first condition (not
    /// recorded); 0, the default, is none.
    #[serde(default)]
    pub practice_episodes: u32,
    /// The conditions, each a run of the learner the participant teaches.
    #[serde(rename = "condition")]
    pub conditions: Vec<Condition>,
    /// When the distractor task appears in each condition; none without it.
    #[serde(default)]
    pub distractor: Option<DistractorSchedule>,
    /// Questionnaire items asked after each condition.
    #[serde(default, rename = "question")]
    pub questions: Vec<Question>,
}

/// When the distractor task comes on screen in each condition, in the condition's session
/// time: first at `first-s` seconds, then every `every-s` seconds until the condition ends. A
/// task that comes due while the one before is still unanswered appears once that one is
/// answered. While a task is on screen the participant cannot watch the robot: attention is
/// off from its appearance until its answer.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct DistractorSchedule {
    pub first_s: f64,
    pub every_s: f64,
}

impl DistractorSchedule {
    /// The `n`-th (from 0) scheduled appearance, ms.
    pub fn onset_ms(&self, n: u64) -> u64 {
        ((self.first_s + n as f64 * self.every_s) * 1000.0).round() as u64
    }
}

/// One condition: an algorithm, its profile edits and its length.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Condition {
    /// The experimenter's name for it; participants never see it.
    pub id: String,
    pub algorithm: Algorithm,
    /// Profile fields and run parameters, as `--set FIELD=VALUE` takes them.
    #[serde(default)]
    pub set: Vec<String>,
    #[serde(default = "default_episodes")]
    pub episodes: u32,
}

fn default_episodes() -> u32 {
    10
}

/// A rating item on a scale of `points` (e.g. a 7-point Likert item, or a NASA-TLX scale of 21).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, rename_all = "kebab-case")]
pub struct Question {
    pub id: String,
    pub text: String,
    pub points: u8,
    /// What 1 means on the scale ("not at all", "strongly disagree"), shown under it.
    #[serde(default)]
    pub low: Option<String>,
    /// What `points` means ("very much", "strongly agree").
    #[serde(default)]
    pub high: Option<String>,
}

/// Why a protocol cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum ProtocolError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {message}")]
    Invalid { path: String, message: String },
}

/// The latest a distractor may first appear, and the longest interval: a day, in seconds.
const MAX_SECONDS: f64 = 86_400.0;

/// The longest practice block: practice is for learning the keys, not a condition.
pub const MAX_PRACTICE_EPISODES: u32 = 20;

/// Conditions at most: neutral names run from "Robot A" to "Robot Z".
pub const MAX_CONDITIONS: usize = 26;

impl Protocol {
    /// Parse and check a protocol's text; `path` names it in errors.
    pub fn parse(text: &str, path: &Path) -> Result<Protocol, ProtocolError> {
        let invalid = |message: String| ProtocolError::Invalid {
            path: path.display().to_string(),
            message,
        };
        let protocol: Protocol = toml::from_str(text).map_err(|e| invalid(e.to_string()))?;
        let n = protocol.conditions.len();
        if !(2..=MAX_CONDITIONS).contains(&n) {
            return Err(invalid(format!(
                "a study compares 2 to {MAX_CONDITIONS} conditions, this one has {n}"
            )));
        }
        for (i, c) in protocol.conditions.iter().enumerate() {
            if protocol.conditions[..i].iter().any(|d| d.id == c.id) {
                return Err(invalid(format!("condition id \"{}\" is used twice", c.id)));
            }
            if c.id.is_empty()
                || !c
                    .id
                    .chars()
                    .all(|ch| ch.is_ascii_alphanumeric() || ch == '-' || ch == '_')
            {
                return Err(invalid(format!(
                    "condition id \"{}\" must be letters, digits, - and _ (it names the session files)",
                    c.id
                )));
            }
            if c.episodes == 0 {
                return Err(invalid(format!("condition \"{}\" has 0 episodes", c.id)));
            }
        }
        if let Some(d) = protocol.distractor
            && !(d.first_s >= 0.0
                && d.first_s <= MAX_SECONDS
                && d.every_s >= 1.0
                && d.every_s <= MAX_SECONDS)
        {
            return Err(invalid(format!(
                "distractor first-s {} must be in [0, {MAX_SECONDS}] and every-s {} in [1, {MAX_SECONDS}]",
                d.first_s, d.every_s
            )));
        }
        if protocol.practice_episodes > MAX_PRACTICE_EPISODES {
            return Err(invalid(format!(
                "practice-episodes {} is more than {MAX_PRACTICE_EPISODES}: a practice block teaches the keys, it is not a condition",
                protocol.practice_episodes
            )));
        }
        if let Some(q) = protocol.questions.iter().find(|q| q.points < 2) {
            return Err(invalid(format!(
                "question \"{}\" needs a scale of at least 2 points",
                q.id
            )));
        }
        Ok(protocol)
    }

    /// Read and check a protocol file.
    pub fn read(path: &Path) -> Result<Protocol, ProtocolError> {
        let text = std::fs::read_to_string(path).map_err(|source| ProtocolError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Protocol::parse(&text, path)
    }

    /// The practice block: policy shaping on the paper profile with the `set` entries every
    /// condition shares (so a study run at 2 steps/s practises at 2 steps/s).
    pub fn practice(&self) -> Option<Condition> {
        (self.practice_episodes > 0).then(|| Condition {
            id: "practice".to_owned(),
            algorithm: Algorithm::PolicyShaping,
            set: self.conditions[0]
                .set
                .iter()
                .filter(|s| self.conditions.iter().all(|c| c.set.contains(s)))
                .cloned()
                .collect(),
            episodes: self.practice_episodes,
        })
    }

    /// The conditions participant `number` (counted from 1) meets, in order, as indices into
    /// [`Protocol::conditions`].
    pub fn order_for(&self, number: u32) -> Vec<usize> {
        self.counterbalance.order(self.conditions.len(), number)
    }
}

/// What a participant calls the condition they meet in `position` (0-based): "Robot A", …
pub fn neutral_name(position: usize) -> String {
    let letter = char::from(b'A' + u8::try_from(position % MAX_CONDITIONS).unwrap_or(0));
    format!("Robot {letter}")
}

/// A participant's pseudonym from their number: `P07`. Never a name (docs/study.md).
pub fn participant_id(number: u32) -> String {
    format!("P{number:02}")
}

/// The number of a pseudonym as [`participant_id`] writes it (`P07` is 7; `P7`, `P007`,
/// `P00` and anything else, a name above all, are refused).
pub fn participant_number(id: &str) -> Result<u32, String> {
    id.strip_prefix('P')
        .filter(|digits| !digits.is_empty() && digits.chars().all(|c| c.is_ascii_digit()))
        .and_then(|digits| digits.parse::<u32>().ok())
        .filter(|&n| n >= 1 && participant_id(n) == id)
        .ok_or_else(|| {
            format!(
                "participant \"{}\" is not a pseudonym: use P01, P02, … (P then the participant's number, at least two digits); never a name or anything else that identifies a person",
                crate::record::escape_controls(id)
            )
        })
}
