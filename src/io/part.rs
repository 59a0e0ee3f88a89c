//! Render parts: one range of a frame's deterministic sample sequence,
//! rendered by one node of a render farm, and their merge into the frame.
//!
//! A part is an OpenEXR file of the linear Rec.709 mean over its samples
//! (no exposure, no tone curve), with one text attribute, `lensbench.part`,
//! holding [`PartInfo`] as JSON: what the shot is (fingerprints of the lens
//! and the scene, the image size, the seed, dispersion) and which samples
//! it holds. Merging weighs each part's mean by its sample count, so the
//! parts of 0..N give the render of N samples to float rounding; parts of
//! different shots, or holding the same samples twice, are refused.

use std::path::{Path, PathBuf};

use glam::DVec3;
use serde::{Deserialize, Serialize};

use super::atomic::write_atomically;
use super::error::FileError;
use crate::render::film::LinearImage;
use crate::render::limits;
use crate::render::scene::{Environment, Material, Scene};
use crate::render::texture::Texture;

/// The attribute holding the part's description.
pub const PART_ATTRIBUTE: &str = "lensbench.part";
/// The part format this build writes and reads.
pub const PART_FORMAT: u32 = 1;

/// What makes two renders the same shot. Two parts merge only when these
/// are equal.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PartShot {
    /// The lens's name (for messages).
    pub lens: String,
    /// Fingerprint of the lens as rendered (its RON text, focus, f-stop).
    pub lens_fingerprint: String,
    /// The scene as given (a built-in name, a scene file, a backdrop).
    pub scene: String,
    /// Fingerprint of the scene (its file's bytes and images, or the
    /// backdrop's bytes and distance).
    pub scene_fingerprint: String,
    /// Image width, pixels.
    pub width: usize,
    /// Image height, pixels.
    pub height: usize,
    /// The sample sequence's seed.
    pub seed: u32,
    /// Whether each wavelength is traced with its own indices.
    pub dispersion: bool,
    /// The sampler and its strata, e.g. "sobol", "stratified 4x4" (parts
    /// written before samplers were a choice are Sobol's).
    #[serde(default = "sobol")]
    pub sampler: String,
}

fn sobol() -> String {
    "sobol".to_owned()
}

/// A part: its shot and its samples, `first_sample..first_sample + samples`.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct PartInfo {
    /// [`PART_FORMAT`].
    pub format: u32,
    /// The shot.
    pub shot: PartShot,
    /// The first sample index it holds.
    pub first_sample: u32,
    /// How many samples per pixel it holds.
    pub samples: u32,
}

impl PartInfo {
    /// One past the last sample index.
    #[must_use]
    pub fn end_sample(&self) -> u64 {
        u64::from(self.first_sample) + u64::from(self.samples)
    }
}

/// FNV-1a (64 bit), streamed: stable across builds and machines, which is
/// all a fingerprint needs here.
struct Fnv(u64);

impl Fnv {
    fn new() -> Self {
        Self(0xcbf2_9ce4_8422_2325)
    }

    fn write(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The fingerprint of `bytes`, 16 hex digits.
#[must_use]
pub fn fingerprint(bytes: &[u8]) -> String {
    let mut h = Fnv::new();
    h.write(bytes);
    h.hex()
}

/// The fingerprint of a scene: every shape, material and the environment,
/// images by their texels (so two nodes whose copies of a photo differ do
/// not merge).
#[must_use]
pub fn scene_fingerprint(scene: &Scene) -> String {
    let mut h = Fnv::new();
    let texture = |h: &mut Fnv, t: &Texture| match t {
        Texture::Image(image) => {
            h.write(format!("image {} {}", image.width, image.height).as_bytes());
            for p in &image.pixels {
                for c in p {
                    h.write(&c.to_le_bytes());
                }
            }
        }
        other => h.write(format!("{other:?}").as_bytes()),
    };
    for o in &scene.objects {
        h.write(format!("{:?}", o.shape).as_bytes());
        match &o.material {
            Material::Diffuse(t) => {
                h.write(b"diffuse");
                texture(&mut h, t);
            }
            Material::Emissive { texture: t, strength } => {
                h.write(format!("emissive {strength:?}").as_bytes());
                texture(&mut h, t);
            }
            Material::Mirror(tint) => h.write(format!("mirror {tint:?}").as_bytes()),
        }
    }
    match &scene.environment {
        Environment::Image { texture: t, strength } => {
            h.write(format!("environment image {strength:?}").as_bytes());
            texture(&mut h, t);
        }
        other => h.write(format!("{other:?}").as_bytes()),
    }
    h.hex()
}

/// Writes `image` (the mean over the part's samples) with `info`,
/// atomically.
pub fn write_part(path: &Path, image: &LinearImage, info: &PartInfo) -> Result<(), FileError> {
    use exr::prelude::*;
    let json =
        serde_json::to_string(info).map_err(|e| FileError::encode(path, format!("the part's description: {e}")))?;
    let (w, h) = (image.width, image.height);
    let pixels = |p: Vec2<usize>| {
        let c = image.pixels[p.y() * w + p.x()];
        (c.x as f32, c.y as f32, c.z as f32)
    };
    let layer = Layer::new(
        (w, h),
        LayerAttributes::named("lensbench part"),
        Encoding::SMALL_LOSSLESS,
        SpecificChannels::rgb(pixels),
    );
    let mut exr_image = Image::from_layer(layer);
    exr_image.attributes.other.insert(
        Text::from(PART_ATTRIBUTE),
        AttributeValue::Text(Text::from(json.as_str())),
    );
    let mut bytes = std::io::Cursor::new(Vec::new());
    exr_image
        .write()
        .non_parallel()
        .to_buffered(&mut bytes)
        .map_err(|e| FileError::encode(path, format!("the part: {e}")))?;
    write_atomically(path, bytes.get_ref())
}

/// Memory a part's pixel takes while read and merged: the decoded f64
/// RGB, and as much again for the merged frame it is added into.
const PART_BYTES_PER_PIXEL: u64 = 48;

/// Reads a part: its mean image and description. The size in the header
/// is checked before any pixel is read.
pub fn read_part(path: &Path) -> Result<(LinearImage, PartInfo), FileError> {
    use exr::prelude::*;
    let bad = |m: String| FileError::invalid(path, m);
    super::bounded::regular_file(path, "a render part")?;
    let meta = exr::meta::MetaData::read_from_file(path, false).map_err(|e| bad(format!("not a readable EXR: {e}")))?;
    if meta.headers.len() != 1 {
        // Size from one layer and pixels from another scramble the frame.
        return Err(bad(format!(
            "the EXR has {} layers; a part has one (its RGB)",
            meta.headers.len()
        )));
    }
    let header = &meta.headers[0];
    let size = header.layer_size;
    limits::check_side("width", size.width()).map_err(|e| bad(e.to_string()))?;
    limits::check_side("height", size.height()).map_err(|e| bad(e.to_string()))?;
    // The decoded pixels (f64 RGB) against the memory budget, before any
    // is allocated: a small file may declare 16384 x 16384.
    let needed = (size.width() * size.height()) as u64 * PART_BYTES_PER_PIXEL;
    if let Some(free) = super::memory::available_bytes()
        && needed > free
    {
        return Err(FileError::refused(
            path,
            format!(
                "its {} x {} pixels need {} MiB to read; {} MiB is available",
                size.width(),
                size.height(),
                needed >> 20,
                free >> 20
            ),
        ));
    }
    // Written as an image attribute; a single-layer file may give it back
    // among the layer's own.
    let key = Text::from(PART_ATTRIBUTE);
    let info_text = header
        .shared_attributes
        .other
        .get(&key)
        .or_else(|| header.own_attributes.other.get(&key))
        .and_then(|v| match v {
            AttributeValue::Text(t) => Some(t.to_string()),
            _ => None,
        })
        .ok_or_else(|| {
            bad(format!(
                "not a lensbench part (no {PART_ATTRIBUTE} attribute): render it with --samples"
            ))
        })?;
    let info: PartInfo = serde_json::from_str(&info_text).map_err(|e| bad(format!("its {PART_ATTRIBUTE}: {e}")))?;
    if info.format != PART_FORMAT {
        return Err(bad(format!(
            "part format {} (this build reads {PART_FORMAT})",
            info.format
        )));
    }
    if (info.shot.width, info.shot.height) != (size.width(), size.height()) {
        return Err(bad(format!(
            "its description says {} x {} pixels, its image is {} x {}",
            info.shot.width,
            info.shot.height,
            size.width(),
            size.height()
        )));
    }
    let image = read()
        .no_deep_data()
        .largest_resolution_level()
        .rgb_channels(
            |resolution, _| LinearImage {
                width: resolution.width(),
                height: resolution.height(),
                pixels: vec![DVec3::ZERO; resolution.width() * resolution.height()],
            },
            |image: &mut LinearImage, p: Vec2<usize>, (r, g, b): (f32, f32, f32)| {
                let w = image.width;
                image.pixels[p.y() * w + p.x()] = DVec3::new(f64::from(r), f64::from(g), f64::from(b));
            },
        )
        .first_valid_layer()
        .all_attributes()
        .non_parallel()
        .from_file(path)
        .map_err(|e| bad(format!("the part's pixels: {e}")))?;
    let image = image.layer_data.channel_data.pixels;
    if image.pixels.iter().any(|p| !p.is_finite()) {
        return Err(bad("the part holds non-finite pixels".into()));
    }
    Ok((image, info))
}

/// The merged frame and what went into it.
#[derive(Clone, Debug)]
pub struct Merged {
    /// The mean over every part's samples.
    pub image: LinearImage,
    /// The shot.
    pub shot: PartShot,
    /// The sample ranges merged, sorted.
    pub ranges: Vec<(u32, u64)>,
    /// Samples per pixel in all.
    pub samples: u64,
}

/// Merges parts read with [`read_part`], weighing each mean by its sample
/// count. Refused: no parts, parts of different shots (naming the first
/// field that differs and both files), parts holding the same samples.
pub fn merge_parts(parts: &[(PathBuf, LinearImage, PartInfo)]) -> Result<Merged, FileError> {
    let Some((first_path, _, first)) = parts.first() else {
        return Err(FileError::invalid("merge", "no parts to merge"));
    };
    for (path, _, info) in &parts[1..] {
        if let Some(field) = mismatch(&first.shot, &info.shot) {
            return Err(FileError::refused(
                path,
                format!(
                    "its {field} differs from {}'s: not parts of one shot",
                    first_path.display()
                ),
            ));
        }
    }
    let mut order: Vec<&(PathBuf, LinearImage, PartInfo)> = parts.iter().collect();
    order.sort_by_key(|(_, _, i)| i.first_sample);
    for pair in order.windows(2) {
        let ((a_path, _, a), (b_path, _, b)) = (pair[0], pair[1]);
        if u64::from(b.first_sample) < a.end_sample() {
            return Err(FileError::refused(
                b_path,
                format!(
                    "its samples {}..{} overlap {}'s {}..{}",
                    b.first_sample,
                    b.end_sample(),
                    a_path.display(),
                    a.first_sample,
                    a.end_sample()
                ),
            ));
        }
    }
    let (w, h) = (first.shot.width, first.shot.height);
    let samples: u64 = parts.iter().map(|(_, _, i)| u64::from(i.samples)).sum();
    if samples == 0 {
        return Err(FileError::invalid(first_path, "the parts hold no samples"));
    }
    let mut sum = vec![DVec3::ZERO; w * h];
    for (_, image, info) in parts {
        let weight = f64::from(info.samples);
        for (s, p) in sum.iter_mut().zip(&image.pixels) {
            *s += *p * weight;
        }
    }
    let inv = 1.0 / samples as f64;
    sum.iter_mut().for_each(|s| *s *= inv);
    Ok(Merged {
        image: LinearImage {
            width: w,
            height: h,
            pixels: sum,
        },
        shot: first.shot.clone(),
        ranges: order.iter().map(|(_, _, i)| (i.first_sample, i.end_sample())).collect(),
        samples,
    })
}

/// The first field in which two shots differ, named as a user knows it.
fn mismatch(a: &PartShot, b: &PartShot) -> Option<&'static str> {
    if a.lens_fingerprint != b.lens_fingerprint {
        Some("lens")
    } else if a.scene_fingerprint != b.scene_fingerprint {
        Some("scene")
    } else if (a.width, a.height) != (b.width, b.height) {
        Some("image size")
    } else if a.seed != b.seed {
        Some("seed")
    } else if a.dispersion != b.dispersion {
        Some("dispersion setting")
    } else if a.sampler != b.sampler {
        // Different point sets: their sample ranges are not one sequence.
        Some("sampler")
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn shot() -> PartShot {
        PartShot {
            lens: "L".into(),
            lens_fingerprint: fingerprint(b"lens"),
            scene: "default".into(),
            scene_fingerprint: fingerprint(b"default"),
            width: 3,
            height: 2,
            seed: 1,
            dispersion: true,
            sampler: "sobol".into(),
        }
    }

    fn image(v: f64) -> LinearImage {
        LinearImage {
            width: 3,
            height: 2,
            pixels: (0..6).map(|k| DVec3::new(v, v * 0.5, f64::from(k))).collect(),
        }
    }

    #[test]
    fn parts_round_trip_and_merge_by_sample_count() {
        let dir = std::env::temp_dir().join(format!("lensbench-part-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let info = |first, samples| PartInfo {
            format: PART_FORMAT,
            shot: shot(),
            first_sample: first,
            samples,
        };
        let (a, b) = (dir.join("a.exr"), dir.join("b.exr"));
        write_part(&a, &image(1.0), &info(0, 1)).unwrap();
        write_part(&b, &image(4.0), &info(1, 3)).unwrap();
        let parts: Vec<_> = [&a, &b]
            .iter()
            .map(|p| {
                let (img, i) = read_part(p).unwrap();
                ((*p).clone(), img, i)
            })
            .collect();
        assert_eq!(parts[1].2, info(1, 3));
        let merged = merge_parts(&parts).unwrap();
        assert_eq!(merged.samples, 4);
        assert!((merged.image.pixels[0].x - (1.0 + 3.0 * 4.0) / 4.0).abs() < 1e-6);
        assert_eq!(merged.ranges, vec![(0, 1), (1, 4)]);
        // The same samples twice, and another shot, are refused.
        let twice = merge_parts(&[parts[0].clone(), parts[0].clone()]).unwrap_err();
        assert!(twice.to_string().contains("overlap"), "{twice}");
        let mut other = parts[1].clone();
        other.2.shot.seed = 9;
        let err = merge_parts(&[parts[0].clone(), other]).unwrap_err().to_string();
        assert!(
            err.contains("b.exr") && err.contains("seed differs from") && err.contains("a.exr"),
            "{err}"
        );
        let mut stratified = parts[1].clone();
        stratified.2.shot.sampler = "stratified 4x4".into();
        let err = merge_parts(&[parts[0].clone(), stratified]).unwrap_err().to_string();
        assert!(err.contains("its sampler differs from"), "{err}");
        // A plain frame is not a part.
        let frame = dir.join("frame.exr");
        super::super::image_io::write_frame(&frame, &image(1.0), 1.0).unwrap();
        assert!(
            read_part(&frame)
                .unwrap_err()
                .to_string()
                .contains("not a lensbench part")
        );
        std::fs::remove_dir_all(&dir).ok();
    }
}
