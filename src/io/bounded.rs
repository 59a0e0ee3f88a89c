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

/// [`read_bounded`] as UTF-8 text, [`normalize_text`]ed.
pub fn read_bounded_text(path: &Path, what: &str, max_bytes: u64) -> Result<String, FileError> {
    String::from_utf8(read_bounded(path, what, max_bytes)?)
        .map(normalize_text)
        .map_err(|_| FileError::invalid(path, "not UTF-8 text"))
}

/// Text as every reader expects it, so errors name the right line and
/// cause: without a leading byte-order mark (an editor's, not the
/// content), and with old Mac line endings (CR alone) as line feeds
/// (otherwise the whole file is line 1).
#[must_use]
pub fn normalize_text(text: String) -> String {
    let text = match text.strip_prefix('\u{feff}') {
        Some(rest) => rest.to_owned(),
        None => text,
    };
    if text.contains('\r') && !text.contains('\n') {
        text.replace('\r', "\n")
    } else {
        text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_byte_order_mark_and_cr_line_endings_read_as_plain_lines() {
        assert_eq!(normalize_text("\u{feff}(a)\n".into()), "(a)\n");
        assert_eq!(normalize_text("a\rb\r".into()), "a\nb\n");
        // CRLF stays: every reader splits it as lines already.
        assert_eq!(normalize_text("a\r\nb".into()), "a\r\nb");
    }

    #[test]
    fn a_ron_lens_with_a_bom_or_cr_lines_loads_and_errors_name_the_line() {
        let dir = std::env::temp_dir().join(format!("lensbench-bom-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let text = crate::io::lens_text_for(&crate::io::library::default_lens(), Path::new("x.ron")).unwrap();
        for (name, variant) in [
            ("bom.ron", format!("\u{feff}{text}")),
            ("cr.ron", text.replace('\n', "\r")),
        ] {
            let path = dir.join(name);
            std::fs::write(&path, variant).unwrap();
            crate::io::load_lens(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
        }
        // A mistake on line 3 of a CR-only file is reported on line 3.
        let broken: String = text
            .lines()
            .enumerate()
            .map(|(k, l)| {
                if k == 2 {
                    "    oops\r".to_owned()
                } else {
                    format!("{l}\r")
                }
            })
            .collect();
        let path = dir.join("broken.ron");
        std::fs::write(&path, broken).unwrap();
        let err = crate::io::load_lens(&path).unwrap_err().to_string();
        assert!(err.contains("broken.ron:3"), "{err}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
