//! Files written into one folder as a whole or not at all, shared by every command that
//! writes results (`experiment`, `sweep`, the sweep's cell cache): each file goes to a
//! temporary name beside its own and is renamed over it only when all are written, so a
//! reader (a person, or another process assembling a sweep) never sees half a file.

use super::plot::Figure;
use std::hash::{BuildHasher, Hasher};
use std::io::Write;
use std::path::{Path, PathBuf};

/// A file that could not be written, named.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    #[error("cannot write {}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot write {}: it is a folder", path.display())]
    Folder { path: PathBuf },
}

fn io_error(path: &Path) -> impl FnOnce(std::io::Error) -> WriteError + '_ {
    |source| WriteError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The longest file name a [`Staged`] file may have: its temporary name adds at most 34 bytes
/// (`.`, `.PID-NONCE.partial` with a 7-digit process id), and a file name has at most 255.
pub const MAX_FILE_NAME: usize = 255 - 34;

/// A temporary name no other writer uses, also one on another machine writing the same
/// shared folder: the process id and a random number (the standard library's per-process
/// hash keys, from the OS). Only the name is random; nothing written depends on it.
fn temporary_name(file_name: &str) -> String {
    let nonce = std::collections::hash_map::RandomState::new()
        .build_hasher()
        .finish();
    format!(".{file_name}.{}-{nonce:016x}.partial", std::process::id())
}

/// The temporary files in `dir` that a writer killed before it could remove them (`kill -9`,
/// a power cut) left behind: staged names (`.NAME.PID-NONCE.partial`) whose process is not
/// running on this machine, each with that process id. Nothing reads them; the commands that
/// write into `dir` name them so that a user can remove them, and never remove them
/// themselves, since a folder shared by several machines (a sweep's cell cache) holds the
/// live files of processes this machine cannot see. Empty where running processes cannot be
/// told (no `/proc`).
pub fn leftovers(dir: &Path) -> Vec<(PathBuf, u32)> {
    let proc = Path::new("/proc");
    if !proc.join("self").exists() {
        return Vec::new();
    }
    let Ok(entries) = std::fs::read_dir(dir) else {
        return Vec::new();
    };
    let mut found: Vec<(PathBuf, u32)> = entries
        .filter_map(|entry| {
            let path = entry.ok()?.path();
            let name = path.file_name()?.to_str()?;
            let (_, tag) = name
                .strip_prefix('.')?
                .strip_suffix(".partial")?
                .rsplit_once('.')?;
            let (pid, nonce) = tag.split_once('-')?;
            let is_hex = nonce.len() == 16 && nonce.bytes().all(|b| b.is_ascii_hexdigit());
            let pid: u32 = pid.parse().ok().filter(|_| is_hex)?;
            (!proc.join(pid.to_string()).exists()).then_some((path, pid))
        })
        .collect();
    found.sort();
    found
}

/// Say on stderr which [`leftovers`] each of `dirs` holds (a note: the run goes on).
pub fn note_leftovers(dirs: &[&Path]) {
    let mut err = std::io::stderr().lock();
    for (path, pid) in dirs.iter().flat_map(|d| leftovers(d)) {
        // A closed stderr loses a note, not the run.
        let _ = writeln!(
            err,
            "note: {} was left by process {pid}, which is not running on this machine (a run \
             killed while writing); nothing reads it, and it can be removed",
            path.display()
        );
    }
}

/// Files written into one folder as a whole or not at all: each to a temporary file beside
/// its name, then all renamed over their names at [`Staged::commit`]. Until then the old
/// files are untouched; a failure (a full disk) names the file, and the temporary files are
/// removed when the stage is dropped.
#[derive(Debug)]
pub struct Staged {
    dir: PathBuf,
    /// (temporary file, its final name) of every file written so far.
    files: Vec<(PathBuf, PathBuf)>,
}

impl Staged {
    pub fn new(dir: &Path) -> Self {
        Staged {
            dir: dir.to_path_buf(),
            files: Vec::new(),
        }
    }

    /// Write `name` with `write`, to the disk (synced) before it counts as written.
    pub fn write(
        &mut self,
        name: &str,
        write: impl FnOnce(&mut std::io::BufWriter<std::fs::File>) -> std::io::Result<()>,
    ) -> Result<(), WriteError> {
        let mut file = self.create(name)?;
        let written = write(file.writer());
        file.check(written)?;
        self.finish(file)
    }

    /// Start writing `name`: a file written piece by piece (rows as runs finish), staged like
    /// the others once [`Staged::finish`] has it on the disk. Dropped before that, it is removed.
    pub fn create(&self, name: &str) -> Result<StagedFile, WriteError> {
        let path = self.dir.join(name);
        // Beside its name, also when `name` is in a subfolder, so the rename stays in one folder.
        let file_name = path.file_name().unwrap_or_default().to_string_lossy();
        let temp = path.with_file_name(temporary_name(&file_name));
        let file = std::fs::File::create(&temp).map_err(io_error(&path))?;
        Ok(StagedFile {
            writer: Some(std::io::BufWriter::with_capacity(1 << 16, file)),
            temp,
            path,
        })
    }

    /// Flush `file` and sync it to the disk: from then on it is written, and
    /// [`Staged::commit`] puts it in its place.
    pub fn finish(&mut self, mut file: StagedFile) -> Result<(), WriteError> {
        let writer = file.writer.take().expect("a file is finished once");
        let synced = writer
            .into_inner()
            .map_err(|e| e.into_error())
            .and_then(|f| f.sync_all());
        if let Err(e) = synced {
            let _ = std::fs::remove_file(&file.temp);
            return Err(io_error(&file.path)(e));
        }
        self.files.push((
            std::mem::take(&mut file.temp),
            std::mem::take(&mut file.path),
        ));
        Ok(())
    }

    /// [`Staged::write`] of bytes.
    pub fn bytes(&mut self, name: &str, bytes: &[u8]) -> Result<(), WriteError> {
        self.write(name, |w| w.write_all(bytes))
    }

    /// `STEM.svg` and `STEM.png` of `figure`, staged like the tables they are drawn from.
    pub fn figure(&mut self, stem: &str, figure: &Figure) -> Result<(), WriteError> {
        self.bytes(&format!("{stem}.svg"), figure.svg.as_bytes())?;
        self.bytes(&format!("{stem}.png"), &figure.png)
    }

    /// Put every file written in its place.
    pub fn commit(mut self) -> Result<(), WriteError> {
        // What would stop a rename half way, found before the first.
        if let Some((_, path)) = self.files.iter().find(|(_, path)| path.is_dir()) {
            return Err(WriteError::Folder { path: path.clone() });
        }
        for (temp, path) in std::mem::take(&mut self.files) {
            if let Err(e) = std::fs::rename(&temp, &path) {
                let _ = std::fs::remove_file(&temp);
                return Err(io_error(&path)(e));
            }
        }
        Ok(())
    }
}

/// A file being written for a [`Staged`] set; removed if dropped before it is finished.
#[derive(Debug)]
pub struct StagedFile {
    /// `None` once finished.
    writer: Option<std::io::BufWriter<std::fs::File>>,
    temp: PathBuf,
    path: PathBuf,
}

impl StagedFile {
    pub fn writer(&mut self) -> &mut std::io::BufWriter<std::fs::File> {
        self.writer.as_mut().expect("a file being written")
    }

    /// Append `bytes`; a failure (a full disk) names the file.
    pub fn write_all(&mut self, bytes: &[u8]) -> Result<(), WriteError> {
        let written = self.writer().write_all(bytes);
        self.check(written)
    }

    /// `result` of writing this file, with its name on failure.
    fn check(&self, result: std::io::Result<()>) -> Result<(), WriteError> {
        result.map_err(io_error(&self.path))
    }
}

impl Drop for StagedFile {
    fn drop(&mut self) {
        if self.writer.take().is_some() {
            let _ = std::fs::remove_file(&self.temp);
        }
    }
}

impl Drop for Staged {
    fn drop(&mut self) {
        for (temp, _) in &self.files {
            let _ = std::fs::remove_file(temp);
        }
    }
}

/// Write `bytes` to `dir/name` whole or not at all, naming the file on failure.
pub fn write_file(dir: &Path, name: &str, bytes: &[u8]) -> Result<(), WriteError> {
    let mut staged = Staged::new(dir);
    staged.bytes(name, bytes)?;
    staged.commit()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn nothing_is_in_place_before_the_commit_and_nothing_is_left_after_a_drop() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(dir.path().join("a.txt"), "old").unwrap();
        let mut staged = Staged::new(dir.path());
        staged.bytes("a.txt", b"new").unwrap();
        staged.bytes("b.txt", b"b").unwrap();
        assert_eq!(std::fs::read(dir.path().join("a.txt")).unwrap(), b"old");
        assert!(!dir.path().join("b.txt").exists());
        staged.commit().unwrap();
        assert_eq!(std::fs::read(dir.path().join("a.txt")).unwrap(), b"new");

        let mut dropped = Staged::new(dir.path());
        dropped.bytes("c.txt", b"c").unwrap();
        drop(dropped);
        let names: Vec<String> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names.len(), 2, "{names:?}");
    }

    #[test]
    fn two_writers_of_one_name_never_share_a_temporary_file() {
        assert_ne!(temporary_name("x.json"), temporary_name("x.json"));
    }
}
