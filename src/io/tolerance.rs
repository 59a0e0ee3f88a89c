//! Tolerance files: a grade's defaults, kind-wide limits and per-parameter
//! overrides as RON, version 1 (docs/tolerancing.md). Surfaces are
//! numbered as the viewer's table numbers them (1 = the front surface).

use std::path::Path;

use super::error::FileError;
use super::merit::line_of;
use crate::optics::Lens;
use crate::optics::tolerance::{Tolerance, ToleranceError, ToleranceSet};

/// The largest tolerance file read (one of thousands of overrides is a
/// few hundred KiB).
pub const MAX_TOLERANCE_BYTES: u64 = 16 << 20;

fn options() -> ron::Options {
    ron::Options::default().with_default_extension(ron::extensions::Extensions::IMPLICIT_SOME)
}

/// Parses tolerance-file text; `path` names it in errors.
pub fn parse_tolerances(text: &str, path: &Path) -> Result<ToleranceSet, FileError> {
    let set: ToleranceSet = options()
        .from_str(text)
        .map_err(|e| FileError::parse(path, e.span.start.line.max(1), e.code.to_string()))?;
    set.check().map_err(|e| located(e, text, path))?;
    Ok(set)
}

/// Reads a tolerance file: a regular file of at most
/// [`MAX_TOLERANCE_BYTES`]. Returns the set and its text.
pub fn load_tolerances(path: &Path) -> Result<(ToleranceSet, String), FileError> {
    let text = super::bounded::read_bounded_text(path, "a tolerance file", MAX_TOLERANCE_BYTES)?;
    let set = parse_tolerances(&text, path)?;
    Ok((set, text))
}

/// The set's tolerances for `lens`; an entry that does not fit the lens is
/// refused naming its line of the file.
pub fn tolerances_for(set: &ToleranceSet, lens: &Lens, text: &str, path: &Path) -> Result<Vec<Tolerance>, FileError> {
    set.expand(lens).map_err(|e| located(e, text, path))
}

/// The set as file text.
pub fn write_tolerances(set: &ToleranceSet) -> Result<String, ron::Error> {
    let pretty = ron::ser::PrettyConfig::new().depth_limit(2).struct_names(false);
    options().to_string_pretty(set, pretty)
}

fn located(e: ToleranceError, text: &str, path: &Path) -> FileError {
    let line = match &e {
        ToleranceError::Set { what, .. } => line_of(text, what),
        _ => None,
    };
    match line {
        Some(line) => FileError::parse(path, line, e.to_string()),
        None => FileError::invalid(path, e.to_string()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optics::tolerance::{Grade, Parameter};

    fn lens() -> Lens {
        crate::io::library::find_shipped("dgauss-50mm").unwrap().load().unwrap()
    }

    #[test]
    fn a_file_reads_its_grade_limits_and_overrides() {
        let text = "(version: 1, grade: Precision, thickness_mm: 0.02,\n overrides: [(parameter: Thickness(3), limit: 0.1), (parameter: Index(1), limit: 0)])";
        let set = parse_tolerances(text, Path::new("t.ron")).unwrap();
        let t = tolerances_for(&set, &lens(), text, Path::new("t.ron")).unwrap();
        let limit = |p: Parameter| t.iter().find(|t| t.parameter == p).map(|t| t.limit);
        assert_eq!(limit(Parameter::Thickness(1)), Some(0.02));
        assert_eq!(limit(Parameter::Thickness(3)), Some(0.1));
        assert_eq!(limit(Parameter::Index(1)), None);
        assert_eq!(limit(Parameter::Index(3)), Some(Grade::Precision.limits().index));
        assert_eq!(limit(Parameter::RadiusFraction(1)), Some(0.001));
        // The film distance is the compensator, never a tolerance.
        let n = lens().surfaces.len();
        assert_eq!(limit(Parameter::Thickness(n)), None);
    }

    #[test]
    fn bad_entries_are_refused_naming_the_line() {
        let text = "(version: 1,\n grade: Commercial,\n overrides: [\n (parameter: Thickness(99), limit: 0.1)])";
        let set = parse_tolerances(text, Path::new("t.ron")).unwrap();
        let e = tolerances_for(&set, &lens(), text, Path::new("t.ron"))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("t.ron") && e.contains(":4") && e.contains("surfaces 1 to"),
            "{e}"
        );
        let e = parse_tolerances("(version: 1,\n index: -0.1)", Path::new("t.ron"))
            .unwrap_err()
            .to_string();
        assert!(e.contains(":2") && e.contains("not a limit"), "{e}");
        let e = parse_tolerances("(version: 2)", Path::new("t.ron"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("version 2"), "{e}");
        let e = parse_tolerances("(version: 1, tilt_deg: 90)", Path::new("t.ron"))
            .unwrap_err()
            .to_string();
        assert!(e.contains("beyond any manufactured lens"), "{e}");
        assert!(parse_tolerances("(version: 1, colour: 3)", Path::new("t.ron")).is_err());
    }

    #[test]
    fn a_written_set_reads_back_the_same() {
        let mut set = ToleranceSet::of_grade(Grade::Commercial);
        set.decentre_mm = Some(0.02);
        set.overrides.push(crate::optics::tolerance::set::Override {
            parameter: Parameter::TiltX(1, 2),
            limit: Some(0.05),
        });
        let text = write_tolerances(&set).unwrap();
        assert_eq!(parse_tolerances(&text, Path::new("t.ron")).unwrap(), set);
    }
}
