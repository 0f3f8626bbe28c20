//! A run's lock file (`runs/<key>/running.lock`): two processes never run one run at once;
//! a lock left by a killed process of this machine is taken over.

use std::path::{Path, PathBuf};

use anyhow::Context as _;

use super::LOCK;

/// This machine's name (for run locks), or `unknown`.
fn host_name() -> String {
    std::fs::read_to_string("/proc/sys/kernel/hostname")
        .or_else(|_| std::fs::read_to_string("/etc/hostname"))
        .map(|h| h.trim().to_string())
        .ok()
        .filter(|h| !h.is_empty())
        .unwrap_or_else(|| "unknown".into())
}

/// A process of this machine is alive (Linux: /proc/PID; elsewhere every holder counts as
/// alive, so a stale lock is removed by hand).
fn alive(pid: u32) -> bool {
    if cfg!(target_os = "linux") {
        Path::new("/proc").join(pid.to_string()).exists()
    } else {
        true
    }
}

/// A run's lock, removed when dropped: two processes (two sweeps into one folder, shards
/// sharing it) never run the same run at once. A lock left by a killed process of this
/// machine is taken over.
pub(super) struct RunLock(PathBuf);

impl RunLock {
    /// Ok(Ok(lock)): the run is ours; Ok(Err(holder)): a live process has it.
    pub(super) fn claim(dir: &Path) -> anyhow::Result<Result<RunLock, String>> {
        let path = dir.join(LOCK);
        let me = format!("{} pid {}", host_name(), std::process::id());
        for _ in 0..2 {
            match std::fs::OpenOptions::new()
                .write(true)
                .create_new(true)
                .open(&path)
            {
                Ok(mut f) => {
                    use std::io::Write as _;
                    writeln!(f, "{me}")
                        .with_context(|| format!("cannot write {}", path.display()))?;
                    return Ok(Ok(RunLock(path)));
                }
                Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => {
                    let holder = std::fs::read_to_string(&path).unwrap_or_default();
                    let holder = holder.trim().to_string();
                    let stale = holder
                        .rsplit_once(" pid ")
                        .filter(|(h, _)| *h == host_name())
                        .and_then(|(_, p)| p.parse::<u32>().ok())
                        .is_some_and(|p| !alive(p));
                    if !stale {
                        return Ok(Err(holder));
                    }
                    std::fs::remove_file(&path)
                        .with_context(|| format!("cannot remove {}", path.display()))?;
                }
                Err(e) => {
                    return Err(e).with_context(|| format!("cannot create {}", path.display()))
                }
            }
        }
        Ok(Err(format!("{} (lock taken over twice)", path.display())))
    }
}

impl Drop for RunLock {
    fn drop(&mut self) {
        let _ = std::fs::remove_file(&self.0);
    }
}
