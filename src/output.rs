//! Writing results so that a result is complete or absent.
//!
//! - [`write_atomic`]: one file, written to a temporary file in the same folder and renamed over
//!   the target (`tempfile`'s `persist`; a rename is atomic on one file system), so a crash or a
//!   full disk never leaves a half-written file.
//! - [`Staging`]: a result folder. Its files are written into a hidden staging folder inside it,
//!   then moved into place one by one, and a completion marker `complete.json` is written last,
//!   holding the result's fingerprint and every file with its size. The marker is removed before
//!   any new file is written, so a folder with a marker is a complete result of the fingerprint it
//!   names, and [`Completion::check`] is how resume tells complete results from the rest.

use std::io::Write;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};

/// The completion marker's file name.
pub const MARKER: &str = "complete.json";

/// An I/O failure, with the path it concerns (printed once).
#[derive(Debug, thiserror::Error)]
#[error("{}: {source}", path.display())]
pub struct IoError {
    /// The file or folder.
    pub path: PathBuf,
    /// The OS error.
    #[source]
    pub source: std::io::Error,
}

impl IoError {
    /// `source` about `path`.
    pub fn new(path: &Path, source: std::io::Error) -> Self {
        IoError { path: path.to_path_buf(), source }
    }
}

/// Write `bytes` to `path` atomically, creating the parent folder if needed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), IoError> {
    let parent = path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    std::fs::create_dir_all(parent).map_err(|e| IoError::new(parent, e))?;
    let mut tmp = tempfile::Builder::new()
        .prefix(".helisim-")
        .suffix(".tmp")
        .tempfile_in(parent)
        .map_err(|e| IoError::new(path, e))?;
    tmp.write_all(bytes).and_then(|_| tmp.as_file().sync_all()).map_err(|e| IoError::new(path, e))?;
    // A temporary file is private to its owner; a result is as readable as any other file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file().set_permissions(std::fs::Permissions::from_mode(0o644)).map_err(|e| IoError::new(path, e))?;
    }
    tmp.persist(path).map_err(|e| IoError::new(path, e.error))?;
    Ok(())
}

/// One file of a complete result.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct FileEntry {
    /// Path relative to the result folder.
    pub name: String,
    /// Size, bytes.
    pub bytes: u64,
}

/// The completion marker of a result folder.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct Completion {
    /// Fingerprint of everything that determined the result.
    pub fingerprint: String,
    /// helisim's version.
    pub helisim_version: String,
    /// Every file of the result.
    pub files: Vec<FileEntry>,
}

/// Whether a folder holds a complete result, and of what.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ResultState {
    /// No marker: nothing, or an interrupted result.
    Absent,
    /// A marker whose files are all there with their sizes, of this fingerprint.
    Complete(String),
    /// A marker whose files are missing or of other sizes.
    Damaged(String),
}

impl Completion {
    /// The state of the result folder `dir`.
    pub fn check(dir: &Path) -> ResultState {
        let Ok(text) = std::fs::read_to_string(dir.join(MARKER)) else { return ResultState::Absent };
        let Ok(c) = serde_json::from_str::<Completion>(&text) else {
            return ResultState::Damaged(format!("{} is not readable", dir.join(MARKER).display()));
        };
        for f in &c.files {
            match std::fs::metadata(dir.join(&f.name)) {
                Ok(m) if m.len() == f.bytes => {}
                Ok(m) => return ResultState::Damaged(format!("{} has {} bytes, not {}", f.name, m.len(), f.bytes)),
                Err(_) => return ResultState::Damaged(format!("{} is missing", f.name)),
            }
        }
        ResultState::Complete(c.fingerprint)
    }
}

/// A result folder being written (see the module docs).
pub struct Staging {
    dir: PathBuf,
    staging: Option<tempfile::TempDir>,
    files: Vec<String>,
    created: bool,
}

impl Drop for Staging {
    /// A result that was never published leaves nothing: the staging folder goes, and so does
    /// the result folder if this result made it and it is empty.
    fn drop(&mut self) {
        if let Some(s) = self.staging.take() {
            let _ = s.close();
            if self.created {
                let _ = std::fs::remove_dir(&self.dir);
            }
        }
    }
}

impl Staging {
    /// Start a result in `dir`: create it, remove its completion marker and make the staging
    /// folder. Fails, before anything is computed, if `dir` cannot be written.
    pub fn begin(dir: &Path) -> Result<Self, IoError> {
        let created = !dir.exists();
        std::fs::create_dir_all(dir).map_err(|e| IoError::new(dir, e))?;
        match std::fs::remove_file(dir.join(MARKER)) {
            Ok(()) => {}
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(IoError::new(&dir.join(MARKER), e)),
        }
        let staging = tempfile::Builder::new().prefix(".staging-").tempdir_in(dir).map_err(|e| IoError::new(dir, e))?;
        Ok(Staging { dir: dir.to_path_buf(), staging: Some(staging), files: Vec::new(), created })
    }

    /// The result folder.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    /// Where the result's file `name` is written before it is published.
    pub fn path(&mut self, name: &str) -> PathBuf {
        if !self.files.iter().any(|f| f == name) {
            self.files.push(name.to_string());
        }
        self.staging.as_ref().expect("staging until published").path().join(name)
    }

    /// Write the result's file `name`.
    pub fn write(&mut self, name: &str, bytes: &[u8]) -> Result<(), IoError> {
        let p = self.path(name);
        write_atomic(&p, bytes)
    }

    /// Move every file into the result folder and write the completion marker last. Returns
    /// the published files.
    pub fn publish(mut self, fingerprint: &str) -> Result<Vec<PathBuf>, IoError> {
        let staging = self.staging.take().expect("published once");
        let mut entries = Vec::new();
        let mut published = Vec::new();
        for name in &self.files {
            let from = staging.path().join(name);
            let to = self.dir.join(name);
            if let Some(parent) = to.parent() {
                std::fs::create_dir_all(parent).map_err(|e| IoError::new(parent, e))?;
            }
            let bytes = std::fs::metadata(&from).map_err(|e| IoError::new(&from, e))?.len();
            std::fs::rename(&from, &to).map_err(|e| IoError::new(&to, e))?;
            entries.push(FileEntry { name: name.clone(), bytes });
            published.push(to);
        }
        let marker = Completion {
            fingerprint: fingerprint.to_string(),
            helisim_version: crate::record::HELISIM_VERSION.to_string(),
            files: entries,
        };
        let text = serde_json::to_string_pretty(&marker).expect("a marker serialises");
        write_atomic(&self.dir.join(MARKER), text.as_bytes())?;
        staging.close().map_err(|e| IoError::new(&self.dir, e))?;
        Ok(published)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_atomic_write_replaces_and_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("a/b.txt");
        write_atomic(&p, b"one").unwrap();
        write_atomic(&p, b"two").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "two");
        assert_eq!(std::fs::read_dir(p.parent().unwrap()).unwrap().count(), 1);
    }

    #[test]
    fn a_result_is_complete_only_once_published_and_while_its_files_are_intact() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("r");
        let mut s = Staging::begin(&out).unwrap();
        s.write("result.json", b"{}").unwrap();
        s.write("sub/flow.vtu", b"<vtk/>").unwrap();
        assert_eq!(Completion::check(&out), ResultState::Absent, "nothing is published before publish()");
        assert!(!out.join("result.json").exists());
        s.publish("abc").unwrap();
        assert_eq!(Completion::check(&out), ResultState::Complete("abc".into()));
        let leftovers: Vec<_> = std::fs::read_dir(&out).unwrap().map(|e| e.unwrap().file_name()).collect();
        assert_eq!(leftovers.len(), 3, "{leftovers:?}");
        std::fs::write(out.join("sub/flow.vtu"), b"<vt").unwrap();
        assert!(matches!(Completion::check(&out), ResultState::Damaged(_)));
        // A new result in the same folder withdraws the old marker first.
        let _again = Staging::begin(&out).unwrap();
        assert_eq!(Completion::check(&out), ResultState::Absent);
    }
}
