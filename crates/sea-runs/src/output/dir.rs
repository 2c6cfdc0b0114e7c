//! A run's output directory, so that outputs are never lost or mixed:
//!
//! - [`OutputDir::open`] creates the directory, checks that it can be written, and takes an
//!   exclusive lock on it (an OS file lock on `DIR/.sea-lock`, released when the process
//!   ends, however it ends): a second run into the same directory fails at once with
//!   [`OutputError::InUse`] and leaves the first unharmed;
//! - every file of the run is written under a staging directory `DIR/.sea-staging-PID/`
//!   ([`OutputDir::staging`]), with the relative names it will have;
//! - [`OutputDir::commit`] flushes them to disk and renames each into place (one atomic
//!   rename per file, on the same file system), then removes the files of the previous
//!   run that this run did not write (listed in `DIR/.sea-outputs`), then records its own.
//!
//! A run that stops before the commit (an error, a kill) leaves the previous outputs as
//! they were, and its staging directory is removed (at once, or by the next run that
//! opens the directory). The commit itself is a handful of renames that take
//! microseconds; only a process killed in that window (SIGKILL, power loss) can leave a
//! mix. `sea simulate` defers SIGINT and SIGTERM ([`crate::interrupt`]) so an interrupt
//! never lands there.

use crate::output::json::{to_json, NonFiniteNumber};
use sea_sim::Recording;
use serde::Serialize;
use std::collections::BTreeSet;
use std::fs::{self, File, OpenOptions, TryLockError};
use std::io::{self, Write};
use std::path::{Path, PathBuf};

const LOCK_FILE: &str = ".sea-lock";
const MANIFEST_FILE: &str = ".sea-outputs";
const STAGING_PREFIX: &str = ".sea-staging-";

/// Why an output directory could not be used.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OutputError {
    /// Another run holds the directory's lock.
    #[error(
        "the output directory '{}' is in use by another run (it holds the lock '{}'); wait \
         for that run to finish or choose another directory",
        dir.display(),
        lock.display()
    )]
    InUse {
        /// The directory.
        dir: PathBuf,
        /// Its lock file.
        lock: PathBuf,
    },
    /// The directory cannot be created or written.
    #[error("cannot write to the output directory '{}': {source}", dir.display())]
    NotWritable {
        /// The directory.
        dir: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
    /// A value to be written as JSON holds a non-finite number.
    #[error("cannot write '{}': {source}", path.display())]
    NonFinite {
        /// The file.
        path: PathBuf,
        /// Where the number is.
        #[source]
        source: NonFiniteNumber,
    },
    /// A file could not be written or moved into place.
    #[error("cannot write '{}': {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
}

fn io_error(path: &Path) -> impl FnOnce(io::Error) -> OutputError + '_ {
    move |source| OutputError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// An output directory held by this run (see the module documentation).
#[derive(Debug)]
pub struct OutputDir {
    root: PathBuf,
    staging: PathBuf,
    /// Holds the lock until dropped.
    _lock: File,
    committed: bool,
}

impl OutputDir {
    /// Creates `root` if needed, locks it for this run, and prepares the staging directory.
    /// Fails at once if another run holds it or it cannot be written.
    pub fn open(root: impl AsRef<Path>) -> Result<Self, OutputError> {
        let root = root.as_ref().to_path_buf();
        let not_writable = |source| OutputError::NotWritable {
            dir: root.clone(),
            source,
        };
        fs::create_dir_all(&root).map_err(not_writable)?;
        let lock_path = root.join(LOCK_FILE);
        let lock = OpenOptions::new()
            .create(true)
            .truncate(false)
            .write(true)
            .open(&lock_path)
            .map_err(not_writable)?;
        match lock.try_lock() {
            Ok(()) => {}
            Err(TryLockError::WouldBlock) => {
                return Err(OutputError::InUse {
                    dir: root,
                    lock: lock_path,
                })
            }
            Err(TryLockError::Error(e)) => return Err(not_writable(e)),
        }
        // Staging directories of runs that stopped before their commit: nobody else can be
        // using them while we hold the lock.
        for entry in fs::read_dir(&root).map_err(not_writable)?.flatten() {
            if entry
                .file_name()
                .to_string_lossy()
                .starts_with(STAGING_PREFIX)
            {
                let _ = fs::remove_dir_all(entry.path());
            }
        }
        let staging = root.join(format!("{STAGING_PREFIX}{}", std::process::id()));
        fs::create_dir(&staging).map_err(not_writable)?;
        Ok(Self {
            root,
            staging,
            _lock: lock,
            committed: false,
        })
    }

    /// The output directory.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// Where this run writes its files, with the relative names they will have in
    /// [`OutputDir::root`].
    pub fn staging(&self) -> &Path {
        &self.staging
    }

    /// The staging path of the output file `relative` (its parent directories created).
    pub fn file(&self, relative: impl AsRef<Path>) -> Result<PathBuf, OutputError> {
        let path = self.staging.join(relative);
        if let Some(parent) = path.parent() {
            fs::create_dir_all(parent).map_err(io_error(parent))?;
        }
        Ok(path)
    }

    /// Writes `bytes` as the output file `relative`.
    pub fn write(&self, relative: impl AsRef<Path>, bytes: &[u8]) -> Result<(), OutputError> {
        let path = self.file(relative)?;
        let mut file = File::create(&path).map_err(io_error(&path))?;
        file.write_all(bytes).map_err(io_error(&path))
    }

    /// Writes `value` as the JSON output file `relative` ([`crate::to_json`]: a non-finite
    /// number is an error naming it, never a `null`).
    pub fn write_json(
        &self,
        relative: impl AsRef<Path>,
        value: &impl Serialize,
    ) -> Result<(), OutputError> {
        let relative = relative.as_ref();
        let text = to_json(value).map_err(|source| OutputError::NonFinite {
            path: self.root.join(relative),
            source,
        })?;
        self.write(relative, text.as_bytes())
    }

    /// Writes `recording` as the CSV output file `relative` ([`crate::write_recording`]).
    pub fn write_csv(
        &self,
        relative: impl AsRef<Path>,
        recording: &Recording,
    ) -> Result<(), OutputError> {
        let path = self.file(relative)?;
        let file = File::create(&path).map_err(io_error(&path))?;
        crate::output::csv::write_recording(recording, file).map_err(io_error(&path))
    }

    /// Moves every staged file into place (see the module documentation) and returns their
    /// final paths.
    pub fn commit(mut self) -> Result<Vec<PathBuf>, OutputError> {
        let mut relative = Vec::new();
        collect_files(&self.staging, Path::new(""), &mut relative)
            .map_err(io_error(&self.staging))?;
        relative.sort();
        // On disk before any rename, so a rename never exposes a file still in the cache
        // only.
        for r in &relative {
            let path = self.staging.join(r);
            File::open(&path)
                .and_then(|f| f.sync_all())
                .map_err(io_error(&path))?;
        }
        let mut written = Vec::with_capacity(relative.len());
        for r in &relative {
            let target = self.root.join(r);
            if let Some(parent) = target.parent() {
                fs::create_dir_all(parent).map_err(io_error(parent))?;
            }
            fs::rename(self.staging.join(r), &target).map_err(io_error(&target))?;
            written.push(target);
        }
        let manifest = self.root.join(MANIFEST_FILE);
        let new: BTreeSet<String> = relative.iter().map(|r| manifest_entry(r)).collect();
        if let Ok(old) = fs::read_to_string(&manifest) {
            for entry in old.lines().filter(|e| !e.is_empty() && !new.contains(*e)) {
                // Only plain relative names of files this tool wrote.
                let path = Path::new(entry);
                if path.is_relative() && !entry.split('/').any(|c| c == ".." || c.is_empty()) {
                    let _ = fs::remove_file(self.root.join(path));
                }
            }
        }
        let text: String = new.iter().map(|e| format!("{e}\n")).collect();
        let staged_manifest = self.staging.join(MANIFEST_FILE);
        fs::write(&staged_manifest, text).map_err(io_error(&staged_manifest))?;
        fs::rename(&staged_manifest, &manifest).map_err(io_error(&manifest))?;
        let _ = fs::remove_dir_all(&self.staging);
        self.committed = true;
        Ok(written)
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        if !self.committed {
            let _ = fs::remove_dir_all(&self.staging);
        }
    }
}

/// `relative` with `/` separators, as the manifest lists it.
fn manifest_entry(relative: &Path) -> String {
    relative
        .components()
        .map(|c| c.as_os_str().to_string_lossy())
        .collect::<Vec<_>>()
        .join("/")
}

/// Every file under `dir`, as paths relative to it (prefixed by `prefix`).
fn collect_files(dir: &Path, prefix: &Path, out: &mut Vec<PathBuf>) -> io::Result<()> {
    for entry in fs::read_dir(dir)? {
        let entry = entry?;
        let relative = prefix.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            collect_files(&entry.path(), &relative, out)?;
        } else {
            out.push(relative);
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("sea-output-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        dir
    }

    /// A committed run replaces the previous one's files, removes those it did not write,
    /// keeps files it never wrote (the user's), and leaves no staging directory behind.
    #[test]
    fn commit_replaces_the_previous_run_whole() {
        let root = temp("commit");
        let first = OutputDir::open(&root).unwrap();
        first.write("run.csv", b"old").unwrap();
        first.write("case/contact.png", b"old").unwrap();
        first.commit().unwrap();
        fs::write(root.join("notes.txt"), "mine").unwrap();
        let second = OutputDir::open(&root).unwrap();
        second.write("run.csv", b"new").unwrap();
        // Not yet committed: the previous outputs are untouched.
        assert_eq!(fs::read(root.join("run.csv")).unwrap(), b"old");
        let written = second.commit().unwrap();
        assert_eq!(written, vec![root.join("run.csv")]);
        assert_eq!(fs::read(root.join("run.csv")).unwrap(), b"new");
        assert!(!root.join("case/contact.png").exists());
        assert_eq!(fs::read(root.join("notes.txt")).unwrap(), b"mine");
        let leftovers: Vec<_> = fs::read_dir(&root)
            .unwrap()
            .flatten()
            .filter(|e| e.file_name().to_string_lossy().starts_with(STAGING_PREFIX))
            .collect();
        assert!(leftovers.is_empty());
        fs::remove_dir_all(&root).ok();
    }

    /// A run that is dropped without commit (an error) leaves the previous outputs intact
    /// and its staging directory is gone.
    #[test]
    fn an_uncommitted_run_changes_nothing() {
        let root = temp("abort");
        let first = OutputDir::open(&root).unwrap();
        first.write("run.csv", b"old").unwrap();
        first.commit().unwrap();
        let second = OutputDir::open(&root).unwrap();
        second.write("run.csv", b"half a r").unwrap();
        let staging = second.staging().to_path_buf();
        drop(second);
        assert_eq!(fs::read(root.join("run.csv")).unwrap(), b"old");
        assert!(!staging.exists());
        fs::remove_dir_all(&root).ok();
    }

    /// While one run holds the directory, a second open fails at once naming it; once the
    /// first is done, the directory is free again.
    #[test]
    fn a_second_run_is_refused_while_the_first_holds_the_directory() {
        let root = temp("lock");
        let first = OutputDir::open(&root).unwrap();
        match OutputDir::open(&root) {
            Err(e @ OutputError::InUse { .. }) => {
                assert!(e.to_string().contains(&root.display().to_string()), "{e}")
            }
            other => panic!("expected InUse, got {other:?}"),
        }
        drop(first);
        OutputDir::open(&root).unwrap();
        fs::remove_dir_all(&root).ok();
    }
}
