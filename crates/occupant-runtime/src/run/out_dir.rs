//! The output folder a run owns: a lock while it runs (a second run into the same
//! folder is refused), the previous results removed before the new run writes
//! anything (a reader never sees an old summary beside a new history), and files
//! written atomically (a temporary file renamed into place), so `summary.json` is
//! always either the last complete one or absent.

use std::io::Write;
use std::path::{Path, PathBuf};

/// The files a run writes, removed before it starts.
const OUTPUTS: [&str; 3] = ["history.csv", "summary.json", "history_filtered.csv"];
const LOCK: &str = ".occupant.lock";

/// A claimed output folder; the lock is released when it is dropped.
pub struct OutputDir {
    dir: PathBuf,
}

/// Whether process `pid` is alive (Linux: its /proc entry exists).
fn alive(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

impl OutputDir {
    /// Create `dir` if needed, take its lock (a stale lock of a process that no longer
    /// runs is taken over) and remove the previous results.
    pub fn claim(dir: &Path) -> Result<OutputDir, String> {
        std::fs::create_dir_all(dir)
            .map_err(|e| format!("{}: cannot create: {e}", dir.display()))?;
        let lock = dir.join(LOCK);
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&lock)
            {
                Ok(mut f) => {
                    let _ = writeln!(f, "{}", std::process::id());
                    let claimed = OutputDir {
                        dir: dir.to_path_buf(),
                    };
                    claimed.clear()?;
                    return Ok(claimed);
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&lock).unwrap_or_default();
                    match holder.trim().parse::<u32>() {
                        Ok(pid) if alive(pid) && pid != std::process::id() => {
                            return Err(format!(
                                "{}: another run (process {pid}) is writing here; wait for it, \
                                 or choose another --out",
                                dir.display()
                            ));
                        }
                        // Stale (its process is gone) or unreadable: take it over.
                        _ => {
                            let _ = std::fs::remove_file(&lock);
                        }
                    }
                }
                Err(e) => return Err(format!("{}: cannot lock: {e}", lock.display())),
            }
        }
        Err(format!("{}: cannot take the lock", lock.display()))
    }

    /// The folder.
    pub fn path(&self) -> &Path {
        &self.dir
    }

    fn clear(&self) -> Result<(), String> {
        for name in OUTPUTS {
            let p = self.dir.join(name);
            match std::fs::remove_file(&p) {
                Ok(()) => {}
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => {
                    return Err(format!(
                        "{}: cannot remove the previous result: {e}",
                        p.display()
                    ));
                }
            }
        }
        // A report of the previous results (`occupant report`) goes with them.
        let report = self.dir.join(crate::report::REPORT_DIR);
        crate::report::clear_report(&report).map_err(|e| {
            format!(
                "{}: cannot remove the previous report: {e}",
                report.display()
            )
        })
    }

    /// Write `name` atomically: a temporary file in the folder, synced, renamed.
    pub fn write_atomic(&self, name: &str, text: impl AsRef<[u8]>) -> Result<(), String> {
        let path = self.dir.join(name);
        let tmp = self.dir.join(format!(".{name}.tmp"));
        let write = || -> std::io::Result<()> {
            let mut f = std::fs::File::create(&tmp)?;
            f.write_all(text.as_ref())?;
            f.sync_all()?;
            std::fs::rename(&tmp, &path)
        };
        write().map_err(|e| {
            let _ = std::fs::remove_file(&tmp);
            format!("{}: {e}", path.display())
        })
    }
}

impl Drop for OutputDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(self.dir.join(LOCK));
    }
}
