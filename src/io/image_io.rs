//! Frames out (PNG, EXR) and textures in (PNG, JPEG, EXR).
//!
//! Frames are written atomically: to a temporary file beside the target,
//! then renamed over it, so a failed write (a full disk, a missing folder)
//! leaves no partial file and the old one, if any, untouched.

use std::io::Write;
use std::path::{Path, PathBuf};

use super::error::FileError;
use crate::render::film::{LinearImage, srgb_encode, tone_map};
use crate::render::texture::ImageTexture;

/// The frame formats.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FrameFormat {
    /// 8-bit sRGB with the display tone curve.
    Png,
    /// 32-bit float linear Rec.709, no tone curve.
    Exr,
}

impl FrameFormat {
    /// The format for a file name's extension.
    pub fn from_path(path: &Path) -> Result<Self, FileError> {
        match path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .as_deref()
        {
            Some("png") => Ok(Self::Png),
            Some("exr") => Ok(Self::Exr),
            _ => Err(FileError::parse(path, 0, "the frame must be a .png or .exr file")),
        }
    }
}

/// Encodes `image` (scaled by `exposure`) in `format`.
pub fn encode_frame(image: &LinearImage, exposure: f64, format: FrameFormat) -> Result<Vec<u8>, String> {
    let (w, h) = (image.width as u32, image.height as u32);
    let mut bytes = std::io::Cursor::new(Vec::new());
    match format {
        FrameFormat::Png => {
            let data: Vec<u8> = image
                .pixels
                .iter()
                .flat_map(|p| [p.x, p.y, p.z])
                .map(|v| (srgb_encode(tone_map(v * exposure)) * 255.0).round() as u8)
                .collect();
            let img = image::RgbImage::from_raw(w, h, data).ok_or("image size mismatch")?;
            img.write_to(&mut bytes, image::ImageFormat::Png)
                .map_err(|e| e.to_string())?;
        }
        FrameFormat::Exr => {
            let data: Vec<f32> = image
                .pixels
                .iter()
                .flat_map(|p| [p.x, p.y, p.z])
                .map(|v| (v * exposure) as f32)
                .collect();
            let img = image::Rgb32FImage::from_raw(w, h, data).ok_or("image size mismatch")?;
            img.write_to(&mut bytes, image::ImageFormat::OpenExr)
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(bytes.into_inner())
}

/// Writes `image` to `path` (PNG or EXR by extension), atomically.
pub fn write_frame(path: &Path, image: &LinearImage, exposure: f64) -> Result<(), FileError> {
    let format = FrameFormat::from_path(path)?;
    let bytes = encode_frame(image, exposure, format).map_err(|m| FileError::parse(path, 0, m))?;
    write_atomically(path, &bytes)
}

/// Writes `bytes` to a temporary file beside `path`, then renames it over
/// `path`; on any failure the temporary file is removed.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FileError> {
    let io = |source| FileError::Io {
        path: path.to_owned(),
        source,
    };
    let temp = temp_path(path);
    let result = (|| {
        let mut file = std::fs::File::create(&temp)?;
        file.write_all(bytes)?;
        file.sync_all()?;
        std::fs::rename(&temp, path)
    })();
    if result.is_err() {
        std::fs::remove_file(&temp).ok();
    }
    result.map_err(io)
}

fn temp_path(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or_else(|| "frame".into(), |n| n.to_string_lossy().into_owned());
    path.with_file_name(format!(".{name}.{}.tmp", std::process::id()))
}

/// Reads a PNG, JPEG or EXR file as a linear-RGB texture (8-bit images are
/// sRGB-decoded).
pub fn load_texture(path: &Path) -> Result<ImageTexture, FileError> {
    let bytes = std::fs::read(path).map_err(|source| FileError::Io {
        path: path.to_owned(),
        source,
    })?;
    decode_texture(&bytes, path)
}

/// Decodes image bytes; `path` names them in errors and picks nothing: the
/// format is sniffed from the content.
pub fn decode_texture(bytes: &[u8], path: &Path) -> Result<ImageTexture, FileError> {
    let img =
        image::load_from_memory(bytes).map_err(|e| FileError::parse(path, 0, format!("not a readable image: {e}")))?;
    let linear = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let rgb = img.to_rgb32f();
    let decode = |v: f32| if linear { v } else { srgb_decode(v) };
    Ok(ImageTexture {
        width: rgb.width() as usize,
        height: rgb.height() as usize,
        pixels: rgb
            .pixels()
            .map(|p| [decode(p[0]), decode(p[1]), decode(p[2])])
            .collect(),
    })
}

fn srgb_decode(v: f32) -> f32 {
    if v <= 0.04045 {
        v / 12.92
    } else {
        ((v + 0.055) / 1.055).powf(2.4)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    fn image() -> LinearImage {
        LinearImage {
            width: 3,
            height: 2,
            pixels: (0..6).map(|i| DVec3::splat(i as f64 * 0.1)).collect(),
        }
    }

    #[test]
    fn png_and_exr_round_trip() {
        let dir = std::env::temp_dir().join(format!("lensbench-io-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let exr = dir.join("f.exr");
        write_frame(&exr, &image(), 2.0).unwrap();
        let back = load_texture(&exr).unwrap();
        assert_eq!((back.width, back.height), (3, 2));
        assert!(
            (back.pixels[5][1] - 1.0).abs() < 1e-6,
            "linear, exposure applied, no tone curve"
        );
        let png = dir.join("f.png");
        write_frame(&png, &image(), 1.0).unwrap();
        let back = load_texture(&png).unwrap();
        assert!((f64::from(back.pixels[5][0]) - tone_map(0.5)).abs() < 0.01);
        assert!(
            std::fs::read_dir(&dir)
                .unwrap()
                .all(|e| !e.unwrap().file_name().to_string_lossy().ends_with(".tmp"))
        );
        std::fs::remove_dir_all(&dir).ok();
    }

    #[test]
    fn a_failed_write_leaves_nothing_behind() {
        let missing = std::env::temp_dir().join("lensbench-no-such-dir").join("f.png");
        let err = write_frame(&missing, &image(), 1.0).unwrap_err().to_string();
        assert!(err.contains("f.png"), "{err}");
        assert!(!missing.parent().unwrap().exists());
        assert!(
            write_frame(Path::new("frame.tiff"), &image(), 1.0)
                .unwrap_err()
                .to_string()
                .contains(".png or .exr")
        );
        assert!(
            decode_texture(b"not an image", Path::new("x.png"))
                .unwrap_err()
                .to_string()
                .contains("x.png")
        );
    }
}
