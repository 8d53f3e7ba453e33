//! The recorder: one `write` system call per event on an unbuffered file, so what was written
//! survives a kill at any moment. A write error (a full disk, a vanished directory) stops the
//! recording, is kept for the screen to show, and never stops the session.

use super::{Event, Header, encode, encode_step};
use crate::session::StepOutcome;
use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A recording that could not start.
#[derive(Debug, thiserror::Error)]
pub enum RecordError {
    #[error("cannot create session file {path}: {source}")]
    Create {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot write session header to {path}: {source}")]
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
    /// Why recording stopped, if it did.
    pub error: Option<String>,
}

/// Writes one session file.
pub struct Recorder {
    path: PathBuf,
    /// An unbuffered file in practice; any writer in tests of the failure paths.
    file: Option<Box<dyn Write + Send>>,
    buf: Vec<u8>,
    events: u64,
    error: Option<String>,
}

impl std::fmt::Debug for Recorder {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Recorder")
            .field("path", &self.path)
            .field("events", &self.events)
            .field("error", &self.error)
            .finish()
    }
}

impl Recorder {
    /// Create `path` (and its folder) and write the header. An existing file is never
    /// overwritten.
    pub fn create(path: &Path, header: &Header) -> Result<Recorder, RecordError> {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|source| RecordError::Create {
                path: path.into(),
                source,
            })?;
        }
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(path)
            .map_err(|source| RecordError::Create {
                path: path.into(),
                source,
            })?;
        Self::from_file(file, path, header)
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
            events: 0,
            error: None,
        })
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
        encode_step(out, &mut self.buf);
        self.write_line();
    }

    /// One `write` call for the line in `buf`.
    fn write_line(&mut self) {
        let Some(file) = self.file.as_mut() else {
            return;
        };
        match file.write_all(&self.buf) {
            Ok(()) => self.events += 1,
            Err(e) => {
                tracing::error!(path = %self.path.display(), error = %e, "recording stopped");
                self.error = Some(format!(
                    "recording stopped after {} events: {e}",
                    self.events
                ));
                self.file = None;
            }
        }
    }

    pub fn status(&self) -> RecorderStatus {
        RecorderStatus {
            path: self.path.clone(),
            events: self.events,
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

/// Record into a new file in `dir` named by [`default_path`] (with `-2`, `-3`… if taken).
pub fn create_in(dir: &Path, header: &Header) -> Result<Recorder, RecordError> {
    let first = default_path(dir, header);
    let mut path = first.clone();
    for n in 2.. {
        match Recorder::create(&path, header) {
            Err(RecordError::Create { source, .. })
                if source.kind() == std::io::ErrorKind::AlreadyExists && n < 100 =>
            {
                path = first.with_extension(format!("{n}.jsonl"));
            }
            other => return other,
        }
    }
    unreachable!("the loop returns")
}

/// `sessions/2026-12-14T02-30-00Z-teach-paper-amps-seed0.jsonl`: sortable and descriptive.
pub fn default_path(dir: &Path, header: &Header) -> PathBuf {
    let stamp = header.created.replace(':', "-");
    let c = &header.config;
    dir.join(format!(
        "{stamp}-{}-{}-{}-seed{}.jsonl",
        header.mode, c.profile.name, c.algorithm, c.seed
    ))
}
