//! Checking a command's outputs against its inputs before any work starts:
//! an output that is also an input (the same path, or the same file under
//! another name: a link, `./x`, `../d/x`) would be destroyed by the write,
//! and an output that cannot be written would be found out only after the
//! work (a render of hours). Both are refused with a message naming the
//! file, as `cp` refuses to copy a file onto itself or over a read-only
//! target.

use std::path::{Path, PathBuf};

use super::atomic::{create_temp, folder_of, refuse_read_only};
use super::error::FileError;

/// Refuses, before anything runs:
/// - an output that names one of `inputs` (equal canonical paths, or on
///   Unix the same device and inode);
/// - two outputs that name the same file;
/// - an output that is a folder, or an existing file without any write
///   permission (mode 0444: the user protected it; it is not replaced,
///   whoever runs the command);
/// - an output whose folder does not exist or cannot be written (probed by
///   creating and removing a temporary file there).
///
/// Inputs that do not exist are ignored (shipped lens ids, defaults).
pub fn check_outputs(inputs: &[&Path], outputs: &[&Path]) -> Result<(), FileError> {
    for (k, out) in outputs.iter().enumerate() {
        if let Some(input) = inputs.iter().find(|i| same_file(i, out)) {
            return Err(FileError::refused(
                out,
                format!(
                    "it is also an input ({}): writing it would destroy it; write to another file",
                    input.display()
                ),
            ));
        }
        if let Some(other) = outputs[..k].iter().find(|o| same_path(o, out)) {
            return Err(FileError::refused(
                out,
                format!(
                    "it is written twice (also as {}); give each output its own file",
                    other.display()
                ),
            ));
        }
        writable(out)?;
    }
    Ok(())
}

/// Refuses a folder that files will be written into (tolerancing's kept
/// copies) unless it exists, is a folder and takes a new file.
pub fn check_output_folder(folder: &Path) -> Result<(), FileError> {
    let meta = std::fs::metadata(folder).map_err(|source| FileError::Io {
        path: folder.to_owned(),
        source,
    })?;
    if !meta.is_dir() {
        return Err(FileError::refused(folder, "it is not a folder"));
    }
    probe_folder(folder, folder)
}

/// Whether `a` and `b` are one existing file.
fn same_file(a: &Path, b: &Path) -> bool {
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if let (Ok(ma), Ok(mb)) = (std::fs::metadata(a), std::fs::metadata(b))
            && ma.dev() == mb.dev()
            && ma.ino() == mb.ino()
        {
            return true;
        }
    }
    a.exists() && b.exists() && same_path(a, b)
}

/// Whether `a` and `b` name the same place, existing or not: equal once
/// their folders are canonical.
fn same_path(a: &Path, b: &Path) -> bool {
    a == b || matches!((canonical(a), canonical(b)), (Some(x), Some(y)) if x == y)
}

/// `path` with its folder made canonical (the file itself may not exist).
fn canonical(path: &Path) -> Option<PathBuf> {
    if let Ok(p) = path.canonicalize() {
        return Some(p);
    }
    let folder = folder_of(path).canonicalize().ok()?;
    Some(folder.join(path.file_name()?))
}

/// Refuses an output that cannot be written (see [`check_outputs`]).
fn writable(out: &Path) -> Result<(), FileError> {
    if std::fs::metadata(out).is_ok_and(|m| m.is_dir()) {
        return Err(FileError::refused(out, "it is a folder, not a file"));
    }
    refuse_read_only(out)?;
    let folder = folder_of(out);
    match std::fs::metadata(folder) {
        Ok(meta) if meta.is_dir() => probe_folder(folder, out),
        Ok(_) => Err(FileError::refused(out, format!("{} is not a folder", folder.display()))),
        Err(_) => Err(FileError::refused(
            out,
            format!("its folder {} does not exist", folder.display()),
        )),
    }
}

/// Creates and removes a temporary file in `folder`, as the write itself
/// will ([`super::atomic::create_temp`]): the only check that holds for
/// every user, file system and mount option.
fn probe_folder(folder: &Path, named: &Path) -> Result<(), FileError> {
    match create_temp(&folder.join(".lensbench-probe")) {
        Ok((file, probe)) => {
            drop(file);
            std::fs::remove_file(&probe).ok();
            Ok(())
        }
        Err(e) => Err(FileError::refused(
            named,
            format!("nothing can be written in {} ({e})", folder.display()),
        )),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn temp_dir(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("lensbench-outputs-{name}-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn an_output_that_is_an_input_is_refused_under_any_name() {
        let dir = temp_dir("same");
        let input = dir.join("lens.zmx");
        std::fs::write(&input, "x").unwrap();
        let err = check_outputs(&[&input], &[&input]).unwrap_err().to_string();
        assert!(err.contains("also an input"), "{err}");
        // Another spelling of it, and a hard link to it.
        let dotted = dir.join(".").join("lens.zmx");
        assert!(check_outputs(&[&input], &[&dotted]).is_err());
        let link = dir.join("link.zmx");
        std::fs::hard_link(&input, &link).unwrap();
        assert!(
            check_outputs(&[&input], &[&link]).is_err(),
            "a hard link is the same file"
        );
        // Another file is fine, and so is an input that does not exist.
        let other = dir.join("other.ron");
        check_outputs(&[&input, Path::new("dgauss-50mm")], &[&other]).unwrap();
        assert_eq!(std::fs::read_to_string(&input).unwrap(), "x", "nothing was touched");
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn read_only_targets_missing_folders_and_folders_are_refused() {
        let dir = temp_dir("perm");
        let target = dir.join("frame.exr");
        std::fs::write(&target, "old").unwrap();
        let mut perms = std::fs::metadata(&target).unwrap().permissions();
        perms.set_readonly(true);
        std::fs::set_permissions(&target, perms).unwrap();
        let err = check_outputs(&[], &[&target]).unwrap_err().to_string();
        assert!(err.contains("read-only"), "{err}");
        let missing = dir.join("no-such-folder").join("frame.png");
        let err = check_outputs(&[], &[&missing]).unwrap_err().to_string();
        assert!(
            err.contains("does not exist") && err.contains("no-such-folder"),
            "{err}"
        );
        let err = check_outputs(&[], &[&dir]).unwrap_err().to_string();
        assert!(err.contains("is a folder"), "{err}");
        let twice = dir.join("a.png");
        let err = check_outputs(&[], &[&twice, &dir.join(".").join("a.png")])
            .unwrap_err()
            .to_string();
        assert!(err.contains("written twice"), "{err}");
        check_output_folder(&dir).unwrap();
        assert!(check_output_folder(&target).is_err());
        assert!(
            std::fs::read_dir(&dir)
                .unwrap()
                .all(|e| !e.unwrap().file_name().to_string_lossy().contains("probe")),
            "the probe is gone"
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
