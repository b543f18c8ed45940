//! glTF 2.0 models (`.gltf` with embedded or external buffers, and `.glb`), read through
//! the `gltf` crate and pre-processed like every other mesh.
//!
//! What is read, and how:
//!
//! - The node hierarchy of the document's default scene (or its first scene) is walked,
//!   and every triangle primitive of every mesh a node holds is placed with that node's
//!   world transform (parent transforms applied), so a model looks as it does in other
//!   viewers. A mesh that two nodes hold appears twice. A document without scenes has
//!   its meshes read as they are, untransformed. Transforms with a negative determinant
//!   (mirrors) have their triangles' winding reversed so front faces stay outward.
//! - Positions (`POSITION`), the first texture coordinate set (`TEXCOORD_0`, optional:
//!   without it see [`Mesh::from_triangles`]) and indices (optional: without them the
//!   vertices are taken in order). `TRIANGLES`, `TRIANGLE_STRIP` and `TRIANGLE_FAN`
//!   primitives become triangle lists; points and lines are an error. Normals, tangents
//!   and materials in the file are ignored: the technique derives its own normals, and
//!   its material comes from the scene.
//! - Every accessor is checked (element type, count, bounds within its buffer view and
//!   buffer) before it is read, so malformed files are errors naming the file, mesh and
//!   primitive rather than panics inside the reader.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;

use ::gltf::accessor::{DataType, Dimensions};
use ::gltf::buffer::Data;
use ::gltf::mesh::Mode;
use glam::{Mat4, Vec2, Vec3};

use super::{Mesh, MeshError};

/// Deepest node hierarchy walked; deeper means a cycle or a hostile file.
const MAX_NODE_DEPTH: usize = 256;

/// Every triangle primitive of the model, one [`Mesh`] each, placed by its node's world
/// transform and named `file: mesh 'name', primitive i`.
pub fn load(path: &Path) -> Result<Vec<Mesh>, MeshError> {
    read(path)?
        .into_iter()
        .map(|p| Mesh::from_triangles(&p.name, &p.positions, p.uvs.as_deref(), &p.indices))
        .collect()
}

/// The model as one mesh: the triangle primitives of the meshes named `mesh` (every mesh
/// when `None`), joined before pre-processing so that averaged normals weld across
/// primitive borders too and the outline does not open where two primitives meet. If
/// some but not all primitives have texture coordinates, the others get `(0, 0)`.
pub fn load_merged(path: &Path, mesh: Option<&str>) -> Result<Mesh, MeshError> {
    let prims = read(path)?;
    let available: Vec<String> = prims.iter().map(|p| p.mesh_label.clone()).collect();
    let prims: Vec<Primitive> = match mesh {
        None => prims,
        Some(name) => prims
            .into_iter()
            .filter(|p| p.mesh_name.as_deref() == Some(name))
            .collect(),
    };
    if prims.is_empty() {
        let mut available = available;
        available.dedup();
        return Err(MeshError::GltfDocument {
            path: path.to_owned(),
            message: match mesh {
                Some(name) => format!(
                    "no mesh named '{name}' with triangles (meshes: {})",
                    available.join(", ")
                ),
                None => "no mesh with triangles".to_owned(),
            },
        });
    }
    let any_uvs = prims.iter().any(|p| p.uvs.is_some());
    let (mut positions, mut uvs, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for p in &prims {
        let base = positions.len() as u32;
        positions.extend_from_slice(&p.positions);
        match &p.uvs {
            Some(u) => uvs.extend_from_slice(u),
            None => uvs.resize(positions.len(), Vec2::ZERO),
        }
        indices.extend(p.indices.iter().map(|i| base + i));
    }
    let name = match mesh {
        Some(m) => format!("{}: mesh '{m}'", path.display()),
        None => path.display().to_string(),
    };
    Mesh::from_triangles(&name, &positions, any_uvs.then_some(&uvs[..]), &indices)
}

/// One primitive's triangle list, transformed, before pre-processing.
struct Primitive {
    name: String,
    mesh_name: Option<String>,
    mesh_label: String,
    positions: Vec<Vec3>,
    uvs: Option<Vec<Vec2>>,
    indices: Vec<u32>,
}

fn read(path: &Path) -> Result<Vec<Primitive>, MeshError> {
    let bytes = std::fs::read(path).map_err(|e| MeshError::GltfRead {
        path: path.to_owned(),
        source: ::gltf::Error::Io(e),
    })?;
    // The reader is checked before every call below; this is the net for what the
    // checks do not foresee, so a hostile file is an error and never a crash.
    catch_unwind(AssertUnwindSafe(|| read_document(path, &bytes))).unwrap_or_else(|_| {
        Err(MeshError::GltfDocument {
            path: path.to_owned(),
            message: "the glTF reader failed on malformed data".to_owned(),
        })
    })
}

fn read_document(path: &Path, bytes: &[u8]) -> Result<Vec<Primitive>, MeshError> {
    let read_error = |source| MeshError::GltfRead {
        path: path.to_owned(),
        source,
    };
    let ::gltf::Gltf { document, blob } = ::gltf::Gltf::from_slice(bytes).map_err(read_error)?;
    for buffer in document.buffers() {
        if let ::gltf::buffer::Source::Uri(uri) = buffer.source() {
            if !uri.contains(':') && !percent_decodes_to_utf8(uri) {
                return Err(MeshError::GltfDocument {
                    path: path.to_owned(),
                    message: format!("buffer {}: URI '{uri}' is not valid UTF-8", buffer.index()),
                });
            }
        }
    }
    let base = path.parent().unwrap_or(Path::new(""));
    let buffers = ::gltf::import_buffers(&document, Some(base), blob).map_err(read_error)?;

    let mut placed: Vec<(::gltf::Mesh<'_>, Mat4, Option<String>)> = Vec::new();
    match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => {
            let mut ancestors = Vec::new();
            for node in scene.nodes() {
                walk(path, node, Mat4::IDENTITY, &mut ancestors, &mut placed)?;
            }
        }
        None => placed.extend(document.meshes().map(|m| (m, Mat4::IDENTITY, None))),
    }

    let mut out = Vec::new();
    for (mesh, world, node) in placed {
        let mesh_label = match mesh.name() {
            Some(n) => format!("'{n}'"),
            None => format!("#{}", mesh.index()),
        };
        for prim in mesh.primitives() {
            let fail = |message: String| MeshError::GltfPrimitive {
                path: path.to_owned(),
                mesh: mesh_label.clone(),
                primitive: prim.index(),
                message,
            };
            let name = match &node {
                Some(node) => format!(
                    "{}: node {node}, mesh {mesh_label}, primitive {}",
                    path.display(),
                    prim.index()
                ),
                None => format!(
                    "{}: mesh {mesh_label}, primitive {}",
                    path.display(),
                    prim.index()
                ),
            };
            let (positions, uvs, indices) = read_primitive(&prim, &buffers).map_err(fail)?;
            let positions: Vec<Vec3> = positions
                .into_iter()
                .map(|p| world.transform_point3(Vec3::from(p)))
                .collect();
            let mut indices = indices;
            if world.determinant() < 0.0 {
                for tri in indices.chunks_exact_mut(3) {
                    tri.swap(1, 2);
                }
            }
            out.push(Primitive {
                name,
                mesh_name: mesh.name().map(str::to_owned),
                mesh_label: mesh_label.clone(),
                positions,
                uvs,
                indices,
            });
        }
    }
    if out.is_empty() {
        return Err(MeshError::GltfDocument {
            path: path.to_owned(),
            message: "the document has no mesh primitives".to_owned(),
        });
    }
    Ok(out)
}

fn walk<'a>(
    path: &Path,
    node: ::gltf::Node<'a>,
    parent: Mat4,
    ancestors: &mut Vec<usize>,
    placed: &mut Vec<(::gltf::Mesh<'a>, Mat4, Option<String>)>,
) -> Result<(), MeshError> {
    if ancestors.contains(&node.index()) || ancestors.len() >= MAX_NODE_DEPTH {
        return Err(MeshError::GltfDocument {
            path: path.to_owned(),
            message: format!(
                "node {} is its own ancestor, or the hierarchy is deeper than {MAX_NODE_DEPTH}",
                node.index()
            ),
        });
    }
    let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
    if let Some(mesh) = node.mesh() {
        let label = match node.name() {
            Some(n) => format!("'{n}'"),
            None => format!("#{}", node.index()),
        };
        placed.push((mesh, world, Some(label)));
    }
    ancestors.push(node.index());
    for child in node.children() {
        walk(path, child, world, ancestors, placed)?;
    }
    ancestors.pop();
    Ok(())
}

type Triangles = (Vec<[f32; 3]>, Option<Vec<Vec2>>, Vec<u32>);

fn read_primitive(prim: &::gltf::Primitive<'_>, buffers: &[Data]) -> Result<Triangles, String> {
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        return Err(format!("mode {mode:?} is not made of triangles"));
    }
    let position = prim
        .get(&::gltf::Semantic::Positions)
        .ok_or("has no POSITION attribute")?;
    check_accessor(
        &position,
        "POSITION",
        &[Dimensions::Vec3],
        &[DataType::F32],
        buffers,
    )?;
    let texcoord = prim.get(&::gltf::Semantic::TexCoords(0));
    if let Some(t) = &texcoord {
        check_accessor(
            t,
            "TEXCOORD_0",
            &[Dimensions::Vec2],
            &[DataType::F32, DataType::U8, DataType::U16],
            buffers,
        )?;
    }
    if let Some(i) = prim.indices() {
        check_accessor(
            &i,
            "indices",
            &[Dimensions::Scalar],
            &[DataType::U8, DataType::U16, DataType::U32],
            buffers,
        )?;
    }

    let reader = prim.reader(|b| buffers.get(b.index()).map(|d| &d.0[..]));
    let positions: Vec<[f32; 3]> = reader
        .read_positions()
        .ok_or("POSITION cannot be read")?
        .collect();
    let uvs = match texcoord {
        Some(_) => Some(
            reader
                .read_tex_coords(0)
                .ok_or("TEXCOORD_0 cannot be read")?
                .into_f32()
                .map(Vec2::from)
                .collect::<Vec<_>>(),
        ),
        None => None,
    };
    let order: Vec<u32> = match reader.read_indices() {
        Some(i) => i.into_u32().collect(),
        None if prim.indices().is_some() => return Err("indices cannot be read".to_owned()),
        None => (0..positions.len() as u32).collect(),
    };
    let indices = match mode {
        Mode::TriangleStrip => (2..order.len())
            .flat_map(|i| {
                // Every other triangle of a strip is wound the other way round.
                if i % 2 == 0 {
                    [order[i - 2], order[i - 1], order[i]]
                } else {
                    [order[i - 1], order[i - 2], order[i]]
                }
            })
            .collect(),
        Mode::TriangleFan => (2..order.len())
            .flat_map(|i| [order[0], order[i - 1], order[i]])
            .collect(),
        _ => {
            if !order.len().is_multiple_of(3) {
                return Err(format!(
                    "{} indices are not a whole number of triangles",
                    order.len()
                ));
            }
            order
        }
    };
    Ok((positions, uvs, indices))
}

/// Refuses an accessor the reader would misread or panic on: the wrong element type, no
/// elements, a stride smaller than an element, or elements beyond its view or buffer.
fn check_accessor(
    accessor: &::gltf::Accessor<'_>,
    what: &str,
    dimensions: &[Dimensions],
    types: &[DataType],
    buffers: &[Data],
) -> Result<(), String> {
    let dims = accessor.dimensions();
    let ty = accessor.data_type();
    if !dimensions.contains(&dims) || !types.contains(&ty) {
        return Err(format!(
            "{what} accessor {} has {dims:?} of {ty:?}, expected {dimensions:?} of one of {types:?}",
            accessor.index()
        ));
    }
    let count = accessor.count();
    if count == 0 {
        return Err(format!(
            "{what} accessor {} has no elements",
            accessor.index()
        ));
    }
    let element = accessor.size();
    let range = |view: ::gltf::buffer::View<'_>, offset: usize, count: usize, element: usize| {
        let stride = view.stride().unwrap_or(element);
        let end = stride
            .checked_mul(count - 1)
            .and_then(|n| n.checked_add(element))
            .and_then(|n| n.checked_add(offset));
        let view_end = view.offset().checked_add(view.length());
        let buffer_len = buffers.get(view.buffer().index()).map_or(0, |d| d.0.len());
        let fits = stride >= element
            && end.is_some_and(|end| end <= view.length())
            && view_end.is_some_and(|end| end <= buffer_len);
        if fits {
            Ok(())
        } else {
            Err(format!(
                "{what} accessor {} reaches past its buffer view or buffer",
                accessor.index()
            ))
        }
    };
    match accessor.view() {
        Some(view) => range(view, accessor.offset(), count, element)?,
        None if accessor.sparse().is_none() => {
            return Err(format!("{what} accessor {} has no data", accessor.index()));
        }
        None => {}
    }
    if let Some(sparse) = accessor.sparse() {
        let n = sparse.count();
        if n == 0 || n > count {
            return Err(format!(
                "{what} accessor {} has {n} sparse elements for {count}",
                accessor.index()
            ));
        }
        let indices = sparse.indices();
        range(
            indices.view(),
            indices.offset(),
            n,
            indices.index_type().size(),
        )?;
        let values = sparse.values();
        range(values.view(), values.offset(), n, element)?;
    }
    Ok(())
}

/// Whether a relative URI's percent-decoding is UTF-8 (the glTF reader assumes it is).
fn percent_decodes_to_utf8(uri: &str) -> bool {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        let hex = |b: u8| (b as char).to_digit(16);
        match (bytes[i], bytes.get(i + 1), bytes.get(i + 2)) {
            (b'%', Some(&h), Some(&l)) if hex(h).is_some() && hex(l).is_some() => {
                out.push((hex(h).unwrap_or(0) * 16 + hex(l).unwrap_or(0)) as u8);
                i += 3;
            }
            (b, _, _) => {
                out.push(b);
                i += 1;
            }
        }
    }
    std::str::from_utf8(&out).is_ok()
}

#[cfg(test)]
mod tests {
    use std::path::PathBuf;

    use super::*;

    /// A scratch folder for one test, removed when dropped.
    struct TempDir(PathBuf);

    impl TempDir {
        fn new(name: &str) -> Self {
            let dir = std::env::temp_dir().join(format!("toon-gltf-{}-{name}", std::process::id()));
            let _ = std::fs::remove_dir_all(&dir);
            std::fs::create_dir_all(&dir).unwrap();
            TempDir(dir)
        }
    }

    impl Drop for TempDir {
        fn drop(&mut self) {
            let _ = std::fs::remove_dir_all(&self.0);
        }
    }

    fn base64(bytes: &[u8]) -> String {
        const ABC: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut out = String::new();
        for chunk in bytes.chunks(3) {
            let b = [
                chunk[0],
                *chunk.get(1).unwrap_or(&0),
                *chunk.get(2).unwrap_or(&0),
            ];
            let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
            for k in 0..4 {
                if k <= chunk.len() {
                    out.push(ABC[(n >> (18 - 6 * k) & 63) as usize] as char);
                } else {
                    out.push('=');
                }
            }
        }
        out
    }

    /// A unit quad in the xy plane: 4 positions, 4 UVs, 6 u16 indices (92 bytes).
    fn quad_buffer() -> Vec<u8> {
        quad_buffer_with([0, 1, 2, 0, 2, 3])
    }

    fn quad_buffer_with(indices: [u16; 6]) -> Vec<u8> {
        let mut b = Vec::new();
        for p in [
            [0.0f32, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [1.0, 1.0, 0.0],
            [0.0, 1.0, 0.0],
        ] {
            p.iter().for_each(|c| b.extend(c.to_le_bytes()));
        }
        for uv in [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]] {
            uv.iter().for_each(|c| b.extend(c.to_le_bytes()));
        }
        for i in indices {
            b.extend(i.to_le_bytes());
        }
        b
    }

    /// The document around [`quad_buffer`]: a parent node (translated, scaled) whose
    /// child holds the mesh. `uri` is `None` for a GLB's own buffer.
    fn quad_json(uri: Option<&str>, mode: u32, index_count: u32) -> String {
        let uri = uri.map_or(String::new(), |u| format!(r#", "uri": "{u}""#));
        format!(
            r#"{{
  "asset": {{ "version": "2.0" }},
  "scene": 0,
  "scenes": [{{ "nodes": [0] }}],
  "nodes": [
    {{ "name": "parent", "translation": [0, 0, 5], "scale": [2, 2, 2], "children": [1] }},
    {{ "name": "child", "mesh": 0, "translation": [1, 0, 0] }}
  ],
  "meshes": [{{ "name": "quad", "primitives": [
    {{ "attributes": {{ "POSITION": 0, "TEXCOORD_0": 1 }}, "indices": 2, "mode": {mode} }}
  ] }}],
  "buffers": [{{ "byteLength": 92{uri} }}],
  "bufferViews": [
    {{ "buffer": 0, "byteOffset": 0, "byteLength": 48 }},
    {{ "buffer": 0, "byteOffset": 48, "byteLength": 32 }},
    {{ "buffer": 0, "byteOffset": 80, "byteLength": 12 }}
  ],
  "accessors": [
    {{ "bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3", "min": [0, 0, 0], "max": [1, 1, 0] }},
    {{ "bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2" }},
    {{ "bufferView": 2, "componentType": 5123, "count": {index_count}, "type": "SCALAR" }}
  ]
}}"#
        )
    }

    fn embedded(mode: u32, index_count: u32) -> String {
        let uri = format!(
            "data:application/octet-stream;base64,{}",
            base64(&quad_buffer())
        );
        quad_json(Some(&uri), mode, index_count)
    }

    fn glb(json: &str, bin: &[u8]) -> Vec<u8> {
        let mut json = json.as_bytes().to_vec();
        while !json.len().is_multiple_of(4) {
            json.push(b' ');
        }
        let mut bin = bin.to_vec();
        while !bin.len().is_multiple_of(4) {
            bin.push(0);
        }
        let total = 12 + 8 + json.len() + 8 + bin.len();
        let mut out = Vec::new();
        out.extend(b"glTF");
        out.extend(2u32.to_le_bytes());
        out.extend((total as u32).to_le_bytes());
        out.extend((json.len() as u32).to_le_bytes());
        out.extend(0x4E4F_534Au32.to_le_bytes());
        out.extend(json);
        out.extend((bin.len() as u32).to_le_bytes());
        out.extend(0x004E_4942u32.to_le_bytes());
        out.extend(bin);
        out
    }

    fn check_quad(mesh: &Mesh) {
        assert_eq!(mesh.triangle_count(), 2);
        // World = T(0, 0, 5) * S(2) * T(1, 0, 0).
        let (lo, hi) = mesh.bounds().unwrap();
        assert_eq!(lo, Vec3::new(2.0, 0.0, 5.0));
        assert_eq!(hi, Vec3::new(4.0, 2.0, 5.0));
        for v in &mesh.vertices {
            assert_eq!(v.normal, Vec3::Z);
            assert_eq!(v.smooth_normal, Vec3::Z);
            let uv = Vec2::new((v.position.x - 2.0) / 2.0, 1.0 - v.position.y / 2.0);
            assert_eq!(v.uv, uv);
        }
    }

    #[test]
    fn round_trip_embedded_external_and_binary() {
        let dir = TempDir::new("round-trip");
        let embedded_path = dir.0.join("quad.gltf");
        std::fs::write(&embedded_path, embedded(4, 6)).unwrap();
        let meshes = load(&embedded_path).unwrap();
        assert_eq!(meshes.len(), 1);
        check_quad(&meshes[0]);
        let name = &meshes[0].name;
        assert!(
            name.contains("quad.gltf") && name.contains("'quad'") && name.contains("primitive 0"),
            "{name}"
        );
        check_quad(&load_merged(&embedded_path, Some("quad")).unwrap());

        std::fs::create_dir_all(dir.0.join("data")).unwrap();
        std::fs::write(dir.0.join("data/quad buffer.bin"), quad_buffer()).unwrap();
        let external = dir.0.join("external.gltf");
        std::fs::write(&external, quad_json(Some("data/quad%20buffer.bin"), 4, 6)).unwrap();
        check_quad(&load(&external).unwrap()[0]);

        let binary = dir.0.join("quad.glb");
        std::fs::write(&binary, glb(&quad_json(None, 4, 6), &quad_buffer())).unwrap();
        check_quad(&load(&binary).unwrap()[0]);
    }

    #[test]
    fn strips_and_fans_become_counter_clockwise_triangles() {
        let dir = TempDir::new("modes");
        for (mode, indices) in [(5, [0, 1, 3, 2, 0, 0]), (6, [0, 1, 2, 3, 0, 0])] {
            let uri = format!(
                "data:application/octet-stream;base64,{}",
                base64(&quad_buffer_with(indices))
            );
            let path = dir.0.join(format!("mode-{mode}.gltf"));
            std::fs::write(&path, quad_json(Some(&uri), mode, 4)).unwrap();
            check_quad(&load(&path).unwrap()[0]);
        }
    }

    #[test]
    fn bad_files_are_errors_naming_file_mesh_and_primitive() {
        let dir = TempDir::new("errors");
        let missing = dir.0.join("missing.gltf");
        let e = load(&missing).unwrap_err();
        assert!(matches!(e, MeshError::GltfRead { .. }));
        assert!(e.to_string().contains("missing.gltf"), "{e}");

        let corrupt = dir.0.join("corrupt.gltf");
        std::fs::write(&corrupt, "{ not json").unwrap();
        let e = load(&corrupt).unwrap_err();
        assert!(e.to_string().contains("corrupt.gltf"), "{e}");

        let truncated = dir.0.join("truncated.glb");
        let mut bytes = glb(&quad_json(None, 4, 6), &quad_buffer());
        bytes.truncate(60);
        assert!(load(&truncated).is_err());
        std::fs::write(&truncated, bytes).unwrap();
        assert!(load(&truncated).is_err());

        let points = dir.0.join("points.gltf");
        std::fs::write(&points, embedded(0, 6)).unwrap();
        let e = load(&points).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("points.gltf") && msg.contains("'quad'") && msg.contains("primitive 0"),
            "{msg}"
        );

        let no_positions = dir.0.join("no-positions.gltf");
        std::fs::write(
            &no_positions,
            embedded(4, 6).replace(r#""POSITION": 0, "#, ""),
        )
        .unwrap();
        // The glTF crate's validation already requires POSITION; either way it is named.
        let e = chain(&load(&no_positions).unwrap_err());
        assert!(
            e.contains("no-positions.gltf") && e.contains("POSITION"),
            "{e}"
        );

        // Seven u16 indices do not fit the 12-byte view.
        let overrun = dir.0.join("overrun.gltf");
        std::fs::write(&overrun, embedded(4, 7)).unwrap();
        let e = load(&overrun).unwrap_err();
        assert!(e.to_string().contains("reaches past"), "{e}");

        // An index beyond the four vertices.
        let mut buffer = quad_buffer();
        buffer[90] = 9;
        let uri = format!("data:application/octet-stream;base64,{}", base64(&buffer));
        let out_of_range = dir.0.join("out-of-range.gltf");
        std::fs::write(&out_of_range, quad_json(Some(&uri), 4, 6)).unwrap();
        let e = load(&out_of_range).unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.contains("out-of-range.gltf") && msg.contains("primitive 0"),
            "{msg}"
        );
        assert!(
            matches!(e, MeshError::IndexOutOfRange { index: 9, .. }),
            "{e:?}"
        );

        let bad_uri = dir.0.join("bad-uri.gltf");
        std::fs::write(&bad_uri, quad_json(Some("%ff%fe.bin"), 4, 6)).unwrap();
        assert!(load(&bad_uri).is_err());

        let no_file_buffer = dir.0.join("no-buffer.gltf");
        std::fs::write(&no_file_buffer, quad_json(Some("absent.bin"), 4, 6)).unwrap();
        assert!(load(&no_file_buffer).is_err());

        let e = load_merged(&embedded_at(&dir), Some("nope")).unwrap_err();
        assert!(e.to_string().contains("'nope'"), "{e}");
    }

    /// The error and its causes, as the command line prints them.
    fn chain(e: &dyn std::error::Error) -> String {
        let mut out = e.to_string();
        let mut source = e.source();
        while let Some(s) = source {
            out += &format!("; {s}");
            source = s.source();
        }
        out
    }

    fn embedded_at(dir: &TempDir) -> PathBuf {
        let path = dir.0.join("quad.gltf");
        std::fs::write(&path, embedded(4, 6)).unwrap();
        path
    }
}
