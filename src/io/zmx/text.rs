//! The bytes of a `.zmx` (or AGF) file as text: UTF-16 with its byte-order
//! mark, UTF-8, or the Windows-1252 text older files use.

use std::path::Path;

use crate::io::error::FileError;

/// Decodes the bytes of a `.zmx` (or AGF) file to text: UTF-16 (LE or BE)
/// with its byte-order mark, else UTF-8 (with or without one), else the
/// Windows-1252 ("ANSI") text that older Zemax versions and many vendors'
/// files use (a name such as "Ø18 mm" in Latin-1). The flag is true for
/// that last fallback. Bytes with NULs or other control characters are not
/// text and are refused.
pub fn decode_text(bytes: &[u8], path: &Path) -> Result<(String, bool), FileError> {
    let utf16 = |pairs: &mut dyn Iterator<Item = u16>| {
        char::decode_utf16(pairs)
            .collect::<Result<String, _>>()
            .map_err(|_| FileError::invalid(path, "invalid UTF-16 text"))
    };
    let text = match bytes {
        [0xFF, 0xFE, rest @ ..] => utf16(&mut rest.chunks_exact(2).map(|c| u16::from_le_bytes([c[0], c[1]])))?,
        [0xFE, 0xFF, rest @ ..] => utf16(&mut rest.chunks_exact(2).map(|c| u16::from_be_bytes([c[0], c[1]])))?,
        [0xEF, 0xBB, 0xBF, rest @ ..] => {
            String::from_utf8(rest.to_vec()).map_err(|_| FileError::invalid(path, "invalid UTF-8 text"))?
        }
        _ => match String::from_utf8(bytes.to_vec()) {
            Ok(text) => text,
            Err(_) => {
                let text: String = bytes.iter().map(|&b| windows_1252(b)).collect();
                refuse_binary(&text, path)?;
                return Ok((crate::io::bounded::normalize_text(text), true));
            }
        },
    };
    refuse_binary(&text, path)?;
    Ok((crate::io::bounded::normalize_text(text), false))
}

/// Refuses text with control characters other than tab, CR, LF and form
/// feed: such bytes are a binary file, not a lens.
fn refuse_binary(text: &str, path: &Path) -> Result<(), FileError> {
    match text
        .char_indices()
        .find(|(_, c)| c.is_control() && !matches!(c, '\t' | '\n' | '\r' | '\x0c'))
    {
        Some((at, c)) => Err(FileError::parse(
            path,
            text[..at].lines().count().max(1),
            format!("not a text file (control character U+{:04X})", u32::from(c)),
        )),
        None => Ok(()),
    }
}

/// One Windows-1252 byte as a char (0x80..0x9F are its typographic
/// characters; the five unassigned bytes map to U+FFFD).
fn windows_1252(b: u8) -> char {
    const HIGH: [char; 32] = [
        '€', '\u{FFFD}', '‚', 'ƒ', '„', '…', '†', '‡', 'ˆ', '‰', 'Š', '‹', 'Œ', '\u{FFFD}', 'Ž', '\u{FFFD}',
        '\u{FFFD}', '‘', '’', '“', '”', '•', '–', '—', '˜', '™', 'š', '›', 'œ', '\u{FFFD}', 'ž', 'Ÿ',
    ];
    match b {
        0x80..=0x9F => HIGH[usize::from(b - 0x80)],
        _ => char::from(b),
    }
}
