//! Reading two columns of a CSV file into groups, for the `stats` command.

use super::Group;
use std::path::{Path, PathBuf};

/// Why a CSV file could not be turned into groups.
#[derive(Debug, thiserror::Error)]
pub enum ColumnsError {
    #[error("cannot read {}: {error}", path.display())]
    Io {
        path: PathBuf,
        error: std::io::Error,
    },
    #[error("{} is empty: expected a header row naming the columns", path.display())]
    Empty { path: PathBuf },
    #[error("{} has a header row but no data rows", path.display())]
    NoRows { path: PathBuf },
    #[error("{}: no column \"{name}\"; the columns are {}", path.display(), list(available))]
    MissingColumn {
        path: PathBuf,
        name: String,
        available: Vec<String>,
    },
    #[error("{} line {line}: value \"{value}\" in column \"{column}\" is not a finite number", path.display())]
    NotNumber {
        path: PathBuf,
        line: u64,
        column: String,
        value: String,
    },
    #[error("{} line {line}: {message}", path.display())]
    Malformed {
        path: PathBuf,
        line: u64,
        message: String,
    },
}

fn list(names: &[String]) -> String {
    let quoted: Vec<String> = names.iter().map(|n| format!("\"{n}\"")).collect();
    quoted.join(", ")
}

/// Groups from the CSV file at `path`: the `group_column` value names each row's group and
/// the `value_column` value is its observation. Groups come in order of first appearance.
pub fn read_groups(
    path: &Path,
    group_column: &str,
    value_column: &str,
) -> Result<Vec<Group>, ColumnsError> {
    let bytes = std::fs::read(path).map_err(|error| ColumnsError::Io {
        path: path.to_owned(),
        error,
    })?;
    read_groups_from(&bytes, path, group_column, value_column)
}

/// [`read_groups`] on CSV text already in memory; `path` only labels errors.
///
/// A leading UTF-8 byte-order mark and CRLF line ends are accepted.
pub fn read_groups_from(
    bytes: &[u8],
    path: &Path,
    group_column: &str,
    value_column: &str,
) -> Result<Vec<Group>, ColumnsError> {
    let body = bytes.strip_prefix("\u{feff}".as_bytes()).unwrap_or(bytes);
    if body.iter().all(u8::is_ascii_whitespace) {
        return Err(ColumnsError::Empty {
            path: path.to_owned(),
        });
    }
    let malformed = |error: csv::Error| ColumnsError::Malformed {
        path: path.to_owned(),
        line: error.position().map_or(0, |p| line_at(body, p.byte())),
        message: match error.kind() {
            csv::ErrorKind::Utf8 { err, .. } => format!("not valid UTF-8 ({err})"),
            _ => error.to_string(),
        },
    };
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .flexible(true)
        .from_reader(body);
    let headers: Vec<String> = reader
        .headers()
        .map_err(malformed)?
        .iter()
        .map(|h| h.trim().to_owned())
        .collect();
    let find = |name: &str| {
        headers
            .iter()
            .position(|h| h == name.trim())
            .ok_or_else(|| ColumnsError::MissingColumn {
                path: path.to_owned(),
                name: name.to_owned(),
                available: headers.clone(),
            })
    };
    let group_index = find(group_column)?;
    let value_index = find(value_column)?;

    let mut groups: Vec<Group> = Vec::new();
    let mut record = csv::StringRecord::new();
    while reader.read_record(&mut record).map_err(malformed)? {
        let name = record.get(group_index).unwrap_or("").trim();
        let raw = record.get(value_index).unwrap_or("").trim();
        let value = raw
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| ColumnsError::NotNumber {
                path: path.to_owned(),
                line: record.position().map_or(0, |p| line_at(body, p.byte())),
                column: value_column.to_owned(),
                value: raw.to_owned(),
            })?;
        // Few groups: a linear search keeps first-appearance order without a map.
        match groups.iter_mut().find(|g| g.name == name) {
            Some(group) => group.values.push(value),
            None => groups.push(Group::new(name, vec![value])),
        }
    }
    if groups.is_empty() {
        return Err(ColumnsError::NoRows {
            path: path.to_owned(),
        });
    }
    Ok(groups)
}

/// The 1-based line on which the record at byte `offset` starts. csv reports the offset of the
/// previous line's terminator for CRLF files and its own line count is off by one there, so
/// skip line ends and count `\n`s. Only computed for an error message.
fn line_at(body: &[u8], offset: u64) -> u64 {
    let offset = usize::try_from(offset)
        .unwrap_or(usize::MAX)
        .min(body.len());
    let blank = body[offset..]
        .iter()
        .take_while(|b| matches!(b, b'\r' | b'\n'))
        .count();
    let newlines = body[..offset + blank]
        .iter()
        .filter(|&&b| b == b'\n')
        .count();
    newlines as u64 + 1
}
