//! The chapter's pre-processing: face normals for flat shading, and averaged normals
//! (`smooth_normal`, the chapter's tangent slot) for the inverted-hull outline.
//!
//! Rules, in the order they apply:
//!
//! 1. Every position must be finite ([`MeshError::NonFinitePosition`] names the vertex),
//!    every index in range ([`MeshError::IndexOutOfRange`] names the triangle), and the
//!    index count a multiple of three.
//! 2. Texture coordinates are optional. Without them every vertex gets `(0, 0)`, so each
//!    map is sampled at a single texel (the object shows one diffuse colour and one
//!    outline width); that keeps models without UVs drawable instead of refusing them.
//! 3. A triangle whose face normal `normalize(cross(b - a, c - a))` is not defined (zero
//!    area, collinear corners, or a cross product that overflows to inf or NaN) is
//!    dropped and counted in [`PreprocessReport::dropped_degenerate`]; if no triangle is
//!    left, [`MeshError::NoTriangles`] names the mesh.
//! 4. Vertices are welded by position for the averaged normal: positions are quantised to
//!    a grid of [`WELD_EPSILON_RELATIVE`] times the largest side of the mesh's bounding
//!    box, and vertices in the same grid cell share one averaged normal. Two positions
//!    closer than the cell can still fall into neighbouring cells; generators and
//!    exporters write seam vertices with identical coordinates, which always weld.
//! 5. The averaged normal of a welded vertex is the sum of the face normals of the
//!    triangles around it, each weighted by the triangle's corner angle at that vertex,
//!    normalized. Angle weighting makes the result independent of how a flat face is
//!    triangulated (a cube corner points along the diagonal whichever way its faces are
//!    split). If the sum is zero (opposite faces cancel, as on a two-sided sheet), the
//!    face normal of the first triangle that uses the vertex is taken instead, counted
//!    in [`PreprocessReport::normal_fallbacks`].
//! 6. The output is split per face: three vertices per kept triangle, in input order, so
//!    the face normal is constant across each face.

use std::collections::HashMap;

use glam::{Vec2, Vec3};

use super::{Mesh, MeshError};
use crate::program::interface::ToonVertex;

/// Weld tolerance, as a fraction of the largest side of the mesh's bounding box: small
/// enough that distinct vertices of any sensibly tessellated model stay apart, large
/// enough to absorb the rounding of positions that were computed, not copied.
pub const WELD_EPSILON_RELATIVE: f32 = 1e-5;

/// What pre-processing did, for callers that report it.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PreprocessReport {
    /// Triangles kept (and drawn).
    pub triangles: usize,
    /// Degenerate triangles dropped.
    pub dropped_degenerate: usize,
    /// Distinct welded positions among the kept triangles.
    pub welded_positions: usize,
    /// Welded positions whose angle-weighted sum of normals was zero, which took the
    /// face normal of their first triangle.
    pub normal_fallbacks: usize,
}

impl Mesh {
    /// Pre-processes an indexed triangle list (counter-clockwise front faces) into a
    /// drawable mesh, following the rules in this module's documentation.
    pub fn from_triangles(
        name: &str,
        positions: &[Vec3],
        uvs: Option<&[Vec2]>,
        indices: &[u32],
    ) -> Result<Mesh, MeshError> {
        Self::from_triangles_with_report(name, positions, uvs, indices).map(|(mesh, _)| mesh)
    }

    /// [`Mesh::from_triangles`], also saying how many triangles were dropped and how many
    /// positions were welded.
    pub fn from_triangles_with_report(
        name: &str,
        positions: &[Vec3],
        uvs: Option<&[Vec2]>,
        indices: &[u32],
    ) -> Result<(Mesh, PreprocessReport), MeshError> {
        check_input(name, positions, uvs, indices)?;

        // Face normals; degenerate triangles are dropped here.
        let mut kept: Vec<([u32; 3], Vec3)> = Vec::with_capacity(indices.len() / 3);
        for tri in indices.chunks_exact(3) {
            let [a, b, c] = [tri[0], tri[1], tri[2]].map(|i| positions[i as usize]);
            if let Some(n) = (b - a).cross(c - a).try_normalize() {
                kept.push(([tri[0], tri[1], tri[2]], n));
            }
        }
        let dropped = indices.len() / 3 - kept.len();
        if kept.is_empty() {
            return Err(MeshError::NoTriangles {
                mesh: name.to_owned(),
                dropped,
            });
        }
        if kept.len() * 3 > u32::MAX as usize {
            return Err(MeshError::TooLarge {
                mesh: name.to_owned(),
                triangles: kept.len(),
            });
        }

        // Weld by quantised position; accumulate angle-weighted face normals.
        let weld = Welder::new(positions);
        let mut group_of_key: HashMap<[i64; 3], usize> = HashMap::new();
        let mut sums: Vec<Vec3> = Vec::new();
        let mut first_normal: Vec<Vec3> = Vec::new();
        let mut corner_group: Vec<usize> = Vec::with_capacity(kept.len() * 3);
        for (tri, n) in &kept {
            let p = tri.map(|i| positions[i as usize]);
            for k in 0..3 {
                let key = weld.key(p[k]);
                let group = *group_of_key.entry(key).or_insert_with(|| {
                    sums.push(Vec3::ZERO);
                    first_normal.push(*n);
                    sums.len() - 1
                });
                let angle = corner_angle(p[k], p[(k + 1) % 3], p[(k + 2) % 3]);
                sums[group] += *n * angle;
                corner_group.push(group);
            }
        }
        let mut fallbacks = 0;
        let averaged: Vec<Vec3> = sums
            .iter()
            .zip(&first_normal)
            .map(|(sum, first)| {
                sum.try_normalize().unwrap_or_else(|| {
                    fallbacks += 1;
                    *first
                })
            })
            .collect();

        // Split per face.
        let uv_of = |i: u32| uvs.map_or(Vec2::ZERO, |uvs| uvs[i as usize]);
        let vertices = kept
            .iter()
            .flat_map(|(tri, n)| tri.map(|i| (i, *n)))
            .zip(&corner_group)
            .map(|((i, n), &group)| ToonVertex {
                position: positions[i as usize],
                normal: n,
                uv: uv_of(i),
                smooth_normal: averaged[group],
            })
            .collect::<Vec<_>>();
        let indices = (0..vertices.len() as u32).collect();
        let report = PreprocessReport {
            triangles: kept.len(),
            dropped_degenerate: dropped,
            welded_positions: averaged.len(),
            normal_fallbacks: fallbacks,
        };
        Ok((
            Mesh {
                name: name.to_owned(),
                vertices,
                indices,
            },
            report,
        ))
    }

    /// The axis-aligned bounding box of the vertices, `(min, max)`; `None` for an empty
    /// mesh.
    pub fn bounds(&self) -> Option<(Vec3, Vec3)> {
        let first = self.vertices.first()?.position;
        Some(self.vertices.iter().fold((first, first), |(lo, hi), v| {
            (lo.min(v.position), hi.max(v.position))
        }))
    }

    /// The number of triangles drawn.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

fn check_input(
    name: &str,
    positions: &[Vec3],
    uvs: Option<&[Vec2]>,
    indices: &[u32],
) -> Result<(), MeshError> {
    if let Some(vertex) = positions.iter().position(|p| !p.is_finite()) {
        return Err(MeshError::NonFinitePosition {
            mesh: name.to_owned(),
            vertex,
            position: positions[vertex],
        });
    }
    if let Some(uvs) = uvs {
        if uvs.len() != positions.len() {
            return Err(MeshError::UvCount {
                mesh: name.to_owned(),
                expected: positions.len(),
                found: uvs.len(),
            });
        }
        if let Some(vertex) = uvs.iter().position(|uv| !uv.is_finite()) {
            return Err(MeshError::NonFiniteUv {
                mesh: name.to_owned(),
                vertex,
                uv: uvs[vertex],
            });
        }
    }
    if !indices.len().is_multiple_of(3) {
        return Err(MeshError::IndexCount {
            mesh: name.to_owned(),
            count: indices.len(),
        });
    }
    if let Some(at) = indices.iter().position(|&i| i as usize >= positions.len()) {
        return Err(MeshError::IndexOutOfRange {
            mesh: name.to_owned(),
            triangle: at / 3,
            index: indices[at],
            vertex_count: positions.len(),
        });
    }
    Ok(())
}

/// The interior angle at `a` of the triangle `a, b, c`, in radians; `atan2` keeps it
/// accurate for the very thin and the very obtuse.
fn corner_angle(a: Vec3, b: Vec3, c: Vec3) -> f32 {
    let (e1, e2) = (b - a, c - a);
    e1.cross(e2).length().atan2(e1.dot(e2))
}

/// Quantises positions onto the weld grid.
struct Welder {
    origin: Vec3,
    inv_cell: f64,
}

impl Welder {
    fn new(positions: &[Vec3]) -> Self {
        let (lo, hi) = positions
            .iter()
            .fold((Vec3::INFINITY, Vec3::NEG_INFINITY), |(lo, hi), &p| {
                (lo.min(p), hi.max(p))
            });
        let extent = f64::from((hi - lo).max_element());
        let cell = extent * f64::from(WELD_EPSILON_RELATIVE);
        // A mesh with no extent has only degenerate triangles and never gets here; keep
        // the grid defined anyway.
        let inv_cell = if cell > 0.0 && cell.is_finite() {
            1.0 / cell
        } else {
            1.0
        };
        Welder {
            origin: lo,
            inv_cell,
        }
    }

    fn key(&self, p: Vec3) -> [i64; 3] {
        let d = p - self.origin;
        [d.x, d.y, d.z].map(|c| (f64::from(c) * self.inv_cell).round() as i64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_degenerate_triangle_is_dropped_and_counted() {
        let p = [
            Vec3::ZERO,
            Vec3::X,
            Vec3::Y,
            Vec3::new(2.0, 0.0, 0.0), // collinear with 0 and X
        ];
        let (mesh, report) =
            Mesh::from_triangles_with_report("t", &p, None, &[0, 1, 2, 0, 1, 3, 2, 2, 1]).unwrap();
        assert_eq!(report.dropped_degenerate, 2);
        assert_eq!(report.triangles, 1);
        assert_eq!(mesh.vertices.len(), 3);
        assert_eq!(mesh.indices, vec![0, 1, 2]);
        for v in &mesh.vertices {
            assert_eq!(v.normal, Vec3::Z, "counter-clockwise front faces +z");
            assert_eq!(v.smooth_normal, Vec3::Z);
            assert_eq!(v.uv, Vec2::ZERO, "no UVs: (0, 0)");
        }
    }

    #[test]
    fn only_degenerate_triangles_is_an_error_naming_the_mesh() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::X * 2.0];
        let e = Mesh::from_triangles("flat line", &p, None, &[0, 1, 2]).unwrap_err();
        assert!(matches!(e, MeshError::NoTriangles { dropped: 1, .. }));
        assert!(e.to_string().contains("flat line"), "{e}");
        let e = Mesh::from_triangles("empty", &[], None, &[]).unwrap_err();
        assert!(matches!(e, MeshError::NoTriangles { dropped: 0, .. }));
    }

    #[test]
    fn non_finite_positions_are_rejected_with_the_vertex_index() {
        let mut p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::ONE];
        p[3] = Vec3::new(0.0, f32::NAN, 0.0);
        let e = Mesh::from_triangles("bad", &p, None, &[0, 1, 2]).unwrap_err();
        assert!(matches!(e, MeshError::NonFinitePosition { vertex: 3, .. }));
        let msg = e.to_string();
        assert!(msg.contains("bad") && msg.contains("vertex 3"), "{msg}");
        p[3] = Vec3::new(f32::INFINITY, 0.0, 0.0);
        assert!(Mesh::from_triangles("bad", &p, None, &[0, 1, 2]).is_err());
        let uv = [Vec2::ZERO, Vec2::X, Vec2::new(f32::NAN, 0.0), Vec2::ZERO];
        p[3] = Vec3::ONE;
        let e = Mesh::from_triangles("bad uv", &p, Some(&uv), &[0, 1, 2]).unwrap_err();
        assert!(matches!(e, MeshError::NonFiniteUv { vertex: 2, .. }));
    }

    #[test]
    fn bad_indices_and_counts_are_errors() {
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let e = Mesh::from_triangles("m", &p, None, &[0, 1, 2, 0, 1, 7]).unwrap_err();
        assert!(matches!(
            e,
            MeshError::IndexOutOfRange {
                triangle: 1,
                index: 7,
                vertex_count: 3,
                ..
            }
        ));
        assert!(e.to_string().contains("triangle 1"), "{e}");
        let e = Mesh::from_triangles("m", &p, None, &[0, 1]).unwrap_err();
        assert!(matches!(e, MeshError::IndexCount { count: 2, .. }));
        let e = Mesh::from_triangles("m", &p, Some(&[Vec2::ZERO]), &[0, 1, 2]).unwrap_err();
        assert!(matches!(
            e,
            MeshError::UvCount {
                expected: 3,
                found: 1,
                ..
            }
        ));
    }

    #[test]
    fn split_vertices_weld_and_average_by_corner_angle() {
        // A roof: two faces meeting at a ridge, each split into its own vertices (a UV
        // seam along the ridge). The ridge vertices must weld, and with equal angles the
        // average bisects the two face normals.
        let p = [
            Vec3::new(-1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(0.0, 1.0, -1.0),
            Vec3::new(0.0, 1.0, 1.0),
            Vec3::new(1.0, 0.0, 0.0),
            Vec3::new(0.0, 1.0, -1.0),
        ];
        let (mesh, report) =
            Mesh::from_triangles_with_report("roof", &p, None, &[0, 1, 2, 3, 4, 5]).unwrap();
        assert_eq!(report.welded_positions, 4);
        let ridge: Vec<_> = mesh
            .vertices
            .iter()
            .filter(|v| v.position.y == 1.0)
            .collect();
        assert_eq!(ridge.len(), 4);
        for v in ridge {
            assert!(
                (v.smooth_normal - Vec3::Y).length() < 1e-6,
                "{}",
                v.smooth_normal
            );
        }
    }

    #[test]
    fn cancelling_normals_fall_back_to_the_first_face() {
        // A two-sided sheet: the same triangle both ways round.
        let p = [Vec3::ZERO, Vec3::X, Vec3::Y];
        let (mesh, report) =
            Mesh::from_triangles_with_report("sheet", &p, None, &[0, 1, 2, 0, 2, 1]).unwrap();
        assert_eq!(report.normal_fallbacks, 3);
        assert!(mesh.vertices.iter().all(|v| v.smooth_normal == Vec3::Z));
    }
}
