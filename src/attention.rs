//! When the teacher is watching. Schedules are per episode (ranges of 0-based episodes), or a
//! per-step probability drawn from the run's own `attention` stream. In live teaching the
//! operator toggles attention and the schedule only sets the initial state.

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

    /// `paper`, `seed-code`, `always`, `never`, `p=0.3` (per step), or ranges of 0-based
    /// episodes like `0-4,20-25` or `3`.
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
            let parse = |t: &str| {
                t.trim().parse::<u32>().map_err(|_| {
                    format!(
                        "attention '{s}': '{t}' is not an episode number \
                         (expected paper, seed-code, always, never, p=PROB or ranges like 0-4,20-25)"
                    )
                })
            };
            let (a, b) = match part.split_once('-') {
                Some((a, b)) => (parse(a)?, parse(b)?),
                None => {
                    let e = parse(part)?;
                    (e, e)
                }
            };
            if a > b {
                return Err(format!("attention '{s}': range {a}-{b} runs backwards"));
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
                        (a, u32::MAX) => format!("{a}-"),
                        (a, b) if a == b => a.to_string(),
                        (a, b) => format!("{a}-{b}"),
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
            "0-4,20-25".parse::<AttentionSchedule>().unwrap(),
            AttentionSchedule::paper()
        );
        assert_eq!(
            "p=0.25".parse::<AttentionSchedule>().unwrap().per_step(),
            Some(0.25)
        );
        assert!("7".parse::<AttentionSchedule>().unwrap().attends_episode(7));
        assert!("5-2".parse::<AttentionSchedule>().is_err());
        assert!("p=2".parse::<AttentionSchedule>().is_err());
        let err = "sometimes".parse::<AttentionSchedule>().unwrap_err();
        assert!(err.contains("sometimes"), "{err}");
    }
}
