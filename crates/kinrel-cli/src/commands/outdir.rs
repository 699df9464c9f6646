//! The output folder of `kinrel run`: written beside the target under a temporary name, then
//! swapped in, so that an interrupted run never leaves a half-written folder; a folder kinrel
//! did not make is refused without `--force`.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

/// The marker file that says kinrel made a folder.
pub const MARKER: &str = ".kinrel-run";

/// A folder being written; [`OutDir::commit`] swaps it into place.
pub struct OutDir {
    /// The final folder.
    pub target: PathBuf,
    /// The folder being written.
    pub tmp: PathBuf,
}

impl OutDir {
    /// Prepares to write `target`: refuses an existing non-empty folder without the marker
    /// (unless `force`), and creates the temporary folder.
    pub fn create(target: &Path, force: bool) -> anyhow::Result<Self> {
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
        let parent = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
        std::fs::create_dir_all(parent).with_context(|| format!("cannot create {}", parent.display()))?;
        let name = target.file_name().map_or_else(|| "run".into(), |n| n.to_string_lossy().into_owned());
        let tmp = parent.join(format!(".{name}.partial-{}", std::process::id()));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).with_context(|| format!("cannot clear {}", tmp.display()))?;
        }
        std::fs::create_dir_all(&tmp).with_context(|| format!("cannot create {}", tmp.display()))?;
        std::fs::write(tmp.join(MARKER), "made by kinrel run; safe to replace\n")?;
        Ok(Self { target: target.to_owned(), tmp })
    }

    /// The path of a file in the folder being written.
    pub fn file(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// Swaps the written folder into place, removing the previous results.
    pub fn commit(self) -> anyhow::Result<PathBuf> {
        if self.target.exists() {
            let old = self.tmp.with_extension("old");
            std::fs::rename(&self.target, &old)
                .with_context(|| format!("cannot move the previous {} aside", self.target.display()))?;
            std::fs::rename(&self.tmp, &self.target)
                .with_context(|| format!("cannot move the results to {}", self.target.display()))?;
            std::fs::remove_dir_all(&old).with_context(|| format!("cannot remove {}", old.display()))?;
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
