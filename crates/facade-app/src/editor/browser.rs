//! The file prompt's browser: the folder of the path being typed, its subfolders first, then the
//! files the action takes (documents, photos, or the export's format). A click on a folder
//! opens it, a click on a file puts its path in the field (keeping the typed name when saving
//! into another folder), a double click on a file confirms. Entries are only listed, never
//! opened, so a FIFO or a device in the folder cannot hang the editor.

use std::path::{Path, PathBuf};

use super::commands::PathAction;

/// Most entries listed (a folder of thousands of photos shows the first ones, sorted).
pub const MAX_ENTRIES: usize = 2000;

/// One listed entry.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Entry {
    pub name: String,
    pub is_dir: bool,
}

/// A folder's listing, kept while the prompt shows that folder.
#[derive(Clone, Debug)]
pub struct Listing {
    pub dir: PathBuf,
    pub entries: Vec<Entry>,
    /// Why the folder could not be read.
    pub error: Option<String>,
}

/// The file extensions (lowercase) an action lists.
pub fn extensions(action: PathAction) -> &'static [&'static str] {
    match action {
        PathAction::NewFromPhoto => &["png", "jpg", "jpeg"],
        PathAction::Open | PathAction::SaveAs => &[facade_core::DOCUMENT_EXTENSION],
        PathAction::ExportPng => &["png"],
        PathAction::ExportExr => &["exr"],
        PathAction::ExportGltf => &["glb"],
    }
}

/// The folder the typed `text` points into (itself when it names a folder or ends with a
/// separator, else its parent; the working folder for an empty or relative bare name) and the
/// file name typed after it, if any; one look at the file system.
fn split_typed(text: &str) -> (PathBuf, Option<String>) {
    let path = Path::new(text.trim());
    if text.trim().is_empty() {
        return (PathBuf::from("."), None);
    }
    if text.ends_with(std::path::MAIN_SEPARATOR) || path.is_dir() {
        return (path.to_owned(), None);
    }
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned());
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => (p.to_owned(), name),
        _ => (PathBuf::from("."), name),
    }
}

/// Lists `dir`: subfolders, then the files with one of `extensions`, each sorted by name;
/// hidden entries left out.
pub fn list(dir: &Path, extensions: &[&str]) -> Listing {
    let mut entries = Vec::new();
    let read = match std::fs::read_dir(dir) {
        Ok(r) => r,
        Err(e) => {
            return Listing {
                dir: dir.to_owned(),
                entries,
                error: Some(format!("cannot read {}: {e}", dir.display())),
            };
        }
    };
    for entry in read.flatten() {
        let name = entry.file_name().to_string_lossy().into_owned();
        if name.starts_with('.') {
            continue;
        }
        // The entry's own type, following a link (metadata only: nothing is opened).
        let is_dir = std::fs::metadata(entry.path()).is_ok_and(|m| m.is_dir());
        let wanted = is_dir
            || crate::service::extension_of(Path::new(&name))
                .is_some_and(|e| extensions.contains(&e.as_str()));
        if wanted {
            entries.push(Entry { name, is_dir });
        }
    }
    entries.sort_by(|a, b| {
        (!a.is_dir, a.name.to_lowercase()).cmp(&(!b.is_dir, b.name.to_lowercase()))
    });
    entries.truncate(MAX_ENTRIES);
    Listing {
        dir: dir.to_owned(),
        entries,
        error: None,
    }
}

/// What the user did in the browser.
pub enum Picked {
    /// Put this text in the path field.
    Text(String),
    /// Put this text in the field and confirm.
    Confirm(String),
}

/// Draws the listing of the folder `text` points into (listing it again when that folder
/// changed); returns what was picked.
pub fn show(
    ui: &mut egui::Ui,
    action: PathAction,
    text: &str,
    listing: &mut Option<Listing>,
) -> Option<Picked> {
    let (dir, typed_name) = split_typed(text);
    if listing.as_ref().is_none_or(|l| l.dir != dir) {
        *listing = Some(list(&dir, extensions(action)));
    }
    let listing = listing.as_ref()?;
    let join = |dir: &Path, name: Option<&str>| {
        let mut s = dir.join(name.unwrap_or("")).display().to_string();
        if name.is_none() && !s.ends_with(std::path::MAIN_SEPARATOR) {
            s.push(std::path::MAIN_SEPARATOR);
        }
        s
    };
    let mut picked = None;
    ui.label(format!("In {}", shown_dir(&listing.dir)));
    egui::ScrollArea::vertical()
        .max_height(220.0)
        .auto_shrink([false, true])
        .show(ui, |ui| {
            let parent = std::path::absolute(&listing.dir)
                .ok()
                .and_then(|d| d.parent().map(Path::to_owned));
            if let Some(parent) = parent
                && ui
                    .selectable_label(false, format!("..{}", std::path::MAIN_SEPARATOR))
                    .clicked()
            {
                picked = Some(Picked::Text(keep_name(
                    join(&parent, None),
                    action,
                    typed_name.as_deref(),
                )));
            }
            for e in &listing.entries {
                if e.is_dir {
                    let label = format!("{}{}", e.name, std::path::MAIN_SEPARATOR);
                    if ui.selectable_label(false, label).clicked() {
                        let sub = listing.dir.join(&e.name);
                        picked = Some(Picked::Text(keep_name(
                            join(&sub, None),
                            action,
                            typed_name.as_deref(),
                        )));
                    }
                } else {
                    let selected = typed_name.as_deref() == Some(e.name.as_str());
                    let r = ui.selectable_label(selected, &e.name);
                    let path = join(&listing.dir, Some(&e.name));
                    // A double click confirms only the file its first click picked (the
                    // first click may have opened a folder, and the second landed on
                    // whatever entry now sits under the pointer).
                    if r.double_clicked() && text.trim() == path {
                        picked = Some(Picked::Confirm(path));
                    } else if r.clicked() {
                        picked = Some(Picked::Text(path));
                    }
                }
            }
            if listing.entries.is_empty() {
                ui.weak(match &listing.error {
                    Some(e) => e.clone(),
                    None => format!("no folders or {} files here", extensions(action).join(", ")),
                });
            }
        });
    picked
}

/// A folder path the user reads: absolute where it can be made so.
fn shown_dir(dir: &Path) -> String {
    std::path::absolute(dir)
        .unwrap_or_else(|_| dir.to_owned())
        .display()
        .to_string()
}

/// When saving or exporting into another folder, the typed file name goes along.
fn keep_name(folder: String, action: PathAction, name: Option<&str>) -> String {
    match (action, name) {
        (
            PathAction::SaveAs
            | PathAction::ExportPng
            | PathAction::ExportExr
            | PathAction::ExportGltf,
            Some(n),
        ) => {
            format!("{folder}{n}")
        }
        _ => folder,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_lists_its_subfolders_then_the_files_the_action_takes() {
        let dir = tempfile::tempdir().unwrap();
        for f in [
            "b.facade",
            "A.facade",
            "photo.JPG",
            "notes.txt",
            ".hidden.facade",
        ] {
            std::fs::write(dir.path().join(f), b"x").unwrap();
        }
        std::fs::create_dir(dir.path().join("zeta")).unwrap();
        let names = |l: &Listing| l.entries.iter().map(|e| e.name.clone()).collect::<Vec<_>>();
        let open = list(dir.path(), extensions(PathAction::Open));
        assert_eq!(names(&open), ["zeta", "A.facade", "b.facade"]);
        let photos = list(dir.path(), extensions(PathAction::NewFromPhoto));
        assert_eq!(names(&photos), ["zeta", "photo.JPG"]);
        let missing = list(&dir.path().join("gone"), extensions(PathAction::Open));
        assert!(missing.entries.is_empty() && missing.error.is_some());
    }

    #[test]
    fn the_folder_of_what_is_typed() {
        let dir = tempfile::tempdir().unwrap();
        let d = dir.path().display().to_string();
        assert_eq!(split_typed(&d), (dir.path().to_owned(), None));
        assert_eq!(
            split_typed(&format!("{d}/new.facade")),
            (dir.path().to_owned(), Some("new.facade".to_owned()))
        );
        assert_eq!(split_typed(""), (PathBuf::from("."), None));
        assert_eq!(
            split_typed("plain.facade"),
            (PathBuf::from("."), Some("plain.facade".to_owned()))
        );
        assert_eq!(
            keep_name("/x/".into(), PathAction::SaveAs, Some("a.facade")),
            "/x/a.facade"
        );
        assert_eq!(
            keep_name("/x/".into(), PathAction::Open, Some("a.facade")),
            "/x/"
        );
    }
}
