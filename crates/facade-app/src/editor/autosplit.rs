//! Automatic splitting from the editor, on a worker thread so the window never freezes: the
//! photo's luminance is decoded once in the background; split-x / split-y of the selected leaves
//! and full auto-subdivision produce a new document that replaces the old one as one undo step.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::mpsc::{Receiver, channel};
use std::time::Instant;

use facade_core::{Axis, Facade, ShapeId};
use facade_split::{LoadLimits, Luma, Params, Region, SubdivideOptions};

/// What a job computes.
#[derive(Clone, Debug, PartialEq)]
pub enum AutoSplitKind {
    /// Split each of these leaves along the axis at the detected lines.
    Leaves(Axis, Vec<ShapeId>),
    /// Split the whole photo into floors and tiles, with groups of similar tiles.
    Subdivide,
    /// Split each of these leaves into floors and tiles (detected in the leaf alone); the rest
    /// of the document is kept.
    SubdivideLeaves(Vec<ShapeId>),
    /// Propose groups of similar leaves for the user to accept (the document is not changed).
    SuggestGroups,
    /// Detect the windows and doors on the whole photo and model these leaves (all leaves when
    /// empty) around them: recessed glass windows, recessed doors. Edited leaves are kept.
    Model(Vec<ShapeId>),
}

/// What a finished job produced.
pub struct JobResult {
    /// The new document, for jobs that change it.
    pub doc: Option<Facade>,
    /// Proposed groups of similar leaves.
    pub suggestions: Vec<Vec<ShapeId>>,
    pub message: String,
}

enum Outcome {
    Luma(PhotoKey, Arc<Luma>),
    Done(Box<JobResult>),
    Failed(String),
}

/// A running background job.
pub struct Job {
    rx: Receiver<Outcome>,
    pub label: String,
    pub started: Instant,
}

/// Which photo a cached luminance is of: its path and the content hash the document records.
type PhotoKey = (PathBuf, String);

/// The editor's photo luminance and at most one running job.
#[derive(Default)]
pub struct AutoSplitter {
    /// The luminance of the photo it was decoded from: used only for a document over that
    /// photo (a rectified or another document has its own; the cache used to be kept across
    /// them, so every automatic split after a rectification failed on the old photo's size).
    pub luma: Option<(PhotoKey, Arc<Luma>)>,
    pub job: Option<Job>,
}

impl AutoSplitter {
    /// Starts a job on a copy of `doc`; refused while another runs.
    pub fn start(
        &mut self,
        doc: &Facade,
        photo: PathBuf,
        kind: AutoSplitKind,
    ) -> Result<(), String> {
        if self.job.is_some() {
            return Err("an automatic split is already running".into());
        }
        let (tx, rx) = channel();
        let key: PhotoKey = (photo.clone(), doc.photo().content_hash.clone());
        let luma = self
            .luma
            .as_ref()
            .filter(|(k, _)| *k == key)
            .map(|(_, l)| l.clone());
        let doc = doc.clone();
        let label = match &kind {
            AutoSplitKind::Leaves(axis, l) => format!("auto-split {axis} of {} shape(s)", l.len()),
            AutoSplitKind::Subdivide => "auto-subdivide".to_owned(),
            AutoSplitKind::SubdivideLeaves(l) => format!("auto-subdivide {} shape(s)", l.len()),
            AutoSplitKind::SuggestGroups => "suggest groups".to_owned(),
            AutoSplitKind::Model(l) if l.is_empty() => "auto model".to_owned(),
            AutoSplitKind::Model(l) => format!("auto model of {} shape(s)", l.len()),
        };
        std::thread::Builder::new()
            .name("auto-split".into())
            .spawn(move || {
                if let AutoSplitKind::Model(leaves) = &kind {
                    let _ = tx.send(match auto_model(&doc, &photo, leaves) {
                        Ok(r) => Outcome::Done(Box::new(r)),
                        Err(e) => Outcome::Failed(e),
                    });
                    return;
                }
                let luma = match luma {
                    Some(l) => l,
                    None => match crate::service::read_luma(&photo) {
                        Ok(l) => {
                            let l = Arc::new(l);
                            let _ = tx.send(Outcome::Luma(key, l.clone()));
                            l
                        }
                        Err(e) => {
                            let _ = tx.send(Outcome::Failed(format!("{e:#}")));
                            return;
                        }
                    },
                };
                let _ = tx.send(match run(&doc, &luma, &kind) {
                    Ok(r) => Outcome::Done(Box::new(r)),
                    Err(e) => Outcome::Failed(e),
                });
            })
            .map_err(|e| format!("cannot start a worker thread: {e}"))?;
        self.job = Some(Job {
            rx,
            label,
            started: Instant::now(),
        });
        Ok(())
    }

    /// Collects a finished job, if one finished.
    pub fn poll(&mut self) -> Option<Result<JobResult, String>> {
        let job = self.job.as_ref()?;
        let mut result = None;
        while let Ok(o) = job.rx.try_recv() {
            match o {
                Outcome::Luma(k, l) => self.luma = Some((k, l)),
                Outcome::Done(r) => result = Some(Ok(*r)),
                Outcome::Failed(e) => result = Some(Err(e)),
            }
        }
        if result.is_some() {
            self.job = None;
        }
        result
    }
}

/// Auto model: the photo decoded in colour, elements detected on all of it, the leaves
/// modeled (see `facade_split::model_leaves`).
fn auto_model(
    doc: &Facade,
    photo: &std::path::Path,
    leaves: &[ShapeId],
) -> Result<JobResult, String> {
    let (luma, rgb, _) =
        crate::service::read_photo(photo, LoadLimits::default()).map_err(|e| format!("{e:#}"))?;
    if (luma.width_px(), luma.height_px()) != (doc.photo().width_px, doc.photo().height_px) {
        return Err(size_differs(
            photo,
            (luma.width_px(), luma.height_px()),
            doc,
        ));
    }
    let options = facade_split::BuildOptions::default();
    let elements =
        facade_split::detect_elements_rgb(luma.view(), rgb.as_deref(), &options.elements)
            .map_err(|e| e.to_string())?;
    let targets: Vec<ShapeId> = if leaves.is_empty() {
        doc.tree().leaves().map(|l| l.id).collect()
    } else {
        leaves
            .iter()
            .flat_map(|&s| doc.tree().leaves_under(s))
            .collect()
    };
    let m = facade_split::model_leaves(doc, &elements, &targets, &options)
        .map_err(|e| e.to_string())?;
    let mut message = format!("{} window(s) and {} door(s) modeled", m.windows, m.doors);
    let mut modeled = m.doc;
    // A document still at the default scale gets the one `facade build` would give it (the
    // storey pitch as 3.2 m), when the whole facade is modeled; a scale the user set is kept.
    let default_scale = (doc.metres_per_px() - Facade::DEFAULT_METRES_PER_PX).abs()
        <= 1e-9 * Facade::DEFAULT_METRES_PER_PX;
    // The whole facade: nothing selected, or the root (a first click on a new document's photo
    // selects it).
    let whole = leaves.is_empty() || leaves.contains(&doc.tree().root());
    if whole && default_scale {
        let width = f64::from(doc.photo().width_px);
        if let (mpp, facade_split::ScaleSource::StoreyPitch { pitch_px, storey_m }) =
            facade_split::choose_scale(&elements, width, options.scale)
        {
            modeled.set_metres_per_px(mpp).map_err(|e| e.to_string())?;
            message.push_str(&format!(
                "; scale {mpp:.4} m/px from the median storey pitch {pitch_px:.1} px = \
                 {storey_m} m"
            ));
        }
    }
    if m.skipped_edited > 0 {
        message.push_str(&format!(
            "; {} shape(s) already edited or modeled kept as they were",
            m.skipped_edited
        ));
    }
    if let Some(note) = elements.threshold_note(options.elements.min_score) {
        message.push_str(&format!("; {note}"));
    }
    Ok(JobResult {
        doc: Some(modeled),
        suggestions: Vec::new(),
        message,
    })
}

fn run(doc: &Facade, luma: &Luma, kind: &AutoSplitKind) -> Result<JobResult, String> {
    let params = Params::default();
    let image = luma.view();
    if (image.width_px(), image.height_px()) != (doc.photo().width_px, doc.photo().height_px) {
        return Err(size_differs(
            &doc.photo().path,
            (image.width_px(), image.height_px()),
            doc,
        ));
    }
    match kind {
        AutoSplitKind::Subdivide => {
            // Groups are proposed for the user to accept, not made silently.
            let options = SubdivideOptions {
                groups: false,
                ..SubdivideOptions::default()
            };
            let built =
                facade_split::subdivide(image, doc.photo().clone(), doc.metres_per_px(), &options)
                    .map_err(|e| e.to_string())?;
            // The new tree; every other field of the document (materials, light, camera,
            // settings, minimum shape size, rectification) kept.
            let new = doc.with_structure_of(&built).map_err(|e| e.to_string())?;
            let suggestions = facade_split::groups::propose_groups(image, &new);
            let msg = format!(
                "{} leaves, {} suggested groups",
                new.tree().leaves().count(),
                suggestions.len()
            );
            Ok(JobResult {
                doc: Some(new),
                suggestions,
                message: msg,
            })
        }
        AutoSplitKind::SubdivideLeaves(leaves) => {
            let mut new = doc.clone();
            let mut made = 0;
            // One batch of edits, checked once.
            new.batch(|new| {
                for &leaf in leaves {
                    if !new.tree().get(leaf).is_some_and(|s| s.is_leaf()) {
                        continue;
                    }
                    facade_split::subdivide::subdivide_leaf(new, leaf, image, &params)?;
                    made += 1;
                }
                Ok::<_, facade_split::SplitError>(())
            })
            .map_err(|e| e.to_string())?;
            let (before, leaves_now) = (doc.tree().leaves().count(), new.tree().leaves().count());
            Ok(JobResult {
                doc: Some(new),
                suggestions: Vec::new(),
                message: format!(
                    "{made} selected shape(s) subdivided (with the members of their groups); \
                     {before} -> {leaves_now} leaves"
                ),
            })
        }
        AutoSplitKind::Leaves(axis, leaves) => {
            let mut new = doc.clone();
            let mut lines = 0;
            for &leaf in leaves {
                let Some(shape) = new.tree().get(leaf) else {
                    continue;
                };
                if !shape.is_leaf() {
                    continue;
                }
                let region = Region::from_rect(shape.rect, image.width_px(), image.height_px());
                let found = facade_split::detect_axis(image, region, *axis, &params)
                    .map_err(|e| e.to_string())?;
                let positions = found.positions_px();
                if !positions.is_empty() && new.split(leaf, *axis, &positions).is_ok() {
                    lines += positions.len();
                }
            }
            Ok(JobResult {
                doc: Some(new),
                suggestions: Vec::new(),
                message: format!("{lines} split line(s) found"),
            })
        }
        AutoSplitKind::Model(_) => Err("auto model runs on its own path".into()),
        AutoSplitKind::SuggestGroups => {
            let suggestions: Vec<Vec<ShapeId>> = facade_split::groups::propose_groups(image, doc)
                .into_iter()
                .map(|g| {
                    g.into_iter()
                        .filter(|s| doc.group_of(*s).is_none())
                        .collect::<Vec<_>>()
                })
                .filter(|g| g.len() >= 2)
                .collect();
            let message = format!("{} group(s) of similar tiles proposed", suggestions.len());
            Ok(JobResult {
                doc: None,
                suggestions,
                message,
            })
        }
    }
}

/// The photo at `path` is `found` (width, height) but `doc` records another size: said as
/// check and render say it.
fn size_differs(path: &std::path::Path, found: (u32, u32), doc: &Facade) -> String {
    let recorded = (doc.photo().width_px, doc.photo().height_px);
    format!(
        "{}; make a new document from it",
        facade_core::PhotoError::size_differs(path, found, recorded)
    )
}
