//! What a pass declares about itself: its name, its WGSL source, what it reads and writes, when
//! it runs and its settings with their ranges. The plan, the renderer, the shader list, the
//! editor's render-settings panel, the renderer's check of a document's settings and the frame
//! stats all read these descriptors (see [`super::REGISTRY`]), so adding a pass is one file in
//! `passes/`, one WGSL file and one name in the registry.

use facade_core::ranges::Bounds;
use facade_core::{EffectValue, RenderSettings};

use crate::plan::{PassKind, PlanInputs};

/// A texture (or set of textures) a pass reads or writes, for the descriptor's data flow.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Resource {
    /// The uploaded scene: geometry, photo, sky, relief.
    Scene,
    /// The shadow map, kept across frames.
    ShadowMap,
    /// The G-buffer: colour, view normals and depth.
    GBuffer,
    /// The SSAO output (AO, view depth and normal per texel).
    Ao,
    /// The blurred, full-size AO.
    BlurredAo,
    /// The composed linear HDR frame.
    Hdr,
    /// The final 8-bit image. A pass that reads and writes it is a filter: the renderer gives
    /// it a copy of the image to read ([`crate::targets::Targets::output_source`]).
    Output,
    /// The export layers (normals, depth, colour, shape id).
    Layers,
}

/// How a setting is edited and which values it takes.
#[derive(Clone, Copy, Debug)]
pub enum SettingKind {
    /// On or off (stored as 1 or 0 by [`SettingSpec::get`]).
    Switch,
    /// A number within `bounds`; `logarithmic` for a slider over decades.
    Number { bounds: Bounds, logarithmic: bool },
    /// A whole number within `bounds`.
    Whole { bounds: Bounds },
    /// One of a few values, each with its label.
    Choice {
        options: &'static [(f64, &'static str)],
    },
}

/// Where a setting's value lives in the document's [`RenderSettings`].
#[derive(Clone, Copy, Debug)]
pub enum Storage {
    /// A field the document format names (`shadows.map_size_px`), through these functions.
    Field {
        get: fn(&RenderSettings) -> f64,
        set: fn(&mut RenderSettings, f64),
    },
    /// In [`RenderSettings::effects`] under the pass's name and the setting's key, `default`
    /// when the document leaves it out.
    Effect { default: f64 },
}

/// One setting of a pass.
#[derive(Clone, Copy, Debug)]
pub struct SettingSpec {
    /// The setting's name: its JSON path in the render settings for a [`Storage::Field`]
    /// (`ssao.samples`), its key under the pass in `effects` for a [`Storage::Effect`].
    pub key: &'static str,
    /// The editor's label.
    pub label: &'static str,
    /// The editor's hover text (empty for none).
    pub help: &'static str,
    pub kind: SettingKind,
    pub storage: Storage,
    /// Switches, as (pass, key), that must be on for this setting to matter (the editor greys
    /// it out otherwise).
    pub needs: &'static [(PassKind, &'static str)],
}

/// Why a document's setting does not fit its pass's declaration.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SettingError {
    #[error("render setting effects.{pass}: no pass is named {pass:?} (passes: {known})")]
    UnknownPass { pass: String, known: String },
    #[error(
        "render setting effects.{pass}.{key}: pass {pass} has no such setting (it has: {known})"
    )]
    UnknownSetting {
        pass: String,
        key: String,
        known: String,
    },
    #[error("render setting effects.{pass}.{key}: {why}")]
    BadValue {
        pass: String,
        key: String,
        why: String,
    },
}

impl SettingSpec {
    /// The value in `settings` (the default when an effect is left out), brought into the
    /// setting's range so a renderer stays finite whatever it is given.
    pub fn get(&self, pass: PassKind, settings: &RenderSettings) -> f64 {
        let raw = match self.storage {
            Storage::Field { get, .. } => get(settings),
            Storage::Effect { default } => settings
                .effect(pass.label(), self.key)
                .map_or(default, EffectValue::as_f64),
        };
        self.fit(raw).unwrap_or_else(|_| self.default_value())
    }

    /// Whether the setting is on (for a [`SettingKind::Switch`]).
    pub fn is_on(&self, pass: PassKind, settings: &RenderSettings) -> bool {
        self.get(pass, settings) != 0.0
    }

    /// Sets the value (brought into range first); a value that cannot be brought into range
    /// (NaN) leaves `settings` as it was.
    pub fn set(&self, pass: PassKind, settings: &mut RenderSettings, value: f64) {
        let Ok(value) = self.fit(value) else {
            return;
        };
        match self.storage {
            Storage::Field { set, .. } => set(settings, value),
            Storage::Effect { .. } => {
                let v = match self.kind {
                    SettingKind::Switch => EffectValue::Switch(value != 0.0),
                    _ => EffectValue::Number(value),
                };
                settings.set_effect(pass.label(), self.key, v);
            }
        }
    }

    /// The value of a document that does not set it.
    pub fn default_value(&self) -> f64 {
        match self.storage {
            Storage::Field { get, .. } => get(&RenderSettings::default()),
            Storage::Effect { default } => default,
        }
    }

    /// Whether the editor's slider changes it continuously (drags coalesce into one undo step).
    pub fn is_slider(&self) -> bool {
        matches!(
            self.kind,
            SettingKind::Number { .. } | SettingKind::Whole { .. }
        )
    }

    /// `value` within the setting's range (clamped, rounded, or snapped to the nearest choice).
    fn fit(&self, value: f64) -> Result<f64, String> {
        if !value.is_finite() {
            return Err(format!("{value} is not a finite number"));
        }
        Ok(match self.kind {
            SettingKind::Switch => f64::from(u8::from(value != 0.0)),
            SettingKind::Number { bounds, .. } => bounds.clamp(value),
            SettingKind::Whole { bounds } => bounds.clamp(value.round()),
            SettingKind::Choice { options } => options
                .iter()
                .map(|&(v, _)| v)
                .min_by(|a, b| (a - value).abs().total_cmp(&(b - value).abs()))
                .unwrap_or(value),
        })
    }

    /// Whether a document's stored value is one this setting takes as it is.
    fn accepts(&self, value: EffectValue) -> Result<(), String> {
        match (self.kind, value) {
            (SettingKind::Switch, EffectValue::Switch(_)) => Ok(()),
            (SettingKind::Switch, EffectValue::Number(v)) => {
                Err(format!("a switch takes true or false, got {v}"))
            }
            (_, EffectValue::Switch(on)) => Err(format!("a number is expected, got {on}")),
            (SettingKind::Number { bounds, .. }, EffectValue::Number(v)) => {
                bounds.check(v).map(|_| ()).map_err(|e| e.to_string())
            }
            (SettingKind::Whole { bounds }, EffectValue::Number(v)) => {
                bounds.check(v).map_err(|e| e.to_string())?;
                if v.fract() == 0.0 {
                    Ok(())
                } else {
                    Err(format!("a whole number is expected, got {v}"))
                }
            }
            (SettingKind::Choice { options }, EffectValue::Number(v)) => {
                if options.iter().any(|&(o, _)| o == v) {
                    Ok(())
                } else {
                    let list: Vec<String> = options.iter().map(|(o, _)| o.to_string()).collect();
                    Err(format!("one of {} is expected, got {v}", list.join(", ")))
                }
            }
        }
    }
}

/// Everything a pass declares; one `static` per pass file, listed in [`super::REGISTRY`].
pub struct PassDescriptor {
    pub kind: PassKind,
    /// One line on what the pass does (the stats and the editor's hover texts show it).
    pub summary: &'static str,
    /// The pass's WGSL source (`shaders/<name>.wgsl`; the common part is prepended).
    pub shader: &'static str,
    /// Passes whose WGSL (functions and bindings) this pass's module also holds, between the
    /// common part and its own: the compose evaluates the blur.
    pub includes: &'static [PassKind],
    pub reads: &'static [Resource],
    pub writes: &'static [Resource],
    pub settings: &'static [SettingSpec],
    /// Why the pass does not run in a frame with these inputs; none when it runs.
    pub skip: fn(&PlanInputs<'_>) -> Option<&'static str>,
    /// Creates the pass's pipelines.
    pub create: fn(&super::PassSetup<'_>) -> Box<dyn super::Pass>,
}

impl PassDescriptor {
    /// The setting named `key`.
    pub fn setting(&self, key: &str) -> Option<&'static SettingSpec> {
        self.settings.iter().find(|s| s.key == key)
    }

    /// Whether the pass filters the image: it reads and writes [`Resource::Output`].
    pub fn filters_output(&self) -> bool {
        self.reads.contains(&Resource::Output) && self.writes.contains(&Resource::Output)
    }
}

impl std::fmt::Debug for PassDescriptor {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PassDescriptor")
            .field("kind", &self.kind)
            .field("reads", &self.reads)
            .field("writes", &self.writes)
            .field("settings", &self.settings.len())
            .finish()
    }
}

/// The value of the switch `(pass, key)` in `settings` (false when no such switch exists).
pub fn switch_on(settings: &RenderSettings, pass: PassKind, key: &str) -> bool {
    super::descriptor_of(pass)
        .and_then(|d| d.setting(key))
        .is_some_and(|s| s.is_on(pass, settings))
}

/// Checks a document's pass settings against the passes' declarations: every entry of
/// [`RenderSettings::effects`] names a pass and one of its settings kept there, with a value of
/// the right kind inside its range. (The fields the format names are checked by
/// `facade_core::validate::render`, against the same ranges.)
pub fn check_settings(settings: &RenderSettings) -> Result<(), SettingError> {
    let names = |it: &mut dyn Iterator<Item = &'static str>| it.collect::<Vec<_>>().join(", ");
    for (pass, entries) in &settings.effects {
        let Some(d) = super::REGISTRY.iter().find(|d| d.kind.label() == pass) else {
            return Err(SettingError::UnknownPass {
                pass: pass.clone(),
                known: names(&mut super::REGISTRY.iter().map(|d| d.kind.label())),
            });
        };
        let effects = || {
            d.settings
                .iter()
                .filter(|s| matches!(s.storage, Storage::Effect { .. }))
        };
        for (key, value) in entries {
            let Some(spec) = effects().find(|s| s.key == key) else {
                return Err(SettingError::UnknownSetting {
                    pass: pass.clone(),
                    key: key.clone(),
                    known: names(&mut effects().map(|s| s.key)),
                });
            };
            spec.accepts(*value).map_err(|why| SettingError::BadValue {
                pass: pass.clone(),
                key: key.clone(),
                why,
            })?;
        }
    }
    Ok(())
}

/// A [`Storage::Field`] from a getter and setter written as closures over the settings.
#[macro_export]
#[doc(hidden)]
macro_rules! field {
    (|$s:ident| $get:expr, |$t:ident, $v:ident| $set:expr) => {
        $crate::passes::descriptor::Storage::Field {
            get: |$s: &facade_core::RenderSettings| $get,
            set: |$t: &mut facade_core::RenderSettings, $v: f64| $set,
        }
    };
}

/// A switch stored in a boolean field of the render settings.
#[macro_export]
#[doc(hidden)]
macro_rules! switch_field {
    ($key:literal, $label:literal, $help:literal, $($path:ident).+, needs: $needs:expr) => {
        $crate::passes::descriptor::SettingSpec {
            key: $key,
            label: $label,
            help: $help,
            kind: $crate::passes::descriptor::SettingKind::Switch,
            storage: $crate::field!(|s| f64::from(u8::from(s.$($path).+)), |s, v| s.$($path).+ = v != 0.0),
            needs: $needs,
        }
    };
}
