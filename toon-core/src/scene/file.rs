//! The scene file's schema, as serde reads it. Every table refuses unknown keys, and
//! every value keeps its span, so each error points at the text that caused it. The
//! keys, defaults and ranges are documented in `docs/scenes.md`; validation and defaults
//! live in `resolve.rs`.

use std::fmt;
use std::ops::Range;

use serde::de::{self, Deserializer, MapAccess, SeqAccess, Visitor};
use serde::Deserialize;
use toml::Spanned;

/// A value with its byte range in the file.
pub(crate) type S<T> = Spanned<T>;

/// The whole file.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct SceneFile {
    /// The scene-wide outline colour, which materials may override.
    pub outline_color: Option<S<Vec<f32>>>,
    pub output: Option<OutputFile>,
    pub camera: Option<CameraFile>,
    pub light: Option<LightFile>,
    #[serde(default)]
    pub object: Vec<S<ObjectFile>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct OutputFile {
    pub width: Option<S<i64>>,
    pub height: Option<S<i64>>,
    pub background: Option<S<Vec<f32>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct CameraFile {
    pub position: Option<S<[f32; 3]>>,
    pub target: Option<S<[f32; 3]>>,
    pub up: Option<S<[f32; 3]>>,
    pub fov_y: Option<S<f32>>,
    pub near: Option<S<f32>>,
    pub far: Option<S<f32>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct LightFile {
    pub direction: Option<S<[f32; 3]>>,
    pub color: Option<S<Vec<f32>>>,
    pub intensity: Option<S<f32>>,
    pub ambient: Option<S<Vec<f32>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ObjectFile {
    pub name: Option<S<String>>,
    pub mesh: S<MeshFile>,
    pub position: Option<S<[f32; 3]>>,
    pub rotation: Option<S<[f32; 3]>>,
    pub scale: Option<S<Triple>>,
    pub material: Option<MaterialFile>,
    pub program: Option<S<ProgramFile>>,
}

/// An object drawn by a program of the library rather than toon's: the program's name,
/// its parameters by uniform member name, and its maps by texture name. Which keys a
/// program takes is known only once its manifest is read, so they are checked when
/// resolving.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct ProgramFile {
    pub name: S<String>,
    #[serde(default)]
    pub parameters: std::collections::BTreeMap<String, S<Numbers>>,
    #[serde(default)]
    pub maps: std::collections::BTreeMap<String, S<MapFile>>,
}

/// A number or an array of numbers: a parameter's components.
pub(crate) struct Numbers(pub Vec<f32>);

impl<'de> Deserialize<'de> for Numbers {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct NumbersVisitor;
        impl<'de> Visitor<'de> for NumbersVisitor {
            type Value = Numbers;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an array of numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Numbers, E> {
                Ok(Numbers(vec![v as f32]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Numbers, E> {
                Ok(Numbers(vec![v as f32]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Numbers, E> {
                Ok(Numbers(vec![v as f32]))
            }
            fn visit_bool<E: de::Error>(self, v: bool) -> Result<Numbers, E> {
                Ok(Numbers(vec![f32::from(u8::from(v))]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Numbers, A::Error> {
                let mut out = Vec::new();
                while let Some(x) = seq.next_element::<f32>()? {
                    out.push(x);
                }
                Ok(Numbers(out))
            }
        }
        deserializer.deserialize_any(NumbersVisitor)
    }
}

/// Every generator's parameters in one table; which apply depends on `kind` (checked
/// when resolving, so a parameter of another kind is named in the error).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MeshFile {
    pub kind: S<String>,
    pub segments: Option<S<i64>>,
    pub rings: Option<S<i64>>,
    pub size: Option<S<Triple>>,
    pub radius: Option<S<f32>>,
    pub p: Option<S<i64>>,
    pub q: Option<S<i64>>,
    pub tube_segments: Option<S<i64>>,
    pub radial_segments: Option<S<i64>>,
    pub tube: Option<S<f32>>,
    pub path: Option<S<String>>,
    pub mesh: Option<S<String>>,
}

impl MeshFile {
    /// The parameters present, with the spans of their values.
    pub fn present(&self) -> Vec<(&'static str, Range<usize>)> {
        let mut out = Vec::new();
        let mut add = |name, span: Option<Range<usize>>| {
            if let Some(span) = span {
                out.push((name, span));
            }
        };
        add("segments", self.segments.as_ref().map(S::span));
        add("rings", self.rings.as_ref().map(S::span));
        add("size", self.size.as_ref().map(S::span));
        add("radius", self.radius.as_ref().map(S::span));
        add("p", self.p.as_ref().map(S::span));
        add("q", self.q.as_ref().map(S::span));
        add("tube_segments", self.tube_segments.as_ref().map(S::span));
        add(
            "radial_segments",
            self.radial_segments.as_ref().map(S::span),
        );
        add("tube", self.tube.as_ref().map(S::span));
        add("path", self.path.as_ref().map(S::span));
        add("mesh", self.mesh.as_ref().map(S::span));
        out
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct MaterialFile {
    pub emission_intensity: Option<S<f32>>,
    pub outline_scale: Option<S<f32>>,
    pub outline_min_offset: Option<S<f32>>,
    pub outline_max_offset: Option<S<f32>>,
    pub outline_depth_offset: Option<S<f32>>,
    pub outline_fade_width: Option<S<f32>>,
    pub outline_width: Option<S<String>>,
    pub halftone_anchor: Option<S<String>>,
    pub outline_color: Option<S<Vec<f32>>>,
    pub repeat_rate: Option<S<f32>>,
    pub ht_scale: Option<S<f32>>,
    pub ht_cutoff: Option<S<f32>>,
    pub ht_color: Option<S<Vec<f32>>>,
    pub ht_pattern_angle: Option<S<f32>>,
    pub min_fade: Option<S<f32>>,
    pub max_fade: Option<S<f32>>,
    pub diffuse_map: Option<S<MapFile>>,
    pub light_ramp: Option<S<MapFile>>,
    pub emission_map: Option<S<MapFile>>,
    pub outline_thickness_map: Option<S<MapFile>>,
    pub effects: Option<S<Vec<S<String>>>>,
}

/// A map: an image file's path, or a table describing a generated texture.
pub(crate) enum MapFile {
    Path(String),
    Generate(Box<GenerateFile>),
}

impl<'de> Deserialize<'de> for MapFile {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct MapVisitor;
        impl<'de> Visitor<'de> for MapVisitor {
            type Value = MapFile;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("an image path or a table `{ generate = \"checker\", ... }`")
            }
            fn visit_str<E: de::Error>(self, v: &str) -> Result<MapFile, E> {
                Ok(MapFile::Path(v.to_owned()))
            }
            fn visit_map<A: MapAccess<'de>>(self, map: A) -> Result<MapFile, A::Error> {
                // Reading the table through the TOML reader's own map access keeps the
                // spans and the unknown-key check of `GenerateFile`.
                GenerateFile::deserialize(de::value::MapAccessDeserializer::new(map))
                    .map(|g| MapFile::Generate(Box::new(g)))
            }
        }
        deserializer.deserialize_any(MapVisitor)
    }
}

/// Every texture generator's parameters in one table; which apply depends on
/// `generate`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct GenerateFile {
    pub generate: S<String>,
    pub size: Option<S<[i64; 2]>>,
    pub cells: Option<S<[i64; 2]>>,
    pub colors: Option<S<Vec<S<Vec<f32>>>>>,
    pub color: Option<S<Vec<f32>>>,
    pub steps: Option<S<Vec<f32>>>,
    pub width: Option<S<i64>>,
    pub count: Option<S<i64>>,
    pub direction: Option<S<String>>,
    pub duty: Option<S<f32>>,
    pub seed: Option<S<i64>>,
}

impl GenerateFile {
    /// The parameters present, with the spans of their values.
    pub fn present(&self) -> Vec<(&'static str, Range<usize>)> {
        let mut out = Vec::new();
        let mut add = |name, span: Option<Range<usize>>| {
            if let Some(span) = span {
                out.push((name, span));
            }
        };
        add("size", self.size.as_ref().map(S::span));
        add("cells", self.cells.as_ref().map(S::span));
        add("colors", self.colors.as_ref().map(S::span));
        add("color", self.color.as_ref().map(S::span));
        add("steps", self.steps.as_ref().map(S::span));
        add("width", self.width.as_ref().map(S::span));
        add("count", self.count.as_ref().map(S::span));
        add("direction", self.direction.as_ref().map(S::span));
        add("duty", self.duty.as_ref().map(S::span));
        add("seed", self.seed.as_ref().map(S::span));
        out
    }
}

/// One number for all three axes, or one per axis (`scale = 2` or `scale = [1, 2, 1]`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Triple(pub [f32; 3]);

impl<'de> Deserialize<'de> for Triple {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct TripleVisitor;
        impl<'de> Visitor<'de> for TripleVisitor {
            type Value = Triple;
            fn expecting(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str("a number or an array of three numbers")
            }
            fn visit_f64<E: de::Error>(self, v: f64) -> Result<Triple, E> {
                Ok(Triple([v as f32; 3]))
            }
            fn visit_i64<E: de::Error>(self, v: i64) -> Result<Triple, E> {
                Ok(Triple([v as f32; 3]))
            }
            fn visit_u64<E: de::Error>(self, v: u64) -> Result<Triple, E> {
                Ok(Triple([v as f32; 3]))
            }
            fn visit_seq<A: SeqAccess<'de>>(self, mut seq: A) -> Result<Triple, A::Error> {
                let mut out = [0.0; 3];
                for (i, slot) in out.iter_mut().enumerate() {
                    *slot = seq
                        .next_element()?
                        .ok_or_else(|| de::Error::invalid_length(i, &self))?;
                }
                if seq.next_element::<f32>()?.is_some() {
                    return Err(de::Error::invalid_length(4, &self));
                }
                Ok(Triple(out))
            }
        }
        deserializer.deserialize_any(TripleVisitor)
    }
}
