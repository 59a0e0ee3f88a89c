//! How big a render may be: sides, samples, and the memory a frame
//! needs, checked before anything is allocated.

/// The longest image side, pixels.
pub const MAX_SIDE_PX: usize = 16384;
/// The most samples per pixel of one render.
pub const MAX_SPP: u32 = 1 << 20;
/// Host memory a frame needs per pixel, bytes: the XYZ sums (24), the
/// linear image (24), the encoded output and a read-back (16).
pub const BYTES_PER_PIXEL: u64 = 64;

/// Why a render size is refused.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SizeError {
    /// A side is zero or too long.
    #[error("{side} {px} pixels: each side must be 1 to {MAX_SIDE_PX}")]
    Side {
        /// Which side ("width" or "height").
        side: &'static str,
        /// Its length asked for.
        px: usize,
    },
    /// Too many samples.
    #[error("{spp} samples per pixel: it must be 1 to {MAX_SPP}")]
    Samples {
        /// The count asked for.
        spp: u32,
    },
    /// More memory than there is.
    #[error("a {width} x {height} frame needs about {needed_mib} MiB of memory and {available_mib} MiB is available")]
    Memory {
        /// Width asked for.
        width: usize,
        /// Height asked for.
        height: usize,
        /// The estimate, MiB.
        needed_mib: u64,
        /// What the system has free, MiB.
        available_mib: u64,
    },
}

/// Checks one side's length, pixels.
pub fn check_side(side: &'static str, px: usize) -> Result<(), SizeError> {
    if px == 0 || px > MAX_SIDE_PX {
        return Err(SizeError::Side { side, px });
    }
    Ok(())
}

/// Checks a sample count per pixel.
pub fn check_spp(spp: u32) -> Result<(), SizeError> {
    if spp == 0 || spp > MAX_SPP {
        return Err(SizeError::Samples { spp });
    }
    Ok(())
}

/// Checks a frame's size and samples, and, when `available_bytes` is
/// known, that its memory fits.
pub fn check(width: usize, height: usize, spp: u32, available_bytes: Option<u64>) -> Result<(), SizeError> {
    check_side("width", width)?;
    check_side("height", height)?;
    check_spp(spp)?;
    let needed = (width * height) as u64 * BYTES_PER_PIXEL;
    match available_bytes {
        Some(free) if needed > free => Err(SizeError::Memory {
            width,
            height,
            needed_mib: needed >> 20,
            available_mib: free >> 20,
        }),
        _ => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sizes_in_and_out_of_range() {
        assert!(check(1920, 1280, 64, None).is_ok());
        assert!(matches!(check(0, 10, 1, None), Err(SizeError::Side { .. })));
        assert!(matches!(check(1_000_000, 10, 1, None), Err(SizeError::Side { .. })));
        assert!(check(16384, 16384, 1, None).is_ok());
        assert!(matches!(
            check(64, 16385, 1, None),
            Err(SizeError::Side { side: "height", .. })
        ));
        assert!(matches!(check(64, 64, 0, None), Err(SizeError::Samples { .. })));
        assert!(matches!(
            check(64, 64, (1 << 20) + 1, None),
            Err(SizeError::Samples { .. })
        ));
        let e = check(8000, 8000, 1, Some(1 << 30)).unwrap_err();
        assert!(
            e.to_string().contains("3906 MiB") && e.to_string().contains("1024 MiB"),
            "{e}"
        );
    }
}
