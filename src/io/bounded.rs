//! Opening an input (a lens, a scene, a render part, a merit, a tolerance
//! set, a glass catalog): a regular file (a FIFO would block forever, a
//! device such as /dev/zero never end; both are refused unopened), of
//! bounded size (read through a limit, so a file that grows meanwhile
//! cannot exceed it), refused with a message naming it otherwise.

use std::path::Path;

use super::error::FileError;

/// The bytes of `path`, a regular file of at most `max_bytes`; `what`
/// names the kind of file in messages ("a merit file").
pub fn read_bounded(path: &Path, what: &str, max_bytes: u64) -> Result<Vec<u8>, FileError> {
    let io = |source| FileError::Io {
        path: path.to_owned(),
        source,
    };
    let meta = regular_file(path, what)?;
    let too_big = |len: u64| {
        FileError::refused(
            path,
            format!(
                "the file is {} MiB; {what} may be at most {} MiB",
                len >> 20,
                max_bytes >> 20
            ),
        )
    };
    if meta.len() > max_bytes {
        return Err(too_big(meta.len()));
    }
    let file = std::fs::File::open(path).map_err(io)?;
    let mut bytes = Vec::with_capacity(meta.len() as usize);
    std::io::Read::read_to_end(&mut std::io::Read::take(file, max_bytes + 1), &mut bytes).map_err(io)?;
    if bytes.len() as u64 > max_bytes {
        return Err(too_big(bytes.len() as u64));
    }
    Ok(bytes)
}

/// `path`'s metadata when it is a regular file (links followed), else
/// refused naming `what` it was to be read as.
pub fn regular_file(path: &Path, what: &str) -> Result<std::fs::Metadata, FileError> {
    let meta = std::fs::metadata(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        source,
    })?;
    if !meta.is_file() {
        return Err(FileError::refused(
            path,
            format!("only a regular file is read as {what}"),
        ));
    }
    Ok(meta)
}

/// [`read_bounded`] as UTF-8 text.
pub fn read_bounded_text(path: &Path, what: &str, max_bytes: u64) -> Result<String, FileError> {
    String::from_utf8(read_bounded(path, what, max_bytes)?).map_err(|_| FileError::invalid(path, "not UTF-8 text"))
}
