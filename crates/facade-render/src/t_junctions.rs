//! Closing the cracks at T-junctions.
//!
//! Faces meet along their edges only partly: the long bottom edge of a floor strip has the
//! corners of the shapes below it lying inside it, and a step face between two depths ends
//! inside the long edge of its neighbour's front. Rasterized separately, the long edge and the
//! short edges beside it round differently, and single pixels of whatever lies behind (the
//! ground, the sky) show through. [`EdgePoints`] collects every face corner; [`EdgePoints::outline`]
//! inserts those lying inside a face's edges, so neighbouring faces share every vertex exactly
//! and the mesh is watertight on the GPU and manifold in other tools. All faces are axis-aligned
//! and shared coordinates are bit-exact in the document, so exact float comparison is right here.

use std::collections::HashMap;

use crate::scene::{Quad, Vertex};

/// The corners of all faces, for each axis-aligned line (the axis it runs along and its two
/// fixed coordinates) the sorted positions along it.
#[derive(Debug, Default)]
pub struct EdgePoints {
    lines: HashMap<(usize, u32, u32), Vec<f32>>,
}

/// A coordinate as a map key; -0 and 0 are one key.
fn key(v: f32) -> u32 {
    (v + 0.0).to_bits()
}

/// The line through `p` along `axis`: the axis and the other two coordinates.
fn line(axis: usize, p: [f32; 3]) -> (usize, u32, u32) {
    let (i, j) = ((axis + 1) % 3, (axis + 2) % 3);
    (axis, key(p[i]), key(p[j]))
}

impl EdgePoints {
    pub fn new<'q>(quads: impl IntoIterator<Item = &'q Quad>) -> Self {
        let mut points = Self::default();
        for v in quads.into_iter().flat_map(|q| &q.corners) {
            for axis in 0..3 {
                points
                    .lines
                    .entry(line(axis, v.position_m))
                    .or_default()
                    .push(v.position_m[axis]);
            }
        }
        for list in points.lines.values_mut() {
            list.sort_by(f32::total_cmp);
            list.dedup();
        }
        points
    }

    /// The corners of `q` in order, with every corner of another face that lies strictly inside
    /// one of its axis-aligned edges inserted between the edge's ends, attributes interpolated.
    pub fn outline(&self, q: &Quad) -> Vec<Vertex> {
        let mut out = Vec::with_capacity(4);
        for i in 0..4 {
            let (a, b) = (q.corners[i], q.corners[(i + 1) % 4]);
            out.push(a);
            let (pa, pb) = (a.position_m, b.position_m);
            let differs: Vec<usize> = (0..3).filter(|&k| pa[k] != pb[k]).collect();
            let [axis] = differs[..] else { continue };
            let Some(list) = self.lines.get(&line(axis, pa)) else {
                continue;
            };
            let (from, to) = (pa[axis], pb[axis]);
            let (lo, hi) = (from.min(to), from.max(to));
            let first = list.partition_point(|&c| c <= lo);
            let last = list.partition_point(|&c| c < hi);
            let mut between: Vec<f32> = list[first..last.max(first)].to_vec();
            if from > to {
                between.reverse();
            }
            out.extend(
                between
                    .into_iter()
                    .map(|c| lerp(&a, &b, (c - from) / (to - from), axis, c)),
            );
        }
        out
    }
}

/// The vertex at `t` along `a`..`b` whose coordinate on `axis` (the one that varies along the
/// edge) is exactly `at`.
fn lerp(a: &Vertex, b: &Vertex, t: f32, axis: usize, at: f32) -> Vertex {
    let mix = |p: f32, q: f32| p + (q - p) * t;
    let mut v = *a;
    v.position_m = std::array::from_fn(|k| mix(a.position_m[k], b.position_m[k]));
    v.position_m[axis] = at;
    v.uv = std::array::from_fn(|k| mix(a.uv[k], b.uv[k]));
    v
}

/// Triangle corners (counter-clockwise, as the quad's) for the convex `outline` of `q`: the
/// quad's two triangles when nothing was inserted, else a fan around the centre of the quad,
/// which is then the last vertex (index `outline.len()`). Indices are relative to the outline's
/// first vertex.
pub fn triangulate(q: &Quad, outline: &[Vertex]) -> (Option<Vertex>, Vec<u32>) {
    let n = outline.len() as u32;
    if n == 4 {
        return (None, Quad::TRIANGLES.iter().map(|&i| i as u32).collect());
    }
    let mut centre = q.corners[0];
    centre.position_m =
        std::array::from_fn(|k| q.corners.iter().map(|c| c.position_m[k]).sum::<f32>() / 4.0);
    centre.uv = std::array::from_fn(|k| q.corners.iter().map(|c| c.uv[k]).sum::<f32>() / 4.0);
    let fan = (0..n).flat_map(|k| [n, k, (k + 1) % n]).collect();
    (Some(centre), fan)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn vertex(x: f32, y: f32) -> Vertex {
        Vertex {
            position_m: [x, y, 0.0],
            normal: [0.0, 0.0, 1.0],
            uv: [x / 4.0, 1.0 - y / 2.0],
            params: [1.0, 0.0, 0.0, 0.0],
        }
    }

    fn quad(x0: f32, y0: f32, x1: f32, y1: f32) -> Quad {
        Quad {
            corners: [
                vertex(x0, y0),
                vertex(x1, y0),
                vertex(x1, y1),
                vertex(x0, y1),
            ],
            glass: false,
            back: false,
        }
    }

    #[test]
    fn the_long_edge_gets_the_short_faces_corners_and_a_fan() {
        // One wide face on top of two narrow ones: their shared corner (2, 1) lies inside the
        // wide face's bottom edge.
        let top = quad(0.0, 1.0, 4.0, 2.0);
        let (left, right) = (quad(0.0, 0.0, 2.0, 1.0), quad(2.0, 0.0, 4.0, 1.0));
        let points = EdgePoints::new([&top, &left, &right]);
        let outline = points.outline(&top);
        let xy: Vec<[f32; 2]> = outline
            .iter()
            .map(|v| [v.position_m[0], v.position_m[1]])
            .collect();
        assert_eq!(
            xy,
            [[0.0, 1.0], [2.0, 1.0], [4.0, 1.0], [4.0, 2.0], [0.0, 2.0]]
        );
        assert_eq!(outline[1].uv, vertex(2.0, 1.0).uv, "interpolated UV");
        let (centre, tris) = triangulate(&top, &outline);
        let centre = centre.expect("a fan needs the centre");
        assert_eq!(centre.position_m, [2.0, 1.5, 0.0]);
        assert_eq!(tris.len(), 3 * outline.len());
        // Every fan triangle keeps the quad's counter-clockwise winding (+z normal).
        let at = |i: u32| {
            let v = if i as usize == outline.len() {
                centre
            } else {
                outline[i as usize]
            };
            glam::Vec3::from(v.position_m)
        };
        for t in tris.chunks(3) {
            let n = (at(t[1]) - at(t[0])).cross(at(t[2]) - at(t[0]));
            assert!(n.z > 0.0, "{t:?}");
        }
        // The narrow faces gain nothing: their corners are all there is on their edges.
        assert_eq!(points.outline(&left).len(), 4);
        assert_eq!(
            triangulate(&left, &points.outline(&left)).1,
            [0, 1, 2, 0, 2, 3]
        );
    }

    #[test]
    fn only_points_on_the_same_line_are_inserted() {
        // A face behind the wall gains nothing from a face on the wall plane...
        let mut back = quad(0.0, 0.0, 4.0, 1.0);
        for c in &mut back.corners {
            c.position_m[2] = -0.3;
        }
        let other = quad(2.0, 0.0, 3.0, 0.5);
        let points = EdgePoints::new([&back, &other]);
        assert_eq!(points.outline(&back).len(), 4);
        // ...but does from a step face ending inside its edge at its own depth.
        let mut step = quad(0.0, 0.0, 1.0, 1.0);
        let at = [
            [2.0, 0.0, -0.3],
            [2.0, 0.0, 0.0],
            [2.0, 1.0, 0.0],
            [2.0, 1.0, -0.3],
        ];
        for (c, p) in step.corners.iter_mut().zip(at) {
            c.position_m = p;
        }
        let points = EdgePoints::new([&back, &step]);
        let outline = points.outline(&back);
        assert_eq!(outline.len(), 6, "(2, 0) and (2, 1) inserted at z = -0.3");
        assert!(outline.iter().all(|v| v.position_m[2] == -0.3));
    }
}
