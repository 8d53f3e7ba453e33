//! A participant's folder: what one participant's part of a study leaves behind, and the
//! manifest that lets `study analyze` trust it. Every file is listed with its SHA-256, so a
//! file that went missing or was changed after the study wrote it is found and named, and the
//! protocol's copy carries the hash every participant of one study shares.
//!
//! ```text
//! P01/manifest.json       what is here, with hashes (written last)
//! P01/protocol.toml       the protocol, byte for byte
//! P01/order.csv           the order actually run: position, neutral name, condition, session
//! P01/1-amps.jsonl        one session file per condition (the normal recording, with times)
//! P01/distractor.csv      each distractor task: when shown and answered, what was answered
//! P01/questionnaire.csv   the answers after each condition (absent if none were asked)
//! P01/preference.csv      the final ranking, 1 = liked best (absent if not asked)
//! ```

use super::distractor::Task;
use crate::teacher::Teacher;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

pub const MANIFEST: &str = "manifest.json";
pub const PROTOCOL_COPY: &str = "protocol.toml";
pub const ORDER: &str = "order.csv";
pub const DISTRACTOR: &str = "distractor.csv";
pub const QUESTIONNAIRE: &str = "questionnaire.csv";
pub const PREFERENCE: &str = "preference.csv";
/// A run's journal while the participant's part is under way (`study run`): what is done, so
/// `--resume` goes on from there. Removed once the manifest is written; never listed.
pub const JOURNAL: &str = "progress.jsonl";

/// The manifest's `format` and the version this build writes and reads.
pub const FORMAT: &str = "amps-lab-study-participant";
pub const VERSION: &str = "1.1";

/// The largest file a participant's folder holds that analysis reads whole: a session of the
/// longest run is far smaller.
const MAX_FILE: u64 = 1 << 30;

/// `manifest.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Manifest {
    pub format: String,
    pub version: String,
    pub study: String,
    /// The pseudonym (`P07`) and the number that chose the order.
    pub participant: String,
    pub number: u32,
    /// SHA-256 of `protocol.toml`, lower-case hex.
    pub protocol_sha256: String,
    /// Set when the sessions were made by `study simulate`: who taught, from which seed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub simulated: Option<Simulated>,
    /// The conditions in the order they were run.
    pub conditions: Vec<RunCondition>,
    /// Every other file of the folder, by name, in name order.
    pub files: Vec<FileEntry>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Simulated {
    pub teacher: Teacher,
    pub seed: u64,
    /// What the simulation did not make up.
    pub not_simulated: Vec<String>,
}

/// One condition as it was run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunCondition {
    /// 1-based.
    pub position: usize,
    /// What the participant saw it as ("Robot A").
    pub name: String,
    /// The protocol's condition id.
    pub condition: String,
    /// Its session file.
    pub session: String,
    /// The experimenter ended it before its last episode (1.1): its session is kept and
    /// checked, and analysis leaves its learning and distractor measures out.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub skipped: bool,
}

#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FileEntry {
    pub name: String,
    pub bytes: u64,
    pub sha256: String,
}

/// What is wrong with a participant's folder. Every message names the file.
#[derive(Debug, thiserror::Error)]
pub enum FolderError {
    #[error("{}: {source}", .path.display())]
    Io {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("cannot read {}: {source}", .path.display())]
    Read {
        path: PathBuf,
        source: crate::files::FileError,
    },
    #[error("{} is missing: the folder is not a complete participant's folder", .path.display())]
    Missing { path: PathBuf },
    #[error("{} is not a study manifest: {message}", .path.display())]
    BadManifest { path: PathBuf, message: String },
    #[error(
        "{} was changed after the study wrote it: its SHA-256 is {found}, the manifest says {expected}",
        .path.display()
    )]
    Altered {
        path: PathBuf,
        found: String,
        expected: String,
    },
    #[error(
        "{} is another protocol than this study's: its SHA-256 is {found}, {} has {expected}",
        .path.display(), .reference
    )]
    OtherProtocol {
        path: PathBuf,
        reference: String,
        found: String,
        expected: String,
    },
    #[error("{}: {message}", .path.display())]
    Invalid { path: PathBuf, message: String },
}

/// SHA-256 of `bytes`, lower-case hex.
pub fn sha256_hex(bytes: &[u8]) -> String {
    let digest = Sha256::digest(bytes);
    let mut hex = String::with_capacity(64);
    for b in digest {
        hex.push_str(&format!("{b:02x}"));
    }
    hex
}

/// Read a file of the folder whole, a missing one named as missing.
pub fn read(path: &Path) -> Result<Vec<u8>, FolderError> {
    crate::files::read_bytes(path, MAX_FILE).map_err(|e| {
        if e.is_not_found() {
            FolderError::Missing { path: path.into() }
        } else {
            FolderError::Read {
                path: path.into(),
                source: e,
            }
        }
    })
}

/// The entry for a file already written into `dir`.
pub fn entry(dir: &Path, name: &str) -> Result<FileEntry, FolderError> {
    let bytes = read(&dir.join(name))?;
    Ok(FileEntry {
        name: name.to_owned(),
        bytes: bytes.len() as u64,
        sha256: sha256_hex(&bytes),
    })
}

/// Write `bytes` as `dir/name`, refusing to replace a file (a participant's data is never
/// overwritten), and return its entry.
pub fn write_new(dir: &Path, name: &str, bytes: &[u8]) -> Result<FileEntry, FolderError> {
    use std::io::Write as _;
    let path = dir.join(name);
    let io = |source| FolderError::Io {
        path: path.clone(),
        source,
    };
    let mut file = std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&path)
        .map_err(io)?;
    file.write_all(bytes).map_err(io)?;
    file.sync_all().map_err(io)?;
    Ok(FileEntry {
        name: name.to_owned(),
        bytes: bytes.len() as u64,
        sha256: sha256_hex(bytes),
    })
}

/// One questionnaire answer (a row of `questionnaire.csv`).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Answer {
    pub condition: String,
    pub question: String,
    /// 1 to the item's `points`.
    pub answer: u8,
}

/// What a participant's folder holds beside its sessions, written once their part is over.
#[derive(Debug, Clone, Copy)]
pub struct Tables<'a> {
    /// The conditions in the order run.
    pub conditions: &'a [RunCondition],
    /// Every distractor task with the position and condition id it was shown in.
    pub tasks: &'a [(usize, &'a str, &'a Task)],
    /// The questionnaire's answers; none: no `questionnaire.csv`.
    pub answers: &'a [Answer],
    /// The condition ids, liked best first; none: no `preference.csv`.
    pub ranking: &'a [String],
}

fn csv_bytes<R: AsRef<[u8]>>(header: &[&str], rows: impl IntoIterator<Item = Vec<R>>) -> Vec<u8> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(header).expect("writes to memory");
    for row in rows {
        w.write_record(row).expect("writes to memory");
    }
    w.into_inner().expect("writes to memory")
}

impl Tables<'_> {
    fn distractor_csv(&self) -> Vec<u8> {
        csv_bytes(
            &[
                "position",
                "condition",
                "shown_ms",
                "answered_ms",
                "number",
                "expected",
                "answer",
            ],
            self.tasks.iter().map(|(position, condition, t)| {
                vec![
                    position.to_string(),
                    (*condition).to_owned(),
                    t.shown_ms.to_string(),
                    t.answered_ms.to_string(),
                    t.number.to_string(),
                    t.expected.to_string(),
                    t.answer.map(|a| a.to_string()).unwrap_or_default(),
                ]
            }),
        )
    }

    fn order_csv(&self) -> Vec<u8> {
        csv_bytes(
            &["position", "name", "condition", "session"],
            self.conditions.iter().map(|c| {
                vec![
                    c.position.to_string(),
                    c.name.clone(),
                    c.condition.clone(),
                    c.session.clone(),
                ]
            }),
        )
    }

    fn questionnaire_csv(&self) -> Vec<u8> {
        csv_bytes(
            &["condition", "question", "answer"],
            self.answers.iter().map(|a| {
                vec![
                    a.condition.clone(),
                    a.question.clone(),
                    a.answer.to_string(),
                ]
            }),
        )
    }

    fn preference_csv(&self) -> Vec<u8> {
        csv_bytes(
            &["rank", "condition"],
            self.ranking
                .iter()
                .enumerate()
                .map(|(i, c)| vec![(i + 1).to_string(), c.clone()]),
        )
    }
}

/// Close participant `number`'s folder: write its tables, then the manifest listing every
/// file of the folder (sessions, the protocol's copy, a condition's interrupted attempts) with
/// its hash, then remove the journal. `simulated` says who taught if no person did.
pub fn complete(
    folder: &Path,
    study: &str,
    number: u32,
    simulated: Option<Simulated>,
    tables: Tables<'_>,
) -> Result<Manifest, FolderError> {
    write_new(folder, DISTRACTOR, &tables.distractor_csv())?;
    write_new(folder, ORDER, &tables.order_csv())?;
    if !tables.answers.is_empty() {
        write_new(folder, QUESTIONNAIRE, &tables.questionnaire_csv())?;
    }
    if !tables.ranking.is_empty() {
        write_new(folder, PREFERENCE, &tables.preference_csv())?;
    }
    let io = |source| FolderError::Io {
        path: folder.into(),
        source,
    };
    let mut names = Vec::new();
    for e in std::fs::read_dir(folder).map_err(io)? {
        let e = e.map_err(io)?;
        let name = e.file_name().to_string_lossy().into_owned();
        if e.file_type().map_err(io)?.is_file() && name != MANIFEST && name != JOURNAL {
            names.push(name);
        }
    }
    names.sort();
    let files = names
        .iter()
        .map(|n| entry(folder, n))
        .collect::<Result<Vec<_>, _>>()?;
    let protocol_sha256 = files
        .iter()
        .find(|f| f.name == PROTOCOL_COPY)
        .map(|f| f.sha256.clone())
        .ok_or_else(|| FolderError::Missing {
            path: folder.join(PROTOCOL_COPY),
        })?;
    let manifest = Manifest {
        format: FORMAT.to_owned(),
        version: VERSION.to_owned(),
        study: study.to_owned(),
        participant: super::participant_id(number),
        number,
        protocol_sha256,
        simulated,
        conditions: tables.conditions.to_vec(),
        files,
    };
    manifest.write(folder)?;
    match std::fs::remove_file(folder.join(JOURNAL)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(io(e)),
        _ => Ok(manifest),
    }
}

impl Manifest {
    /// Write the manifest last: its presence says the folder is complete.
    pub fn write(&self, dir: &Path) -> Result<(), FolderError> {
        let mut text = serde_json::to_string_pretty(self).expect("a manifest serializes");
        text.push('\n');
        write_new(dir, MANIFEST, text.as_bytes()).map(|_| ())
    }

    /// Read `dir/manifest.json` and check every file it lists against its hash, the protocol's
    /// copy against the manifest's protocol hash, and that every condition's session is listed.
    pub fn read_checked(dir: &Path) -> Result<Manifest, FolderError> {
        let path = dir.join(MANIFEST);
        let bytes = read(&path)?;
        let bad = |message: String| FolderError::BadManifest {
            path: path.clone(),
            message,
        };
        let manifest: Manifest = serde_json::from_slice(&bytes).map_err(|e| bad(e.to_string()))?;
        if manifest.format != FORMAT {
            return Err(bad(format!("its format is {:?}", manifest.format)));
        }
        if manifest.version.split('.').next() != VERSION.split('.').next() {
            return Err(bad(format!(
                "version {} (this build reads {VERSION})",
                manifest.version
            )));
        }
        for f in &manifest.files {
            if f.name.contains(['/', '\\']) || f.name.starts_with('.') || f.name == MANIFEST {
                return Err(bad(format!(
                    "it lists {:?}, not a file of the folder",
                    f.name
                )));
            }
            let file = dir.join(&f.name);
            let found = sha256_hex(&read(&file)?);
            if found != f.sha256 {
                return Err(FolderError::Altered {
                    path: file,
                    found,
                    expected: f.sha256.clone(),
                });
            }
        }
        let listed = |name: &str| manifest.files.iter().any(|f| f.name == name);
        for name in [PROTOCOL_COPY, ORDER, DISTRACTOR]
            .into_iter()
            .chain(manifest.conditions.iter().map(|c| c.session.as_str()))
        {
            if !listed(name) {
                return Err(bad(format!("it does not list {name}")));
            }
        }
        let protocol = manifest
            .files
            .iter()
            .find(|f| f.name == PROTOCOL_COPY)
            .expect("checked above");
        if protocol.sha256 != manifest.protocol_sha256 {
            return Err(FolderError::Altered {
                path: dir.join(PROTOCOL_COPY),
                found: protocol.sha256.clone(),
                expected: manifest.protocol_sha256.clone(),
            });
        }
        Ok(manifest)
    }
}
