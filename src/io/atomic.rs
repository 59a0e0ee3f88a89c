//! Writing a file so that it is either the old one or the whole new one:
//! never half written, never empty, never through a planted link.
//!
//! The bytes go to a temporary file beside the target, created
//! exclusively (`O_CREAT | O_EXCL`: a symbolic link planted at that name
//! is not followed), given the target's permissions, synced, renamed over
//! the target, and the folder synced so the rename itself survives a
//! power cut. On any failure the temporary file is removed and the target
//! is as it was. A target without any write permission (the user
//! protected it) is refused, not replaced, and temporaries of this naming
//! left by a process that no longer runs (a killed write) are removed.

use std::fs::{File, OpenOptions};
use std::io::Write;
use std::path::{Path, PathBuf};

use super::error::FileError;

/// How many temporary names are tried before giving up.
const TEMP_NAME_TRIES: u32 = 64;

/// Writes `bytes` to `path` atomically.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let io = |source| FileError::Io {
        path: path.to_owned(),
        source,
    };
    refuse_read_only(path)?;
    remove_stale_temps(path);
    let (mut file, temp) = create_temp(path).map_err(io)?;
    let result = (|| {
        file.write_all(bytes)?;
        keep_permissions(path, &file)?;
        file.sync_all()?;
        drop(file);
        std::fs::rename(&temp, path)?;
        sync_folder(path)
    })();
    if result.is_err() {
        // Ours alone: it was created exclusively above.
        std::fs::remove_file(&temp).ok();
    }
    result.map_err(io)
}

/// Refuses a `path` that exists without any write permission (mode 0444:
/// the user protected it; it is not replaced, whoever writes).
pub(super) fn refuse_read_only(path: &Path) -> Result<(), FileError> {
    if std::fs::metadata(path).is_ok_and(|m| m.permissions().readonly()) {
        return Err(FileError::refused(
            path,
            "the file is read-only; it is not replaced (make it writable, or write to another file)",
        ));
    }
    Ok(())
}

/// The folder `path` lies in ("." for a bare name).
pub(super) fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The temporary name of `path` for process `pid`, attempt `attempt`:
/// `.NAME.PID-ATTEMPT.tmp` beside it.
fn temp_name(path: &Path, pid: u32, attempt: u32) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "file".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{pid}-{attempt}.tmp"))
}

/// Removes `path`'s temporaries (see [`temp_name`]) whose process no
/// longer runs: a write killed between create and rename leaves one.
/// Linux only (a process runs while /proc/PID exists); best effort.
fn remove_stale_temps(path: &Path) {
    #[cfg(target_os = "linux")]
    {
        let Some(name) = path.file_name().map(|n| n.to_string_lossy().into_owned()) else {
            return;
        };
        let Ok(entries) = std::fs::read_dir(folder_of(path)) else {
            return;
        };
        let prefix = format!(".{name}.");
        for entry in entries.flatten() {
            let file = entry.file_name().to_string_lossy().into_owned();
            let Some(pid) = file
                .strip_prefix(&prefix)
                .and_then(|rest| rest.strip_suffix(".tmp"))
                .and_then(|rest| rest.split_once('-'))
                .filter(|(_, attempt)| attempt.parse::<u32>().is_ok())
                .and_then(|(pid, _)| pid.parse::<u32>().ok())
            else {
                continue;
            };
            if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
                // Another writer's file may vanish meanwhile: nothing to do then.
                std::fs::remove_file(entry.path()).ok();
            }
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = path;
}

/// A new, exclusively created temporary file beside `path`.
pub(super) fn create_temp(path: &Path) -> std::io::Result<(File, PathBuf)> {
    let mut last = None;
    for attempt in 0..TEMP_NAME_TRIES {
        let temp = temp_name(path, std::process::id(), attempt);
        match OpenOptions::new().write(true).create_new(true).open(&temp) {
            Ok(file) => return Ok((file, temp)),
            Err(e) if e.kind() == std::io::ErrorKind::AlreadyExists => last = Some(e),
            Err(e) => return Err(e),
        }
    }
    Err(last.unwrap_or_else(|| std::io::Error::other("no free temporary name")))
}

/// Gives the new file the permissions of the one it replaces (a new
/// file keeps the defaults).
fn keep_permissions(path: &Path, file: &File) -> std::io::Result<()> {
    match std::fs::metadata(path) {
        Ok(old) => file.set_permissions(old.permissions()),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(()),
        Err(e) => Err(e),
    }
}

/// Syncs the folder holding `path`, so the rename is on disk.
fn sync_folder(path: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        File::open(folder_of(path))?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(tag: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lensbench-atomic-{tag}-{}", std::process::id()));
        std::fs::remove_dir_all(&dir).ok();
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    fn leftovers(dir: &Path) -> Vec<String> {
        std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .filter(|n| n.ends_with(".tmp"))
            .collect()
    }

    #[test]
    fn replaces_the_whole_file_and_keeps_its_permissions() {
        let dir = folder("replace");
        let target = dir.join("lens.ron");
        write_atomically(&target, b"old").unwrap();
        #[cfg(unix)]
        {
            use std::os::unix::fs::PermissionsExt;
            std::fs::set_permissions(&target, std::fs::Permissions::from_mode(0o640)).unwrap();
            write_atomically(&target, b"new").unwrap();
            let mode = std::fs::metadata(&target).unwrap().permissions().mode() & 0o777;
            assert_eq!(mode, 0o640);
        }
        assert_eq!(std::fs::read(&target).unwrap(), b"new");
        assert!(leftovers(&dir).is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[cfg(unix)]
    #[test]
    fn a_link_planted_at_the_temporary_name_is_not_followed() {
        let dir = folder("planted");
        let target = dir.join("lens.ron");
        let victim = dir.join("victim.txt");
        std::fs::write(&victim, b"precious").unwrap();
        let planted = dir.join(format!(".lens.ron.{}-0.tmp", std::process::id()));
        std::os::unix::fs::symlink(&victim, &planted).unwrap();
        write_atomically(&target, b"lens").unwrap();
        assert_eq!(std::fs::read(&victim).unwrap(), b"precious");
        assert_eq!(std::fs::read(&target).unwrap(), b"lens");
        assert!(std::fs::symlink_metadata(&planted).unwrap().file_type().is_symlink());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_failed_write_leaves_the_old_file_and_no_temporary() {
        let dir = folder("fail");
        let target = dir.join("lens.ron");
        write_atomically(&target, b"old").unwrap();
        // A folder where the file should be: the rename fails.
        let blocked = dir.join("blocked");
        std::fs::create_dir_all(blocked.join("inside")).unwrap();
        assert!(write_atomically(&blocked, b"new").is_err());
        assert!(blocked.is_dir());
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        assert!(leftovers(&dir).is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_read_only_target_is_refused_and_kept() {
        let dir = folder("readonly");
        let target = dir.join("frame.png");
        std::fs::write(&target, b"old").unwrap();
        let mut perms = std::fs::metadata(&target).unwrap().permissions();
        perms.set_readonly(true);
        std::fs::set_permissions(&target, perms).unwrap();
        let err = write_atomically(&target, b"new").unwrap_err().to_string();
        assert!(err.contains("read-only") && err.contains("frame.png"), "{err}");
        assert_eq!(std::fs::read(&target).unwrap(), b"old");
        assert!(leftovers(&dir).is_empty());
        std::fs::remove_dir_all(&dir).ok();
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn a_killed_writers_temporary_is_cleaned_up_and_a_live_ones_kept() {
        let dir = folder("stale");
        let target = dir.join("lens.ron");
        // No process has this id (above the kernel's pid_max).
        let dead = temp_name(&target, 4_000_000_000, 0);
        let live = temp_name(&target, 1, 0);
        let unrelated = dir.join(".lens.ron.notes.tmp");
        for f in [&dead, &live, &unrelated] {
            std::fs::write(f, b"half").unwrap();
        }
        write_atomically(&target, b"lens").unwrap();
        assert!(!dead.exists(), "the dead writer's temporary is removed");
        assert!(live.exists() && unrelated.exists(), "others' files are left alone");
        std::fs::remove_dir_all(&dir).ok();
    }
}
