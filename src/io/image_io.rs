//! Frames out (PNG, EXR) and textures in (PNG, JPEG, EXR).
//!
//! Frames are written atomically (see `io::atomic`): to a temporary file beside the target,
//! then renamed over it, so a failed write (a full disk, a missing folder)
//! leaves no partial file and the old one, if any, untouched.

use std::path::Path;

use super::atomic::write_atomically;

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
            _ => Err(FileError::refused(path, "the frame must be a .png or .exr file")),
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
    // Never a frame of NaN or infinite pixels, whatever made them.
    if !exposure.is_finite() {
        return Err(FileError::encode(
            path,
            format!("the exposure scale is {exposure}: not written"),
        ));
    }
    // Finite in f64 and in the f32 an EXR stores.
    let unwritable = |p: &glam::DVec3| {
        let q = *p * exposure;
        !(q.is_finite() && q.abs().max_element() <= f64::from(f32::MAX))
    };
    let mut bad = image
        .pixels
        .iter()
        .enumerate()
        .filter(|(_, p)| unwritable(p))
        .map(|(i, _)| i);
    if let Some(first) = bad.next() {
        return Err(FileError::encode(
            path,
            format!(
                "{} pixels are not finite (the first at x {}, y {}): the frame is not written",
                1 + bad.count(),
                first % image.width.max(1),
                first / image.width.max(1)
            ),
        ));
    }
    let bytes = encode_frame(image, exposure, format).map_err(|m| FileError::encode(path, m))?;
    write_atomically(path, &bytes)
}

/// The largest texture file read, bytes.
pub const MAX_TEXTURE_FILE_BYTES: u64 = 512 << 20;
/// The longest texture side, pixels.
pub const MAX_TEXTURE_SIDE_PX: u32 = 16384;
/// The most texels in one texture (64 Mpx: a 45 Mpx photo fits; each
/// texel is three f32 in memory, so 768 MiB at most).
pub const MAX_TEXTURE_PIXELS: u64 = 64 << 20;

/// Reads a PNG, JPEG or EXR file as a linear-RGB texture (8-bit images are
/// sRGB-decoded). Only a regular file (a symlink to one counts) of at most
/// [`MAX_TEXTURE_FILE_BYTES`] is read, and its size in pixels is checked
/// before it is decoded.
pub fn load_texture(path: &Path) -> Result<ImageTexture, FileError> {
    let io = |source| FileError::Io {
        path: path.to_owned(),
        source,
    };
    let meta = std::fs::metadata(path).map_err(io)?;
    if !meta.is_file() {
        return Err(FileError::refused(path, "only a regular file is read as an image"));
    }
    if meta.len() > MAX_TEXTURE_FILE_BYTES {
        return Err(FileError::refused(
            path,
            format!(
                "the file is {} MiB; an image may be at most {} MiB",
                meta.len() >> 20,
                MAX_TEXTURE_FILE_BYTES >> 20
            ),
        ));
    }
    // Read at most one byte past the limit: the file may grow after the
    // check above.
    let mut bytes = Vec::new();
    std::io::Read::read_to_end(
        &mut std::io::Read::take(std::fs::File::open(path).map_err(io)?, MAX_TEXTURE_FILE_BYTES + 1),
        &mut bytes,
    )
    .map_err(io)?;
    if bytes.len() as u64 > MAX_TEXTURE_FILE_BYTES {
        return Err(FileError::refused(
            path,
            "the file grew past the image size limit while read",
        ));
    }
    decode_texture(&bytes, path)
}

/// Decodes image bytes; `path` names them in errors and picks nothing: the
/// format is sniffed from the content. The size in the header is checked
/// against [`MAX_TEXTURE_SIDE_PX`] and [`MAX_TEXTURE_PIXELS`] before any
/// pixel is decoded; non-finite texels (an EXR can hold them) are refused
/// and negative ones (from colour transforms) clipped to 0.
pub fn decode_texture(bytes: &[u8], path: &Path) -> Result<ImageTexture, FileError> {
    let unreadable = |e: image::ImageError| FileError::invalid(path, format!("not a readable image: {e}"));
    let reader = || {
        image::ImageReader::new(std::io::Cursor::new(bytes))
            .with_guessed_format()
            .map_err(|e| unreadable(image::ImageError::IoError(e)))
    };
    let (w, h) = reader()?.into_dimensions().map_err(unreadable)?;
    check_texture_size(path, w, h)?;
    let mut limits = image::Limits::default();
    limits.max_image_width = Some(MAX_TEXTURE_SIDE_PX);
    limits.max_image_height = Some(MAX_TEXTURE_SIDE_PX);
    limits.max_alloc = Some(MAX_TEXTURE_PIXELS * 16);
    let mut decoder = reader()?;
    decoder.limits(limits);
    let img = decoder.decode().map_err(unreadable)?;
    let linear = matches!(
        img,
        image::DynamicImage::ImageRgb32F(_) | image::DynamicImage::ImageRgba32F(_)
    );
    let rgb = img.to_rgb32f();
    let bad = rgb.pixels().filter(|p| p.0.iter().any(|v| !v.is_finite())).count();
    if bad > 0 {
        return Err(FileError::refused(
            path,
            format!("{bad} pixels are not finite numbers (NaN or infinity)"),
        ));
    }
    let decode = |v: f32| if linear { v.max(0.0) } else { srgb_decode(v) };
    Ok(ImageTexture {
        width: rgb.width() as usize,
        height: rgb.height() as usize,
        pixels: rgb
            .pixels()
            .map(|p| [decode(p[0]), decode(p[1]), decode(p[2])])
            .collect(),
    })
}

fn check_texture_size(path: &Path, w: u32, h: u32) -> Result<(), FileError> {
    let side_ok = (1..=MAX_TEXTURE_SIDE_PX).contains(&w) && (1..=MAX_TEXTURE_SIDE_PX).contains(&h);
    if !side_ok || u64::from(w) * u64::from(h) > MAX_TEXTURE_PIXELS {
        return Err(FileError::refused(
            path,
            format!(
                "the image is {w} x {h} pixels; an image may be at most {MAX_TEXTURE_SIDE_PX} a side and {} Mpx",
                MAX_TEXTURE_PIXELS >> 20
            ),
        ));
    }
    Ok(())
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

    fn png_bytes(w: u32, h: u32) -> Vec<u8> {
        let mut bytes = std::io::Cursor::new(Vec::new());
        image::GrayImage::new(w, h)
            .write_to(&mut bytes, image::ImageFormat::Png)
            .unwrap();
        bytes.into_inner()
    }

    #[test]
    fn textures_too_large_or_not_finite_are_refused_before_use() {
        let err = decode_texture(&png_bytes(MAX_TEXTURE_SIDE_PX + 1, 1), Path::new("wide.png")).unwrap_err();
        assert!(matches!(err, FileError::Refused { .. }), "{err}");
        assert!(
            err.to_string().contains("wide.png: the image is 16385 x 1 pixels"),
            "{err}"
        );
        let err = check_texture_size(Path::new("big.png"), 16384, 4097).unwrap_err();
        assert!(err.to_string().contains("64 Mpx"), "{err}");
        assert!(
            check_texture_size(Path::new("ok.png"), 8256, 5504).is_ok(),
            "a 45 Mpx photo"
        );
        assert!(decode_texture(&png_bytes(3, 2), Path::new("small.png")).is_ok());
        let mut nan = image::Rgb32FImage::new(2, 2);
        nan.put_pixel(1, 0, image::Rgb([f32::NAN, 0.0, 0.0]));
        nan.put_pixel(0, 1, image::Rgb([-0.5, 1.0, f32::INFINITY]));
        let mut bytes = std::io::Cursor::new(Vec::new());
        nan.write_to(&mut bytes, image::ImageFormat::OpenExr).unwrap();
        let err = decode_texture(bytes.get_ref(), Path::new("nan.exr")).unwrap_err();
        assert!(err.to_string().contains("2 pixels are not finite"), "{err}");
    }

    #[test]
    fn a_frame_with_non_finite_pixels_is_not_written() {
        let dir = std::env::temp_dir().join(format!("lensbench-nonfinite-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let mut image = LinearImage {
            width: 4,
            height: 2,
            pixels: vec![glam::DVec3::splat(0.5); 8],
        };
        let path = dir.join("frame.exr");
        write_frame(&path, &image, 1.0).unwrap();
        let before = std::fs::read(&path).unwrap();
        image.pixels[5] = glam::DVec3::new(f64::NAN, 0.0, 0.0);
        let err = write_frame(&path, &image, 1.0).unwrap_err().to_string();
        assert!(err.contains("1 pixels are not finite (the first at x 1, y 1)"), "{err}");
        image.pixels[5] = glam::DVec3::splat(1e300);
        assert!(write_frame(&path, &image, 1.0).is_err(), "beyond f32");
        image.pixels[5] = glam::DVec3::splat(0.5);
        assert!(write_frame(&path, &image, f64::NAN).is_err());
        assert_eq!(std::fs::read(&path).unwrap(), before, "the last good frame is kept");
        std::fs::remove_dir_all(&dir).ok();
    }
}
