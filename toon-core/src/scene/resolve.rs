//! From a scene file to a [`Scene`]: every value is checked against its range first
//! (with its span, so the error names the key, line and column), with defaults for
//! what is left out; only then are meshes built and textures generated or loaded, so a
//! bad value is reported before anything large is allocated or read.

use std::collections::HashMap;
use std::ops::{Range, RangeInclusive};
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec2, Vec3, Vec4};

use super::default::*;
use super::file::{
    GenerateFile, MapFile, MaterialFile, MeshFile, ObjectFile, ProgramFile, SceneFile, S,
};
use super::textures::{load_image, StripeAxis, TextureSpec, MAX_TEXTURE_SIDE};
use super::{Camera, Location, Maps, Object, ProgramMaterial, Scene, SceneError};
use crate::declare::{Library, Program};
use crate::dsl::{ColorSpace, Texture2d};
use crate::export::interface::Interface;
use crate::mesh::{generate, gltf, MeshError};
use crate::program::effects::{Effects, HalftoneAnchor, OutlineWidth};
use crate::program::interface::Material;

/// Largest output side, in pixels.
pub const MAX_SIDE: u32 = 16384;
/// Largest output size, in pixels (64 Mi: a 256 MiB RGBA8 target).
pub const MAX_PIXELS: u64 = 64 * 1024 * 1024;

impl Scene {
    /// Reads a scene from TOML text. `source_name` names the text in messages (usually
    /// its path); relative texture and glTF paths are taken from `base_dir`.
    pub fn from_toml_str(
        text: &str,
        source_name: &str,
        base_dir: &Path,
    ) -> Result<Scene, SceneError> {
        Scene::from_toml_str_with(text, source_name, base_dir, &Library::new())
    }

    /// [`Scene::from_toml_str`] with the programs an `[object.program]` may name: each
    /// such object's parameters and maps are checked against its program's manifest
    /// (names, component counts, every texture given), and an error names the file,
    /// line and column with the valid names.
    pub fn from_toml_str_with(
        text: &str,
        source_name: &str,
        base_dir: &Path,
        library: &Library,
    ) -> Result<Scene, SceneError> {
        let cx = Cx {
            file: source_name,
            text,
            base_dir,
            library,
            manifests: std::cell::RefCell::new(HashMap::new()),
        };
        let file: SceneFile = toml::from_str(text).map_err(|e| cx.syntax(&e))?;
        cx.scene(&file)
    }

    /// Reads a scene file; relative paths in it are taken from its folder.
    pub fn load(path: &Path) -> Result<Scene, SceneError> {
        Scene::load_with(path, &Library::new())
    }

    /// [`Scene::load`] with the programs an `[object.program]` may name
    /// ([`Scene::from_toml_str_with`]).
    pub fn load_with(path: &Path, library: &Library) -> Result<Scene, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_owned(),
            source,
        })?;
        let base = path.parent().unwrap_or(Path::new(""));
        Scene::from_toml_str_with(&text, &path.display().to_string(), base, library)
    }

    /// The same scene at another output size (a command-line override), within the same
    /// limits as `[output]`: each side in 1..=16384, at most 64 Mi pixels.
    pub fn with_resolution(self, width: u32, height: u32) -> Result<Scene, SceneError> {
        check_resolution(u64::from(width), u64::from(height))?;
        Ok(Scene {
            width,
            height,
            ..self
        })
    }
}

fn check_resolution(width: u64, height: u64) -> Result<(), SceneError> {
    let fail = |key, message: String| {
        Err(SceneError::Resolution {
            width,
            height,
            key,
            message,
        })
    };
    let side = 1..=u64::from(MAX_SIDE);
    if !side.contains(&width) {
        return fail(
            "width",
            format!("is {width}, but must be in 1..={MAX_SIDE}"),
        );
    }
    if !side.contains(&height) {
        return fail(
            "height",
            format!("is {height}, but must be in 1..={MAX_SIDE}"),
        );
    }
    if width * height > MAX_PIXELS {
        return fail(
            "height",
            format!(
                "makes {} pixels, more than the {MAX_PIXELS} (64 Mi) allowed",
                width * height
            ),
        );
    }
    Ok(())
}

/// The scene file being read.
struct Cx<'a> {
    file: &'a str,
    text: &'a str,
    base_dir: &'a Path,
    /// The programs an `[object.program]` may name.
    library: &'a Library,
    /// Each named program's manifest, read once.
    manifests: std::cell::RefCell<HashMap<String, std::rc::Rc<Interface>>>,
}

/// What to build for an object of a library program, all values checked.
struct ProgramPlan {
    program: Program,
    parameters: crate::bind::Parameters,
    maps: Vec<(String, MapPlan)>,
}

/// What to build for one object, all values checked.
struct ObjectPlan {
    name: String,
    mesh: MeshPlan,
    mesh_key: String,
    mesh_span: Range<usize>,
    transform: Mat4,
    material: Material,
    maps: [MapPlan; 4],
    /// The material's `effects` list, when it has one.
    effects: Option<Effects>,
    /// The options its `halftone_anchor` and `outline_width` choose.
    options: Effects,
    /// The library program that draws it instead of toon's, if any.
    program: Option<ProgramPlan>,
}

enum MeshPlan {
    Sphere(u32, u32),
    Cube(f32),
    RoundedBox(Vec3, f32, u32),
    TorusKnot(u32, u32, u32, u32, f32, f32),
    Gltf(PathBuf, Option<String>),
}

struct MapPlan {
    key: String,
    span: Range<usize>,
    color_space: ColorSpace,
    source: MapSource,
}

enum MapSource {
    Generated(TextureSpec),
    File(PathBuf),
}

const MESH_KINDS: [(&str, &[&str]); 5] = [
    ("sphere", &["segments", "rings"]),
    ("cube", &["size"]),
    ("rounded_box", &["size", "radius", "segments"]),
    (
        "torus_knot",
        &[
            "p",
            "q",
            "tube_segments",
            "radial_segments",
            "radius",
            "tube",
        ],
    ),
    ("gltf", &["path", "mesh"]),
];

const GENERATORS: [(&str, &[&str]); 5] = [
    ("checker", &["size", "cells", "colors"]),
    ("ramp3", &["steps", "width"]),
    ("noise", &["size", "cells", "seed", "colors"]),
    ("stripes", &["size", "count", "direction", "duty", "colors"]),
    ("solid", &["color"]),
];

type Res<T> = Result<T, SceneError>;

impl Cx<'_> {
    fn at(&self, span: &Range<usize>) -> Location {
        Location::at(self.file, self.text, span.start)
    }

    fn syntax(&self, e: &toml::de::Error) -> SceneError {
        SceneError::Syntax {
            at: self.at(&e.span().unwrap_or(0..0)),
            message: e.to_string().trim_end().to_owned(),
        }
    }

    fn fail<T>(&self, span: &Range<usize>, key: &str, message: impl Into<String>) -> Res<T> {
        Err(SceneError::Value {
            at: self.at(span),
            key: key.to_owned(),
            message: message.into(),
        })
    }

    /// A finite number for which `ok` holds (`expected` says what that means).
    fn number(&self, v: &S<f32>, key: &str, ok: impl Fn(f32) -> bool, expected: &str) -> Res<f32> {
        let x = *v.get_ref();
        if x.is_finite() && ok(x) {
            Ok(x)
        } else {
            self.fail(&v.span(), key, format!("is {x}, but must be {expected}"))
        }
    }

    fn finite(&self, v: &S<f32>, key: &str) -> Res<f32> {
        self.number(v, key, |_| true, "finite")
    }

    fn opt_number(
        &self,
        v: &Option<S<f32>>,
        key: &str,
        default: f32,
        ok: impl Fn(f32) -> bool,
        expected: &str,
    ) -> Res<f32> {
        v.as_ref()
            .map_or(Ok(default), |v| self.number(v, key, ok, expected))
    }

    fn integer<T: TryFrom<i64> + Copy + Into<i64>>(
        &self,
        v: &Option<S<i64>>,
        key: &str,
        default: T,
        range: RangeInclusive<T>,
    ) -> Res<T> {
        let Some(v) = v else { return Ok(default) };
        let x = *v.get_ref();
        let (lo, hi) = ((*range.start()).into(), (*range.end()).into());
        match T::try_from(x) {
            Ok(t) if (lo..=hi).contains(&x) => Ok(t),
            _ => self.fail(
                &v.span(),
                key,
                format!("is {x}, but must be in {lo}..={hi}"),
            ),
        }
    }

    fn vec3(&self, v: &S<[f32; 3]>, key: &str) -> Res<Vec3> {
        let p = Vec3::from_array(*v.get_ref());
        if p.is_finite() {
            Ok(p)
        } else {
            self.fail(&v.span(), key, format!("is {p}, but must be finite"))
        }
    }

    fn opt_vec3(&self, v: &Option<S<[f32; 3]>>, key: &str, default: Vec3) -> Res<Vec3> {
        v.as_ref().map_or(Ok(default), |v| self.vec3(v, key))
    }

    /// An RGB colour (or RGBA where `alpha`), each channel in [0, 1]; alpha defaults to 1.
    fn color(&self, v: &S<Vec<f32>>, key: &str, alpha: bool) -> Res<[f32; 4]> {
        let c = v.get_ref();
        let lengths = if alpha { "3 or 4" } else { "3" };
        if !(c.len() == 3 || (alpha && c.len() == 4)) {
            return self.fail(
                &v.span(),
                key,
                format!(
                    "has {} channels, but must have {lengths} (RGB{})",
                    c.len(),
                    if alpha { "[A]" } else { "" }
                ),
            );
        }
        if let Some(x) = c.iter().find(|x| !(0.0..=1.0).contains(*x)) {
            return self.fail(
                &v.span(),
                key,
                format!("has the channel {x}, but colours must be in [0, 1]"),
            );
        }
        Ok([c[0], c[1], c[2], c.get(3).copied().unwrap_or(1.0)])
    }

    fn opt_color(
        &self,
        v: &Option<S<Vec<f32>>>,
        key: &str,
        alpha: bool,
        default: [f32; 4],
    ) -> Res<[f32; 4]> {
        v.as_ref()
            .map_or(Ok(default), |v| self.color(v, key, alpha))
    }

    /// Refuses parameters that belong to another kind of mesh or texture.
    fn only(
        &self,
        key: &str,
        what: &str,
        kind: &str,
        allowed: &[&str],
        present: Vec<(&'static str, Range<usize>)>,
    ) -> Res<()> {
        for (name, span) in present {
            if !allowed.contains(&name) {
                return self.fail(
                    &span,
                    &format!("{key}.{name}"),
                    format!(
                        "does not apply to {what} = \"{kind}\", which takes: {}",
                        allowed.join(", ")
                    ),
                );
            }
        }
        Ok(())
    }

    fn scene(&self, file: &SceneFile) -> Res<Scene> {
        // The output size first: it is refused before anything is allocated.
        let output = file.output.as_ref();
        let width = self.integer(
            &output.and_then(|o| o.width.clone()),
            "output.width",
            DEFAULT_WIDTH,
            1..=MAX_SIDE,
        )?;
        let height = self.integer(
            &output.and_then(|o| o.height.clone()),
            "output.height",
            DEFAULT_HEIGHT,
            1..=MAX_SIDE,
        )?;
        if u64::from(width) * u64::from(height) > MAX_PIXELS {
            let span = output
                .and_then(|o| o.height.as_ref().or(o.width.as_ref()))
                .map_or(0..0, S::span);
            return self.fail(
                &span,
                "output.height",
                format!(
                    "makes {width}x{height} = {} pixels, more than the {MAX_PIXELS} (64 Mi) allowed",
                    u64::from(width) * u64::from(height)
                ),
            );
        }
        let background = Vec4::from_array(self.opt_color(
            &output.and_then(|o| o.background.clone()),
            "output.background",
            true,
            DEFAULT_BACKGROUND.to_array(),
        )?);

        let camera = self.camera(file)?;
        let light_direction = match file.light.as_ref().and_then(|l| l.direction.as_ref()) {
            None => DEFAULT_LIGHT_DIRECTION.normalize(),
            Some(v) => match self.vec3(v, "light.direction")?.try_normalize() {
                Some(d) => d,
                None => {
                    return self.fail(
                        &v.span(),
                        "light.direction",
                        "is zero, but must give a direction",
                    )
                }
            },
        };
        let light = file.light.as_ref();
        let color = self.opt_color(
            &light.and_then(|l| l.color.clone()),
            "light.color",
            false,
            [1.0; 4],
        )?;
        let intensity = self.opt_number(
            &light.and_then(|l| l.intensity.clone()),
            "light.intensity",
            1.0,
            |x| x >= 0.0,
            "at least 0",
        )?;
        let light_color = Vec3::new(color[0], color[1], color[2]) * intensity;
        let ambient = self.opt_color(
            &light.and_then(|l| l.ambient.clone()),
            "light.ambient",
            false,
            [0.0, 0.0, 0.0, 1.0],
        )?;
        let ambient_color = Vec3::new(ambient[0], ambient[1], ambient[2]);
        let outline_color = Vec4::from_array(self.opt_color(
            &file.outline_color,
            "outline_color",
            true,
            Material::default().outline_color.to_array(),
        )?);

        let plans = file
            .object
            .iter()
            .enumerate()
            .map(|(i, o)| self.object(i, o, outline_color))
            .collect::<Res<Vec<_>>>()?;
        let mut textures = HashMap::new();
        let objects = plans
            .into_iter()
            .map(|plan| self.build(plan, &mut textures))
            .collect::<Res<Vec<_>>>()?;
        Ok(Scene {
            width,
            height,
            background,
            camera,
            light_direction,
            light_color,
            ambient_color,
            objects,
        })
    }

    fn camera(&self, file: &SceneFile) -> Res<Camera> {
        let d = DEFAULT_CAMERA;
        let Some(c) = &file.camera else { return Ok(d) };
        let position = self.opt_vec3(&c.position, "camera.position", d.position)?;
        let target = self.opt_vec3(&c.target, "camera.target", d.target)?;
        let up = self.opt_vec3(&c.up, "camera.up", d.up)?;
        let fov = self.opt_number(
            &c.fov_y,
            "camera.fov_y",
            d.fov_y_degrees,
            |x| x > 0.0 && x < 180.0,
            "in (0, 180) degrees",
        )?;
        let near = self.opt_number(&c.near, "camera.near", d.near, |x| x > 0.0, "> 0")?;
        let far = self.opt_number(
            &c.far,
            "camera.far",
            d.far,
            |x| x > near,
            &format!("> near ({near})"),
        )?;
        let span_of = |v: &Option<S<[f32; 3]>>| v.as_ref().map_or(0..0, S::span);
        let forward = target - position;
        if forward.length() <= 0.0 {
            let span = c
                .target
                .as_ref()
                .or(c.position.as_ref())
                .map_or(0..0, S::span);
            return self.fail(
                &span,
                "camera.target",
                "is the camera's position, so there is no view direction",
            );
        }
        if forward.cross(up).length() <= 1e-6 * forward.length() * up.length() {
            let span = if c.up.is_some() {
                span_of(&c.up)
            } else {
                span_of(&c.target)
            };
            return self.fail(
                &span,
                "camera.up",
                format!("is {up}, which is zero or parallel to the view direction {forward}"),
            );
        }
        Ok(Camera {
            position,
            target,
            up,
            fov_y_degrees: fov,
            near,
            far,
            jitter: Vec2::ZERO,
        })
    }

    fn object(&self, i: usize, o: &S<ObjectFile>, outline_color: Vec4) -> Res<ObjectPlan> {
        let key = format!("object[{i}]");
        let o = o.get_ref();
        let name = o
            .name
            .as_ref()
            .map_or_else(|| format!("object {i}"), |n| n.get_ref().clone());
        let mesh_key = format!("{key}.mesh");
        let mesh = self.mesh(&mesh_key, o.mesh.get_ref())?;

        let position = self.opt_vec3(&o.position, &format!("{key}.position"), Vec3::ZERO)?;
        let rotation = self.opt_vec3(&o.rotation, &format!("{key}.rotation"), Vec3::ZERO)?;
        let scale = match &o.scale {
            None => Vec3::ONE,
            Some(s) => {
                let v = Vec3::from_array(s.get_ref().0);
                if !v.is_finite() || v.cmpeq(Vec3::ZERO).any() {
                    return self.fail(
                        &s.span(),
                        &format!("{key}.scale"),
                        format!("is {v}, but must be finite and non-zero on every axis"),
                    );
                }
                v
            }
        };
        let r = rotation * (std::f32::consts::PI / 180.0);
        let transform = Mat4::from_translation(position)
            * Mat4::from_rotation_x(r.x)
            * Mat4::from_rotation_y(r.y)
            * Mat4::from_rotation_z(r.z)
            * Mat4::from_scale(scale);

        let program =
            match &o.program {
                None => None,
                Some(p) if o.material.is_some() => return self.fail(
                    &p.span(),
                    &format!("{key}.program"),
                    "is given with [object.material]: an object is drawn by toon's material or \
                     by a program, not both; remove one of the two tables",
                ),
                Some(p) => Some(self.program(&format!("{key}.program"), p)?),
            };
        let (material, maps) = self.material(
            &format!("{key}.material"),
            o.material.as_ref(),
            outline_color,
        )?;
        let effects = match o.material.as_ref().and_then(|m| m.effects.as_ref()) {
            None => None,
            Some(list) => {
                let mut effects = Vec::new();
                for name in list.get_ref() {
                    match Effects::named(name.get_ref()) {
                        Ok(effect) => effects.push(effect),
                        Err(why) => {
                            return self.fail(&name.span(), &format!("{key}.material.effects"), why)
                        }
                    }
                }
                Some(Effects::from_list(&effects))
            }
        };
        let material_file = o.material.as_ref();
        let mut options = Effects::empty();
        if let Some(anchor) = material_file.and_then(|m| m.halftone_anchor.as_ref()) {
            match HalftoneAnchor::named(anchor.get_ref()) {
                Ok(anchor) => options |= anchor.flag(),
                Err(why) => {
                    return self.fail(
                        &anchor.span(),
                        &format!("{key}.material.halftone_anchor"),
                        why,
                    )
                }
            }
        }
        if let Some(width) = material_file.and_then(|m| m.outline_width.as_ref()) {
            match OutlineWidth::named(width.get_ref()) {
                Ok(width) => options |= width.flag(),
                Err(why) => {
                    return self.fail(&width.span(), &format!("{key}.material.outline_width"), why)
                }
            }
        }
        Ok(ObjectPlan {
            name,
            mesh,
            mesh_span: o.mesh.span(),
            mesh_key,
            transform,
            material,
            maps,
            effects,
            options,
            program,
        })
    }

    /// The manifest of a library program, built and read once per scene.
    fn manifest(
        &self,
        program: &Program,
        at: &Range<usize>,
        key: &str,
    ) -> Res<std::rc::Rc<Interface>> {
        if let Some(known) = self.manifests.borrow().get(program.name()) {
            return Ok(known.clone());
        }
        let files = program
            .build()
            .map_err(|e| e.to_string())
            .and_then(|passes| crate::export::emit(&passes, &[]).map_err(|e| e.to_string()));
        let files = match files {
            Ok(files) => files,
            Err(why) => {
                return self.fail(
                    at,
                    key,
                    format!(
                        "names program `{}`, which does not build: {why}",
                        program.name()
                    ),
                )
            }
        };
        let manifest: Interface =
            serde_json::from_slice(&files.last().expect("emit writes interface.json").contents)
                .expect("toon reads its own manifest back");
        let manifest = std::rc::Rc::new(manifest);
        self.manifests
            .borrow_mut()
            .insert(program.name().to_owned(), manifest.clone());
        Ok(manifest)
    }

    /// An `[object.program]` table checked against its program's manifest: the program
    /// must be in the library, every parameter a member without a semantic of one of
    /// its uniform blocks with as many numbers as the member has components, every map a
    /// texture it samples, and every texture it samples given a map.
    fn program(&self, key: &str, p: &S<ProgramFile>) -> Res<ProgramPlan> {
        let file = p.get_ref();
        let name = file.name.get_ref();
        let Some(program) = self.library.get(name) else {
            let known = self.library.names();
            let message = if known.is_empty() {
                format!(
                    "is `{name}`, but this `toon` has no programs but toon's own (drawn with \
                     [object.material]); a crate's own `toon` bin registers its programs \
                     (README, \"Your own program\")"
                )
            } else {
                format!(
                    "is `{name}`, which is not a program here; the programs are: {}",
                    known.join(", ")
                )
            };
            return self.fail(&file.name.span(), &format!("{key}.name"), message);
        };
        let manifest = self.manifest(program, &file.name.span(), &format!("{key}.name"))?;
        let members: Vec<&crate::export::interface::UniformMember> = manifest
            .passes
            .values()
            .flat_map(|pass| &pass.uniform_blocks)
            .flat_map(|b| &b.members)
            .filter(|m| m.semantic.is_none())
            .collect();
        let mut names: Vec<&str> = members.iter().map(|m| m.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        let mut parameters = crate::bind::Parameters::new();
        for (parameter, value) in &file.parameters {
            let at = format!("{key}.parameters.{parameter}");
            let Some(member) = members.iter().find(|m| m.name == *parameter) else {
                return self.fail(
                    &value.span(),
                    &at,
                    format!(
                        "is not a parameter of program `{name}`; its parameters are: {}",
                        names.join(", ")
                    ),
                );
            };
            let components = crate::bind::component_offsets(&member.ty).map_or(0, |(o, _)| o.len());
            let numbers = &value.get_ref().0;
            if numbers.len() != components {
                return self.fail(
                    &value.span(),
                    &at,
                    format!(
                        "has {} number(s), but `{parameter}` is a {} of {components}",
                        numbers.len(),
                        member.ty
                    ),
                );
            }
            if let Some(x) = numbers.iter().find(|x| !x.is_finite()) {
                return self.fail(&value.span(), &at, format!("has {x}, but must be finite"));
            }
            parameters.insert(parameter.clone(), numbers.clone());
        }
        let mut textures: Vec<(&str, ColorSpace)> = manifest
            .passes
            .values()
            .flat_map(|pass| &pass.textures)
            .map(|t| {
                let space = match t.color_space.as_deref() {
                    Some("srgb") => ColorSpace::Srgb,
                    _ => ColorSpace::Linear,
                };
                (t.name.as_str(), space)
            })
            .collect();
        textures.sort_unstable_by_key(|t| t.0);
        textures.dedup_by_key(|t| t.0);
        let texture_names: Vec<&str> = textures.iter().map(|t| t.0).collect();
        let mut maps = Vec::new();
        for (texture, value) in &file.maps {
            let at = format!("{key}.maps.{texture}");
            let Some(&(_, space)) = textures.iter().find(|t| t.0 == texture) else {
                return self.fail(
                    &value.span(),
                    &at,
                    format!(
                        "is not a texture of program `{name}`; its textures are: {}",
                        if texture_names.is_empty() {
                            "none".to_owned()
                        } else {
                            texture_names.join(", ")
                        }
                    ),
                );
            };
            maps.push((texture.clone(), self.map_plan(&at, value, space)?));
        }
        if let Some(missing) = texture_names.iter().find(|t| !file.maps.contains_key(**t)) {
            return self.fail(
                &p.span(),
                &format!("{key}.maps"),
                format!(
                    "gives no map for `{missing}`; program `{name}` samples: {} (give each an \
                     image path or a generated map)",
                    texture_names.join(", ")
                ),
            );
        }
        Ok(ProgramPlan {
            program: program.clone(),
            parameters,
            maps,
        })
    }

    fn mesh(&self, key: &str, m: &MeshFile) -> Res<MeshPlan> {
        let kind = m.kind.get_ref().as_str();
        let Some((_, allowed)) = MESH_KINDS.iter().find(|(k, _)| *k == kind) else {
            let kinds: Vec<String> = MESH_KINDS.iter().map(|(k, _)| format!("\"{k}\"")).collect();
            return self.fail(
                &m.kind.span(),
                &format!("{key}.kind"),
                format!("is \"{kind}\", but must be one of {}", kinds.join(", ")),
            );
        };
        self.only(key, "kind", kind, allowed, m.present())?;
        let k = |name: &str| format!("{key}.{name}");
        let positive = |v: &Option<S<f32>>, name: &str, default: f32| {
            self.opt_number(v, &k(name), default, |x| x > 0.0, "> 0")
        };
        Ok(match kind {
            "sphere" => MeshPlan::Sphere(
                self.integer(&m.segments, &k("segments"), 32, generate::SPHERE_SEGMENTS)?,
                self.integer(&m.rings, &k("rings"), 16, generate::SPHERE_RINGS)?,
            ),
            "cube" => {
                let size = match &m.size {
                    None => 1.0,
                    Some(s) => {
                        let [x, y, z] = s.get_ref().0;
                        if x != y || y != z {
                            return self.fail(&s.span(), &k("size"), "must be one number (a cube has equal sides; use scale or rounded_box for a box)");
                        }
                        self.number(&S::new(s.span(), x), &k("size"), |x| x > 0.0, "> 0")?
                    }
                };
                MeshPlan::Cube(size)
            }
            "rounded_box" => {
                let size = match &m.size {
                    None => Vec3::ONE,
                    Some(s) => {
                        let v = Vec3::from_array(s.get_ref().0);
                        if !(v.is_finite() && v.min_element() > 0.0) {
                            return self.fail(
                                &s.span(),
                                &k("size"),
                                format!("is {v}, but every side must be finite and > 0"),
                            );
                        }
                        v
                    }
                };
                let max = size.min_element() * 0.5;
                let radius = self.opt_number(
                    &m.radius,
                    &k("radius"),
                    size.min_element() * 0.15,
                    |x| x >= 0.0 && x <= max,
                    &format!("in [0, {max}] (half the smallest side)"),
                )?;
                let segments = self.integer(
                    &m.segments,
                    &k("segments"),
                    3,
                    generate::ROUNDED_BOX_SEGMENTS,
                )?;
                MeshPlan::RoundedBox(size, radius, segments)
            }
            "torus_knot" => MeshPlan::TorusKnot(
                self.integer(&m.p, &k("p"), 2, generate::TORUS_KNOT_WINDINGS)?,
                self.integer(&m.q, &k("q"), 3, generate::TORUS_KNOT_WINDINGS)?,
                self.integer(
                    &m.tube_segments,
                    &k("tube_segments"),
                    128,
                    generate::TORUS_KNOT_TUBE_SEGMENTS,
                )?,
                self.integer(
                    &m.radial_segments,
                    &k("radial_segments"),
                    16,
                    generate::TORUS_KNOT_RADIAL_SEGMENTS,
                )?,
                positive(&m.radius, "radius", 1.0)?,
                positive(&m.tube, "tube", 0.3)?,
            ),
            _ => {
                let Some(path) = &m.path else {
                    return self.fail(
                        &m.kind.span(),
                        &k("path"),
                        "is missing: kind = \"gltf\" needs the model's path",
                    );
                };
                MeshPlan::Gltf(
                    self.base_dir.join(path.get_ref()),
                    m.mesh.as_ref().map(|n| n.get_ref().clone()),
                )
            }
        })
    }

    fn material(
        &self,
        key: &str,
        m: Option<&MaterialFile>,
        outline_color: Vec4,
    ) -> Res<(Material, [MapPlan; 4])> {
        let d = Material {
            outline_color,
            ..Material::default()
        };
        let none = |slot: &str, cs, default: TextureSpec| MapPlan {
            key: format!("{key}.{slot}"),
            span: 0..0,
            color_space: cs,
            source: MapSource::Generated(default),
        };
        let Some(m) = m else {
            return Ok((
                d,
                [
                    none("diffuse_map", ColorSpace::Srgb, default_diffuse_map()),
                    none("light_ramp", ColorSpace::Linear, default_light_ramp()),
                    none("emission_map", ColorSpace::Srgb, default_emission_map()),
                    none(
                        "outline_thickness_map",
                        ColorSpace::Linear,
                        default_outline_thickness_map(),
                    ),
                ],
            ));
        };
        let k = |name: &str| format!("{key}.{name}");
        let any = |_: f32| true;
        let non_negative = |x: f32| x >= 0.0;
        let outline_min_offset = self.opt_number(
            &m.outline_min_offset,
            &k("outline_min_offset"),
            d.outline_min_offset,
            any,
            "finite",
        )?;
        let outline_max_offset = self.opt_number(
            &m.outline_max_offset,
            &k("outline_max_offset"),
            d.outline_max_offset,
            any,
            "finite",
        )?;
        if outline_min_offset > outline_max_offset {
            let span = m
                .outline_max_offset
                .as_ref()
                .or(m.outline_min_offset.as_ref())
                .map_or(0..0, S::span);
            return self.fail(&span, &k("outline_max_offset"), format!("is {outline_max_offset}, but must be >= outline_min_offset ({outline_min_offset})"));
        }
        let min_fade = self.opt_number(&m.min_fade, &k("min_fade"), d.min_fade, any, "finite")?;
        let max_fade = self.opt_number(&m.max_fade, &k("max_fade"), d.max_fade, any, "finite")?;
        if min_fade > max_fade {
            let span = m
                .max_fade
                .as_ref()
                .or(m.min_fade.as_ref())
                .map_or(0..0, S::span);
            return self.fail(
                &span,
                &k("max_fade"),
                format!("is {max_fade}, but must be >= min_fade ({min_fade})"),
            );
        }
        let ht_color = self.opt_color(
            &m.ht_color,
            &k("ht_color"),
            false,
            d.ht_color.extend(1.0).to_array(),
        )?;
        let material = Material {
            ht_color: Vec3::new(ht_color[0], ht_color[1], ht_color[2]),
            emission_intensity: self.opt_number(
                &m.emission_intensity,
                &k("emission_intensity"),
                d.emission_intensity,
                non_negative,
                ">= 0",
            )?,
            outline_color: Vec4::from_array(self.opt_color(
                &m.outline_color,
                &k("outline_color"),
                true,
                d.outline_color.to_array(),
            )?),
            outline_scale: self.opt_number(
                &m.outline_scale,
                &k("outline_scale"),
                d.outline_scale,
                non_negative,
                ">= 0",
            )?,
            outline_min_offset,
            outline_max_offset,
            outline_depth_offset: self.opt_number(
                &m.outline_depth_offset,
                &k("outline_depth_offset"),
                d.outline_depth_offset,
                non_negative,
                ">= 0",
            )?,
            outline_fade_width: self.opt_number(
                &m.outline_fade_width,
                &k("outline_fade_width"),
                d.outline_fade_width,
                non_negative,
                ">= 0",
            )?,
            repeat_rate: self.opt_number(
                &m.repeat_rate,
                &k("repeat_rate"),
                d.repeat_rate,
                |x| x > 0.0,
                "> 0",
            )?,
            ht_scale: self.opt_number(
                &m.ht_scale,
                &k("ht_scale"),
                d.ht_scale,
                non_negative,
                ">= 0",
            )?,
            ht_cutoff: self.opt_number(
                &m.ht_cutoff,
                &k("ht_cutoff"),
                d.ht_cutoff,
                any,
                "finite",
            )?,
            ht_pattern_angle: match &m.ht_pattern_angle {
                None => d.ht_pattern_angle,
                Some(v) => self.finite(v, &k("ht_pattern_angle"))?.to_radians(),
            },
            min_fade,
            max_fade,
        };
        let maps = [
            self.map(
                &k("diffuse_map"),
                &m.diffuse_map,
                ColorSpace::Srgb,
                default_diffuse_map,
            )?,
            self.map(
                &k("light_ramp"),
                &m.light_ramp,
                ColorSpace::Linear,
                default_light_ramp,
            )?,
            self.map(
                &k("emission_map"),
                &m.emission_map,
                ColorSpace::Srgb,
                default_emission_map,
            )?,
            self.map(
                &k("outline_thickness_map"),
                &m.outline_thickness_map,
                ColorSpace::Linear,
                default_outline_thickness_map,
            )?,
        ];
        Ok((material, maps))
    }

    fn map(
        &self,
        key: &str,
        v: &Option<S<MapFile>>,
        color_space: ColorSpace,
        default: fn() -> TextureSpec,
    ) -> Res<MapPlan> {
        match v {
            None => Ok(MapPlan {
                key: key.to_owned(),
                span: 0..0,
                color_space,
                source: MapSource::Generated(default()),
            }),
            Some(v) => self.map_plan(key, v, color_space),
        }
    }

    /// A given map: an image file, or a generated texture, checked.
    fn map_plan(&self, key: &str, v: &S<MapFile>, color_space: ColorSpace) -> Res<MapPlan> {
        let source = match v.get_ref() {
            MapFile::Path(p) => {
                if p.is_empty() {
                    return self.fail(&v.span(), key, "is an empty path");
                }
                MapSource::File(self.base_dir.join(p))
            }
            MapFile::Generate(g) => MapSource::Generated(self.generated(key, g)?),
        };
        Ok(MapPlan {
            key: key.to_owned(),
            span: v.span(),
            color_space,
            source,
        })
    }

    fn generated(&self, key: &str, g: &GenerateFile) -> Res<TextureSpec> {
        let kind = g.generate.get_ref().as_str();
        let Some((_, allowed)) = GENERATORS.iter().find(|(k, _)| *k == kind) else {
            let kinds: Vec<String> = GENERATORS.iter().map(|(k, _)| format!("\"{k}\"")).collect();
            return self.fail(
                &g.generate.span(),
                &format!("{key}.generate"),
                format!("is \"{kind}\", but must be one of {}", kinds.join(", ")),
            );
        };
        self.only(key, "generate", kind, allowed, g.present())?;
        let k = |name: &str| format!("{key}.{name}");
        let pair =
            |v: &Option<S<[i64; 2]>>, name: &str, default: [u32; 2], max: u32| -> Res<[u32; 2]> {
                let Some(v) = v else { return Ok(default) };
                let [a, b] = *v.get_ref();
                match (u32::try_from(a), u32::try_from(b)) {
                    (Ok(x), Ok(y)) if (1..=max).contains(&x) && (1..=max).contains(&y) => {
                        Ok([x, y])
                    }
                    _ => self.fail(
                        &v.span(),
                        &k(name),
                        format!("is [{a}, {b}], but each must be in 1..={max}"),
                    ),
                }
            };
        let size = || pair(&g.size, "size", [256, 256], MAX_TEXTURE_SIDE);
        let cells = || pair(&g.cells, "cells", [8, 8], 1024);
        let colors = |default: [[f32; 4]; 2]| -> Res<[[f32; 4]; 2]> {
            let Some(v) = &g.colors else {
                return Ok(default);
            };
            let list = v.get_ref();
            if list.len() != 2 {
                return self.fail(
                    &v.span(),
                    &k("colors"),
                    format!("has {} colours, but must have 2", list.len()),
                );
            }
            Ok([
                self.color(&list[0], &k("colors"), true)?,
                self.color(&list[1], &k("colors"), true)?,
            ])
        };
        Ok(match kind {
            "checker" => TextureSpec::Checker {
                size: size()?,
                cells: cells()?,
                colors: colors(DEFAULT_CHECKER_COLORS)?,
            },
            "ramp3" => {
                let steps = match &g.steps {
                    None => DEFAULT_RAMP_STEPS.to_vec(),
                    Some(v) => {
                        let s = v.get_ref();
                        if s.is_empty() || s.len() > 256 {
                            return self.fail(
                                &v.span(),
                                &k("steps"),
                                format!("has {} values, but must have 1 to 256", s.len()),
                            );
                        }
                        if let Some(x) = s.iter().find(|x| !(0.0..=1.0).contains(*x)) {
                            return self.fail(
                                &v.span(),
                                &k("steps"),
                                format!("has the value {x}, but steps must be in [0, 1]"),
                            );
                        }
                        s.clone()
                    }
                };
                let min = steps.len() as u32;
                let width = self.integer(
                    &g.width,
                    &k("width"),
                    256u32.max(min),
                    min..=MAX_TEXTURE_SIDE,
                )?;
                TextureSpec::Ramp { steps, width }
            }
            "noise" => TextureSpec::Noise {
                size: size()?,
                cells: cells()?,
                seed: self.integer(&g.seed, &k("seed"), 1, 0..=u32::MAX)?,
                colors: colors(BLACK_TO_WHITE)?,
            },
            "stripes" => TextureSpec::Stripes {
                size: size()?,
                count: self.integer(&g.count, &k("count"), 8, 1..=1024)?,
                along: match g
                    .direction
                    .as_ref()
                    .map(|d| (d.get_ref().as_str(), d.span()))
                {
                    None | Some(("u", _)) => StripeAxis::U,
                    Some(("v", _)) => StripeAxis::V,
                    Some((other, span)) => {
                        return self.fail(
                            &span,
                            &k("direction"),
                            format!("is \"{other}\", but must be \"u\" or \"v\""),
                        )
                    }
                },
                duty: self.opt_number(
                    &g.duty,
                    &k("duty"),
                    0.5,
                    |x| (0.0..=1.0).contains(&x),
                    "in [0, 1]",
                )?,
                colors: colors(BLACK_TO_WHITE)?,
            },
            _ => TextureSpec::Solid {
                color: self.opt_color(&g.color, &k("color"), true, [1.0; 4])?,
            },
        })
    }

    fn build(&self, plan: ObjectPlan, textures: &mut HashMap<String, Texture2d>) -> Res<Object> {
        let mesh = match &plan.mesh {
            MeshPlan::Sphere(s, r) => generate::sphere(*s, *r),
            MeshPlan::Cube(size) => generate::cube(*size),
            MeshPlan::RoundedBox(size, r, s) => generate::rounded_box(*size, *r, *s),
            MeshPlan::TorusKnot(p, q, t, r, radius, tube) => {
                generate::torus_knot(*p, *q, *t, *r, *radius, *tube)
            }
            MeshPlan::Gltf(path, name) => gltf::load_merged(path, name.as_deref()),
        }
        .map_err(|source: MeshError| SceneError::Mesh {
            at: self.at(&plan.mesh_span),
            key: plan.mesh_key.clone(),
            what: match &plan.mesh {
                MeshPlan::Gltf(path, _) => format!("the glTF model {}", path.display()),
                MeshPlan::Sphere(..) => "the sphere".to_owned(),
                MeshPlan::Cube(..) => "the cube".to_owned(),
                MeshPlan::RoundedBox(..) => "the rounded box".to_owned(),
                MeshPlan::TorusKnot(..) => "the torus knot".to_owned(),
            },
            source: Box::new(source),
        })?;
        let mut mesh = mesh;
        if plan.transform.determinant() < 0.0 {
            // A mirroring transform turns counter-clockwise faces clockwise on screen;
            // reversing the winding keeps front faces in front. The stored normals stay
            // right: the normal matrix mirrors them with the positions.
            for tri in mesh.indices.chunks_exact_mut(3) {
                tri.swap(1, 2);
            }
        }
        let [diffuse, ramp, emission, thickness] = plan.maps.map(|m| self.texture(m, textures));
        let maps = Maps {
            diffuse: diffuse?,
            ramp: ramp?,
            emission: emission?,
            thickness: thickness?,
        };
        // The options apply to a listed set as to a derived one; the depth offset and
        // the fade are the material's parameters', whichever way the effects come
        // (`of_material` includes them already).
        let effects = match plan.effects {
            Some(listed) => listed | Effects::parameter_options(&plan.material),
            None => Effects::of_material(&plan.material, &maps.ramp, &maps.emission),
        };
        let effects = (effects | plan.options).normalized();
        let program = match plan.program {
            None => None,
            Some(p) => {
                let mut maps = std::collections::BTreeMap::new();
                for (name, map) in p.maps {
                    maps.insert(name, self.texture(map, textures)?);
                }
                Some(ProgramMaterial {
                    program: p.program,
                    parameters: p.parameters,
                    maps,
                })
            }
        };
        Ok(Object {
            name: plan.name,
            mesh,
            transform: plan.transform,
            material: plan.material,
            maps,
            effects,
            program,
        })
    }

    fn texture(&self, plan: MapPlan, cache: &mut HashMap<String, Texture2d>) -> Res<Texture2d> {
        let id = match &plan.source {
            MapSource::Generated(spec) => format!("{spec:?} {:?}", plan.color_space),
            MapSource::File(path) => format!("file {} {:?}", path.display(), plan.color_space),
        };
        if let Some(t) = cache.get(&id) {
            return Ok(t.clone());
        }
        let texture = match &plan.source {
            MapSource::Generated(spec) => spec.generate(plan.color_space).or_else(|e| {
                self.fail(&plan.span, &plan.key, format!("cannot be generated: {e}"))
            })?,
            MapSource::File(path) => {
                load_image(path, plan.color_space).map_err(|source| SceneError::Texture {
                    at: self.at(&plan.span),
                    key: plan.key.clone(),
                    path: path.clone(),
                    source,
                })?
            }
        };
        cache.insert(id, texture.clone());
        Ok(texture)
    }
}
