//! The output folder of a run, a sweep or a convergence study, written so that
//! nothing is lost:
//!
//! * every file goes into a hidden temporary folder beside the target
//!   (`.<name>.partial-<pid>`), which is renamed into place only when complete,
//!   so a failed or interrupted run never leaves a half-written target;
//! * the target is resolved to its canonical path first, and `/`, the home
//!   directory, the working directory and its ancestors are refused outright;
//! * an existing folder that holds files is replaced only with `--force`, and
//!   only when it is an earlier output folder of this program (it holds that
//!   kind's signature files, e.g. `scene.ron` and `summary.json` for a run);
//!   the old folder is moved aside, the new one put in place, and only then is
//!   the old one deleted;
//! * the temporary folder is locked by the process working in it
//!   ([`crate::io::folder_lock`]), so that no second process can take it up;
//! * the temporary folder is removed when the run fails before anything
//!   worth keeping is in it (and on unwinding), and kept, with the message
//!   saying where, when the final move fails.

use std::fs;
use std::io::ErrorKind;
use std::path::{Component, Path, PathBuf};

use anyhow::{Context, Result, bail};

use crate::io::folder_lock::{self, FolderLock};

pub use crate::io::folder_lock::CHECKPOINT_DIR;

/// What kind of output a folder holds: which files prove that an existing
/// folder is an earlier output of this program, and so may be replaced.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FolderKind {
    /// `deposit run`: `scene.ron` and `summary.json`.
    Run,
    /// `deposit convergence`: `convergence.csv`.
    Convergence,
    /// `deposit sweep`: `sweep.ron` (written first, so a sweep that failed
    /// half-way can be rerun with `--force`).
    Sweep,
    /// `deposit analyse --out`: `analysis.txt`.
    Analysis,
}

impl FolderKind {
    /// Files every folder of this kind holds.
    pub fn signature(self) -> &'static [&'static str] {
        match self {
            Self::Run => &["scene.ron", "summary.json"],
            Self::Convergence => &["convergence.csv"],
            Self::Sweep => &["sweep.ron"],
            Self::Analysis => &["analysis.txt"],
        }
    }

    fn describe(self) -> &'static str {
        match self {
            Self::Run => "run folder",
            Self::Convergence => "convergence folder",
            Self::Sweep => "sweep folder",
            Self::Analysis => "analysis folder",
        }
    }

    /// Whether `dir` looks like an earlier output folder of this kind.
    pub fn is_earlier_output(self, dir: &Path) -> bool {
        self.signature().iter().all(|f| dir.join(f).is_file())
    }

    /// Whether `name` (an entry of a folder of this kind; `is_dir` when a
    /// folder) is one that `deposit` writes there.
    fn writes(self, name: &str, is_dir: bool) -> bool {
        let numbered = |prefix: &str, suffix: &str| {
            name.strip_prefix(prefix)
                .and_then(|rest| rest.strip_suffix(suffix))
                .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
        };
        match (self, is_dir) {
            (Self::Run, false) => {
                RUN_FILES.contains(&name)
                    || numbered("particles-", ".csv")
                    || numbered("trajectory-", ".xyz")
                    || numbered("trajectory-", ".gsd")
            }
            (Self::Run, true) => name == CHECKPOINT_DIR,
            (Self::Convergence, false) => ["convergence.csv", "convergence.png"].contains(&name),
            (Self::Analysis, false) => ANALYSIS_FILES.contains(&name),
            (Self::Sweep, false) => {
                ["sweep.ron", "base.ron", "sweep.csv", "sweep.png"].contains(&name)
            }
            // A point's folder, or a point's run in progress beside it.
            (Self::Sweep, true) => {
                let point = |n: &str| {
                    n.strip_prefix('p').is_some_and(|r| {
                        r.split('-')
                            .next()
                            .is_some_and(|k| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
                    })
                };
                point(name)
                    || name
                        .strip_prefix('.')
                        .is_some_and(|n| point(n) && n.contains(".partial-"))
            }
            _ => false,
        }
    }

    /// The entries of `dir` that `deposit` does not write in a folder of this
    /// kind (a sweep's point folders are checked as run folders).
    pub fn unknown_entries(self, dir: &Path) -> Vec<String> {
        let Ok(entries) = fs::read_dir(dir) else {
            return vec!["(the folder cannot be listed)".into()];
        };
        let mut unknown = Vec::new();
        for entry in entries.flatten() {
            let name = entry.file_name().to_string_lossy().into_owned();
            let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
            if !self.writes(&name, is_dir) {
                unknown.push(crate::scene::text::sanitize(&name, 60));
            } else if self == Self::Sweep && is_dir && !name.starts_with('.') {
                let inner = Self::Run.unknown_entries(&entry.path());
                unknown.extend(inner.into_iter().map(|n| format!("{name}/{n}")));
            }
        }
        unknown.sort();
        unknown
    }
}

/// The files of a run folder (besides the numbered particle and trajectory files).
const RUN_FILES: [&str; 16] = [
    "scene.ron",
    "summary.json",
    "profile.csv",
    "front.csv",
    "front_angular.csv",
    "morphology.csv",
    "order_profile.csv",
    "final.png",
    "final.svg",
    "profile.png",
    "evolution.png",
    "front.png",
    "morphology.png",
    "order_map.png",
    "order_profile.png",
    "species_profile.png",
];

/// The files of an analysis folder.
const ANALYSIS_FILES: [&str; 11] = [
    "analysis.txt",
    "analysis.json",
    "morphology.csv",
    "order_profile.csv",
    "profile.csv",
    "particles.csv",
    "front_angular.csv",
    "morphology.png",
    "order_map.png",
    "order_profile.png",
    "profile.png",
];

/// An output folder being written.
#[derive(Debug)]
pub struct RunFolder {
    target: PathBuf,
    partial: PathBuf,
    replaces: bool,
    /// False once committed or deliberately kept: then `Drop` leaves it alone.
    owns_partial: bool,
    /// This process's lock on `partial`, held until the folder is dropped.
    lock: FolderLock,
}

/// `runs/<name>`, or the first of `runs/<name>-2`, `-3`, ... that does not
/// exist yet, so that a run without `--out` never touches an earlier one.
pub fn default_out_dir(name: &str) -> PathBuf {
    free_sibling(&Path::new("runs").join(name))
}

/// `path` itself if nothing is there, else the first free `path-2`, `path-3`, ...
fn free_sibling(path: &Path) -> PathBuf {
    if fs::symlink_metadata(path).is_err() {
        return path.to_path_buf();
    }
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    (2..)
        .map(|k| path.with_file_name(format!("{name}-{k}")))
        .find(|p| fs::symlink_metadata(p).is_err())
        .expect("some suffix is free")
}

/// The absolute, canonical form of `target`, which need not exist yet: its
/// parent (created if missing) is canonicalised and the last component kept.
/// `.` and `..` as the last component are resolved too.
fn resolve(target: &Path) -> Result<PathBuf> {
    let absolute = std::path::absolute(target)
        .with_context(|| format!("cannot resolve the output path {}", target.display()))?;
    let last_is_plain = matches!(
        absolute.components().next_back(),
        Some(Component::Normal(_))
    );
    if !last_is_plain {
        return fs::canonicalize(&absolute)
            .with_context(|| format!("cannot resolve the output path {}", target.display()));
    }
    let parent = absolute.parent().unwrap_or(Path::new("/"));
    fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
    let parent = fs::canonicalize(parent)
        .with_context(|| format!("cannot resolve the output path {}", target.display()))?;
    Ok(parent.join(absolute.file_name().expect("a normal last component")))
}

/// Refuses `/`, the home directory and its ancestors, and the working
/// directory and its ancestors: no output may ever land on (or replace) one
/// of these.
fn refuse_protected(canonical: &Path, shown: &Path) -> Result<()> {
    let cwd = std::env::current_dir()
        .ok()
        .and_then(|d| fs::canonicalize(d).ok());
    let home = std::env::home_dir().and_then(|d| fs::canonicalize(d).ok());
    let why = if canonical.parent().is_none() {
        Some("the root directory")
    } else if home.as_deref() == Some(canonical) {
        Some("your home directory")
    } else if home.as_deref().is_some_and(|h| h.starts_with(canonical)) {
        Some("an ancestor of your home directory")
    } else if cwd.as_deref() == Some(canonical) {
        Some("the working directory")
    } else if cwd.as_deref().is_some_and(|c| c.starts_with(canonical)) {
        Some("an ancestor of the working directory")
    } else {
        None
    };
    match why {
        Some(what) => bail!(
            "output folder {} is {what} ({}); deposit never writes its outputs there: choose a new folder with --out",
            shown.display(),
            canonical.display()
        ),
        None => Ok(()),
    }
}

fn is_nonempty_dir(path: &Path) -> bool {
    fs::read_dir(path)
        .map(|mut d| d.next().is_some())
        .unwrap_or(false)
}

/// Decides whether `target` (canonical) may be written, and whether that
/// replaces an earlier output folder.
fn check_target(target: &Path, shown: &Path, force: bool, kind: FolderKind) -> Result<bool> {
    let meta = match fs::symlink_metadata(target) {
        Err(e) if e.kind() == ErrorKind::NotFound => return Ok(false),
        Err(e) => bail!("cannot inspect the output path {}: {e}", shown.display()),
        Ok(meta) => meta,
    };
    if meta.file_type().is_symlink() {
        bail!(
            "output path {} is a symbolic link; deposit does not write through links: give the folder it points to, or another --out",
            shown.display()
        );
    }
    if !meta.is_dir() {
        bail!(
            "output path {} exists and is not a folder; choose another --out",
            shown.display()
        );
    }
    if !is_nonempty_dir(target) {
        return Ok(false);
    }
    if !force {
        bail!(
            "output folder {} already holds files; pass --force to replace it (only an earlier {} of deposit is replaced), or choose another --out",
            shown.display(),
            kind.describe()
        );
    }
    if !kind.is_earlier_output(target) {
        bail!(
            "output folder {} holds files but is not an earlier {} of deposit (it lacks {}); --force replaces only those, so nothing was touched: choose another --out",
            shown.display(),
            kind.describe(),
            kind.signature().join(" and ")
        );
    }
    let unknown = kind.unknown_entries(target);
    if !unknown.is_empty() {
        let shown_names: Vec<&str> = unknown.iter().take(10).map(String::as_str).collect();
        bail!(
            "output folder {} is an earlier {} of deposit, but also holds what deposit does not write there: {}{}; --force replaces only deposit's own outputs, so nothing was touched: move those away, or choose another --out",
            shown.display(),
            kind.describe(),
            shown_names.join(", "),
            if unknown.len() > 10 {
                format!(" and {} more", unknown.len() - 10)
            } else {
                String::new()
            }
        );
    }
    Ok(true)
}

/// Removes the temporary folders `.<name>.partial-<pid>` in `parent` left by
/// processes that are gone (a crash, a kill -9) and that hold no checkpoint:
/// they are this program's own half-written output, and nobody can resume
/// them. A folder with a checkpoint is kept for `deposit resume`; one whose
/// process still runs (a concurrent run) is left alone.
fn reclaim_dead_partials(parent: &Path, name: &str) {
    let prefix = format!(".{name}.partial-");
    let Ok(entries) = fs::read_dir(parent) else {
        return;
    };
    for entry in entries.flatten() {
        let file_name = entry.file_name().to_string_lossy().into_owned();
        let Some(pid) = file_name
            .strip_prefix(&prefix)
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let path = entry.path();
        let is_dir = entry.file_type().is_ok_and(|t| t.is_dir());
        let alive = Path::new("/proc").join(pid.to_string()).exists();
        // A folder that holds saved repeats or a summary is kept (a stopped
        // run, or finished outputs whose final move failed), and so is one
        // that a resuming process (of another pid) works in. A checkpoint
        // folder with nothing saved in it (a run killed or aborted before
        // its first checkpoint) holds nothing to resume.
        let worth_keeping = holds_saved_repeats(&path)
            || ["summary.json", "convergence.csv", "analysis.txt"]
                .iter()
                .any(|name| path.join(name).exists());
        if is_dir && !alive && !worth_keeping && !folder_lock::in_use(&path) {
            let _ = fs::remove_dir_all(&path);
        }
    }
}

/// Whether the temporary folder `dir` holds a saved repeat (a checkpoint
/// `.state` or a finished `.done`).
fn holds_saved_repeats(dir: &Path) -> bool {
    fs::read_dir(dir.join(CHECKPOINT_DIR)).is_ok_and(|entries| {
        entries.flatten().any(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name.ends_with(".state") || name.ends_with(".done")
        })
    })
}

/// Temporary folders of stopped runs with the target `target`
/// (`.<name>.partial-<pid>` beside it, holding a checkpoint) that no live
/// process works in: those that can be taken up now.
pub fn stopped_runs_beside(target: &Path) -> Vec<PathBuf> {
    let mut free = runs_beside(target);
    free.retain(|dir| !folder_lock::in_use(dir));
    free
}

/// Temporary folders of runs with the target `target` that hold a
/// checkpoint, stopped or still running.
pub fn runs_beside(target: &Path) -> Vec<PathBuf> {
    let Ok(absolute) = std::path::absolute(target) else {
        return Vec::new();
    };
    let (Some(parent), Some(name)) = (absolute.parent(), absolute.file_name()) else {
        return Vec::new();
    };
    let prefix = format!(".{}.partial-", name.to_string_lossy());
    let Ok(entries) = fs::read_dir(parent) else {
        return Vec::new();
    };
    let mut found: Vec<PathBuf> = entries
        .flatten()
        .filter(|e| e.file_name().to_string_lossy().starts_with(&prefix))
        .map(|e| e.path())
        .filter(|p| p.join(CHECKPOINT_DIR).join("scene.ron").is_file())
        // Nothing saved and nobody working in it: nothing to take up (the
        // next run reclaims it).
        .filter(|p| holds_saved_repeats(p) || folder_lock::in_use(p))
        .collect();
    found.sort();
    found
}

/// For outputs written in place, one atomic folder per part (a sweep's
/// points): applies the same checks as [`RunFolder::create`] to `target`,
/// creates it, and returns its canonical path.
pub fn prepare_in_place(target: &Path, force: bool, kind: FolderKind) -> Result<PathBuf> {
    let canonical = resolve(target)?;
    refuse_protected(&canonical, target)?;
    check_target(&canonical, target, force, kind)?;
    fs::create_dir_all(&canonical)
        .with_context(|| format!("cannot create {}", target.display()))?;
    Ok(canonical)
}

impl RunFolder {
    /// Checks that `target` may be written (see the module docs) and creates
    /// the temporary folder beside it.
    pub fn create(target: &Path, force: bool, kind: FolderKind) -> Result<Self> {
        let canonical = resolve(target)?;
        refuse_protected(&canonical, target)?;
        let replaces = check_target(&canonical, target, force, kind)?;
        let parent = canonical.parent().expect("not the root: refused above");
        let name = canonical
            .file_name()
            .expect("a canonical non-root path has a last component")
            .to_string_lossy()
            .into_owned();
        reclaim_dead_partials(parent, &name);
        let partial = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if partial.join(CHECKPOINT_DIR).exists() {
            bail!(
                "{} holds a stopped run of an earlier process that had this process id; `deposit resume {}` takes it up (or delete it)",
                partial.display(),
                partial.display()
            );
        }
        if fs::symlink_metadata(&partial).is_ok() {
            // Our own pid's leftover: a crashed earlier process with this pid.
            fs::remove_dir_all(&partial)
                .with_context(|| format!("cannot remove the stale {}", partial.display()))?;
        }
        fs::create_dir(&partial).with_context(|| format!("cannot create {}", partial.display()))?;
        let lock = FolderLock::new_folder(&partial).inspect_err(|_| {
            let _ = fs::remove_dir_all(&partial);
        })?;
        Ok(Self {
            target: canonical,
            partial,
            replaces,
            owns_partial: true,
            lock,
        })
    }

    /// Takes over the temporary folder of an earlier process (a stopped run
    /// being resumed), locked by `lock`, to be moved to `target` when done;
    /// `target` is checked as by [`Self::create`].
    pub fn adopt(lock: FolderLock, target: &Path, force: bool, kind: FolderKind) -> Result<Self> {
        let partial = fs::canonicalize(lock.path())
            .with_context(|| format!("cannot open {}", lock.path().display()))?;
        let canonical = resolve(target)?;
        refuse_protected(&canonical, target)?;
        let replaces = check_target(&canonical, target, force, kind)?;
        Ok(Self {
            target: canonical,
            partial,
            replaces,
            // Whatever happens now, the earlier process's work is not deleted.
            owns_partial: false,
            lock,
        })
    }

    /// Writes this process into the folder's owner record (once its
    /// `checkpoint/` folder exists).
    pub fn record_owner(&self) -> Result<()> {
        self.lock.record_owner()
    }

    /// The folder the outputs will be moved to.
    pub fn target(&self) -> &Path {
        &self.target
    }

    /// Leaves the temporary folder where it is (a stopped run, to be resumed).
    pub fn keep(mut self) {
        self.owns_partial = false;
    }

    /// Path of a file inside the (temporary) folder.
    pub fn file(&self, name: &str) -> PathBuf {
        self.partial.join(name)
    }

    /// The temporary folder the outputs are written into.
    pub fn partial_dir(&self) -> &Path {
        &self.partial
    }

    /// Moves the finished folder into place and returns where it is. An
    /// earlier output folder being replaced is moved aside first and deleted
    /// only once the new one is in place. If the target was taken by someone
    /// else during the run, the outputs go to the first free `<target>-2`,
    /// `-3`, ... instead (the returned path says where).
    ///
    /// When the move fails, the temporary folder is kept whole (whatever it
    /// held, the outputs included), and the error says where it is.
    pub fn commit(self) -> Result<PathBuf> {
        self.commit_with(|from, to| fs::rename(from, to))
    }

    /// [`Self::commit`] with the renaming done by `rename` (tests fail it on
    /// purpose: a mount point as `--out` gives EBUSY).
    fn commit_with(
        mut self,
        rename: impl Fn(&Path, &Path) -> std::io::Result<()>,
    ) -> Result<PathBuf> {
        let moved = self.move_into_place(&rename);
        // Moved or not, the temporary folder is not deleted: moved, it is the
        // outputs; not moved, it holds them.
        self.owns_partial = false;
        moved
    }

    fn move_into_place(
        &self,
        rename: &impl Fn(&Path, &Path) -> std::io::Result<()>,
    ) -> Result<PathBuf> {
        if self.replaces {
            self.replace_earlier(rename)?;
            return Ok(self.target.clone());
        }
        let destination = match fs::symlink_metadata(&self.target) {
            Ok(meta) if !meta.is_dir() || is_nonempty_dir(&self.target) => {
                free_sibling(&self.target)
            }
            _ => self.target.clone(),
        };
        rename(&self.partial, &destination).with_context(|| {
            format!(
                "cannot move the finished outputs from {} to {}; they are complete in {}",
                self.partial.display(),
                destination.display(),
                self.partial.display()
            )
        })?;
        Ok(destination)
    }

    fn replace_earlier(&self, rename: &impl Fn(&Path, &Path) -> std::io::Result<()>) -> Result<()> {
        let parent = self
            .partial
            .parent()
            .expect("the partial folder has a parent");
        let name = self.target.file_name().expect("checked at creation");
        let aside = parent.join(format!(
            ".{}.replaced-{}",
            name.to_string_lossy(),
            std::process::id()
        ));
        rename(&self.target, &aside).with_context(|| {
            format!(
                "cannot move the earlier {} aside to replace it; nothing was changed there, and the new outputs are complete in {}",
                self.target.display(),
                self.partial.display()
            )
        })?;
        if let Err(e) = rename(&self.partial, &self.target) {
            let restored = rename(&aside, &self.target).is_ok();
            bail!(
                "cannot move the new outputs into {}: {e}; {}the new outputs are complete in {}",
                self.target.display(),
                if restored {
                    "the earlier folder is back in place, and ".to_string()
                } else {
                    format!("the earlier folder is in {}, and ", aside.display())
                },
                self.partial.display()
            );
        }
        fs::remove_dir_all(&aside).with_context(|| {
            format!(
                "the new outputs are in {}, but the earlier folder, moved aside to {}, could not be deleted",
                self.target.display(),
                aside.display()
            )
        })
    }

    /// Removes the temporary folder (after a failure).
    pub fn abandon(mut self) {
        self.owns_partial = false;
        let _ = fs::remove_dir_all(&self.partial);
    }
}

impl Drop for RunFolder {
    fn drop(&mut self) {
        if self.owns_partial {
            let _ = fs::remove_dir_all(&self.partial);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stopped_runs_of_a_target_are_found_beside_it() {
        let dir = scratch("stopped");
        let stopped = dir.join(".big.partial-41");
        fs::create_dir_all(stopped.join("checkpoint")).unwrap();
        fs::write(stopped.join("checkpoint/scene.ron"), "Scene()").unwrap();
        fs::write(stopped.join("checkpoint/repeat-0.state"), "saved").unwrap();
        // A crashed run without a checkpoint, and another target's stopped run.
        fs::create_dir_all(dir.join(".big.partial-42")).unwrap();
        fs::create_dir_all(dir.join(".bigger.partial-43/checkpoint")).unwrap();
        fs::write(dir.join(".bigger.partial-43/checkpoint/scene.ron"), "").unwrap();
        fs::write(dir.join(".bigger.partial-43/checkpoint/repeat-0.done"), "").unwrap();
        // Regression: a run aborted (exit 134) before its first checkpoint
        // left a folder with scene.ron and nothing saved, offered forever.
        let aborted = dir.join(".big.partial-4000000001");
        fs::create_dir_all(aborted.join("checkpoint")).unwrap();
        fs::write(aborted.join("checkpoint/scene.ron"), "Scene()").unwrap();
        assert_eq!(
            stopped_runs_beside(&dir.join("big")),
            std::slice::from_ref(&stopped)
        );
        // A dead process's half-written folder without a checkpoint is
        // reclaimed by the next run, and so is the aborted one; the stopped
        // run is not.
        let dead = dir.join(".big.partial-4000000000");
        fs::create_dir_all(&dead).unwrap();
        drop(RunFolder::create(&dir.join("big"), false, FolderKind::Run).unwrap());
        assert!(!dead.exists() && !aborted.exists() && stopped.exists());
        // And a new run with this process's id does not delete one.
        let own = dir.join(format!(".big.partial-{}", std::process::id()));
        fs::create_dir_all(own.join("checkpoint")).unwrap();
        let e = RunFolder::create(&dir.join("big"), false, FolderKind::Run).unwrap_err();
        assert!(e.to_string().contains("deposit resume"), "{e}");
        assert!(own.join("checkpoint").exists());
        fs::remove_dir_all(&dir).unwrap();
    }

    fn scratch(name: &str) -> PathBuf {
        let dir =
            std::env::temp_dir().join(format!("deposit-folder-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        fs::canonicalize(dir).unwrap()
    }

    fn earlier_run(dir: &Path) {
        fs::create_dir_all(dir).unwrap();
        fs::write(dir.join("scene.ron"), "old").unwrap();
        fs::write(dir.join("summary.json"), "{}").unwrap();
    }

    #[test]
    fn force_replaces_an_earlier_run_folder_and_nothing_else() {
        let root = scratch("force");
        let old = root.join("old-run");
        earlier_run(&old);
        let folder = RunFolder::create(&old, true, FolderKind::Run).unwrap();
        fs::write(folder.file("scene.ron"), "new").unwrap();
        assert_eq!(folder.commit().unwrap(), old);
        assert_eq!(fs::read_to_string(old.join("scene.ron")).unwrap(), "new");
        assert!(!old.join("summary.json").exists(), "the old folder is gone");
        let names: Vec<_> = fs::read_dir(&root)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names.len(), 1, "nothing left aside: {names:?}");

        let mine = root.join("mine");
        fs::create_dir_all(&mine).unwrap();
        fs::write(mine.join("keep.txt"), "keep").unwrap();
        let e = RunFolder::create(&mine, true, FolderKind::Run)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not an earlier run folder"), "{e}");
        assert_eq!(fs::read_to_string(mine.join("keep.txt")).unwrap(), "keep");
        fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn root_home_and_ancestors_of_the_working_directory_are_refused() {
        for path in [Path::new("/"), Path::new("."), Path::new("..")] {
            let e = RunFolder::create(path, true, FolderKind::Run)
                .unwrap_err()
                .to_string();
            assert!(
                e.contains("deposit never writes its outputs there"),
                "{path:?}: {e}"
            );
        }
        if let Some(home) = std::env::home_dir() {
            let e = RunFolder::create(&home, true, FolderKind::Run)
                .unwrap_err()
                .to_string();
            assert!(e.contains("never writes"), "{e}");
        }
    }

    #[test]
    fn a_failed_run_leaves_no_temporary_folder() {
        let root = scratch("drop");
        {
            let folder = RunFolder::create(&root.join("x"), false, FolderKind::Run).unwrap();
            fs::write(folder.file("a"), "1").unwrap();
            // dropped without commit, as on an early return or a panic
        }
        assert_eq!(fs::read_dir(&root).unwrap().count(), 0);
        fs::remove_dir_all(root).unwrap();
    }

    /// A rename that fails as onto a mount point.
    fn busy(_: &Path, _: &Path) -> std::io::Result<()> {
        Err(std::io::Error::from_raw_os_error(16)) // EBUSY
    }

    #[test]
    fn a_failed_final_move_keeps_the_outputs_where_the_message_says() {
        // Regression: `commit` returned through `?` while it still owned the
        // temporary folder, so `Drop` deleted the outputs it said were kept.
        let root = scratch("busy");
        let folder = RunFolder::create(&root.join("out"), false, FolderKind::Run).unwrap();
        fs::write(folder.file("summary.json"), "{}").unwrap();
        let partial = folder.partial_dir().to_path_buf();
        let e = format!("{:#}", folder.commit_with(busy).unwrap_err());
        assert!(
            e.contains(&format!("complete in {}", partial.display())),
            "{e}"
        );
        assert!(partial.join("summary.json").is_file(), "{e}");
        // The same with --force over an earlier run folder.
        let old = root.join("old");
        earlier_run(&old);
        let folder = RunFolder::create(&old, true, FolderKind::Run).unwrap();
        fs::write(folder.file("summary.json"), "new").unwrap();
        let partial = folder.partial_dir().to_path_buf();
        let e = format!("{:#}", folder.commit_with(busy).unwrap_err());
        assert!(
            e.contains(&format!("complete in {}", partial.display())),
            "{e}"
        );
        assert_eq!(
            fs::read_to_string(partial.join("summary.json")).unwrap(),
            "new"
        );
        assert_eq!(fs::read_to_string(old.join("scene.ron")).unwrap(), "old");
        fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn a_target_taken_during_the_run_sends_the_outputs_beside_it() {
        let root = scratch("taken");
        let target = root.join("t");
        let folder = RunFolder::create(&target, false, FolderKind::Run).unwrap();
        fs::create_dir_all(&target).unwrap();
        fs::write(target.join("other.txt"), "someone else's").unwrap();
        let written = folder.commit().unwrap();
        assert_eq!(written, root.join("t-2"));
        assert_eq!(
            fs::read_to_string(target.join("other.txt")).unwrap(),
            "someone else's"
        );
        fs::remove_dir_all(root).unwrap();
    }

    #[test]
    fn symbolic_links_are_refused_before_the_run() {
        let root = scratch("link");
        std::os::unix::fs::symlink(root.join("nowhere"), root.join("dangling")).unwrap();
        let e = RunFolder::create(&root.join("dangling"), true, FolderKind::Run)
            .unwrap_err()
            .to_string();
        assert!(e.contains("symbolic link"), "{e}");
        fs::remove_dir_all(root).unwrap();
    }
}
