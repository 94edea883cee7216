//! One policy for the files a command reads and writes.
//!
//! Outputs: a path that is one of the command's inputs is refused; so is anything that exists
//! but is not a regular file (a folder, a FIFO, a device, a socket) and a symbolic link (it is
//! never followed: name its target instead); an existing regular file is replaced only with
//! `force`; the folder must exist. Every output of a command is checked before any work starts,
//! and two outputs of one command may not be the same file. Writes are atomic (see
//! [`crate::write_atomic`]) and keep the replaced file's permissions.
//!
//! Inputs: opened only when they are regular files (a FIFO or `/dev/zero` would block or never
//! end), and only up to a stated size.

use std::fs;
use std::path::{Path, PathBuf};

/// Why an output path is refused. Every variant is the user's to fix (exit code 2).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum OutputError {
    #[error("refusing to write {}: it is the input {}; choose another output path", path.display(), input.display())]
    IsInput { path: PathBuf, input: PathBuf },
    #[error("refusing to write {}: it is {kind}, not a regular file", path.display())]
    NotRegular { path: PathBuf, kind: &'static str },
    #[error("refusing to write {}: it is a symbolic link; name the file it points to", path.display())]
    Symlink { path: PathBuf },
    #[error("{} exists; pass --force to replace it", path.display())]
    Exists { path: PathBuf },
    #[error("cannot write {}: the folder {} does not exist", path.display(), folder.display())]
    NoFolder { path: PathBuf, folder: PathBuf },
    #[error("{} is named as two outputs of one command; give each output its own path", path.display())]
    Duplicate { path: PathBuf },
    #[error("cannot write {}: no file can be made in the folder {} ({detail})", path.display(), folder.display())]
    Unwritable {
        path: PathBuf,
        folder: PathBuf,
        detail: String,
        /// Whose the failure is ([`crate::file_error_is_users`]): a full disk is not the user's.
        kind: std::io::ErrorKind,
    },
}

impl OutputError {
    /// Whether the user is to fix it (exit 2): every refusal, and a folder that cannot be
    /// written for a reason of theirs; not a full disk or a device error.
    pub fn is_bad_input(&self) -> bool {
        match self {
            Self::Unwritable { kind, .. } => crate::file_error_is_users(*kind),
            _ => true,
        }
    }
}

/// Why an input file is refused before it is read.
#[derive(Debug, thiserror::Error)]
pub enum InputError {
    #[error("cannot read {}", path.display())]
    Open {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{} is {kind}, not a regular file; only regular files are read", path.display())]
    NotRegular { path: PathBuf, kind: &'static str },
    #[error("{} is {size} bytes; files over {max} bytes are refused", path.display())]
    TooLarge { path: PathBuf, size: u64, max: u64 },
}

/// What an accepted output path holds now.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputState {
    /// Nothing: the file will be created.
    New,
    /// A regular file that will be replaced (only with `force`).
    Replaced,
}

/// The kind of a non-regular file, in words.
fn kind_of(meta: &fs::Metadata) -> &'static str {
    let t = meta.file_type();
    if t.is_dir() {
        return "a folder";
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::FileTypeExt as _;
        if t.is_fifo() {
            return "a FIFO";
        }
        if t.is_char_device() || t.is_block_device() {
            return "a device";
        }
        if t.is_socket() {
            return "a socket";
        }
    }
    "not a regular file"
}

/// The identity of an existing file (device and inode), the same through any link or path.
#[cfg(unix)]
fn file_id(meta: &fs::Metadata) -> Option<(u64, u64)> {
    use std::os::unix::fs::MetadataExt as _;
    Some((meta.dev(), meta.ino()))
}

#[cfg(not(unix))]
fn file_id(_meta: &fs::Metadata) -> Option<(u64, u64)> {
    None
}

/// The files a command reads, by identity, looked up once: every output of a batch is checked
/// against all of its inputs ([`check_output_in`]) without a pass over the inputs each time.
#[derive(Debug, Default)]
pub struct InputSet {
    ids: std::collections::HashMap<(u64, u64), PathBuf>,
}

impl InputSet {
    /// The existing files among `inputs` (one that cannot be read is no file to protect).
    pub fn new(inputs: &[&Path]) -> Self {
        let mut ids = std::collections::HashMap::with_capacity(inputs.len());
        for input in inputs {
            if let Some(id) = fs::metadata(input).ok().as_ref().and_then(file_id) {
                ids.entry(id).or_insert_with(|| input.to_path_buf());
            }
        }
        Self { ids }
    }

    /// True when `path` is one of the inputs (the same file through any link or path).
    pub fn contains(&self, path: &Path) -> bool {
        fs::metadata(path).is_ok_and(|m| self.find(&m).is_some())
    }

    /// The input that is the file `meta` describes, if any.
    fn find(&self, meta: &fs::Metadata) -> Option<&Path> {
        file_id(meta).and_then(|id| self.ids.get(&id).map(PathBuf::as_path))
    }
}

/// The decode limits every command shares for photos: the largest width or height in pixels.
/// A header beyond it is refused before any pixel buffer exists. 16384 px is also the largest
/// texture most GPUs take.
pub const MAX_PHOTO_SIDE_PX: u32 = 16_384;
/// The largest decoded photo buffer, in bytes (2 GiB: a 16384 x 16384 RGB16 photo is 1.5 GiB).
pub const MAX_PHOTO_DECODED_BYTES: u64 = 2 << 30;
/// The largest image file any command reads (photos, skies), in bytes.
pub const MAX_PHOTO_FILE_BYTES: u64 = 512 << 20;

/// How far from the end of a JPEG file its end-of-image marker is looked for (trailers after
/// it, such as multi-picture data, are common).
pub const JPEG_TAIL_BYTES: u64 = 1 << 16;

/// True for a JPEG whose first bytes are `head` (it starts with SOI, `FF D8`) and whose last
/// [`JPEG_TAIL_BYTES`] (or fewer), `tail`, hold no EOI marker (`FF D9`): a decoder would fill
/// the missing part silently. Entropy-coded data never holds `FF D9` (every `FF` there is
/// stuffed), so a cut file has none near its end.
pub fn jpeg_is_truncated(head: &[u8], tail: &[u8]) -> bool {
    head.starts_with(&[0xFF, 0xD8]) && !tail.windows(2).any(|w| w == [0xFF, 0xD9])
}

/// [`jpeg_is_truncated`] of a whole file's bytes.
pub fn jpeg_bytes_truncated(bytes: &[u8]) -> bool {
    let start = (bytes.len() as u64).saturating_sub(JPEG_TAIL_BYTES).max(2) as usize;
    jpeg_is_truncated(bytes, bytes.get(start..).unwrap_or(&[]))
}

/// Checks one output path against the policy (see the module docs).
pub fn check_output(
    path: &Path,
    inputs: &[&Path],
    force: bool,
) -> Result<OutputState, OutputError> {
    check_output_in(path, &InputSet::new(inputs), force)
}

/// [`check_output`] against a batch's inputs looked up once.
pub fn check_output_in(
    path: &Path,
    inputs: &InputSet,
    force: bool,
) -> Result<OutputState, OutputError> {
    let owned = || path.to_owned();
    match fs::symlink_metadata(path) {
        Ok(meta) if meta.file_type().is_symlink() => Err(OutputError::Symlink { path: owned() }),
        Ok(meta) if !meta.is_file() => Err(OutputError::NotRegular {
            path: owned(),
            kind: kind_of(&meta),
        }),
        Ok(meta) => {
            if let Some(input) = inputs.find(&meta) {
                return Err(OutputError::IsInput {
                    path: owned(),
                    input: input.to_path_buf(),
                });
            }
            if force {
                Ok(OutputState::Replaced)
            } else {
                Err(OutputError::Exists { path: owned() })
            }
        }
        Err(_) => {
            let folder = folder_of(path);
            if folder.is_dir() {
                Ok(OutputState::New)
            } else {
                Err(OutputError::NoFolder {
                    path: owned(),
                    folder,
                })
            }
        }
    }
}

/// Checks that no two outputs of one command are the same path (compared as absolute paths).
pub fn check_distinct(outputs: &[&Path]) -> Result<(), OutputError> {
    let mut seen = std::collections::HashSet::with_capacity(outputs.len());
    for p in outputs {
        let abs = std::path::absolute(p).unwrap_or_else(|_| p.to_path_buf());
        if !seen.insert(abs) {
            return Err(OutputError::Duplicate {
                path: p.to_path_buf(),
            });
        }
    }
    Ok(())
}

/// Checks every output of a command before any work: no two the same path
/// ([`check_distinct`]), each against the policy ([`check_output`]), and each output's folder
/// once for a file made and removed there ([`probe_folder`]), so a command with two outputs
/// (a render's PNG and EXR) does not write the first and then fail on the second's folder.
pub fn check_outputs(outputs: &[&Path], inputs: &[&Path], force: bool) -> Result<(), OutputError> {
    check_distinct(outputs)?;
    for p in outputs {
        check_output(p, inputs, force)?;
    }
    let mut probed = std::collections::HashSet::new();
    for p in outputs {
        let folder = folder_of(p);
        if probed.insert(folder.clone()) {
            probe_folder(&folder).map_err(|e| OutputError::Unwritable {
                path: p.to_path_buf(),
                folder,
                detail: e.to_string(),
                kind: e.kind(),
            })?;
        }
    }
    Ok(())
}

/// The folder a file at `path` is written in (`.` for a bare name).
pub(crate) fn folder_of(path: &Path) -> PathBuf {
    match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_owned(),
        _ => PathBuf::from("."),
    }
}

/// Makes a new, empty file in `folder` and removes it again: whether the atomic write's
/// temporary file can be made there (a folder the user may not write to, a read-only disk).
pub fn probe_folder(folder: &Path) -> std::io::Result<()> {
    use std::sync::atomic::{AtomicU64, Ordering};
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let probe = folder.join(format!(
        ".facade-probe-{}-{}",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .open(&probe)?;
    fs::remove_file(&probe)
}

/// Opens `path` for reading only if it is a regular file of at most `max_bytes`; returns the
/// file and its size. Special files are refused before anything blocks on them.
pub fn open_input(path: &Path, max_bytes: u64) -> Result<(fs::File, u64), InputError> {
    let open_err = |source| InputError::Open {
        path: path.to_owned(),
        source,
    };
    let meta = fs::metadata(path).map_err(open_err)?;
    if !meta.is_file() {
        return Err(InputError::NotRegular {
            path: path.to_owned(),
            kind: kind_of(&meta),
        });
    }
    if meta.len() > max_bytes {
        return Err(InputError::TooLarge {
            path: path.to_owned(),
            size: meta.len(),
            max: max_bytes,
        });
    }
    let file = fs::File::open(path).map_err(open_err)?;
    Ok((file, meta.len()))
}

/// The bytes of `path`, read only when it is a regular file of at most `max_bytes`
/// ([`open_input`]); a failed read is an [`InputError::Open`] with its cause.
pub fn read_input(path: &Path, max_bytes: u64) -> Result<Vec<u8>, InputError> {
    use std::io::Read as _;
    let (file, size) = open_input(path, max_bytes)?;
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(max_bytes.saturating_add(1))
        .read_to_end(&mut bytes)
        .map_err(|source| InputError::Open {
            path: path.to_owned(),
            source,
        })?;
    Ok(bytes)
}
