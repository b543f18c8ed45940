//! One pass as a linked GL program, bound the way its entry in `interface.json` says.
//!
//! Everything GL needs to know about the shaders' names and slots comes from the
//! manifest: attribute locations, each stage's uniform block name, each stage's
//! combined-sampler name and its texture unit, and which sampler each texture is
//! paired with. The program is also checked against the manifest after linking, so a
//! manifest that does not describe these files is reported rather than drawn wrongly.

use std::path::Path;

use glow::HasContext;
use toon_core::dsl::ColorSpace;
use toon_core::export::interface::{PassInterface, StageNames, UniformBlock};
use toon_core::export::{Blend, CullFace};

use super::feed::{self, SamplerGl, VertexInput};
use super::{HostError, PassSources};

/// One uniform block and the binding point both stages' blocks are bound to.
#[derive(Clone, Debug)]
pub struct Block {
    /// Its entry in `interface.json`: each member's offset, semantic or default, and
    /// range, from which its bytes are written.
    pub manifest: UniformBlock,
    /// The `GL_UNIFORM_BUFFER` binding point (`glBindBufferBase`).
    pub binding_point: u32,
}

/// One texture and the unit it is sampled through.
#[derive(Clone, Debug)]
pub struct TextureUnit {
    /// The manifest's name for it (`textures[].name`): the object's map of that name is
    /// bound here.
    pub name: String,
    /// `GL_TEXTURE0 + unit`.
    pub unit: u32,
    /// The `(group, binding)` of the sampler whose state the unit gets; `None` for a
    /// texture the shaders only load texels from.
    pub sampler: Option<(u32, u32)>,
    /// The encoding the shaders expect (`textures[].color_space`).
    pub color_space: ColorSpace,
}

/// A pass, compiled, linked and bound.
pub struct PassProgram {
    /// The pass name, for messages.
    pub name: String,
    /// Its entry in `interface.json`.
    pub interface: PassInterface,
    /// The linked program.
    pub program: glow::Program,
    /// What to feed each attribute location, in the order of `vertex_attributes`.
    pub attributes: Vec<VertexInput>,
    /// Bytes of one vertex of the pass's vertex buffer.
    pub stride: i32,
    /// The buffers to bind before drawing.
    pub blocks: Vec<Block>,
    /// The textures to bind before drawing.
    pub textures: Vec<TextureUnit>,
    /// The samplers the textures use, with the state the manifest gives them.
    pub samplers: Vec<((u32, u32), SamplerGl)>,
    /// The pass's place in each object's draws (`pipeline.order`).
    pub order: u32,
    /// `GL_FRONT` or `GL_BACK`, or `None` to cull nothing (`pipeline.cull`).
    pub cull: Option<u32>,
    /// The depth function (`GL_LESS`, `GL_LEQUAL`, ...), or `None` without a depth
    /// test (`pipeline.depth_compare`).
    pub depth_test: Option<u32>,
    /// Whether the pass writes depth (`pipeline.depth_write`).
    pub depth_write: bool,
    /// Whether the colour is blended by its alpha (`pipeline.blend`).
    pub blend_alpha: bool,
}

impl PassProgram {
    /// Checks that the host can feed everything `pass` lists, then compiles and links
    /// `sources` and binds the program as `pass` says.
    ///
    /// # Safety
    /// `gl` must be current on this thread.
    pub unsafe fn build(
        gl: &glow::Context,
        name: &str,
        pass: &PassInterface,
        sources: &PassSources,
    ) -> Result<PassProgram, HostError> {
        let plan = Plan::new(name, pass)?;
        // SAFETY: `gl` is current (the caller's promise); on failure the program is
        // deleted before returning.
        unsafe {
            let program = link(gl, name, pass, sources)?;
            let built = PassProgram {
                name: name.to_owned(),
                interface: pass.clone(),
                program,
                attributes: plan.attributes,
                stride: plan.stride,
                blocks: plan.blocks,
                textures: plan.textures,
                samplers: plan.samplers,
                order: plan.order,
                cull: plan.cull,
                depth_test: plan.depth_test,
                depth_write: plan.depth_write,
                blend_alpha: plan.blend_alpha,
            };
            match built.bind(gl, pass) {
                Ok(()) => Ok(built),
                Err(e) => {
                    built.delete(gl);
                    Err(e)
                }
            }
        }
    }

    /// Connects the linked program's blocks and samplers to the slots the host binds,
    /// and checks its attributes against the manifest.
    unsafe fn bind(&self, gl: &glow::Context, pass: &PassInterface) -> Result<(), HostError> {
        let fail = |what: String| HostError::Shaders(format!("pass `{}`: {what}", self.name));
        let program = self.program;
        // SAFETY: `gl` is current and `program` is linked (the callers' promise).
        unsafe {
            // The GLSL declares `layout(location = N)` on every input, and the manifest
            // gives N; an explicit layout beats glBindAttribLocation, so a manifest
            // that disagrees with the files shows here.
            for (attribute, manifest) in self.attributes.iter().zip(&pass.vertex_attributes) {
                match gl.get_attrib_location(program, &manifest.glsl_name) {
                    Some(location) if location != attribute.location => {
                        return Err(fail(format!(
                            "attribute `{}` is at location {location} in the linked \
                             program, but interface.json says {}",
                            manifest.glsl_name, attribute.location
                        )))
                    }
                    // `None`: the stage declares it but never reads it, so the linker
                    // dropped it.
                    _ => {}
                }
            }

            // naga names a block per stage; after linking they are two blocks of the
            // program, and both go to the one binding point of the buffer.
            for (block, manifest) in self.blocks.iter().zip(&pass.uniform_blocks) {
                for (stage, glsl_name) in stage_names(&manifest.glsl_name) {
                    let Some(index) = gl.get_uniform_block_index(program, glsl_name) else {
                        return Err(fail(format!(
                            "the {stage} stage has no uniform block `{glsl_name}` \
                             (block `{}` in interface.json)",
                            manifest.name
                        )));
                    };
                    gl.uniform_block_binding(program, index, block.binding_point);
                    let gl_size = gl.get_active_uniform_block_parameter_i32(
                        program,
                        index,
                        glow::UNIFORM_BLOCK_DATA_SIZE,
                    );
                    if gl_size > manifest.size as i32 {
                        return Err(fail(format!(
                            "uniform block `{glsl_name}` needs {gl_size} bytes in GL's \
                             std140 layout, more than the {} interface.json gives it",
                            manifest.size
                        )));
                    }
                }
            }

            // GLSL ES 3.00 has no `layout(binding)`: each combined sampler is pointed at
            // its unit by hand, once, while the program is in use.
            gl.use_program(Some(program));
            for (texture, manifest) in self.textures.iter().zip(&pass.textures) {
                for (stage, glsl_name) in stage_names(&manifest.glsl_name) {
                    let Some(location) = gl.get_uniform_location(program, glsl_name) else {
                        return Err(fail(format!(
                            "the {stage} stage has no sampler uniform `{glsl_name}` \
                             (texture `{}` in interface.json)",
                            manifest.name
                        )));
                    };
                    gl.uniform_1_i32(Some(&location), texture.unit as i32);
                }
            }
            gl.use_program(None);
            check_error(gl, &format!("binding pass `{}`", self.name))
        }
    }

    /// Deletes the program.
    ///
    /// # Safety
    /// `gl` must be the context that made it, current on this thread.
    pub unsafe fn delete(&self, gl: &glow::Context) {
        // SAFETY: the caller's promise.
        unsafe { gl.delete_program(self.program) };
    }
}

/// The manifest matched against what the host can feed, before any GL object exists.
struct Plan {
    attributes: Vec<VertexInput>,
    stride: i32,
    blocks: Vec<Block>,
    textures: Vec<TextureUnit>,
    samplers: Vec<((u32, u32), SamplerGl)>,
    order: u32,
    cull: Option<u32>,
    depth_test: Option<u32>,
    depth_write: bool,
    blend_alpha: bool,
}

impl Plan {
    fn new(name: &str, pass: &PassInterface) -> Result<Plan, HostError> {
        let fail =
            |what: String| HostError::Shaders(format!("pass `{name}` in interface.json: {what}"));
        let stale = |what: String| {
            fail(format!(
                "{what}; emit the shaders again with the toon this host was built with"
            ))
        };

        let (attributes, stride) = feed::vertex_layout(&pass.vertex_attributes).map_err(fail)?;

        match pass.fragment_outputs.as_slice() {
            [output] if output.location == 0 && output.ty == "vec4<f32>" => {}
            outputs => {
                return Err(fail(format!(
                    "the host draws into one RGBA colour attachment at location 0, but \
                     the fragment stage has {} output(s): {:?}",
                    outputs.len(),
                    outputs
                        .iter()
                        .map(|o| (o.location, o.ty.as_str()))
                        .collect::<Vec<_>>()
                )))
            }
        }

        let mut blocks = Vec::new();
        for (binding_point, b) in pass.uniform_blocks.iter().enumerate() {
            feed::check_block(b).map_err(fail)?;
            if stage_names(&b.glsl_name).is_empty() {
                return Err(stale(format!("block `{}` has no GLSL name", b.name)));
            }
            blocks.push(Block {
                manifest: b.clone(),
                binding_point: binding_point as u32,
            });
        }

        let mut textures = Vec::new();
        let mut samplers = Vec::new();
        for t in &pass.textures {
            if t.dimension != "2d" || t.sample_type != "float" || t.multisampled {
                return Err(fail(format!(
                    "texture `{}` is a {} {}{} texture; the host binds 2D float textures \
                     (a `&Texture2d` parameter)",
                    t.name,
                    t.dimension,
                    t.sample_type,
                    if t.multisampled { " multisampled" } else { "" }
                )));
            }
            if stage_names(&t.glsl_name).is_empty() {
                return Err(stale(format!("texture `{}` has no GLSL name", t.name)));
            }
            let sampler = match &t.sampler {
                None => None,
                Some(sampler_name) => {
                    let Some(s) = pass.samplers.iter().find(|s| &s.name == sampler_name) else {
                        return Err(stale(format!(
                            "texture `{}` is paired with sampler `{sampler_name}`, which \
                             `samplers` does not list",
                            t.name
                        )));
                    };
                    if s.comparison {
                        return Err(fail(format!(
                            "`{}` is a comparison sampler, which the host does not make; \
                             declare a filtering `&Sampler`",
                            s.name
                        )));
                    }
                    let Some(state) = &s.state else {
                        return Err(stale(format!(
                            "sampler `{}` has no `state` (filtering and addressing)",
                            s.name
                        )));
                    };
                    let state = SamplerGl::from_manifest(state)
                        .map_err(|why| stale(format!("sampler `{}`: {why}", s.name)))?;
                    samplers.push(((s.group, s.binding), state));
                    Some((s.group, s.binding))
                }
            };
            let color_space = match t.color_space.as_deref() {
                Some("srgb") => ColorSpace::Srgb,
                Some("linear") => ColorSpace::Linear,
                other => {
                    return Err(stale(format!(
                        "texture `{}` has colour space {other:?}, neither \"srgb\" nor \"linear\"",
                        t.name
                    )))
                }
            };
            textures.push(TextureUnit {
                name: t.name.clone(),
                unit: t.unit,
                sampler,
                color_space,
            });
        }
        let Some(pipeline) = &pass.pipeline else {
            return Err(fail(
                "`pipeline` is null, so nothing says how the pass is drawn; declare the pass \
                 with `toon_core::declare::Pass`"
                    .to_owned(),
            ));
        };
        let cull = match pipeline.cull {
            CullFace::None => None,
            CullFace::Front => Some(glow::FRONT),
            CullFace::Back => Some(glow::BACK),
        };
        let depth_test = match pipeline.depth_compare.as_deref() {
            None => None,
            Some(compare) => Some(depth_function(compare).ok_or_else(|| {
                stale(format!(
                    "the depth comparison `{compare}` is none of never, less, equal, \
                     less-equal, greater, not-equal, greater-equal, always"
                ))
            })?),
        };
        if pipeline.color_format != "rgba8unorm" || pipeline.color_encoding != "display" {
            return Err(fail(format!(
                "the host draws into an RGBA8 (linear) target that receives display-encoded \
                 colour, but the pass asks for a `{}` target receiving `{}` colour",
                pipeline.color_format, pipeline.color_encoding
            )));
        }
        Ok(Plan {
            attributes,
            stride,
            blocks,
            textures,
            samplers,
            order: pipeline.order,
            cull,
            depth_test,
            depth_write: pipeline.depth_write,
            blend_alpha: match pipeline.blend {
                Blend::Replace => false,
                Blend::Alpha => true,
            },
        })
    }
}

/// GL's depth function for the manifest's (wgpu's) spelling of a comparison.
fn depth_function(compare: &str) -> Option<u32> {
    Some(match compare {
        "never" => glow::NEVER,
        "less" => glow::LESS,
        "equal" => glow::EQUAL,
        "less-equal" => glow::LEQUAL,
        "greater" => glow::GREATER,
        "not-equal" => glow::NOTEQUAL,
        "greater-equal" => glow::GEQUAL,
        "always" => glow::ALWAYS,
        _ => return None,
    })
}

/// The stages that declare a resource, with its name in each.
fn stage_names(names: &StageNames) -> Vec<(&'static str, &str)> {
    [("vertex", &names.vertex), ("fragment", &names.fragment)]
        .into_iter()
        .filter_map(|(stage, name)| name.as_deref().map(|name| (stage, name)))
        .collect()
}

/// Compiles both stages and links them, with each attribute bound to the manifest's
/// location.
unsafe fn link(
    gl: &glow::Context,
    name: &str,
    pass: &PassInterface,
    sources: &PassSources,
) -> Result<glow::Program, HostError> {
    // SAFETY: `gl` is current (the caller's promise); every object made here is
    // deleted on every path out, except the program returned.
    unsafe {
        let vertex = compile(
            gl,
            glow::VERTEX_SHADER,
            &sources.vertex.0,
            &sources.vertex.1,
        )?;
        let fragment = match compile(
            gl,
            glow::FRAGMENT_SHADER,
            &sources.fragment.0,
            &sources.fragment.1,
        ) {
            Ok(shader) => shader,
            Err(e) => {
                gl.delete_shader(vertex);
                return Err(e);
            }
        };
        let program = gl
            .create_program()
            .map_err(|e| HostError::Gl(format!("glCreateProgram failed: {e}")))?;
        gl.attach_shader(program, vertex);
        gl.attach_shader(program, fragment);
        for a in &pass.vertex_attributes {
            gl.bind_attrib_location(program, a.location, &a.glsl_name);
        }
        gl.link_program(program);
        let linked = gl.get_program_link_status(program);
        for shader in [vertex, fragment] {
            gl.detach_shader(program, shader);
            gl.delete_shader(shader);
        }
        if !linked {
            let log = gl.get_program_info_log(program);
            gl.delete_program(program);
            return Err(HostError::Shaders(format!(
                "pass `{name}`: `{}` and `{}` do not link:\n{}",
                sources.vertex.0.display(),
                sources.fragment.0.display(),
                log.trim_end()
            )));
        }
        Ok(program)
    }
}

/// One stage, compiled; the error carries the file name and GL's info log.
unsafe fn compile(
    gl: &glow::Context,
    kind: u32,
    path: &Path,
    source: &str,
) -> Result<glow::Shader, HostError> {
    // SAFETY: `gl` is current (the caller's promise).
    unsafe {
        let shader = gl
            .create_shader(kind)
            .map_err(|e| HostError::Gl(format!("glCreateShader failed: {e}")))?;
        gl.shader_source(shader, source);
        gl.compile_shader(shader);
        if gl.get_shader_compile_status(shader) {
            Ok(shader)
        } else {
            let log = gl.get_shader_info_log(shader);
            gl.delete_shader(shader);
            Err(HostError::Shaders(format!(
                "`{}` does not compile:\n{}",
                path.display(),
                log.trim_end()
            )))
        }
    }
}

/// [`HostError::Gl`] if GL has recorded an error since the last check.
///
/// # Safety
/// `gl` must be current on this thread.
pub unsafe fn check_error(gl: &glow::Context, during: &str) -> Result<(), HostError> {
    // SAFETY: the caller's promise.
    let code = unsafe { gl.get_error() };
    if code == glow::NO_ERROR {
        Ok(())
    } else {
        Err(HostError::Gl(format!(
            "GL error 0x{code:04X} while {during}"
        )))
    }
}
