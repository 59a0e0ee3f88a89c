//! The app's files: open, save, save as, recent files, the user's glass
//! catalogs and frame export, through native dialogs (rfd). Everything the
//! app remembers between runs lives in [`Persisted`].

use std::path::{Path, PathBuf};
use std::sync::Arc;

use serde::{Deserialize, Serialize};

use crate::io::GlassCatalog;

/// Recent files kept.
pub const MAX_RECENT: usize = 8;

/// What the app keeps between runs (eframe's storage; the window and
/// panel layout are kept by eframe and egui themselves).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Persisted {
    /// Recently opened or saved lens files, newest first.
    pub recent: Vec<PathBuf>,
    /// The user's AGF glass catalogs.
    pub glass_catalogs: Vec<PathBuf>,
}

/// True when `path` was deleted: its folder is there and it is not. A
/// file that fails to open for any other reason (a drive not mounted, no
/// permission today, a parse error the user will fix) stays in the recent
/// list.
#[must_use]
pub fn is_gone(path: &Path) -> bool {
    let folder_there = path.parent().is_some_and(|p| p.as_os_str().is_empty() || p.is_dir());
    folder_there && matches!(std::fs::symlink_metadata(path), Err(e) if e.kind() == std::io::ErrorKind::NotFound)
}

/// The storage key.
pub const STORAGE_KEY: &str = "lensbench";

impl Persisted {
    /// Puts `path` first in the recent files.
    pub fn remember(&mut self, path: &Path) {
        self.recent.retain(|p| p != path);
        self.recent.insert(0, path.to_owned());
        self.recent.truncate(MAX_RECENT);
    }

    /// Drops `path` from the recent files (it failed to open).
    pub fn forget(&mut self, path: &Path) {
        self.recent.retain(|p| p != path);
    }
}

/// The glass catalogs with the user's AGF files (the built-in ones when
/// there are none), and why each file left out could not be read.
pub fn catalog_with(paths: &[PathBuf]) -> (Arc<GlassCatalog>, Vec<String>) {
    let (catalog, failed) = GlassCatalog::with_agf_files_skipping(paths);
    (Arc::new(catalog), failed.iter().map(ToString::to_string).collect())
}

/// The message for catalogs left out: they stay listed (a drive not
/// mounted today is there tomorrow) until the user removes them.
#[must_use]
pub fn skipped_catalogs_message(failed: &[String]) -> Option<String> {
    (!failed.is_empty()).then(|| {
        format!(
            "glass catalogs left out this time (still listed under File > Glass Catalogs): {}",
            failed.join("; ")
        )
    })
}

/// True when Save can write `path` in place: our own format. Imported
/// formats (.dat, .zmx) cannot hold everything a document has, so Save
/// asks for a `.ron` name instead.
#[must_use]
pub fn saves_in_place(path: &Path) -> bool {
    path.extension()
        .and_then(|e| e.to_str())
        .is_some_and(|e| e.eq_ignore_ascii_case("ron"))
}

/// The open dialog for lens files.
#[must_use]
pub fn open_dialog() -> Option<PathBuf> {
    rfd::FileDialog::new()
        .add_filter("lens", &["ron", "dat", "zmx"])
        .pick_file()
}

/// The save dialog for a `.ron` lens.
#[must_use]
pub fn save_dialog(lens_name: &str) -> Option<PathBuf> {
    rfd::FileDialog::new()
        .add_filter("lensbench lens", &["ron"])
        .set_file_name(format!("{}.ron", lens_name.replace(['/', '\\'], "-")))
        .save_file()
}

/// The save dialog for exporting a lens to another tool's format.
#[must_use]
pub fn export_lens_dialog(lens_name: &str) -> Option<PathBuf> {
    rfd::FileDialog::new()
        .add_filter("Zemax", &["zmx"])
        .add_filter("pbrt", &["dat"])
        .add_filter("lensbench lens", &["ron"])
        .set_file_name(format!("{}.zmx", lens_name.replace(['/', '\\'], "-")))
        .save_file()
}

/// The open dialog for AGF catalogs.
#[must_use]
pub fn catalog_dialog() -> Option<PathBuf> {
    rfd::FileDialog::new()
        .add_filter("Zemax glass catalog", &["agf", "AGF"])
        .pick_file()
}

/// The open dialog for a backdrop photo.
#[must_use]
pub fn image_dialog() -> Option<PathBuf> {
    rfd::FileDialog::new()
        .add_filter("image", &["png", "jpg", "jpeg", "exr"])
        .pick_file()
}

/// The save dialog for a frame.
#[must_use]
pub fn export_dialog() -> Option<PathBuf> {
    rfd::FileDialog::new()
        .add_filter("PNG", &["png"])
        .add_filter("OpenEXR (linear)", &["exr"])
        .set_file_name("lensbench-frame.png")
        .save_file()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recent_files_are_newest_first_unique_and_bounded() {
        let mut p = Persisted::default();
        for k in 0..12 {
            p.remember(Path::new(&format!("/l/{k}.ron")));
        }
        p.remember(Path::new("/l/5.ron"));
        assert_eq!(p.recent.len(), MAX_RECENT);
        assert_eq!(p.recent[0], Path::new("/l/5.ron"));
        assert_eq!(p.recent.iter().filter(|r| r.ends_with("5.ron")).count(), 1);
        p.forget(Path::new("/l/5.ron"));
        assert_eq!(p.recent[0], Path::new("/l/11.ron"));
    }

    #[test]
    fn persisted_state_round_trips_through_ron_and_tolerates_old_keys() {
        let p = Persisted {
            recent: vec!["/a/b.ron".into()],
            glass_catalogs: vec!["/c/ACME.agf".into()],
        };
        let text = ron::to_string(&p).unwrap();
        assert_eq!(ron::from_str::<Persisted>(&text).unwrap(), p);
        assert_eq!(ron::from_str::<Persisted>("()").unwrap(), Persisted::default());
    }

    #[test]
    fn only_ron_files_save_in_place() {
        assert!(saves_in_place(Path::new("x/lens.RON")));
        assert!(!saves_in_place(Path::new("x/lens.zmx")));
        assert!(!saves_in_place(Path::new("x/lens.dat")));
    }
}
