//! Closing the cracks at T-junctions of the wall plane.
//!
//! Shapes that meet on the wall (z = 0) share their edges only partly: the long bottom edge of
//! a floor strip has the corners of the shapes below it lying inside it. Rasterized separately,
//! the long edge and the short edges beside it round differently, and single pixels of whatever
//! lies behind the wall (the ground, the sky) show through. [`WallPoints`] collects every corner
//! on the wall plane; [`WallPoints::outline`] inserts those lying inside a face's wall edges, so
//! neighbouring faces share every vertex exactly and the mesh is watertight on the GPU. The
//! shared coordinates are bit-exact in the document, so exact float comparison is right here.

use std::collections::HashMap;

use crate::scene::{Quad, Vertex};

/// The corners of all faces that lie on the wall plane, by their y (for horizontal edges) and
/// by their x (for vertical edges), sorted.
#[derive(Debug, Default)]
pub struct WallPoints {
    by_y: HashMap<u32, Vec<f32>>,
    by_x: HashMap<u32, Vec<f32>>,
}

/// A coordinate as a map key; -0 and 0 are one key.
fn key(v: f32) -> u32 {
    (v + 0.0).to_bits()
}

fn on_wall(v: &Vertex) -> bool {
    v.position_m[2] == 0.0
}

impl WallPoints {
    pub fn new<'q>(quads: impl IntoIterator<Item = &'q Quad>) -> Self {
        let mut points = Self::default();
        for v in quads
            .into_iter()
            .flat_map(|q| &q.corners)
            .filter(|v| on_wall(v))
        {
            let [x, y, _] = v.position_m;
            points.by_y.entry(key(y)).or_default().push(x);
            points.by_x.entry(key(x)).or_default().push(y);
        }
        for list in points.by_y.values_mut().chain(points.by_x.values_mut()) {
            list.sort_by(f32::total_cmp);
            list.dedup();
        }
        points
    }

    /// The corners of `q` in order, with every wall point that lies strictly inside one of its
    /// axis-aligned wall edges inserted between the edge's ends, attributes interpolated.
    pub fn outline(&self, q: &Quad) -> Vec<Vertex> {
        let mut out = Vec::with_capacity(4);
        for i in 0..4 {
            let (a, b) = (q.corners[i], q.corners[(i + 1) % 4]);
            out.push(a);
            if !(on_wall(&a) && on_wall(&b)) {
                continue;
            }
            let ([ax, ay, _], [bx, by, _]) = (a.position_m, b.position_m);
            let (list, from, to) = if ay == by && ax != bx {
                (self.by_y.get(&key(ay)), ax, bx)
            } else if ax == bx && ay != by {
                (self.by_x.get(&key(ax)), ay, by)
            } else {
                continue;
            };
            let Some(list) = list else { continue };
            let (lo, hi) = (from.min(to), from.max(to));
            let inside = list.iter().copied().filter(|&c| c > lo && c < hi);
            let mut between: Vec<f32> = inside.collect();
            if from > to {
                between.reverse();
            }
            out.extend(
                between
                    .into_iter()
                    .map(|c| lerp(&a, &b, (c - from) / (to - from), ay == by, c)),
            );
        }
        out
    }
}

/// The vertex at `t` along `a`..`b` whose varying coordinate (x for a horizontal edge, else y)
/// is exactly `at`.
fn lerp(a: &Vertex, b: &Vertex, t: f32, horizontal: bool, at: f32) -> Vertex {
    let mix = |p: f32, q: f32| p + (q - p) * t;
    let mut v = *a;
    v.position_m = std::array::from_fn(|k| mix(a.position_m[k], b.position_m[k]));
    v.position_m[if horizontal { 0 } else { 1 }] = at;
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
        }
    }

    #[test]
    fn the_long_edge_gets_the_short_faces_corners_and_a_fan() {
        // One wide face on top of two narrow ones: their shared corner (2, 1) lies inside the
        // wide face's bottom edge.
        let top = quad(0.0, 1.0, 4.0, 2.0);
        let (left, right) = (quad(0.0, 0.0, 2.0, 1.0), quad(2.0, 0.0, 4.0, 1.0));
        let points = WallPoints::new([&top, &left, &right]);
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
    fn faces_off_the_wall_are_left_alone() {
        let mut back = quad(0.0, 0.0, 4.0, 1.0);
        for c in &mut back.corners {
            c.position_m[2] = -0.3;
        }
        let other = quad(2.0, 0.0, 3.0, 0.5);
        let points = WallPoints::new([&back, &other]);
        assert_eq!(points.outline(&back).len(), 4);
    }
}
