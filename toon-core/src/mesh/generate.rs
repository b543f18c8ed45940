//! Shapes that exercise each part of the technique, all through
//! [`Mesh::from_triangles`] so they are pre-processed exactly like loaded models:
//!
//! - [`sphere`]: a rounded surface whose flat faces step through the ramp's bands;
//! - [`rounded_box`]: flat faces with rounded edges, the same in a boxier silhouette;
//! - [`torus_knot`]: concavities, where the inverted hull intersects itself;
//! - [`cube`]: hard edges and UV seams, where the hull would tear open without welding.
//!
//! Every shape has texture coordinates and counter-clockwise front faces. Seam vertices
//! are computed from the same (wrapped) parameters, so they have identical positions and
//! always weld. Parameters outside the ranges below are [`MeshError::Parameter`] errors,
//! which also bounds how much memory a scene file can ask for.

use std::f32::consts::{FRAC_PI_4, PI, TAU};
use std::ops::RangeInclusive;

use glam::{Vec2, Vec3};

use super::{Mesh, MeshError};

/// Accepted `segments` of [`sphere`] (around the axis).
pub const SPHERE_SEGMENTS: RangeInclusive<u32> = 3..=1024;
/// Accepted `rings` of [`sphere`] (pole to pole).
pub const SPHERE_RINGS: RangeInclusive<u32> = 2..=1024;
/// Accepted `segments` of [`rounded_box`] (per half of a rounded edge).
pub const ROUNDED_BOX_SEGMENTS: RangeInclusive<u32> = 1..=64;
/// Accepted `p` and `q` of [`torus_knot`].
pub const TORUS_KNOT_WINDINGS: RangeInclusive<u32> = 1..=64;
/// Accepted `tube_segments` of [`torus_knot`] (along the curve).
pub const TORUS_KNOT_TUBE_SEGMENTS: RangeInclusive<u32> = 3..=4096;
/// Accepted `radial_segments` of [`torus_knot`] (around the tube).
pub const TORUS_KNOT_RADIAL_SEGMENTS: RangeInclusive<u32> = 3..=512;

/// A unit-radius UV sphere centred at the origin: `segments` around the y axis, `rings`
/// from the north pole (v = 0) to the south pole (v = 1); u runs once around, starting
/// at +z.
pub fn sphere(segments: u32, rings: u32) -> Result<Mesh, MeshError> {
    in_range("sphere", "segments", segments, SPHERE_SEGMENTS)?;
    in_range("sphere", "rings", rings, SPHERE_RINGS)?;
    let (s, r) = (segments as usize, rings as usize);
    let mut positions = Vec::with_capacity((s + 1) * (r + 1));
    let mut uvs = Vec::with_capacity(positions.capacity());
    for i in 0..=r {
        let theta = PI * i as f32 / r as f32;
        for j in 0..=s {
            // The seam column j = s reuses column 0's angle, so its positions are equal.
            let phi = TAU * (j % s) as f32 / s as f32;
            let p = if i == 0 {
                Vec3::Y
            } else if i == r {
                Vec3::NEG_Y
            } else {
                Vec3::new(
                    theta.sin() * phi.sin(),
                    theta.cos(),
                    theta.sin() * phi.cos(),
                )
            };
            positions.push(p);
            // Pole vertices sit in the middle of their triangle's column.
            let u = if i == 0 || i == r {
                (j as f32 + 0.5) / s as f32
            } else {
                j as f32 / s as f32
            };
            uvs.push(Vec2::new(u, i as f32 / r as f32));
        }
    }
    let at = |i: usize, j: usize| (i * (s + 1) + j) as u32;
    let mut indices = Vec::with_capacity(s * r * 6);
    for i in 0..r {
        for j in 0..s {
            let (tl, tr, bl, br) = (at(i, j), at(i, j + 1), at(i + 1, j), at(i + 1, j + 1));
            if i == 0 {
                indices.extend([tl, bl, br]);
            } else if i + 1 == r {
                // bl and br are the same pole; bl carries this column's pole UV.
                indices.extend([tl, bl, tr]);
            } else {
                indices.extend([tl, bl, br, tl, br, tr]);
            }
        }
    }
    Mesh::from_triangles(
        &format!("sphere({segments}, {rings})"),
        &positions,
        Some(&uvs),
        &indices,
    )
}

/// An axis-aligned cube of side `size` centred at the origin: six faces of four
/// vertices each (24 in all), so every edge is hard and every face has its own UV square.
pub fn cube(size: f32) -> Result<Mesh, MeshError> {
    positive("cube", "size", size)?;
    let h = size * 0.5;
    let mut b = Builder::default();
    for face in FACES {
        b.face(face, Vec3::splat(h), &[-h, h], &[-h, h], |p| p);
    }
    b.finish(&format!("cube({size})"))
}

/// A box of extents `size` centred at the origin whose edges and corners are rounded
/// with `radius` (at most half the smallest extent; 0 gives a plain box). Each face is a
/// grid whose outer rows bend around the edges; `segments` subdivides each face's half
/// of a rounded edge, so a quarter circle has `2 * segments` segments.
pub fn rounded_box(size: Vec3, radius: f32, segments: u32) -> Result<Mesh, MeshError> {
    for (axis, v) in ["size.x", "size.y", "size.z"]
        .into_iter()
        .zip(size.to_array())
    {
        positive("rounded_box", axis, v)?;
    }
    let half = size * 0.5;
    let max_radius = half.min_element();
    if !(radius.is_finite() && (0.0..=max_radius).contains(&radius)) {
        return Err(MeshError::Parameter {
            generator: "rounded_box",
            parameter: "radius",
            value: radius.to_string(),
            expected: format!("in [0, {max_radius}] (half the smallest side)"),
        });
    }
    in_range("rounded_box", "segments", segments, ROUNDED_BOX_SEGMENTS)?;
    let inner = half - Vec3::splat(radius);
    // Grid coordinates along one axis of a face: the arc rows are spaced by equal
    // angles (tan maps the angle onto the face plane), the flat middle is one cell.
    let coords = |h: f32| -> Vec<f32> {
        let arc: Vec<f32> = (0..=segments)
            .map(|k| (h - radius) + radius * (FRAC_PI_4 * k as f32 / segments as f32).tan())
            .map(|c| c.min(h))
            .collect();
        let mut out: Vec<f32> = arc.iter().rev().map(|c| -c).collect();
        out.extend(arc);
        out.dedup();
        out
    };
    let mut b = Builder::default();
    for face in FACES {
        let (xs, ys) = (
            coords(face.right.abs().dot(half)),
            coords(face.up.abs().dot(half)),
        );
        b.face(face, half, &xs, &ys, |p| {
            let core = p.clamp(-inner, inner);
            match (p - core).try_normalize() {
                Some(dir) if radius > 0.0 => core + dir * radius,
                _ => p,
            }
        });
    }
    b.finish(&format!(
        "rounded_box([{}, {}, {}], {radius}, {segments})",
        size.x, size.y, size.z
    ))
}

/// A `(p, q)` torus knot (the curve winds `p` times around the torus axis and `q` times
/// through its hole) of overall radius `radius`, swept by a tube of radius `tube`;
/// `tube_segments` along the curve, `radial_segments` around the tube. u runs along the
/// curve, v around the tube. The curve and its frame follow the common three.js form.
pub fn torus_knot(
    p: u32,
    q: u32,
    tube_segments: u32,
    radial_segments: u32,
    radius: f32,
    tube: f32,
) -> Result<Mesh, MeshError> {
    in_range("torus_knot", "p", p, TORUS_KNOT_WINDINGS)?;
    in_range("torus_knot", "q", q, TORUS_KNOT_WINDINGS)?;
    in_range(
        "torus_knot",
        "tube_segments",
        tube_segments,
        TORUS_KNOT_TUBE_SEGMENTS,
    )?;
    in_range(
        "torus_knot",
        "radial_segments",
        radial_segments,
        TORUS_KNOT_RADIAL_SEGMENTS,
    )?;
    positive("torus_knot", "radius", radius)?;
    positive("torus_knot", "tube", tube)?;
    let (pf, qf) = (p as f32, q as f32);
    let curve = |u: f32| {
        let qu = qf / pf * u;
        let r = radius * (2.0 + qu.cos()) * 0.5;
        Vec3::new(r * u.cos(), r * u.sin(), radius * qu.sin() * 0.5)
    };
    let (ts, rs) = (tube_segments as usize, radial_segments as usize);
    let mut positions = Vec::with_capacity((ts + 1) * (rs + 1));
    let mut uvs = Vec::with_capacity(positions.capacity());
    for i in 0..=ts {
        // Seams reuse the wrapped parameters, so their positions are equal.
        let u = (i % ts) as f32 / ts as f32 * pf * TAU;
        let p1 = curve(u);
        let p2 = curve(u + 0.01);
        let t = p2 - p1;
        let b = t.cross(p2 + p1).normalize_or_zero();
        let n = b.cross(t).normalize_or_zero();
        for j in 0..=rs {
            let v = (j % rs) as f32 / rs as f32 * TAU;
            let (cx, cy) = (-tube * v.cos(), tube * v.sin());
            positions.push(p1 + n * cx + b * cy);
            uvs.push(Vec2::new(i as f32 / ts as f32, j as f32 / rs as f32));
        }
    }
    let at = |i: usize, j: usize| (i * (rs + 1) + j) as u32;
    let mut indices = Vec::with_capacity(ts * rs * 6);
    for i in 1..=ts {
        for j in 1..=rs {
            let (a, b, c, d) = (at(i - 1, j - 1), at(i, j - 1), at(i, j), at(i - 1, j));
            indices.extend([a, b, d, b, c, d]);
        }
    }
    Mesh::from_triangles(
        &format!("torus_knot({p}, {q}, {tube_segments}, {radial_segments}, {radius}, {tube})"),
        &positions,
        Some(&uvs),
        &indices,
    )
}

/// One face of an axis-aligned box: its outward normal and in-plane axes, with
/// `right × up = normal` so a grid walked right then up is counter-clockwise from outside.
#[derive(Clone, Copy)]
struct Face {
    normal: Vec3,
    right: Vec3,
    up: Vec3,
}

const FACES: [Face; 6] = [
    Face {
        normal: Vec3::X,
        right: Vec3::NEG_Z,
        up: Vec3::Y,
    },
    Face {
        normal: Vec3::NEG_X,
        right: Vec3::Z,
        up: Vec3::Y,
    },
    Face {
        normal: Vec3::Y,
        right: Vec3::X,
        up: Vec3::NEG_Z,
    },
    Face {
        normal: Vec3::NEG_Y,
        right: Vec3::X,
        up: Vec3::Z,
    },
    Face {
        normal: Vec3::Z,
        right: Vec3::X,
        up: Vec3::Y,
    },
    Face {
        normal: Vec3::NEG_Z,
        right: Vec3::NEG_X,
        up: Vec3::Y,
    },
];

#[derive(Default)]
struct Builder {
    positions: Vec<Vec3>,
    uvs: Vec<Vec2>,
    indices: Vec<u32>,
}

impl Builder {
    /// A grid over one face at the grid coordinates `xs` (along `right`) and `ys` (along
    /// `up`), each point mapped by `shape`; UVs span the face with v = 0 at the top.
    fn face(
        &mut self,
        face: Face,
        half: Vec3,
        xs: &[f32],
        ys: &[f32],
        shape: impl Fn(Vec3) -> Vec3,
    ) {
        let hn = face.normal.abs().dot(half);
        let (hx, hy) = (face.right.abs().dot(half), face.up.abs().dot(half));
        let base = self.positions.len() as u32;
        for &y in ys {
            for &x in xs {
                let p = face.normal * hn + face.right * x + face.up * y;
                self.positions.push(shape(p));
                self.uvs.push(Vec2::new(
                    (x + hx) / (2.0 * hx),
                    1.0 - (y + hy) / (2.0 * hy),
                ));
            }
        }
        let w = xs.len() as u32;
        for row in 0..ys.len() as u32 - 1 {
            for col in 0..w - 1 {
                let p00 = base + row * w + col;
                let (p10, p01, p11) = (p00 + 1, p00 + w, p00 + w + 1);
                self.indices.extend([p00, p10, p11, p00, p11, p01]);
            }
        }
    }

    fn finish(self, name: &str) -> Result<Mesh, MeshError> {
        Mesh::from_triangles(name, &self.positions, Some(&self.uvs), &self.indices)
    }
}

fn in_range(
    generator: &'static str,
    parameter: &'static str,
    value: u32,
    range: RangeInclusive<u32>,
) -> Result<(), MeshError> {
    if range.contains(&value) {
        Ok(())
    } else {
        Err(MeshError::Parameter {
            generator,
            parameter,
            value: value.to_string(),
            expected: format!("in {}..={}", range.start(), range.end()),
        })
    }
}

fn positive(generator: &'static str, parameter: &'static str, value: f32) -> Result<(), MeshError> {
    if value.is_finite() && value > 0.0 {
        Ok(())
    } else {
        Err(MeshError::Parameter {
            generator,
            parameter,
            value: value.to_string(),
            expected: "finite and > 0".to_owned(),
        })
    }
}

#[cfg(test)]
mod tests {
    use std::collections::HashMap;

    use super::*;

    /// Every face normal points away from the shape's centre (front faces outward).
    fn assert_outward(mesh: &Mesh) {
        for tri in mesh.vertices.chunks_exact(3) {
            let centroid = (tri[0].position + tri[1].position + tri[2].position) / 3.0;
            assert!(
                tri[0].normal.dot(centroid) > 0.0,
                "{}: inward face at {centroid}",
                mesh.name
            );
        }
    }

    /// The signed volume enclosed (positive when a closed mesh's faces point outward).
    fn signed_volume(mesh: &Mesh) -> f32 {
        mesh.vertices
            .chunks_exact(3)
            .map(|t| t[0].position.dot(t[1].position.cross(t[2].position)) / 6.0)
            .sum()
    }

    /// Averaged normals of vertices at the same position agree.
    fn assert_welded(mesh: &Mesh) {
        let mut seen: HashMap<[u32; 3], Vec3> = HashMap::new();
        for v in &mesh.vertices {
            let key = v.position.to_array().map(f32::to_bits);
            let t = *seen.entry(key).or_insert(v.smooth_normal);
            assert!(
                (t - v.smooth_normal).length() < 1e-6,
                "{}: split hull at {}",
                mesh.name,
                v.position
            );
        }
    }

    #[test]
    fn the_cube_welds_to_eight_diagonal_normals() {
        let mesh = cube(2.0).unwrap();
        assert_eq!(mesh.triangle_count(), 12);
        assert_eq!(mesh.vertices.len(), 36);
        assert_outward(&mesh);
        let mut distinct: Vec<Vec3> = Vec::new();
        for v in &mesh.vertices {
            assert_eq!(v.position.abs(), Vec3::ONE);
            let diagonal = v.position.normalize();
            assert!(
                (v.smooth_normal - diagonal).length() < 1e-6,
                "{} at {}",
                v.smooth_normal,
                v.position
            );
            if !distinct
                .iter()
                .any(|d| (*d - v.smooth_normal).length() < 1e-6)
            {
                distinct.push(v.smooth_normal);
            }
            // Flat shading: the face normal is an axis.
            assert_eq!(v.normal.abs().max_element(), 1.0);
        }
        assert_eq!(distinct.len(), 8);
        assert!((signed_volume(&mesh) - 8.0).abs() < 1e-4);
    }

    #[test]
    fn sphere_averaged_normals_follow_the_position() {
        let mesh = sphere(32, 16).unwrap();
        assert_eq!(mesh.triangle_count(), 32 * 16 * 2 - 2 * 32);
        assert_outward(&mesh);
        assert_welded(&mesh);
        for v in &mesh.vertices {
            let radial = v.position.normalize();
            assert!(
                v.smooth_normal.dot(radial) > 0.999,
                "{} at {}",
                v.smooth_normal,
                v.position
            );
            assert!((v.position.length() - 1.0).abs() < 1e-5);
            assert!((0.0..=1.0).contains(&v.uv.x) && (0.0..=1.0).contains(&v.uv.y));
        }
        // Flat faces: the face normal differs from the smooth one away from the poles.
        assert!(mesh
            .vertices
            .iter()
            .any(|v| v.normal.dot(v.smooth_normal) < 0.999));
    }

    #[test]
    fn rounded_box_is_closed_and_outward() {
        let mesh = rounded_box(Vec3::new(2.0, 1.0, 1.5), 0.25, 3).unwrap();
        assert_outward(&mesh);
        assert_welded(&mesh);
        let (lo, hi) = mesh.bounds().unwrap();
        assert!((hi - Vec3::new(1.0, 0.5, 0.75)).abs().max_element() < 1e-5);
        assert!((lo + hi).abs().max_element() < 1e-5);
        // A plain box and a fully rounded one are both fine.
        let plain = rounded_box(Vec3::ONE, 0.0, 2).unwrap();
        assert_eq!(plain.triangle_count(), 12);
        assert_outward(&rounded_box(Vec3::ONE, 0.5, 2).unwrap());
    }

    #[test]
    fn torus_knot_is_welded_along_its_seams() {
        let mesh = torus_knot(2, 3, 128, 12, 1.0, 0.3).unwrap();
        assert_eq!(mesh.triangle_count(), 128 * 12 * 2);
        assert_welded(&mesh);
        // Outward faces: the enclosed volume is positive, about the tube's length times
        // its cross-section.
        assert!(signed_volume(&mesh) > 0.0);
        let (lo, hi) = mesh.bounds().unwrap();
        assert!(hi.max_element() < 2.0 && lo.min_element() > -2.0);
        let mut seen = std::collections::HashSet::new();
        for v in &mesh.vertices {
            seen.insert(v.position.to_array().map(f32::to_bits));
        }
        assert_eq!(seen.len(), 128 * 12, "seam vertices share positions");
    }

    #[test]
    fn out_of_range_parameters_are_errors() {
        assert!(sphere(2, 8).is_err());
        assert!(sphere(8, 1).is_err());
        assert!(sphere(100_000, 8).is_err());
        assert!(cube(0.0).is_err());
        assert!(cube(f32::NAN).is_err());
        assert!(rounded_box(Vec3::ONE, 0.6, 2).is_err());
        assert!(rounded_box(Vec3::new(1.0, -1.0, 1.0), 0.1, 2).is_err());
        assert!(torus_knot(0, 3, 64, 8, 1.0, 0.3).is_err());
        let e = torus_knot(2, 3, 64, 8, 1.0, -0.3).unwrap_err();
        assert!(e.to_string().contains("`tube`"), "{e}");
    }
}
