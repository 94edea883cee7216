//! Rules under the CLI and the editor: a document's grammar (with its photo's texture
//! signatures), a resize of a document or of a grammar file, and the resized photo.

use std::path::{Path, PathBuf};

use facade_core::rules::{ExtractOptions, Extraction, Grammar, Resized, extract};
use facade_core::{Facade, PhotoRef};
use facade_split::Luma;

use crate::cli::BadInput;

/// A decoded source photo: 8-bit RGB and its luminance.
pub struct SourcePhoto {
    pub rgb: Vec<u8>,
    pub luma: Luma,
}

impl SourcePhoto {
    pub fn size_px(&self) -> (u32, u32) {
        (self.luma.width_px(), self.luma.height_px())
    }

    /// From decoded pixels (grey photos become grey RGB).
    pub fn from_pixels(p: crate::service::Pixels) -> Self {
        let rgb = if p.image.channels == 3 {
            p.image.data
        } else {
            p.image.data.iter().flat_map(|&v| [v, v, v]).collect()
        };
        Self { rgb, luma: p.luma }
    }
}

/// Reads the photo at `path`, which must be the one `expected` records (same content hash
/// and size): a changed photo would texture the rules with other pixels. With
/// `allow_changed`, a photo of the recorded size whose content changed is used (the user asked
/// for it: `--allow-changed-photo`); the flag returned says whether it had changed.
pub fn read_source_photo(
    path: &Path,
    expected: &PhotoRef,
    allow_changed: bool,
) -> anyhow::Result<(SourcePhoto, bool)> {
    let pixels = crate::service::read_pixels(path)?;
    let changed = pixels.hash != expected.content_hash;
    let hash = pixels.hash.clone();
    let photo = SourcePhoto::from_pixels(pixels);
    let recorded = (expected.width_px, expected.height_px);
    // The size first: its pixels map to the shapes one to one, so another size cannot be used
    // even when allowed (advising --allow-changed-photo first would only lead to this).
    if photo.size_px() != recorded {
        return Err(BadInput(format!(
            "{}; make a new document from it (facade new or build)",
            facade_core::PhotoError::size_differs(path, photo.size_px(), recorded)
        ))
        .into());
    }
    if changed && !allow_changed {
        return Err(facade_core::PhotoError::Changed {
            path: path.to_owned(),
            expected: expected.content_hash.clone(),
            found: hash,
        }
        .into());
    }
    Ok((photo, changed))
}

/// The grammar of `doc`, terminals kept apart by their textures in `luma`. `document` names
/// the document in the grammar; `photo` is the photo's path as the rules file records it.
pub fn extract_rules(
    doc: &Facade,
    document: &str,
    photo: PathBuf,
    luma: &Luma,
) -> anyhow::Result<Extraction> {
    let signatures = facade_split::tiles::texture_signatures(luma.view(), doc)?;
    Ok(extract(
        doc,
        document,
        photo,
        Some(&signatures),
        &ExtractOptions::default(),
    ))
}

/// What a resize starts from.
pub enum ResizeSource<'a> {
    /// A document's rules, with its own sizes (exact at its own size).
    Document(&'a Extraction),
    /// A grammar alone (mean sizes).
    Rules(&'a Grammar),
}

/// A resized facade with its photo encoded.
pub struct ResizedFacade {
    pub resized: Resized,
    /// The resized photo as PNG (sRGB chunks); `resized.doc` records its hash.
    pub png: Vec<u8>,
    /// Evaluating the rules, synthesizing and encoding the photo: milliseconds.
    pub ms: f64,
}

/// The photo of a resized document at `document`: `STEM.png` beside it.
pub fn resized_photo_beside(document: &Path) -> PathBuf {
    document.with_extension("png")
}

/// Resizes to `width_m` x `height_m` (the source's height when `None`) into a document that is
/// to be saved at `document`, its photo at `photo`: every leaf copies its source tile from
/// `pixels`. Returns the document (its photo's hash still a placeholder) and the photo's RGB.
pub fn resize_rgb(
    source: ResizeSource<'_>,
    pixels: &SourcePhoto,
    width_m: f64,
    height_m: Option<f64>,
    document: &Path,
    photo: &Path,
) -> anyhow::Result<(Resized, Vec<u8>)> {
    let stored = crate::service::stored_photo_path(photo, document)?;
    let resized = match source {
        ResizeSource::Document(e) => e.resize(width_m, height_m, stored),
        ResizeSource::Rules(g) => g.resize(width_m, height_m, stored),
    }
    .map_err(|e| BadInput(e.to_string()))?;
    let rgb = facade_split::tiles::synthesize_photo(
        &pixels.rgb,
        pixels.size_px(),
        &resized.doc,
        &resized.sources,
    )?;
    Ok((resized, rgb))
}

/// [`resize_rgb`], the photo encoded as PNG and its hash recorded in the document.
pub fn resize(
    source: ResizeSource<'_>,
    pixels: &SourcePhoto,
    width_m: f64,
    height_m: Option<f64>,
    document: &Path,
    photo: &Path,
) -> anyhow::Result<ResizedFacade> {
    let start = std::time::Instant::now();
    let (mut resized, rgb) = resize_rgb(source, pixels, width_m, height_m, document, photo)?;
    let (w, h) = (resized.doc.photo().width_px, resized.doc.photo().height_px);
    let png = crate::service::encode_png_rgb(&rgb, w, h)?;
    let mut photo_ref = resized.doc.photo().clone();
    photo_ref.content_hash = facade_core::content_hash_of(&png);
    resized.doc.set_photo(photo_ref)?;
    Ok(ResizedFacade {
        resized,
        png,
        ms: start.elapsed().as_secs_f64() * 1e3,
    })
}

/// The repeats whose copies changed, each once: `Floor 4 to 8 (3 times)`, or `Floor 4 copies`
/// from rules alone.
pub fn changed_counts(counts: &[(String, usize, usize)]) -> Vec<String> {
    let mut seen: Vec<(&(String, usize, usize), usize)> = Vec::new();
    for c in counts.iter().filter(|(_, a, b)| a != b) {
        match seen.iter_mut().find(|(s, _)| *s == c) {
            Some((_, n)) => *n += 1,
            None => seen.push((c, 1)),
        }
    }
    seen.into_iter()
        .map(|((rule, a, b), n)| {
            // From rules alone the source's count is unknown (0).
            let change = if *a == 0 {
                format!("{rule} {b} {}", if *b == 1 { "copy" } else { "copies" })
            } else {
                format!("{rule} {a} to {b}")
            };
            match n {
                1 => change,
                n => format!("{change} ({n} times)"),
            }
        })
        .collect()
}

/// A one-line account of a grammar: rules, repeats and what repeats.
pub fn summary(g: &Grammar) -> String {
    let mut repeats = Vec::new();
    for r in &g.rules {
        if let facade_core::rules::Body::Split { parts, .. } = &r.body {
            for p in parts {
                if let facade_core::rules::Part::Repeat(items) = p {
                    let names: Vec<&str> = items.iter().map(|i| i.symbol.as_str()).collect();
                    repeats.push(format!("{} repeats {}", r.symbol, names.join(" ")));
                }
            }
        }
    }
    let plural =
        |n: usize, one: &str, many: &str| format!("{n} {}", if n == 1 { one } else { many });
    let mut s = format!(
        "{}, {}",
        plural(g.rules.len(), "rule", "rules"),
        plural(repeats.len(), "repeat", "repeats")
    );
    if !repeats.is_empty() {
        let shown: Vec<String> = repeats.iter().take(4).cloned().collect();
        s.push_str(&format!(
            " ({}{})",
            shown.join("; "),
            if repeats.len() > 4 { "; ..." } else { "" }
        ));
    }
    s
}
