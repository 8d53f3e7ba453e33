//! Reading session files, streamed line by line (a 2 GB file is never held in memory).
//! Errors name the file, the line and, for a malformed event, the field.

use super::{Event, FORMAT, Header, MAJOR};
use std::fs::File;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// A session file that cannot be read.
#[derive(Debug, thiserror::Error)]
pub enum ReadError {
    #[error("cannot read {path}: {source}")]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is empty: not a session file")]
    Empty { path: PathBuf },
    #[error("{path} is not an amps-lab session file: {why}")]
    NotASession { path: PathBuf, why: String },
    #[error(
        "{path} was written by a newer amps-lab (session format {found}); this build reads format {MAJOR}.x"
    )]
    NewerMajor { path: PathBuf, found: String },
    #[error("{path}, line {line}: {message}")]
    BadLine {
        path: PathBuf,
        line: u64,
        message: String,
    },
}

/// One raw event line.
#[derive(Debug, Clone, Copy)]
pub struct RawLine<'a> {
    /// 1-based line number in the file (the header is line 1).
    pub line: u64,
    /// Byte offset of the line's start.
    pub offset: u64,
    /// The line without its newline.
    pub bytes: &'a [u8],
}

impl RawLine<'_> {
    /// The event kind from the line's prefix, without parsing (`{"event":"step",…`).
    pub fn kind(&self) -> Option<&[u8]> {
        let rest = self.bytes.strip_prefix(b"{\"event\":\"")?;
        let end = memchr::memchr(b'"', rest)?;
        Some(&rest[..end])
    }
}

/// Parse one event line; the message names the field that is wrong. Each kind is read as
/// its own struct (the `event` key is ignored there), which keeps field paths in errors.
pub fn parse_event(path: &Path, line: u64, bytes: &[u8]) -> Result<Event, ReadError> {
    let kind = RawLine {
        line,
        offset: 0,
        bytes,
    }
    .kind()
    .map(<[u8]>::to_vec);
    match kind.as_deref() {
        Some(b"step") => parse_as(path, line, bytes).map(Event::Step),
        Some(b"input") => parse_as(path, line, bytes).map(Event::Input),
        Some(b"step-failed") => parse_as(path, line, bytes).map(Event::StepFailed),
        Some(b"arm") => parse_as(path, line, bytes).map(Event::Arm),
        Some(b"arm-fault") => parse_as(path, line, bytes).map(Event::ArmFault),
        Some(b"end") => parse_as(path, line, bytes).map(Event::End),
        _ => parse_as(path, line, bytes),
    }
}

fn parse_as<T: serde::de::DeserializeOwned>(
    path: &Path,
    line: u64,
    bytes: &[u8],
) -> Result<T, ReadError> {
    let de = &mut serde_json::Deserializer::from_slice(bytes);
    serde_path_to_error::deserialize(de).map_err(|e| {
        let field = e.path().to_string();
        let inner = e.into_inner();
        let message = if field.is_empty() || field == "." {
            inner.to_string()
        } else {
            format!("field '{field}': {inner}")
        };
        ReadError::BadLine {
            path: path.into(),
            line,
            message,
        }
    })
}

/// Streams the events of a session file after its header.
#[derive(Debug)]
pub struct SessionReader {
    path: PathBuf,
    reader: BufReader<File>,
    header: Header,
    buf: Vec<u8>,
    line: u64,
    offset: u64,
    /// Set when the last line was cut off mid-write; reading stops there.
    truncated: Option<u64>,
}

impl SessionReader {
    pub fn open(path: &Path) -> Result<SessionReader, ReadError> {
        let file = File::open(path).map_err(|source| ReadError::Io {
            path: path.into(),
            source,
        })?;
        Self::from_file(file, path)
    }

    pub fn from_file(file: File, path: &Path) -> Result<SessionReader, ReadError> {
        let mut reader = BufReader::with_capacity(1 << 16, file);
        let mut buf = Vec::new();
        let n = reader
            .read_until(b'\n', &mut buf)
            .map_err(|source| ReadError::Io {
                path: path.into(),
                source,
            })?;
        if n == 0 {
            return Err(ReadError::Empty { path: path.into() });
        }
        let header = parse_header(path, trim_newline(&buf))?;
        Ok(SessionReader {
            path: path.into(),
            reader,
            header,
            buf,
            line: 1,
            offset: n as u64,
            truncated: None,
        })
    }

    pub fn header(&self) -> &Header {
        &self.header
    }
    pub fn path(&self) -> &Path {
        &self.path
    }
    /// The line number of a last line that was cut off mid-write, once reading reached it.
    pub fn truncated(&self) -> Option<u64> {
        self.truncated
    }

    /// The next raw line, or `None` at the end (or at a truncated last line).
    pub fn next_line(&mut self) -> Option<Result<RawLine<'_>, ReadError>> {
        loop {
            self.buf.clear();
            let n = match self.reader.read_until(b'\n', &mut self.buf) {
                Ok(0) => return None,
                Ok(n) => n,
                Err(source) => {
                    return Some(Err(ReadError::Io {
                        path: self.path.clone(),
                        source,
                    }));
                }
            };
            self.line += 1;
            let offset = self.offset;
            self.offset += n as u64;
            let complete = self.buf.last() == Some(&b'\n');
            let bytes = trim_newline(&self.buf);
            if bytes.iter().all(u8::is_ascii_whitespace) {
                if complete {
                    continue;
                }
                return None;
            }
            if !complete && serde_json::from_slice::<serde::de::IgnoredAny>(bytes).is_err() {
                self.truncated = Some(self.line);
                return None;
            }
            let line = self.line;
            return Some(Ok(RawLine {
                line,
                offset,
                bytes: trim_newline(&self.buf),
            }));
        }
    }

    /// The next event parsed; unknown event kinds (from newer minor versions) are skipped.
    pub fn next_event(&mut self) -> Option<Result<(u64, Event), ReadError>> {
        loop {
            let path = self.path.clone();
            let raw = match self.next_line()? {
                Ok(r) => r,
                Err(e) => return Some(Err(e)),
            };
            if raw.kind().is_some_and(|k| !is_known_kind(k)) {
                continue;
            }
            let line = raw.line;
            return Some(parse_event(&path, line, raw.bytes).map(|e| (line, e)));
        }
    }
}

/// Event kinds this build understands.
pub fn is_known_kind(kind: &[u8]) -> bool {
    matches!(
        kind,
        b"step" | b"input" | b"step-failed" | b"arm" | b"arm-fault" | b"end"
    )
}

fn trim_newline(b: &[u8]) -> &[u8] {
    let b = b.strip_suffix(b"\n").unwrap_or(b);
    b.strip_suffix(b"\r").unwrap_or(b)
}

fn parse_header(path: &Path, bytes: &[u8]) -> Result<Header, ReadError> {
    let not = |why: String| ReadError::NotASession {
        path: path.into(),
        why,
    };
    let value: serde_json::Value = serde_json::from_slice(bytes)
        .map_err(|e| not(format!("the first line is not JSON ({e})")))?;
    let format = value.get("format").and_then(|f| f.as_str());
    if format != Some(FORMAT) {
        return Err(not(format!(
            "the first line has no \"format\": \"{FORMAT}\""
        )));
    }
    let version = value.get("version").and_then(|v| v.as_str()).unwrap_or("");
    let major: u32 = version
        .split('.')
        .next()
        .and_then(|m| m.parse().ok())
        .ok_or_else(|| not(format!("its version '{version}' is not MAJOR.MINOR")))?;
    if major > MAJOR {
        return Err(ReadError::NewerMajor {
            path: path.into(),
            found: version.into(),
        });
    }
    let de = &mut serde_json::Deserializer::from_slice(bytes);
    serde_path_to_error::deserialize(de).map_err(|e| ReadError::BadLine {
        path: path.into(),
        line: 1,
        message: format!("header field '{}': {}", e.path(), e.inner()),
    })
}
