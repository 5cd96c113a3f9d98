//! One process at a time in a run's temporary folder.
//!
//! A run, or a resume, holds an exclusive advisory lock (`flock(2)`, through
//! the standard library's [`File::try_lock`]) on its temporary folder
//! `.<name>.partial-<pid>` for as long as it works in it, and writes who it
//! is into `checkpoint/owner` ("process 1234 on node17"). A second process
//! that wants the folder (two `deposit run --resume` of one job script, a
//! `deposit resume` beside the live run) is refused with the owner named, or
//! waits for it (`--wait`). The lock is on the folder itself, so it also
//! covers the final rename; the kernel releases it when the process ends,
//! however it ends (SIGKILL included), so a crashed run never leaves a stale
//! lock. `flock` works across the nodes of an NFS mount on Linux (it is
//! emulated there with byte-range locks).

use std::fs::{self, File, TryLockError};
use std::os::unix::fs::MetadataExt;
use std::path::{Path, PathBuf};

/// The folder inside a run's temporary folder that holds its checkpoints
/// (`crate::sim::checkpoint`) and its owner record.
pub const CHECKPOINT_DIR: &str = "checkpoint";

use anyhow::{Context, Result, bail};

/// The file in a run's `checkpoint/` folder that names the process working in it.
pub const OWNER_FILE: &str = "owner";

/// An exclusive lock on a folder, held until dropped.
#[derive(Debug)]
pub struct FolderLock {
    /// The folder, opened: its lock lives as long as this descriptor.
    handle: File,
    path: PathBuf,
}

/// Whether another process holds the lock of `dir` (a live run or resume
/// works in it). A folder that cannot be opened is not in use.
pub fn in_use(dir: &Path) -> bool {
    let Ok(handle) = File::open(dir) else {
        return false;
    };
    // Probing takes the lock for an instant, released at once (see `Drop`).
    match handle.try_lock() {
        Ok(()) => {
            let _ = handle.unlock();
            false
        }
        Err(TryLockError::WouldBlock) => true,
        Err(TryLockError::Error(_)) => false,
    }
}

/// Who holds (or last held) the lock of `dir`, from its owner record.
pub fn owner_of(dir: &Path) -> String {
    let record = dir.join(CHECKPOINT_DIR).join(OWNER_FILE);
    crate::scene::text::read_text_file(&record)
        .ok()
        .map(|text| crate::scene::text::sanitize(text.trim(), 80))
        .filter(|text| !text.is_empty())
        .unwrap_or_else(|| "another process".to_string())
}

/// This process, as the owner record names it.
fn this_process() -> String {
    let host = fs::read_to_string("/proc/sys/kernel/hostname").unwrap_or_default();
    let host = host.trim();
    match host.is_empty() {
        true => format!("process {}", std::process::id()),
        false => format!("process {} on {host}", std::process::id()),
    }
}

/// How [`FolderLock::acquire`] ended.
#[derive(Debug)]
pub enum Acquired {
    /// The folder is ours.
    Locked(FolderLock),
    /// We waited, and the process we waited for finished the run: the folder
    /// is gone (moved into place as the outputs).
    Gone,
}

impl FolderLock {
    /// Locks `dir` (which must exist). When another process holds it: refused,
    /// naming that process, or, with `wait`, waits until it lets go. After a
    /// wait, the folder may have been moved away by the process that held it
    /// ([`Acquired::Gone`]); so may it, rarely, without a wait, between
    /// opening and locking.
    pub fn acquire(dir: &Path, wait: bool) -> Result<Acquired> {
        let handle = File::open(dir).with_context(|| format!("cannot open {}", dir.display()))?;
        Self::acquire_open(handle, dir, wait)
    }

    /// [`Self::acquire`] with `dir` already opened as `handle`.
    fn acquire_open(handle: File, dir: &Path, wait: bool) -> Result<Acquired> {
        match handle.try_lock() {
            Ok(()) => return Self::still_there(handle, dir),
            Err(TryLockError::Error(e)) => {
                return Err(e).with_context(|| format!("cannot lock {}", dir.display()));
            }
            Err(TryLockError::WouldBlock) if !wait => bail!(
                "{} is in use: {} is working in it (a run or a resume); only one process at a time may. \
                 Wait for it to end, or pass --wait to wait for it",
                dir.display(),
                owner_of(dir)
            ),
            Err(TryLockError::WouldBlock) => {}
        }
        eprintln!(
            "waiting for {}, which works in {} ...",
            owner_of(dir),
            dir.display()
        );
        handle
            .lock()
            .with_context(|| format!("cannot lock {}", dir.display()))?;
        Self::still_there(handle, dir)
    }

    /// The lock of `handle`, locked, if it is still the folder at `dir`: the
    /// process that held it may have finished and renamed it since `dir` was
    /// opened, and `handle` then refers to the finished outputs.
    fn still_there(handle: File, dir: &Path) -> Result<Acquired> {
        let same = fs::symlink_metadata(dir).ok().is_some_and(|now| {
            handle
                .metadata()
                .is_ok_and(|ours| ours.ino() == now.ino() && ours.dev() == now.dev())
        });
        if !same {
            return Ok(Acquired::Gone);
        }
        Ok(Acquired::Locked(Self::owned(handle, dir)?))
    }

    /// Locks the folder this process has just created (nobody else can hold it).
    pub fn new_folder(dir: &Path) -> Result<Self> {
        match Self::acquire(dir, false)? {
            Acquired::Locked(lock) => Ok(lock),
            Acquired::Gone => bail!("{} was moved away as it was created", dir.display()),
        }
    }

    fn owned(handle: File, dir: &Path) -> Result<Self> {
        let lock = Self {
            handle,
            path: dir.to_path_buf(),
        };
        lock.record_owner()?;
        Ok(lock)
    }

    /// Writes this process into the folder's owner record, when it has a
    /// `checkpoint/` folder (a run writes it again once it has made one).
    pub fn record_owner(&self) -> Result<()> {
        let checkpoints = self.path.join(CHECKPOINT_DIR);
        if !checkpoints.is_dir() {
            return Ok(());
        }
        let path = checkpoints.join(OWNER_FILE);
        fs::write(&path, format!("{}\n", this_process()))
            .with_context(|| format!("cannot write {}", path.display()))
    }

    /// The locked folder.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

impl Drop for FolderLock {
    /// Unlocks explicitly rather than by closing: a child process being
    /// spawned by another thread holds a copy of every descriptor until it
    /// execs, and the lock, which belongs to the open file, would outlive
    /// our close by that long (seen as a resume refused "in use" by its own
    /// process in the test suite, where tests spawn `deposit` in parallel).
    fn drop(&mut self) {
        let _ = self.handle.unlock();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("deposit-lock-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(dir.join("checkpoint")).unwrap();
        dir
    }

    #[test]
    fn a_second_holder_is_refused_with_the_owner_named() {
        let dir = scratch("second");
        assert!(!in_use(&dir));
        let first = FolderLock::new_folder(&dir).unwrap();
        assert!(in_use(&dir));
        let owner = owner_of(&dir);
        assert!(
            owner.contains(&format!("process {}", std::process::id())),
            "{owner}"
        );
        let e = FolderLock::acquire(&dir, false).unwrap_err().to_string();
        assert!(
            e.contains("is in use") && e.contains(&owner) && e.contains("--wait"),
            "{e}"
        );
        drop(first);
        assert!(!in_use(&dir));
        assert!(matches!(
            FolderLock::acquire(&dir, false).unwrap(),
            Acquired::Locked(_)
        ));
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_waiter_learns_that_the_holder_moved_the_folder_away() {
        let dir = scratch("wait");
        let moved = dir.with_extension("done");
        let _ = fs::remove_dir_all(&moved);
        let first = FolderLock::new_folder(&dir).unwrap();
        // Opened before the move, as a waiter that found the folder would have.
        let handle = File::open(&dir).unwrap();
        let waiter = {
            let dir = dir.clone();
            std::thread::spawn(move || FolderLock::acquire_open(handle, &dir, true).unwrap())
        };
        fs::rename(&dir, &moved).unwrap();
        drop(first);
        assert!(matches!(waiter.join().unwrap(), Acquired::Gone));
        fs::remove_dir_all(moved).unwrap();
    }
}
