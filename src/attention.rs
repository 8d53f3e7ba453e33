//! When the teacher is watching. Schedules are per episode (ranges of 0-based episodes), or a
//! per-step probability drawn from the run's own `attention` stream. In live teaching the
//! operator toggles attention and the schedule only sets the initial state.
//!
//! People type and read episodes from 1 (docs/conventions.md): the text form — `FromStr`, as
//! the `--attention` flag takes it, and `Display` — is 1-based, while the stored ranges (and
//! their serde form in profiles and session headers) are 0-based. This is the one place that
//! converts between the two.

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// A schedule of attention.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum AttentionSchedule {
    /// Attending in the listed inclusive ranges of 0-based episodes.
    Episodes { ranges: Vec<(u32, u32)> },
    /// Attending at each step with this probability.
    PerStep { probability: f64 },
}

impl AttentionSchedule {
    /// The paper's batches: episodes 0–4 and 20–25.
    pub fn paper() -> Self {
        AttentionSchedule::Episodes {
            ranges: vec![(0, 4), (20, 25)],
        }
    }
    /// The published code's batches: episodes 0–5 and 20–25 (twelve episodes).
    pub fn seed_code() -> Self {
        AttentionSchedule::Episodes {
            ranges: vec![(0, 5), (20, 25)],
        }
    }
    pub fn always() -> Self {
        AttentionSchedule::Episodes {
            ranges: vec![(0, u32::MAX)],
        }
    }
    pub fn never() -> Self {
        AttentionSchedule::Episodes { ranges: Vec::new() }
    }

    /// Whether the schedule attends episode `e` (always false for per-step schedules, which
    /// decide step by step).
    pub fn attends_episode(&self, e: u32) -> bool {
        match self {
            AttentionSchedule::Episodes { ranges } => ranges.iter().any(|&(a, b)| a <= e && e <= b),
            AttentionSchedule::PerStep { .. } => false,
        }
    }

    /// The per-step probability, if this is a per-step schedule.
    pub fn per_step(&self) -> Option<f64> {
        match self {
            AttentionSchedule::PerStep { probability } => Some(*probability),
            AttentionSchedule::Episodes { .. } => None,
        }
    }

    /// The first episode (1-based, as people count) that a range names beyond a session of
    /// `episodes` episodes: such a range never attends, so it is almost certainly a typo.
    pub fn beyond(&self, episodes: u32) -> Option<u64> {
        match self {
            AttentionSchedule::Episodes { ranges } => ranges
                .iter()
                .filter(|&&(a, b)| b != u32::MAX && b >= episodes || a >= episodes)
                .map(|&(a, b)| u64::from(if a >= episodes { a } else { b }) + 1)
                .min(),
            AttentionSchedule::PerStep { .. } => None,
        }
    }

    pub fn validate(&self) -> Result<(), &'static str> {
        match self {
            AttentionSchedule::Episodes { ranges } => {
                if ranges.iter().any(|&(a, b)| a > b) {
                    return Err("has a range whose start is after its end");
                }
            }
            AttentionSchedule::PerStep { probability } => {
                if !(0.0..=1.0).contains(probability) {
                    return Err("probability must be in [0, 1]");
                }
            }
        }
        Ok(())
    }
}

impl FromStr for AttentionSchedule {
    type Err = String;

    /// `paper`, `seed-code`, `always`, `never`, `p=0.3` (per step), or ranges of episodes
    /// counted from 1, like `1-5,21-26` (the paper's batches) or `3`.
    fn from_str(s: &str) -> Result<Self, String> {
        let s = s.trim();
        match s {
            "paper" => return Ok(Self::paper()),
            "seed-code" => return Ok(Self::seed_code()),
            "always" => return Ok(Self::always()),
            "never" | "" => return Ok(Self::never()),
            _ => {}
        }
        if let Some(p) = s.strip_prefix("p=") {
            let probability: f64 = p
                .parse()
                .map_err(|_| format!("attention '{s}': '{p}' is not a probability"))?;
            let sched = AttentionSchedule::PerStep { probability };
            sched
                .validate()
                .map_err(|why| format!("attention '{s}': {why}"))?;
            return Ok(sched);
        }
        let mut ranges = Vec::new();
        for part in s.split(',') {
            let part = part.trim();
            let parse = |t: &str| match t.trim().parse::<u32>() {
                Ok(0) => Err(format!(
                    "attention '{s}': episodes count from 1 (the first episode is 1)"
                )),
                Ok(e) => Ok(e - 1),
                Err(_) => Err(format!(
                    "attention '{s}': '{t}' is not an episode number \
                     (expected paper, seed-code, always, never, p=PROB or ranges like 1-5,21-26)"
                )),
            };
            let (a, b) = match part.split_once('-') {
                Some((a, b)) => (parse(a)?, parse(b)?),
                None => {
                    let e = parse(part)?;
                    (e, e)
                }
            };
            if a > b {
                return Err(format!("attention '{s}': range {part} runs backwards"));
            }
            ranges.push((a, b));
        }
        Ok(AttentionSchedule::Episodes { ranges })
    }
}

impl fmt::Display for AttentionSchedule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            AttentionSchedule::PerStep { probability } => write!(f, "p={probability}"),
            AttentionSchedule::Episodes { ranges } if ranges.is_empty() => f.write_str("never"),
            AttentionSchedule::Episodes { ranges } => {
                let parts: Vec<String> = ranges
                    .iter()
                    .map(|&(a, b)| match (a, b) {
                        (0, u32::MAX) => "always".to_string(),
                        (a, u32::MAX) => format!("{}-", u64::from(a) + 1),
                        (a, b) if a == b => (u64::from(a) + 1).to_string(),
                        (a, b) => format!("{}-{}", u64::from(a) + 1, u64::from(b) + 1),
                    })
                    .collect();
                f.write_str(&parts.join(","))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_schedule_attends_eleven_of_fifty_episodes() {
        let s = AttentionSchedule::paper();
        assert_eq!((0..50).filter(|&e| s.attends_episode(e)).count(), 11);
        assert!(s.attends_episode(4) && !s.attends_episode(5) && s.attends_episode(25));
        let s = AttentionSchedule::seed_code();
        assert_eq!((0..50).filter(|&e| s.attends_episode(e)).count(), 12);
    }

    #[test]
    fn schedules_parse_and_reject_nonsense() {
        assert_eq!(
            "1-5,21-26".parse::<AttentionSchedule>().unwrap(),
            AttentionSchedule::paper()
        );
        assert_eq!(AttentionSchedule::paper().to_string(), "1-5,21-26");
        assert_eq!(AttentionSchedule::always().to_string(), "always");
        let e = "0-4".parse::<AttentionSchedule>().unwrap_err();
        assert!(e.contains("count from 1"), "{e}");
        assert_eq!(
            "p=0.25".parse::<AttentionSchedule>().unwrap().per_step(),
            Some(0.25)
        );
        // Episode 7 as people count it is index 6.
        let seventh = "7".parse::<AttentionSchedule>().unwrap();
        assert!(seventh.attends_episode(6) && !seventh.attends_episode(7));
        assert!("5-2".parse::<AttentionSchedule>().is_err());
        assert!("p=2".parse::<AttentionSchedule>().is_err());
        let err = "sometimes".parse::<AttentionSchedule>().unwrap_err();
        assert!(err.contains("sometimes"), "{err}");
    }

    #[test]
    fn ranges_past_the_last_episode_are_named() {
        let s: AttentionSchedule = "1-5,60-70".parse().unwrap();
        assert_eq!(s.beyond(50), Some(60));
        let s: AttentionSchedule = "1-5,45-55".parse().unwrap();
        assert_eq!(s.beyond(50), Some(55));
        assert_eq!(AttentionSchedule::paper().beyond(50), None);
        assert_eq!(AttentionSchedule::always().beyond(1), None);
        assert_eq!(AttentionSchedule::paper().beyond(26), None);
        assert_eq!(AttentionSchedule::paper().beyond(25), Some(26));
    }
}
