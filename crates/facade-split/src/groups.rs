//! Proposals of groups of similar tiles: same size and same appearance.
//!
//! Each leaf gets a descriptor: its luminance box-averaged onto a [`GRID`] x [`GRID`] grid,
//! minus its mean, scaled to unit length (so brightness and contrast changes between floors or
//! across a lighting gradient do not matter). Two leaves are similar when their sizes agree
//! within [`SIZE_TOLERANCE`] and their descriptors correlate at least [`MIN_CORRELATION`].
//! Groups are the connected sets of similar leaves with at least two members; flat leaves (plain
//! wall, no texture to compare) are never grouped.

use facade_core::{Facade, ShapeId};

use crate::LumaRef;
use crate::subdivide::shape_region;

/// Descriptor resolution per side; 6 x 6 cells resolve a window's frame, glass and sill.
pub const GRID: usize = 6;
/// Relative size difference (of width and of height) still counted as the same size.
pub const SIZE_TOLERANCE: f64 = 0.1;
/// Smallest descriptor correlation (cosine of zero-mean descriptors) counted as alike.
pub const MIN_CORRELATION: f64 = 0.8;
/// Smallest standard deviation of a descriptor, on the 16-bit scale, for a leaf to be compared.
pub const MIN_CONTRAST: f64 = 256.0;

struct Tile {
    id: ShapeId,
    size: (f64, f64),
    descriptor: Vec<f64>,
}

/// Groups of similar leaves (each sorted by id; groups in order of their first member).
pub fn propose_groups(image: LumaRef<'_>, doc: &Facade) -> Vec<Vec<ShapeId>> {
    let tiles: Vec<Tile> = doc
        .tree()
        .leaves()
        .filter_map(|s| describe(image, doc, s.id))
        .collect();
    let n = tiles.len();
    let mut label: Vec<usize> = (0..n).collect();
    for i in 0..n {
        for j in i + 1..n {
            if similar(&tiles[i], &tiles[j]) {
                let (a, b) = (find(&mut label, i), find(&mut label, j));
                label[a.max(b)] = a.min(b);
            }
        }
    }
    let mut groups: Vec<Vec<ShapeId>> = Vec::new();
    let mut root_of_group: Vec<usize> = Vec::new();
    for (i, tile) in tiles.iter().enumerate() {
        let r = find(&mut label, i);
        match root_of_group.iter().position(|&g| g == r) {
            Some(k) => groups[k].push(tile.id),
            None => {
                root_of_group.push(r);
                groups.push(vec![tile.id]);
            }
        }
    }
    groups.retain(|g| g.len() >= 2);
    groups
}

fn find(label: &mut [usize], mut i: usize) -> usize {
    while label[i] != i {
        label[i] = label[label[i]];
        i = label[i];
    }
    i
}

fn similar(a: &Tile, b: &Tile) -> bool {
    let close = |p: f64, q: f64| (p - q).abs() <= SIZE_TOLERANCE * p.max(q);
    let corr: f64 = a
        .descriptor
        .iter()
        .zip(&b.descriptor)
        .map(|(p, q)| p * q)
        .sum();
    close(a.size.0, b.size.0) && close(a.size.1, b.size.1) && corr >= MIN_CORRELATION
}

/// The descriptor of leaf `id`, or `None` when it is smaller than the grid or flat.
fn describe(image: LumaRef<'_>, doc: &Facade, id: ShapeId) -> Option<Tile> {
    let r = shape_region(doc, id, image);
    let (w, h) = (r.width_px() as usize, r.height_px() as usize);
    if w < GRID || h < GRID {
        return None;
    }
    let mut sums = vec![0.0; GRID * GRID];
    let mut counts = vec![0.0; GRID * GRID];
    let mut row = vec![0u16; w];
    for y in 0..h {
        image.row_u16(r.y0 + y as u32, r.x0, &mut row);
        let gy = y * GRID / h;
        for (x, &v) in row.iter().enumerate() {
            let k = gy * GRID + x * GRID / w;
            sums[k] += f64::from(v);
            counts[k] += 1.0;
        }
    }
    let mut d: Vec<f64> = sums.iter().zip(&counts).map(|(s, c)| s / c).collect();
    let mean = d.iter().sum::<f64>() / d.len() as f64;
    d.iter_mut().for_each(|v| *v -= mean);
    let norm = d.iter().map(|v| v * v).sum::<f64>().sqrt();
    if norm / (d.len() as f64).sqrt() < MIN_CONTRAST {
        return None;
    }
    d.iter_mut().for_each(|v| *v /= norm);
    Some(Tile {
        id,
        size: (w as f64, h as f64),
        descriptor: d,
    })
}
