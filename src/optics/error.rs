//! Errors for invalid lenses and impossible requests. A ray that is blocked
//! is not an error: see [`crate::optics::trace::Outcome`].

/// Why a lens or a request on it is invalid. Surface numbers are 1-based, as
/// in every prescription table.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum LensError {
    /// The lens has no surfaces.
    #[error("the lens has no surfaces")]
    Empty,
    /// No surface is marked as the aperture stop.
    #[error("no surface is marked as the aperture stop")]
    NoStop,
    /// More than one surface is marked as the stop.
    #[error("surfaces {first} and {second} are both marked as the aperture stop")]
    SeveralStops {
        /// First stop surface.
        first: usize,
        /// Second stop surface.
        second: usize,
    },
    /// A value is NaN or infinite.
    #[error("surface {surface}: {field} is not a finite number")]
    NotFinite {
        /// Surface number.
        surface: usize,
        /// Which value.
        field: &'static str,
    },
    /// A Q-type asphere that cannot be evaluated.
    #[error("surface {surface}: Q-type asphere: {reason}")]
    BadQType {
        /// Surface number.
        surface: usize,
        /// What is wrong.
        reason: String,
    },
    /// Even-asphere coefficients on an odd or Q-type asphere.
    #[error(
        "surface {surface}: an odd or Q-type asphere takes no even-asphere coefficients (an odd asphere's r^2..r^8 terms hold them)"
    )]
    MixedAsphere {
        /// Surface number.
        surface: usize,
    },
    /// A semi-aperture is zero or negative.
    #[error("surface {surface}: clear semi-aperture {semi_aperture_mm} mm must be positive")]
    BadAperture {
        /// Surface number.
        surface: usize,
        /// The value given.
        semi_aperture_mm: f64,
    },
    /// A length or index no real lens has (a typo, or a hostile file).
    #[error("surface {surface}: {field} {value:e} is beyond what a lens can have (at most {limit:e}{unit})")]
    Implausible {
        /// Surface number.
        surface: usize,
        /// What ("thickness", "clear semi-aperture", "index of the medium after it").
        field: &'static str,
        /// The value given.
        value: f64,
        /// The largest allowed magnitude.
        limit: f64,
        /// Its unit, with a leading space (" mm"), or "".
        unit: &'static str,
    },
    /// A medium has an index below 1 (or none) somewhere in the visible.
    #[error(
        "surface {surface}: the medium after it ({medium}) has index {index:.6} at {wavelength_um:.4} um (it must be finite and at least 1 at each design wavelength, and across 0.36-0.83 um for a lens designed in the visible)"
    )]
    IndexBelowOne {
        /// Surface number.
        surface: usize,
        /// Label of the medium.
        medium: String,
        /// The offending index (NaN when the formula has no real value).
        index: f64,
        /// Where.
        wavelength_um: f64,
    },
    /// A medium with no index in the visible, where the renderer traces.
    #[error(
        "surface {surface}: the medium after it ({medium}) has no index at {wavelength_um:.3} um; the renderer traces visible light (0.36-0.83 um), so this lens can be analysed at its design wavelengths but not rendered"
    )]
    OpaqueInVisible {
        /// Surface number.
        surface: usize,
        /// Label of the medium.
        medium: String,
        /// The first visible wavelength without an index.
        wavelength_um: f64,
    },
    /// The clear aperture is larger than the surface can be.
    #[error(
        "surface {surface}: clear semi-aperture {semi_aperture_mm} mm is larger than the surface allows ({limit_mm:.4} mm)"
    )]
    ApertureBeyondSurface {
        /// Surface number.
        surface: usize,
        /// The clear semi-aperture.
        semi_aperture_mm: f64,
        /// The largest radius with a real surface (|R| for a sphere).
        limit_mm: f64,
    },
    /// Two neighbouring surfaces cross inside their clear apertures.
    #[error("surfaces {surface} and {next} cross each other {height_mm:.3} mm from the axis (gap {gap_mm:.4} mm)")]
    SurfacesCross {
        /// The first surface.
        surface: usize,
        /// The one after it.
        next: usize,
        /// Height at which the gap is most negative.
        height_mm: f64,
        /// The (negative) gap there.
        gap_mm: f64,
    },
    /// Surfaces crossed because a thickness has the sign of the wrong
    /// direction of travel (positive after an odd number of mirrors, or
    /// negative after an even one).
    #[error(
        "surface {surface}: thickness {thickness_mm} mm runs against the light, which travels toward {travel} here; after a mirror thicknesses change sign (Zemax's convention)"
    )]
    ThicknessAgainstTravel {
        /// The surface whose thickness it is.
        surface: usize,
        /// Its thickness.
        thickness_mm: f64,
        /// "+z" or "-z".
        travel: &'static str,
    },
    /// A mirror must reflect back into the medium it faces.
    #[error(
        "surface {surface}: a mirror reflects light back into the medium in front of it ({before}), so the medium after it must be that one too, not {after}"
    )]
    MirrorMedium {
        /// The mirror.
        surface: usize,
        /// Label of the medium in front of it.
        before: String,
        /// Label of the medium given after it.
        after: String,
    },
    /// A central obscuration that is negative or covers the whole opening.
    #[error(
        "surface {surface}: obscuration radius {radius_mm} mm must be at least 0 and smaller than the clear semi-aperture {semi_aperture_mm} mm"
    )]
    BadObscuration {
        /// Surface number.
        surface: usize,
        /// The obscuration radius given.
        radius_mm: f64,
        /// The clear semi-aperture.
        semi_aperture_mm: f64,
    },
    /// The film must sit in air.
    #[error("surface {surface}: the medium after the last surface must be air (the film sits in air), not {medium}")]
    ImageSpaceNotAir {
        /// The last surface.
        surface: usize,
        /// Label of the medium found.
        medium: String,
    },
    /// A wavelength outside the range lenses are analysed over.
    #[error("wavelength {wavelength_um} um is outside {lo_um}-{hi_um} um")]
    WavelengthOutOfRange {
        /// The wavelength asked for.
        wavelength_um: f64,
        /// The range's short end, um.
        lo_um: f64,
        /// The range's long end, um.
        hi_um: f64,
    },
    /// The lens has no power (or the paraxial trace degenerates).
    #[error("the lens is afocal or degenerate: {0}")]
    Afocal(&'static str),
    /// The requested focus is closer than the lens can reach.
    #[error(
        "focus distance {requested_m} m is closer than this lens can focus (minimum {minimum_m:.4} m, object plane to film)"
    )]
    FocusTooClose {
        /// Distance asked for, object plane to film.
        requested_m: f64,
        /// The closest the lens can focus.
        minimum_m: f64,
    },
    /// A focus distance that is not a positive number.
    #[error("focus distance {0} m must be a positive number of metres (or infinity)")]
    BadFocusDistance(f64),
    /// An f-number faster than the lens opens, or not positive.
    #[error("f-number {requested} is not reachable: the lens opens to f/{wide_open:.3} at most")]
    FStopTooFast {
        /// The f-number asked for.
        requested: f64,
        /// The wide-open f-number.
        wide_open: f64,
    },
    /// A field angle the lens cannot image (the chief ray fails).
    #[error("no real chief ray at {field_deg} deg: {reason}")]
    NoChiefRay {
        /// Field angle in degrees.
        field_deg: f64,
        /// What went wrong.
        reason: String,
    },
    /// A lens-wide setting (film, stop shape, focus, f-stop, wavelength)
    /// is out of range.
    #[error("{field} {value}: {reason}")]
    BadSetting {
        /// The setting.
        field: &'static str,
        /// Its value as given.
        value: String,
        /// The range it must lie in.
        reason: &'static str,
    },
    /// A decentred or tilted group that cannot be placed.
    #[error("surfaces {first}-{last} (decentre and tilt): {field} {value}: {reason}")]
    BadPlacement {
        /// First surface of the group (1-based).
        first: usize,
        /// Last surface of the group (1-based).
        last: usize,
        /// The value at fault.
        field: &'static str,
        /// Its value as given.
        value: String,
        /// What it must be.
        reason: &'static str,
    },
    /// A computation that assumes a lens centred on its axis, asked of a
    /// lens with decentred or tilted surfaces.
    #[error("{what} assumes a lens centred on its axis, and surfaces {first}-{last} are decentred or tilted")]
    NotCentred {
        /// What was asked.
        what: &'static str,
        /// First surface of the first moved group (1-based).
        first: usize,
        /// Its last surface (1-based).
        last: usize,
    },
    /// A lens-wide quantity an analysis needs cannot be had.
    #[error("{what}: {reason}")]
    NotAnalysable {
        /// The quantity.
        what: &'static str,
        /// Why not.
        reason: String,
    },
}
