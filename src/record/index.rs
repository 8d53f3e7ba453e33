//! An index of a session file for replay: the byte offset of every step and the episodes'
//! boundaries and summaries, built in one streaming pass without parsing step lines (only the
//! few that close an episode). Seeking to any step then reads at most one episode's lines.

use super::reader::{ReadError, SessionReader, parse_event};
use super::{EndReason, Event, Header};
use crate::arm::ArmState;
use crate::session::{Applied, EpisodeSummary, StepOutcome};
use crate::task::Cell;
use std::fs::File;
use std::io::{BufRead, BufReader, Seek, SeekFrom};
use std::path::{Path, PathBuf};

/// One episode's place in the file.
#[derive(Debug, Clone, PartialEq)]
pub struct EpisodeSpan {
    /// Global index of its first step.
    pub first_step: u64,
    /// The file line its first step is on (1-based), for error messages while seeking.
    pub first_line: u64,
    /// Its summary, once it ended.
    pub summary: Option<EpisodeSummary>,
}

/// The `end` event's totals.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EndInfo {
    pub reason: EndReason,
    pub steps: u64,
    pub episodes: u32,
    pub labels: u64,
}

/// The index of one session file.
#[derive(Debug, Clone)]
pub struct SessionIndex {
    pub path: PathBuf,
    pub header: Header,
    /// Byte offset of each step line, by global step index.
    pub step_offsets: Vec<u64>,
    pub episodes: Vec<EpisodeSpan>,
    /// Key labels applied (inputs), in total.
    pub key_labels: u64,
    pub end: Option<EndInfo>,
    /// A last line cut off mid-write (its line number).
    pub truncated: Option<u64>,
}

/// Everything the replay screen shows at one step.
#[derive(Debug, Clone, PartialEq)]
pub struct ReplayFrame {
    pub outcome: StepOutcome,
    /// The arm after the step, when one was recorded.
    pub arm: Option<ArmState>,
    /// Cells of the episode so far, start first, the cup's cell after this step last.
    pub trail: Vec<Cell>,
    /// Inputs applied between the previous step and this one.
    pub inputs_before: Vec<Applied>,
    /// Labels with a verdict given up to and including this step.
    pub labels_given: u64,
}

impl SessionIndex {
    /// Index a session file in one pass.
    pub fn build(path: &Path) -> Result<SessionIndex, ReadError> {
        let mut reader = SessionReader::open(path)?;
        let header = reader.header().clone();
        let mut idx = SessionIndex {
            path: path.into(),
            header,
            step_offsets: Vec::new(),
            episodes: vec![EpisodeSpan {
                first_step: 0,
                first_line: 2,
                summary: None,
            }],
            key_labels: 0,
            end: None,
            truncated: None,
        };
        let finder = memchr::memmem::Finder::new(b"\"episode_end\":");
        while let Some(raw) = reader.next_line() {
            let raw = raw?;
            match raw.kind() {
                Some(b"step") => {
                    if idx
                        .episodes
                        .last()
                        .is_some_and(|e| e.first_step == idx.steps())
                    {
                        idx.episodes.last_mut().expect("never empty").first_line = raw.line;
                    }
                    idx.step_offsets.push(raw.offset);
                    if let Some(at) = finder.find(raw.bytes) {
                        let (line, bytes) = (raw.line, raw.bytes.to_vec());
                        if let Some(summary) =
                            episode_end(path, line, &bytes, at + finder.needle().len())?
                        {
                            let last = idx.episodes.last_mut().expect("never empty");
                            last.summary = Some(summary);
                            idx.episodes.push(EpisodeSpan {
                                first_step: idx.steps(),
                                first_line: line + 1,
                                summary: None,
                            });
                        }
                    }
                }
                Some(b"input") => {
                    let (line, bytes) = (raw.line, raw.bytes.to_vec());
                    if let Event::Input(a) = parse_event(path, line, &bytes)? {
                        idx.key_labels += u64::from(is_verdict_label(&a));
                    }
                }
                Some(b"end") => {
                    let (line, bytes) = (raw.line, raw.bytes.to_vec());
                    if let Event::End(super::EndRecord {
                        reason,
                        steps,
                        episodes,
                        labels,
                    }) = parse_event(path, line, &bytes)?
                    {
                        idx.end = Some(EndInfo {
                            reason,
                            steps,
                            episodes,
                            labels,
                        });
                    }
                }
                _ => {}
            }
        }
        idx.truncated = reader.truncated();
        // Drop the empty span opened after the last episode if no step followed it.
        if idx.episodes.len() > 1
            && idx
                .episodes
                .last()
                .is_some_and(|e| e.first_step as usize >= idx.step_offsets.len())
        {
            idx.episodes.pop();
        }
        Ok(idx)
    }

    pub fn steps(&self) -> u64 {
        self.step_offsets.len() as u64
    }

    /// Episodes that ended.
    pub fn finished_episodes(&self) -> impl Iterator<Item = &EpisodeSummary> {
        self.episodes.iter().filter_map(|e| e.summary.as_ref())
    }

    /// Labels given over the whole file.
    pub fn labels(&self) -> u64 {
        self.end.map_or_else(
            || self.finished_episodes().map(|e| u64::from(e.labels)).sum(),
            |e| e.labels,
        )
    }

    /// The episode (0-based position in `episodes`) that holds step `k`.
    pub fn episode_of(&self, k: u64) -> usize {
        self.episodes
            .partition_point(|e| e.first_step <= k)
            .saturating_sub(1)
    }

    /// The screen's content at step `k`.
    pub fn frame(&self, k: u64) -> Result<ReplayFrame, ReadError> {
        let e = self.episode_of(k);
        let first = self.episodes[e].first_step;
        let labels_before: u64 = self.episodes[..e]
            .iter()
            .filter_map(|s| s.summary)
            .map(|s| u64::from(s.labels))
            .sum();
        let file = File::open(&self.path).map_err(|source| ReadError::Io {
            path: self.path.clone(),
            source,
        })?;
        let mut r = BufReader::new(file);
        let offset = self.step_offsets.get(first as usize).copied().unwrap_or(0);
        r.seek(SeekFrom::Start(offset))
            .map_err(|source| ReadError::Io {
                path: self.path.clone(),
                source,
            })?;
        let mut frame: Option<ReplayFrame> = None;
        // Every episode starts at the grid's start, (0, 0).
        let mut trail = vec![Cell::new(0, 0)];
        let mut labels = labels_before;
        let mut inputs = Vec::new();
        let mut buf = Vec::new();
        let mut step = first;
        let mut line = self.episodes[e].first_line;
        loop {
            buf.clear();
            let n = r
                .read_until(b'\n', &mut buf)
                .map_err(|source| ReadError::Io {
                    path: self.path.clone(),
                    source,
                })?;
            if n == 0 || buf.last() != Some(&b'\n') {
                break;
            }
            let event = parse_event(&self.path, line, &buf[..buf.len() - 1])?;
            line += 1;
            match event {
                Event::Step(out) => {
                    if frame.is_some() {
                        break;
                    }
                    labels += out
                        .labels
                        .iter()
                        .filter(|l| *l != crate::feedback::LabelValue::Seen)
                        .count() as u64;
                    trail.push(out.next);
                    if step == k {
                        frame = Some(ReplayFrame {
                            outcome: out,
                            arm: None,
                            trail: trail.clone(),
                            inputs_before: std::mem::take(&mut inputs),
                            labels_given: labels,
                        });
                    } else {
                        inputs.clear();
                    }
                    step += 1;
                }
                Event::Input(a) => {
                    if frame.is_some() {
                        break;
                    }
                    labels += u64::from(is_verdict_label(&a));
                    if matches!(a.input, crate::session::Input::RestartEpisode) {
                        trail.truncate(1);
                    }
                    inputs.push(a);
                }
                Event::Arm(super::ArmRecord { state, .. }) => {
                    if let Some(f) = frame.as_mut() {
                        f.arm = Some(state);
                        break;
                    }
                }
                _ => {}
            }
        }
        frame.ok_or_else(|| ReadError::BadLine {
            path: self.path.clone(),
            line: 0,
            message: format!("step {k} is not in the file ({} steps)", self.steps()),
        })
    }
}

/// The `episode_end` summary of a step line. It is the line's last field as this build
/// writes it, so only that object is parsed (`value_start` is where it begins); a line
/// written in another field order is parsed whole.
fn episode_end(
    path: &Path,
    line: u64,
    bytes: &[u8],
    value_start: usize,
) -> Result<Option<EpisodeSummary>, ReadError> {
    if let Some(tail) = bytes.get(value_start..bytes.len().saturating_sub(1))
        && let Ok(summary) = serde_json::from_slice::<EpisodeSummary>(tail)
    {
        return Ok(Some(summary));
    }
    match parse_event(path, line, bytes)? {
        Event::Step(out) => Ok(out.episode_end),
        _ => Ok(None),
    }
}

fn is_verdict_label(a: &Applied) -> bool {
    matches!(a.input, crate::session::Input::Label { value, .. } if value != crate::feedback::LabelValue::Seen)
}
