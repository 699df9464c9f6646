//! The output folder of `kinrel run`: written beside the target under a unique temporary name,
//! then swapped in, so that an interrupted run never leaves a half-written folder; a folder
//! kinrel did not make is refused without `--force`.
//!
//! The swap is crash-safe. On Linux the written folder and the previous results are exchanged
//! in one atomic `renameat2(RENAME_EXCHANGE)`: at every moment `target` is a complete folder
//! (the old or the new results). Where the exchange is not available (another system, or a file
//! system without it) the previous results are first renamed to a unique `.<name>.old-<id>` and
//! the new folder renamed into place; a kill between the two renames leaves the previous results
//! complete under that name, and the next run (or any later [`OutDir::create`]) puts them back
//! before it starts. Every run also removes the `.<name>.partial-<id>` and `.<name>.old-<id>`
//! leftovers of interrupted runs (those of processes that no longer run).
//!
//! For the tests that kill the process at exact points of the swap, the hidden environment
//! variable `KINREL_ABORT_AT` aborts it at a named step (`before-swap`, `after-first-rename`,
//! `after-swap`, `during-remove`), and `KINREL_NO_EXCHANGE=1` takes the two-rename path.

use std::path::{Path, PathBuf};
use std::time::{SystemTime, UNIX_EPOCH};

use anyhow::{Context, bail};

/// The marker file that says kinrel made a folder.
pub const MARKER: &str = ".kinrel-run";

/// A folder being written; [`OutDir::commit`] swaps it into place.
pub struct OutDir {
    /// The final folder.
    pub target: PathBuf,
    /// The folder being written.
    pub tmp: PathBuf,
    /// The unique suffix of this run's temporary names (`<pid>-<nanoseconds>`).
    id: String,
}

/// Aborts the process at `step` when `KINREL_ABORT_AT` names it (a test hook: a kill at an exact
/// point of the swap).
fn abort_at(step: &str) {
    if std::env::var_os("KINREL_ABORT_AT").is_some_and(|v| v == step) {
        std::process::abort();
    }
}

/// The parent folder and file name of `target`.
fn split(target: &Path) -> (PathBuf, String) {
    let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new(".")).to_owned();
    let name = target.file_name().map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
    (parent, name)
}

/// Whether the process `pid` may still be writing its folder: this process, or (on Linux) a
/// process that still runs. Elsewhere a leftover of another process is taken as abandoned.
fn running(pid: u32) -> bool {
    pid == std::process::id() || (cfg!(target_os = "linux") && Path::new(&format!("/proc/{pid}")).exists())
}

/// The leftovers of interrupted runs beside `target`: `(path, kind, pid)` for each
/// `.<name>.partial-<pid>-<ns>` and `.<name>.old-<pid>-<ns>` folder, and the names earlier
/// versions used (`.<name>.partial-<pid>`, and `.<name>.partial-<pid>.old`, whose content may be
/// half removed: both are taken as partial, to remove, never to restore).
fn leftovers(parent: &Path, name: &str) -> Vec<(PathBuf, &'static str, u32)> {
    let Ok(entries) = std::fs::read_dir(parent) else { return Vec::new() };
    let digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    let mut out = Vec::new();
    for e in entries.flatten() {
        if !e.path().is_dir() {
            continue;
        }
        let file = e.file_name().to_string_lossy().into_owned();
        for kind in ["partial", "old"] {
            let Some(rest) = file.strip_prefix(&format!(".{name}.{kind}-")) else { continue };
            let rest = if kind == "partial" { rest.strip_suffix(".old").unwrap_or(rest) } else { rest };
            let (pid, ns) = rest.split_once('-').unwrap_or((rest, "0"));
            if digits(pid)
                && digits(ns)
                && let Ok(pid) = pid.parse::<u32>()
            {
                out.push((e.path(), kind, pid));
            }
        }
    }
    out.sort();
    out
}

/// Puts back the previous results of a run interrupted between its two renames (the target is
/// missing and a complete `.old-` folder is there), and removes every other leftover of runs
/// that no longer run.
fn recover(target: &Path) -> anyhow::Result<()> {
    let (parent, name) = split(target);
    let mut found = leftovers(&parent, &name);
    found.retain(|(_, _, pid)| !running(*pid));
    if !target.exists()
        && let Some(i) = found.iter().rposition(|(_, kind, _)| *kind == "old")
    {
        let (old, _, _) = found.remove(i);
        std::fs::rename(&old, target).with_context(|| {
            format!("cannot restore the previous results {} to {}", old.display(), target.display())
        })?;
        eprintln!(
            "note: restored the previous results of {} from an interrupted run ({})",
            target.display(),
            old.display()
        );
    }
    for (path, _, _) in found {
        std::fs::remove_dir_all(&path).with_context(|| {
            format!("cannot remove {}, left by an interrupted run: remove it by hand", path.display())
        })?;
    }
    Ok(())
}

/// Exchanges the folders `a` and `b` atomically; `Ok(false)` where the system or the file system
/// cannot.
#[cfg(target_os = "linux")]
fn exchange(a: &Path, b: &Path) -> std::io::Result<bool> {
    use rustix::fs::{CWD, RenameFlags, renameat_with};
    if std::env::var_os("KINREL_NO_EXCHANGE").is_some() {
        return Ok(false);
    }
    match renameat_with(CWD, a, CWD, b, RenameFlags::EXCHANGE) {
        Ok(()) => Ok(true),
        Err(e) if e == rustix::io::Errno::INVAL || e == rustix::io::Errno::NOSYS => Ok(false),
        Err(e) => Err(e.into()),
    }
}

/// Exchanges the folders `a` and `b` atomically; `Ok(false)` where the system or the file system
/// cannot.
#[cfg(not(target_os = "linux"))]
fn exchange(_a: &Path, _b: &Path) -> std::io::Result<bool> {
    Ok(false)
}

impl OutDir {
    /// Prepares to write `target`: restores or removes what interrupted runs left, refuses an
    /// existing non-empty folder without the marker (unless `force`), and creates the temporary
    /// folder.
    pub fn create(target: &Path, force: bool) -> anyhow::Result<Self> {
        let (parent, name) = split(target);
        if parent.is_dir() {
            recover(target)?;
        }
        if target.exists() {
            if !target.is_dir() {
                bail!("{} exists and is not a folder: choose another -o", target.display());
            }
            let empty = std::fs::read_dir(target)
                .with_context(|| format!("cannot read {}", target.display()))?
                .next()
                .is_none();
            if !empty && !target.join(MARKER).exists() && !force {
                bail!(
                    "{} exists and was not made by kinrel: choose another -o, or pass --force to replace it",
                    target.display()
                );
            }
        }
        std::fs::create_dir_all(&parent).with_context(|| format!("cannot create {}", parent.display()))?;
        let nanos = SystemTime::now().duration_since(UNIX_EPOCH).map_or(0, |d| d.as_nanos());
        let id = format!("{}-{nanos}", std::process::id());
        let tmp = parent.join(format!(".{name}.partial-{id}"));
        std::fs::create_dir(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        std::fs::write(tmp.join(MARKER), "made by kinrel run; safe to replace\n")
            .with_context(|| format!("cannot write in {}", tmp.display()))?;
        Ok(Self { target: target.to_owned(), tmp, id })
    }

    /// The path of a file in the folder being written.
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// Swaps the written folder into place, removing the previous results.
    pub fn commit(self) -> anyhow::Result<PathBuf> {
        abort_at("before-swap");
        if self.target.exists() {
            let moved = || format!("cannot move the results to {}", self.target.display());
            if exchange(&self.tmp, &self.target).with_context(moved)? {
                // `tmp` now holds the previous results: the target was complete throughout.
                abort_at("after-swap");
            } else {
                let (parent, name) = split(&self.target);
                let old = parent.join(format!(".{name}.old-{}", self.id));
                std::fs::rename(&self.target, &old)
                    .with_context(|| format!("cannot move the previous {} aside", self.target.display()))?;
                abort_at("after-first-rename");
                if let Err(e) = std::fs::rename(&self.tmp, &self.target) {
                    // Put the previous results back before reporting.
                    let _ = std::fs::rename(&old, &self.target);
                    return Err(e).with_context(moved);
                }
                abort_at("after-swap");
                std::fs::rename(&old, &self.tmp).with_context(|| format!("cannot rename {}", old.display()))?;
            }
            // A kill while the previous results are removed leaves a `.partial-` folder that
            // the next run removes.
            if std::env::var_os("KINREL_ABORT_AT").is_some_and(|v| v == "during-remove") {
                // Part of the folder gone (its marker first), then the kill.
                let _ = std::fs::remove_file(self.tmp.join(MARKER));
                abort_at("during-remove");
            }
            std::fs::remove_dir_all(&self.tmp).with_context(|| format!("cannot remove {}", self.tmp.display()))?;
        } else {
            std::fs::rename(&self.tmp, &self.target)
                .with_context(|| format!("cannot move the results to {}", self.target.display()))?;
        }
        Ok(self.target.clone())
    }
}

impl Drop for OutDir {
    fn drop(&mut self) {
        // On an error the partial folder is removed; after commit it no longer exists.
        if self.tmp.exists() {
            let _ = std::fs::remove_dir_all(&self.tmp);
        }
    }
}
