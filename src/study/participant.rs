//! A person's part of a study on disk while it is under way (`study run`): the participant's
//! folder, and its journal of what is done — the practice, each condition run (with its
//! distractor tasks), each questionnaire, the ranking — one JSON line each, synced as it
//! happens. `--resume` reads the journal and goes on at the first thing not done; the folder
//! is closed (tables, then the manifest, then the journal removed) by the same code that
//! closes a simulated participant's (super::folder::complete), so `study analyze` reads both.

use super::distractor::Task;
use super::folder::{
    self, Answer, DISTRACTOR, FolderError, JOURNAL, MANIFEST, ORDER, PREFERENCE, PROTOCOL_COPY,
    QUESTIONNAIRE, RunCondition, Tables, sha256_hex, write_new,
};
use super::{Protocol, neutral_name, participant_number};
use serde::{Deserialize, Serialize};
use std::io::Write as _;
use std::path::{Path, PathBuf};

/// One line of the journal: something the participant finished.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "done", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Entry {
    /// The practice block.
    Practice,
    /// The condition in `position` (1-based) ran to its end, or the experimenter skipped the
    /// rest of it; its distractor tasks.
    Condition {
        position: usize,
        condition: String,
        skipped: bool,
        tasks: Vec<Task>,
    },
    /// The questionnaire after the condition in `position`.
    Questionnaire {
        position: usize,
        answers: Vec<Answer>,
    },
    /// The final ranking: condition ids, liked best first.
    Preference { ranking: Vec<String> },
}

/// What comes next for a participant.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Next {
    Practice,
    /// The condition in this position (0-based).
    Condition(usize),
    /// The questionnaire after the condition in this position (0-based).
    Questionnaire(usize),
    Preference,
    /// Everything is done: the folder can be closed.
    Close,
}

/// Why a participant cannot be run.
#[derive(Debug, thiserror::Error)]
pub enum ParticipantError {
    #[error("{0}")]
    BadId(String),
    #[error(
        "{} is complete (it has its {MANIFEST}): a participant's data is never overwritten; a new participant needs a new pseudonym",
        .0.display()
    )]
    Complete(PathBuf),
    #[error(
        "{} exists and is not complete: --resume continues it (a participant's data is never overwritten)",
        .0.display()
    )]
    Unfinished(PathBuf),
    #[error("nothing to resume: {}", .0)]
    NothingToResume(String),
    #[error(
        "{} was run under another protocol (its {PROTOCOL_COPY} differs from this one): resume it with the protocol it began with",
        .0.display()
    )]
    OtherProtocol(PathBuf),
    #[error("{}, line {line}: {message}", .path.display())]
    Journal {
        path: PathBuf,
        line: usize,
        message: String,
    },
    #[error(transparent)]
    Folder(#[from] FolderError),
}

/// A participant's folder, open while they take part.
#[derive(Debug)]
pub struct ParticipantFolder {
    dir: PathBuf,
    number: u32,
    /// The conditions in the order this participant meets them (indices into the protocol's).
    order: Vec<usize>,
    practice: bool,
    questions: bool,
    done: Vec<Entry>,
    journal: std::fs::File,
}

fn io(path: &Path) -> impl Fn(std::io::Error) -> FolderError + '_ {
    move |source| FolderError::Io {
        path: path.into(),
        source,
    }
}

impl ParticipantFolder {
    /// Whether participant `id` can be run into `out` (as [`ParticipantFolder::open`] would
    /// refuse, without creating anything): their number if so.
    pub fn check(
        protocol_text: &[u8],
        out: &Path,
        id: &str,
        resume: bool,
    ) -> Result<u32, ParticipantError> {
        let number = participant_number(id).map_err(ParticipantError::BadId)?;
        let dir = out.join(id);
        if dir.join(MANIFEST).exists() {
            return Err(ParticipantError::Complete(dir));
        }
        if !resume {
            return match std::fs::symlink_metadata(&dir) {
                Ok(_) => Err(ParticipantError::Unfinished(dir)),
                Err(_) => Ok(number),
            };
        }
        if !dir.is_dir() {
            return Err(ParticipantError::NothingToResume(format!(
                "{} does not exist (start {id} without --resume)",
                dir.display()
            )));
        }
        if !dir.join(JOURNAL).is_file() {
            return Err(ParticipantError::NothingToResume(format!(
                "{} has no {JOURNAL}: it is not a participant's folder under way",
                dir.display()
            )));
        }
        let copy = folder::read(&dir.join(PROTOCOL_COPY))?;
        if sha256_hex(&copy) != sha256_hex(protocol_text) {
            return Err(ParticipantError::OtherProtocol(dir));
        }
        Ok(number)
    }

    /// Open participant `id`'s folder in `out`: a new one (it must not exist), or with
    /// `resume` one begun under this protocol and not complete.
    pub fn open(
        protocol: &Protocol,
        protocol_text: &[u8],
        out: &Path,
        id: &str,
        resume: bool,
    ) -> Result<ParticipantFolder, ParticipantError> {
        let number = Self::check(protocol_text, out, id, resume)?;
        let dir = out.join(id);
        let journal_path = dir.join(JOURNAL);
        let mut done = Vec::new();
        let journal = if resume {
            done = read_journal(&journal_path)?;
            let file = std::fs::OpenOptions::new()
                .append(true)
                .open(&journal_path)
                .map_err(io(&journal_path))?;
            // A line a crash cut short was never done: cut it off, so the next line starts
            // on a line of its own.
            let text = folder::read(&journal_path)?;
            let whole = text.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
            if whole < text.len() {
                file.set_len(whole as u64).map_err(io(&journal_path))?;
            }
            file
        } else {
            std::fs::create_dir_all(out).map_err(io(out))?;
            std::fs::create_dir(&dir).map_err(io(&dir))?;
            write_new(&dir, PROTOCOL_COPY, protocol_text)?;
            std::fs::OpenOptions::new()
                .create_new(true)
                .append(true)
                .open(&journal_path)
                .map_err(io(&journal_path))?
        };
        Ok(ParticipantFolder {
            dir,
            number,
            order: protocol.order_for(number),
            practice: protocol.practice_episodes > 0,
            questions: !protocol.questions.is_empty(),
            done,
            journal,
        })
    }

    pub fn dir(&self) -> &Path {
        &self.dir
    }
    pub fn number(&self) -> u32 {
        self.number
    }
    /// The conditions in this participant's order, as indices into the protocol's.
    pub fn order(&self) -> &[usize] {
        &self.order
    }
    /// Whether anything was done before this sitting (a resumed participant).
    pub fn resumed(&self) -> bool {
        !self.done.is_empty()
    }

    fn has(&self, what: impl Fn(&Entry) -> bool) -> bool {
        self.done.iter().any(what)
    }

    /// The first thing not done. The practice is not repeated once a condition has run.
    pub fn next(&self) -> Next {
        let ran = |p: usize| {
            self.has(|e| matches!(e, Entry::Condition { position, .. } if *position == p + 1))
        };
        if self.practice && !self.has(|e| matches!(e, Entry::Practice)) && !ran(0) {
            return Next::Practice;
        }
        for p in 0..self.order.len() {
            if !ran(p) {
                return Next::Condition(p);
            }
            let answered = self
                .has(|e| matches!(e, Entry::Questionnaire { position, .. } if *position == p + 1));
            if self.questions && !answered {
                return Next::Questionnaire(p);
            }
        }
        if self.has(|e| matches!(e, Entry::Preference { .. })) {
            Next::Close
        } else {
            Next::Preference
        }
    }

    /// The session file for the condition in `position` (0-based). An attempt an interruption
    /// left there is kept beside it as `N-ID.interrupted.jsonl` (then `…interrupted-2…`), and
    /// the condition starts again.
    pub fn session_file(
        &self,
        protocol: &Protocol,
        position: usize,
    ) -> Result<PathBuf, ParticipantError> {
        let name = session_name(protocol, &self.order, position);
        let path = self.dir.join(&name);
        if std::fs::symlink_metadata(&path).is_ok() {
            let stem = name.trim_end_matches(".jsonl");
            let kept = (1..)
                .map(|k| match k {
                    1 => format!("{stem}.interrupted.jsonl"),
                    k => format!("{stem}.interrupted-{k}.jsonl"),
                })
                .map(|n| self.dir.join(n))
                .find(|p| std::fs::symlink_metadata(p).is_err())
                .expect("some name is free");
            std::fs::rename(&path, &kept).map_err(io(&path))?;
        }
        Ok(path)
    }

    /// Record that `entry` is done (synced to disk before this returns).
    pub fn record(&mut self, entry: Entry) -> Result<(), ParticipantError> {
        let path = self.dir.join(JOURNAL);
        let mut line = serde_json::to_string(&entry).expect("an entry serializes");
        line.push('\n');
        self.journal
            .write_all(line.as_bytes())
            .and_then(|()| self.journal.sync_data())
            .map_err(io(&path))?;
        self.done.push(entry);
        Ok(())
    }

    /// Close the folder once everything is done: the tables from the journal, the manifest.
    pub fn close(&self, protocol: &Protocol) -> Result<folder::Manifest, ParticipantError> {
        // Tables a crash left half-written are the journal's, written again from it.
        for name in [DISTRACTOR, ORDER, QUESTIONNAIRE, PREFERENCE] {
            let path = self.dir.join(name);
            match std::fs::remove_file(&path) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(&path)(e))?,
                _ => {}
            }
        }
        let mut conditions = Vec::new();
        let mut tasks: Vec<(usize, &str, &Task)> = Vec::new();
        let mut answers = Vec::new();
        let mut ranking: &[String] = &[];
        for e in &self.done {
            match e {
                Entry::Condition {
                    position,
                    condition,
                    skipped,
                    tasks: t,
                } => {
                    conditions.push(RunCondition {
                        position: *position,
                        name: neutral_name(position - 1),
                        condition: condition.clone(),
                        session: session_name(protocol, &self.order, position - 1),
                        skipped: *skipped,
                    });
                    tasks.extend(t.iter().map(|t| (*position, condition.as_str(), t)));
                }
                Entry::Questionnaire { answers: a, .. } => answers.extend(a.iter().cloned()),
                Entry::Preference { ranking: r } => ranking = r,
                Entry::Practice => {}
            }
        }
        conditions.sort_by_key(|c| c.position);
        tasks.sort_by_key(|t| t.0);
        let tables = Tables {
            conditions: &conditions,
            tasks: &tasks,
            answers: &answers,
            ranking,
        };
        Ok(folder::complete(
            &self.dir,
            &protocol.name,
            self.number,
            None,
            tables,
        )?)
    }
}

/// The session file's name of the condition in `position` (0-based): `1-amps.jsonl`.
fn session_name(protocol: &Protocol, order: &[usize], position: usize) -> String {
    format!(
        "{}-{}.jsonl",
        position + 1,
        protocol.conditions[order[position]].id
    )
}

fn read_journal(path: &Path) -> Result<Vec<Entry>, ParticipantError> {
    let text = crate::files::read_text(path, 1 << 30).map_err(|e| FolderError::Read {
        path: path.into(),
        source: e,
    })?;
    // The last line without its newline is a write a crash cut short: not done.
    let whole = text.rfind('\n').map_or("", |i| &text[..=i]);
    whole
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty())
        .map(|(i, l)| {
            serde_json::from_str(l).map_err(|e| ParticipantError::Journal {
                path: path.into(),
                line: i + 1,
                message: e.to_string(),
            })
        })
        .collect()
}
