//! Reading and writing documents: versioned, human-readable JSON, validated on load, written
//! atomically.

use std::fs::{self, File, OpenOptions};
use std::io::{self, Read, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

use sha2::{Digest, Sha256};

use crate::validate::{self, Problem};
use crate::{FORMAT_VERSION, Facade, InputError};

/// The usual file extension of a facade document.
pub const DOCUMENT_EXTENSION: &str = "facade";

/// Documents larger than this are refused before parsing (256 MiB).
pub const MAX_DOCUMENT_BYTES: u64 = 256 << 20;

/// Why a document could not be read or written.
#[derive(Debug, thiserror::Error)]
pub enum DocumentError {
    #[error("cannot read {}", path.display())]
    Read { path: PathBuf, source: io::Error },
    #[error("cannot write {} (the previous file, if any, is unchanged)", path.display())]
    Write { path: PathBuf, source: io::Error },
    #[error("{} is {size} bytes; documents over {MAX_DOCUMENT_BYTES} bytes are refused", path.display())]
    TooLarge { path: PathBuf, size: u64 },
    #[error("{} is not a valid facade document: {message}", path.display())]
    Syntax { path: PathBuf, message: String },
    #[error(
        "{} has format version {found}, but this build reads up to version {FORMAT_VERSION}; open it with a newer Facade",
        path.display()
    )]
    FutureVersion { path: PathBuf, found: u64 },
    #[error("{} is invalid {problem}", path.display())]
    Invalid { path: PathBuf, problem: Problem },
}

/// Why the photo of a document cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum PhotoError {
    #[error("the photo {} of this document cannot be read", path.display())]
    Missing { path: PathBuf, source: io::Error },
    #[error(
        "the photo {} changed since the document was made (hash {found}, expected {expected}); rebuild the document from it, or allow the changed photo (--allow-changed-photo)",
        path.display()
    )]
    Changed {
        path: PathBuf,
        expected: String,
        found: String,
    },
}

impl PhotoError {
    /// What is said of the changed photo at `path` when the user allowed it
    /// (`--allow-changed-photo`): the change, without the advice to allow it.
    pub fn allowed_change(path: &Path) -> String {
        format!(
            "the photo {} changed since the document was made; using it anyway",
            path.display()
        )
    }

    /// What is said of a photo at `path` whose size (`found`, width and height in pixels)
    /// differs from the one the document records: by check and render alike, as an error
    /// ([`PhotoError::SIZE_ADVICE`] follows) or, allowed, as a warning
    /// ([`PhotoError::SIZE_ALLOWED`] follows).
    pub fn size_differs(path: &Path, found: (u32, u32), recorded: (u32, u32)) -> String {
        format!(
            "the photo {} is {} x {} px, but the document records {} x {} px",
            path.display(),
            found.0,
            found.1,
            recorded.0,
            recorded.1
        )
    }

    /// What follows [`PhotoError::size_differs`] in an error.
    pub const SIZE_ADVICE: &str = "make a new document from it (facade new or build), or pass \
        --allow-changed-photo to stretch it over the facade";

    /// What follows [`PhotoError::size_differs`] in the warning when the change is allowed.
    pub const SIZE_ALLOWED: &str = "it is stretched over the facade";
}

impl Facade {
    /// Reads and validates a document. Errors name the file, the place and the problem.
    pub fn load(path: impl AsRef<Path>) -> Result<Self, DocumentError> {
        Self::load_versioned(path).map(|(doc, _)| doc)
    }

    /// [`Facade::load`], with the `format_version` the file has (an older format is read as
    /// the current one, and saved so).
    pub fn load_versioned(path: impl AsRef<Path>) -> Result<(Self, u64), DocumentError> {
        let path = path.as_ref();
        let read_err = |source| DocumentError::Read {
            path: path.to_owned(),
            source,
        };
        // Only a regular file within the size limit is opened: a FIFO would block and a device
        // never end.
        let bytes = crate::files::read_input(path, MAX_DOCUMENT_BYTES).map_err(|e| match e {
            InputError::Open { source, .. } => read_err(source),
            InputError::NotRegular { .. } => {
                read_err(io::Error::new(io::ErrorKind::InvalidInput, e.to_string()))
            }
            InputError::TooLarge { size, .. } => DocumentError::TooLarge {
                path: path.to_owned(),
                size,
            },
        })?;
        Self::from_json_versioned(&bytes).map_err(|e| e.at(path))
    }

    /// Parses and validates a document from JSON bytes.
    pub fn from_json(bytes: &[u8]) -> Result<Self, ParseError> {
        Self::from_json_versioned(bytes).map(|(doc, _)| doc)
    }

    /// [`Facade::from_json`], with the `format_version` the bytes have.
    fn from_json_versioned(bytes: &[u8]) -> Result<(Self, u64), ParseError> {
        let top: serde_json::Value = serde_json::from_slice(bytes).map_err(|e| {
            // A photo given where a document belongs is named as such, with the way on.
            const PHOTO: &str = "make a document from it with `facade new` or `facade build` \
                                 (File > New from photo in the editor)";
            const OUTPUT: &str = "give the .facade document it was made from";
            let image = [
                (&b"\x89PNG"[..], "a PNG image", PHOTO),
                (&b"\xff\xd8\xff"[..], "a JPEG image", PHOTO),
                (
                    &b"\x76\x2f\x31\x01"[..],
                    "an OpenEXR image (a render)",
                    OUTPUT,
                ),
                (&b"glTF"[..], "a binary glTF model (an export)", OUTPUT),
            ]
            .into_iter()
            .find(|(magic, _, _)| bytes.starts_with(magic));
            ParseError::Syntax(match image {
                Some((_, what, advice)) => format!("it is {what}, not a document; {advice}"),
                None => e.to_string(),
            })
        })?;
        let Some(object) = top.as_object() else {
            let kind = match top {
                serde_json::Value::Null => "null",
                serde_json::Value::Bool(_) => "a boolean",
                serde_json::Value::Number(_) => "a number",
                serde_json::Value::String(_) => "a string",
                serde_json::Value::Array(_) => "an array",
                serde_json::Value::Object(_) => "an object",
            };
            return Err(ParseError::Syntax(format!(
                "the top level must be a JSON object with format_version, photo, tree and the \
                 other document fields, found {kind}"
            )));
        };
        let version = match object.get("format_version").cloned() {
            None => return Err(ParseError::Syntax("missing field `format_version`".into())),
            Some(v) => match v.as_u64() {
                Some(n) if n > u64::from(FORMAT_VERSION) => {
                    return Err(ParseError::FutureVersion(n));
                }
                Some(1) => return Self::from_json_v1(top).map(|doc| (doc, 1)),
                Some(n) if n >= 1 => n,
                _ => {
                    return Err(ParseError::Syntax(format!(
                        "format_version must be a whole number from 1, found {v}"
                    )));
                }
            },
        };
        let mut doc: Self =
            serde_json::from_slice(bytes).map_err(|e| ParseError::Syntax(e.to_string()))?;
        validate::link_tree(&mut doc.tree, doc.min_shape_px).map_err(ParseError::Invalid)?;
        validate::check(&doc).map_err(ParseError::Invalid)?;
        Ok((doc, version))
    }

    /// Reads a document of format 1, whose glass had a `reflectivity` (the share of the sky mixed
    /// into the window at every angle): such glass becomes default glass (index 1.5, roughness
    /// 0.05), whose reflectance follows Fresnel instead; everything else is unchanged.
    fn from_json_v1(mut top: serde_json::Value) -> Result<Self, ParseError> {
        if let Some(materials) = top.get_mut("materials").and_then(|m| m.as_array_mut()) {
            for m in materials {
                let glass = m.pointer_mut("/kind/glass").and_then(|g| g.as_object_mut());
                if let Some(glass) = glass
                    && glass.len() == 1
                    && glass.get("reflectivity").is_some_and(|r| r.is_number())
                {
                    glass.clear();
                    glass.insert("ior".into(), 1.5.into());
                    glass.insert("roughness".into(), 0.05.into());
                }
            }
        }
        top["format_version"] = FORMAT_VERSION.into();
        let bytes = serde_json::to_vec(&top).map_err(|e| ParseError::Syntax(e.to_string()))?;
        Self::from_json(&bytes)
    }

    /// The document as pretty-printed JSON, the on-disk form.
    pub fn to_json_pretty(&self) -> String {
        compact_number_arrays(
            &serde_json::to_string_pretty(self).expect("documents always serialize"),
        )
    }

    /// Saves atomically: a temporary file in the same folder is written and flushed, then renamed
    /// over `path`, so a crash or a full disk never leaves a half-written document.
    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), DocumentError> {
        let path = path.as_ref();
        let mut text = self.to_json_pretty();
        text.push('\n');
        write_atomic(path, text.as_bytes()).map_err(|source| DocumentError::Write {
            path: path.to_owned(),
            source,
        })
    }

    /// Compact bytes for the undo stack.
    pub(crate) fn to_snapshot(&self) -> Vec<u8> {
        serde_json::to_vec(self).expect("documents always serialize")
    }

    /// Restores a snapshot made by [`Self::to_snapshot`].
    pub(crate) fn from_snapshot(bytes: &[u8]) -> Self {
        let mut doc: Self = serde_json::from_slice(bytes).expect("snapshots are valid documents");
        validate::link_tree(&mut doc.tree, doc.min_shape_px)
            .expect("snapshots are valid documents");
        doc
    }

    /// Where the photo is, given where the document is.
    pub fn photo_path(&self, document_path: &Path) -> PathBuf {
        let dir = document_path.parent().unwrap_or(Path::new(""));
        dir.join(&self.photo.path)
    }

    /// The original photo a rectified document photo was made from
    /// ([`Facade::rectified_from`]), resolved against the document's folder like the photo.
    pub fn original_photo_path(&self, document_path: &Path) -> Option<PathBuf> {
        let dir = document_path.parent().unwrap_or(Path::new(""));
        self.rectified_from().map(|from| dir.join(&from.path))
    }

    /// The files the document stands on, which no output of a command reading it may
    /// replace: the document itself, its photo and the original photo, if any.
    pub fn input_paths(&self, document_path: &Path) -> Vec<PathBuf> {
        let mut paths = vec![document_path.to_path_buf(), self.photo_path(document_path)];
        paths.extend(self.original_photo_path(document_path));
        paths
    }

    /// Checks that the photo exists and has the recorded content hash.
    pub fn verify_photo(&self, document_path: &Path) -> Result<PathBuf, PhotoError> {
        let path = self.photo_path(document_path);
        let found = content_hash(&path).map_err(|source| PhotoError::Missing {
            path: path.clone(),
            source,
        })?;
        if found != self.photo.content_hash {
            return Err(PhotoError::Changed {
                path,
                expected: self.photo.content_hash.clone(),
                found,
            });
        }
        Ok(path)
    }
}

/// Puts arrays of plain numbers (rectangles, points, member lists) on one line, so the pretty
/// form stays short: `"rect": [0.0, 0.0, 64.0, 48.0]`.
fn compact_number_arrays(pretty: &str) -> String {
    let lines: Vec<&str> = pretty.lines().collect();
    let mut out = String::with_capacity(pretty.len());
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i];
        if line.ends_with('[') {
            let mut j = i + 1;
            let mut items = Vec::new();
            while j < lines.len() {
                let t = lines[j].trim();
                let v = t.strip_suffix(',').unwrap_or(t);
                if v.parse::<f64>().is_ok() {
                    items.push(v);
                    j += 1;
                } else {
                    break;
                }
            }
            if !items.is_empty() && j < lines.len() && lines[j].trim_start().starts_with(']') {
                out.push_str(line);
                out.push_str(&items.join(", "));
                out.push_str(lines[j].trim_start());
                out.push('\n');
                i = j + 1;
                continue;
            }
        }
        out.push_str(line);
        out.push('\n');
        i += 1;
    }
    out.pop();
    out
}

/// A document parse failure before a file name is attached.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParseError {
    #[error("{0}")]
    Syntax(String),
    #[error("format version {0} is newer than this build's {FORMAT_VERSION}")]
    FutureVersion(u64),
    #[error("{0}")]
    Invalid(Problem),
}

impl ParseError {
    /// Attaches the file name.
    pub fn at(self, path: &Path) -> DocumentError {
        let path = path.to_owned();
        match self {
            Self::Syntax(message) => DocumentError::Syntax { path, message },
            Self::FutureVersion(found) => DocumentError::FutureVersion { path, found },
            Self::Invalid(problem) => DocumentError::Invalid { path, problem },
        }
    }
}

/// `sha256:` and the hex digest of a file's bytes, read in chunks. Only regular files are read
/// (a FIFO or `/dev/zero` as a photo would block or never end).
pub fn content_hash(path: &Path) -> io::Result<String> {
    let (mut file, _) = crate::files::open_input(path, u64::MAX).map_err(|e| match e {
        InputError::Open { source, .. } => source,
        other => io::Error::new(io::ErrorKind::InvalidInput, other.to_string()),
    })?;
    let mut hasher = Sha256::new();
    let mut buf = vec![0u8; 1 << 16];
    loop {
        let n = file.read(&mut buf)?;
        if n == 0 {
            break;
        }
        hasher.update(&buf[..n]);
    }
    Ok(content_hash_finish(hasher))
}

/// `sha256:` and the hex digest of bytes in memory.
pub fn content_hash_of(bytes: &[u8]) -> String {
    content_hash_finish(Sha256::new_with_prefix(bytes))
}

fn content_hash_finish(hasher: Sha256) -> String {
    let digest = hasher.finalize();
    let mut s = String::with_capacity(7 + 64);
    s.push_str("sha256:");
    for b in digest {
        s.push_str(&format!("{b:02x}"));
    }
    s
}

/// Removes `.NAME.PID.N.tmp` files in `dir` left by saves of `NAME` whose process is gone (a
/// crash or a kill mid-save). Only where running processes can be listed (`/proc`).
fn remove_stale_temporaries(dir: &Path, name: &str) {
    let proc = Path::new("/proc/self");
    if !proc.exists() {
        return;
    }
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    let prefix = format!(".{name}.");
    for entry in entries.flatten() {
        let file_name = entry.file_name();
        let Some(rest) = file_name
            .to_str()
            .and_then(|f| f.strip_prefix(&prefix))
            .and_then(|f| f.strip_suffix(".tmp"))
        else {
            continue;
        };
        let Some((pid, n)) = rest.split_once('.') else {
            continue;
        };
        let (Ok(pid), true) = (pid.parse::<u32>(), n.chars().all(|c| c.is_ascii_digit())) else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = fs::remove_file(entry.path());
        }
    }
}

/// Whether a file error is the user's to fix by naming another path or changing a folder (one
/// they may not write to, a file where a folder was named, a missing folder, a read-only disk),
/// as opposed to a full disk or a device error: the CLI's exit code 2 against 1.
pub fn file_error_is_users(kind: io::ErrorKind) -> bool {
    use io::ErrorKind as K;
    matches!(
        kind,
        K::PermissionDenied
            | K::NotFound
            | K::NotADirectory
            | K::IsADirectory
            | K::ReadOnlyFilesystem
            | K::InvalidFilename
    )
}

/// Writes `bytes` to `path` atomically (temporary file in the same folder, flush, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> io::Result<()> {
    write_atomic_with(path, |f| f.write_all(bytes))
}

/// Like [`write_atomic`], with the content written by `write`. If `write` fails, the temporary
/// file is removed and `path` is untouched. A replaced file's permissions are kept, and
/// temporaries that an earlier, killed save of the same name left behind are removed.
pub fn write_atomic_with(
    path: &Path,
    write: impl FnOnce(&mut File) -> io::Result<()>,
) -> io::Result<()> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let dir = crate::files::folder_of(path);
    let name = path
        .file_name()
        .ok_or_else(|| io::Error::new(io::ErrorKind::InvalidInput, "the path has no file name"))?;
    let n = COUNTER.fetch_add(1, Ordering::Relaxed);
    let tmp = dir.join(format!(
        ".{}.{}.{n}.tmp",
        name.to_string_lossy(),
        std::process::id()
    ));
    remove_stale_temporaries(&dir, &name.to_string_lossy());
    let kept_permissions = fs::metadata(path)
        .ok()
        .filter(fs::Metadata::is_file)
        .map(|m| m.permissions());
    let result = (|| {
        let mut file = OpenOptions::new().write(true).create_new(true).open(&tmp)?;
        if let Some(permissions) = kept_permissions {
            file.set_permissions(permissions)?;
        }
        write(&mut file)?;
        file.sync_all()?;
        drop(file);
        fs::rename(&tmp, path)?;
        // Make the rename itself durable; not every platform can open a folder, so this is best effort.
        if let Ok(d) = File::open(&dir) {
            let _ = d.sync_all();
        }
        Ok(())
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    result
}
