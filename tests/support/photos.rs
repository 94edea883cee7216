//! Generated facade photos for end-to-end tests.

use std::path::Path;

use facade_split::synth::{SynthSpec, generate};

/// Writes a generated 480 x 360 facade photo (windows, a door, a cornice) made from `seed`.
pub fn write_facade_photo(path: &Path, seed: u64) {
    let spec = SynthSpec {
        width_px: 480,
        height_px: 360,
        seed,
        ..SynthSpec::default()
    };
    generate(&spec).rgb.save(path).expect("write the photo");
}
