//! The recorder: one `write` system call per event on an unbuffered file, so what was written
//! survives a kill at any moment. A write error (a full disk, a vanished directory) stops the
//! recording, is kept for the screen to show, and never stops the session.

use super::encoding::StepEncoder;
use super::{Event, Header, encode, shown};
use crate::session::StepOutcome;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A recording that could not start. No file is left behind by a recording that did not start.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot create session file {}: {source}", shown(.path))]
    Create {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot record to {}: it already exists (a recording never overwrites a file)", shown(.path))]
    Exists { path: PathBuf },
    #[error(
        "cannot record to {}: it is a symbolic link to {}, which does not exist (a recording never follows a link)",
        shown(.path),
        shown(.target)
    )]
    DanglingLink { path: PathBuf, target: PathBuf },
    #[error("cannot record in {}: it is {kind}, not a folder", shown(.dir))]
    NotAFolder { dir: PathBuf, kind: &'static str },
    #[error("cannot record in {}: every name from {} on is taken", shown(.dir), shown(.first))]
    NoFreeName { dir: PathBuf, first: PathBuf },
    #[error("cannot write session header to {}: {source}", shown(.path))]
    Header {
        path: PathBuf,
        source: std::io::Error,
    },
}

/// The state of a recording, for the status bar.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct RecorderStatus {
    pub path: PathBuf,
    /// Events written (the header not counted).
    pub events: u64,
    /// Step events among them: the steps the file holds.
    pub steps: u64,
    /// Why recording stopped, if it did.
    pub error: Option<String>,
}

/// A recording that lost data: the command that made it should exit 1 with this message.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "the recording {} is incomplete: {why}; it keeps the header and {events} events ({steps} steps)",
    shown(.path)
)]
pub struct RecordingFailed {
    pub path: PathBuf,
    pub events: u64,
    pub steps: u64,
    pub why: String,
}

impl RecorderStatus {
    /// `Ok` when every event reached the file; otherwise what was kept and why the rest was not.
    pub fn check(&self) -> Result<(), RecordingFailed> {
        match &self.error {
            None => Ok(()),
            Some(why) => Err(RecordingFailed {
                path: self.path.clone(),
                events: self.events,
                steps: self.steps,
                why: why.clone(),
            }),
        }
    }
}

/// Writes one session file.
pub struct Recorder {
    path: PathBuf,
    /// An unbuffered file in practice; any writer in tests of the failure paths.
    file: Option<Box<dyn Write + Send>>,
    buf: Vec<u8>,
    /// Its float cache lives as long as the recording.
    encoder: StepEncoder,
    events: u64,
    steps: u64,
    error: Option<String>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .field("events", &self.events)
            .field("steps", &self.steps)
            .field("error", &self.error)
            .finish()
    }
}

impl Recorder {
    /// Create `path` (and its folder) and write the header. An existing file, or a link, is
    /// never overwritten or followed; if the header cannot be written the new file is removed.
    pub fn create(path: &Path, header: &Header) -> Result<Recorder, RecordError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            make_folder(dir).map_err(|source| RecordError::Create {
                path: path.into(),
                source,
            })?;
        }
        let file = match OpenOptions::new().write(true).create_new(true).open(path) {
            Ok(file) => file,
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                return Err(existing(path));
            }
            Err(source) => {
                return Err(RecordError::Create {
                    path: path.into(),
                    source,
                });
            }
        };
        Self::from_file(file, path, header).inspect_err(|_| {
            // Created just now by this call (`create_new`), so it is ours to remove.
            let _ = std::fs::remove_file(path);
        })
    }

    /// Record into an already open file.
    pub fn from_file(file: File, path: &Path, header: &Header) -> Result<Recorder, RecordError> {
        Self::from_writer(Box::new(file), path, header)
    }

    /// Record into any writer; it must not buffer, or a crash loses what it holds.
    pub fn from_writer(
        mut out: Box<dyn Write + Send>,
        path: &Path,
        header: &Header,
    ) -> Result<Recorder, RecordError> {
        let mut line = serde_json::to_vec(header).expect("headers serialize");
        line.push(b'\n');
        out.write_all(&line).map_err(|source| RecordError::Header {
            path: path.into(),
            source,
        })?;
        Ok(Recorder {
            path: path.into(),
            file: Some(out),
            buf: Vec::with_capacity(1024),
            encoder: StepEncoder::default(),
            events: 0,
            steps: 0,
            error: None,
        })
    }

    /// Append whole event lines another recording checked (a resumed session's parent), each
    /// with its newline, in one write.
    pub fn copy_events(&mut self, lines: &[u8], steps: u64) {
        if lines.is_empty() {
            return;
        }
        self.buf.clear();
        self.buf.extend_from_slice(lines);
        let events = lines.iter().filter(|&&b| b == b'\n').count() as u64;
        if self.write_line() {
            self.events += events - 1;
            self.steps += steps;
        }
    }

    /// Append one event. After a failure further events are dropped; see [`Recorder::status`].
    pub fn write(&mut self, event: &Event) {
        self.buf.clear();
        encode(event, &mut self.buf);
        self.write_line();
    }

    /// Append a step event without copying the step (the hot path).
    pub fn write_step(&mut self, out: &StepOutcome) {
        self.buf.clear();
        self.encoder.encode(out, &mut self.buf);
        if self.write_line() {
            self.steps += 1;
        }
    }

    /// One `write` call for the line in `buf`; whether it was written.
    fn write_line(&mut self) -> bool {
        let Some(file) = self.file.as_mut() else {
            return false;
        };
        match file.write_all(&self.buf) {
            Ok(()) => {
                self.events += 1;
                true
            }
            Err(e) => {
                tracing::error!(path = %self.path.display(), error = %e, "recording stopped");
                self.error = Some(format!(
                    "recording stopped after {} events: {e}",
                    self.events
                ));
                self.file = None;
                false
            }
        }
    }

    pub fn status(&self) -> RecorderStatus {
        RecorderStatus {
            path: self.path.clone(),
            events: self.events,
            steps: self.steps,
            error: self.error.clone(),
        }
    }

    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Write the final event and close the file; the status of the whole recording.
    pub fn finish(mut self, end: &Event) -> RecorderStatus {
        self.write(end);
        if let Some(mut f) = self.file.take()
            && let Err(e) = f.flush()
        {
            self.error
                .get_or_insert_with(|| format!("could not close the session file: {e}"));
        }
        self.status()
    }
}

/// Why a path could not be created: it exists, or it is a link to nothing.
fn existing(path: &Path) -> RecordError {
    match (std::fs::read_link(path), path.exists()) {
        (Ok(target), false) => RecordError::DanglingLink {
            path: path.into(),
            target,
        },
        _ => RecordError::Exists { path: path.into() },
    }
}

/// Create `dir` and its parents, saying what is in the way when it is not a folder.
fn make_folder(dir: &Path) -> std::io::Result<()> {
    match std::fs::create_dir_all(dir) {
        Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
            let what = match std::fs::metadata(dir) {
                Ok(meta) => format!(
                    "it is {}, not a folder",
                    super::reader::file_kind(meta.file_type())
                ),
                Err(_) => "it is a symbolic link to something that does not exist".into(),
            };
            Err(std::io::Error::new(e.kind(), what))
        }
        other => other,
    }
}

/// The longest profile name that goes into a file name, in characters.
const NAME_PART: usize = 64;

/// Record into a new file in `dir` named by [`default_path`], with `-2`, `-3`… when the name
/// is taken (several recordings started in the same second).
pub fn create_in(dir: &Path, header: &Header) -> Result<Recorder, RecordError> {
    if let Ok(meta) = std::fs::metadata(dir)
        && !meta.is_dir()
    {
        return Err(RecordError::NotAFolder {
            dir: dir.into(),
            kind: super::reader::file_kind(meta.file_type()),
        });
    }
    if std::fs::metadata(dir).is_err() && std::fs::symlink_metadata(dir).is_ok() {
        return Err(RecordError::DanglingLink {
            path: dir.into(),
            target: std::fs::read_link(dir).unwrap_or_default(),
        });
    }
    let first = default_path(dir, header);
    let stem = first.with_extension("");
    for n in 1..=MAX_SUFFIX {
        let path = if n == 1 {
            first.clone()
        } else {
            let mut name = stem.clone().into_os_string();
            name.push(format!("-{n}.jsonl"));
            PathBuf::from(name)
        };
        match Recorder::create(&path, header) {
            Err(RecordError::Exists { .. } | RecordError::DanglingLink { .. }) => {}
            other => return other,
        }
    }
    Err(RecordError::NoFreeName {
        dir: dir.into(),
        first,
    })
}

/// How many names [`create_in`] tries before giving up.
const MAX_SUFFIX: u32 = 100_000;

/// `sessions/2026-12-14T02-30-00Z-teach-paper-amps-seed0.jsonl`: sortable and descriptive. The
/// name is made of `[A-Za-z0-9._-]` only (anything else in the profile's name becomes `_`), so
/// it always lands in `dir` and never carries a control character.
pub fn default_path(dir: &Path, header: &Header) -> PathBuf {
    let c = &header.config;
    let profile: String = c.profile.name.chars().take(NAME_PART).collect();
    let name = format!(
        "{}-{}-{profile}-{}-seed{}.jsonl",
        header.created.replace(':', "-"),
        header.mode,
        c.algorithm,
        c.seed
    );
    dir.join(sanitise_file_name(&name))
}

/// Every character outside `[A-Za-z0-9._-]` replaced by `_`.
fn sanitise_file_name(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-') {
                c
            } else {
                '_'
            }
        })
        .collect()
}
