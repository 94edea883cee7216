//! The pixels behind the facade's rules: small texture signatures that keep unlike tiles
//! apart when symbols are shared, and the photo of a resized facade, each of its leaves copied
//! from the source tile it derives from.

use std::collections::BTreeMap;

use facade_core::rules::TextureSignature;
use facade_core::{Facade, Rect, ShapeId};

use crate::{LumaRef, SplitError};

/// The [`TextureSignature`] of every shape of `doc`: mean luminance (0..1) on a 4 x 4 grid
/// over its rectangle. Cost: about the photo's area per level of the tree.
pub fn texture_signatures(
    luma: LumaRef<'_>,
    doc: &Facade,
) -> Result<BTreeMap<ShapeId, TextureSignature>, SplitError> {
    let (w, h) = (luma.width_px(), luma.height_px());
    if (w, h) != (doc.photo().width_px, doc.photo().height_px) {
        return Err(SplitError::BufferSize {
            width_px: doc.photo().width_px,
            height_px: doc.photo().height_px,
            expected: doc.photo().width_px as usize * doc.photo().height_px as usize,
            found: w as usize * h as usize,
        });
    }
    let mut row = vec![0u16; w as usize];
    let mut out = BTreeMap::new();
    for shape in doc.tree().shapes() {
        let cells = |lo: f64, hi: f64, n: u32| -> [(u32, u32); 4] {
            let mut c = [(0, 0); 4];
            for (i, slot) in c.iter_mut().enumerate() {
                let a = lo + (hi - lo) * i as f64 / 4.0;
                let b = lo + (hi - lo) * (i + 1) as f64 / 4.0;
                let a = (a.floor().max(0.0) as u32).min(n - 1);
                let b = (b.ceil().max(0.0) as u32).clamp(a + 1, n);
                *slot = (a, b);
            }
            c
        };
        let r = shape.rect;
        let (cx, cy) = (cells(r.x0, r.x1, w), cells(r.y0, r.y1, h));
        let mut sig = [0f32; 16];
        for (j, &(y0, y1)) in cy.iter().enumerate() {
            let mut sums = [0u64; 4];
            for y in y0..y1 {
                let (x0, x1) = (cx[0].0, cx[3].1);
                luma.row_u16(y, x0, &mut row[..(x1 - x0) as usize]);
                for (i, &(a, b)) in cx.iter().enumerate() {
                    sums[i] += row[(a - x0) as usize..(b - x0) as usize]
                        .iter()
                        .map(|&v| u64::from(v))
                        .sum::<u64>();
                }
            }
            for (i, &(a, b)) in cx.iter().enumerate() {
                let n = u64::from(b - a) * u64::from(y1 - y0);
                sig[j * 4 + i] = (sums[i] as f64 / n as f64 / 65535.0) as f32;
            }
        }
        out.insert(shape.id, sig);
    }
    Ok(out)
}

/// The photo of a resized facade: every leaf of `doc` listed in `sources` copies its source
/// rectangle of `rgb` (8-bit RGB, `src_width_px` x `src_height_px`), stretched bilinearly to
/// the leaf and never reading outside the source rectangle. A leaf copied at its own size and
/// place comes back pixel for pixel.
pub fn synthesize_photo(
    rgb: &[u8],
    (src_width_px, src_height_px): (u32, u32),
    doc: &Facade,
    sources: &[(ShapeId, Rect)],
) -> Result<Vec<u8>, SplitError> {
    let (sw, sh) = (src_width_px as usize, src_height_px as usize);
    if rgb.len() != 3 * sw * sh || sw == 0 || sh == 0 {
        return Err(SplitError::BufferSize {
            width_px: src_width_px,
            height_px: src_height_px,
            expected: 3 * sw * sh,
            found: rgb.len(),
        });
    }
    let (w, h) = (
        doc.photo().width_px as usize,
        doc.photo().height_px as usize,
    );
    let mut out = vec![0u8; 3 * w * h];
    // The pixels whose centres lie in [lo, hi).
    let span = |lo: f64, hi: f64, n: usize| {
        let a = (lo - 0.5).ceil().clamp(0.0, n as f64) as usize;
        let b = (hi - 0.5).ceil().clamp(0.0, n as f64) as usize;
        a..b
    };
    for (id, src) in sources {
        let Some(dst) = doc.tree().get(*id).map(|s| s.rect) else {
            continue;
        };
        let (kx, ky) = (src.width() / dst.width(), src.height() / dst.height());
        // Source pixel indices the sample may touch.
        let lim = |lo: f64, hi: f64, n: usize| {
            let a = lo.floor().clamp(0.0, (n - 1) as f64);
            let b = (hi.ceil() - 1.0).clamp(a, (n - 1) as f64);
            (a, b)
        };
        let ((ax, bx), (ay, by)) = (lim(src.x0, src.x1, sw), lim(src.y0, src.y1, sh));
        for y in span(dst.y0, dst.y1, h) {
            let fy = (src.y0 + (y as f64 + 0.5 - dst.y0) * ky - 0.5).clamp(ay, by);
            let (y0, ty) = (fy.floor() as usize, fy - fy.floor());
            let y1 = (y0 + 1).min(by as usize);
            for x in span(dst.x0, dst.x1, w) {
                let fx = (src.x0 + (x as f64 + 0.5 - dst.x0) * kx - 0.5).clamp(ax, bx);
                let (x0, tx) = (fx.floor() as usize, fx - fx.floor());
                let x1 = (x0 + 1).min(bx as usize);
                for c in 0..3 {
                    let p = |xx: usize, yy: usize| f64::from(rgb[3 * (yy * sw + xx) + c]);
                    let top = p(x0, y0) * (1.0 - tx) + p(x1, y0) * tx;
                    let bottom = p(x0, y1) * (1.0 - tx) + p(x1, y1) * tx;
                    let v = top * (1.0 - ty) + bottom * ty;
                    out[3 * (y * w + x) + c] = v.round().clamp(0.0, 255.0) as u8;
                }
            }
        }
    }
    Ok(out)
}
