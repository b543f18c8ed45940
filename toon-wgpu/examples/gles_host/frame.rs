//! One frame: every object's passes, in their declared order, into a framebuffer
//! object, read back as an image.
//!
//! The GL state of each pass is what its `pipeline` entry in the manifest says (what the
//! wgpu renderer's pipelines are made from): its culling, depth test and comparison,
//! depth writes and blending, into an RGBA8 (linear) colour target, since the passes
//! write display-encoded colour themselves, and a 32-bit float depth buffer cleared to
//! 1.0. Per object: its vertex buffer per pass from the mesh by each input's semantic,
//! its uniform blocks per pass from the frame and its parameters, and its maps by name.

use std::collections::BTreeMap;

use glow::HasContext;
use image::RgbaImage;
use toon_core::bind::{check_parameters, uniform_bytes, vertex_bytes, Frame};
use toon_core::dsl::{ColorSpace, Texture2d};
use toon_core::export::interface::GlslManifest;
use toon_core::sim::program::ProgramObject;

use super::feed::SamplerObjects;
use super::program::{check_error, PassProgram};
use super::HostError;

/// How the GLSL files map clip space to the framebuffer (`interface.json`'s `glsl`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Conventions {
    /// `GL_CW` or `GL_CCW`: front faces as they land in window space.
    front_face: u32,
    /// Whether the vertex stage flips Y. With the flip, WebGPU's top row lands at GL's
    /// window y = 0, which `glReadPixels` returns first; without it the rows come back
    /// bottom first and are reversed here.
    y_flip: bool,
}

impl Conventions {
    /// The conventions the manifest describes.
    pub fn from_manifest(glsl: &GlslManifest) -> Result<Conventions, HostError> {
        let front_face = match glsl.front_face.as_str() {
            "cw" => glow::CW,
            "ccw" => glow::CCW,
            other => {
                return Err(HostError::Shaders(format!(
                    "interface.json: glsl.front_face is `{other}`, neither `cw` nor `ccw`"
                )))
            }
        };
        Ok(Conventions {
            front_face,
            y_flip: glsl.y_flip,
        })
    }
}

/// Everything built from the shader folder that a frame draws with.
pub struct Programs<'a> {
    /// The passes, in their `pipeline.order`.
    pub passes: &'a [PassProgram],
    /// The sampler objects the passes use.
    pub samplers: &'a SamplerObjects,
    /// How the files map clip space to the framebuffer.
    pub conventions: &'a Conventions,
}

/// One object to draw: what the generic renderers draw (its mesh, model matrix,
/// parameters and textures by name), with a name for messages.
pub struct Drawn<'o, 'a> {
    /// The object's name in messages.
    pub name: &'o str,
    /// The object.
    pub object: &'o ProgramObject<'a>,
}

/// Draws `objects` over a `frame.viewport`-sized target cleared to `background`
/// (display-encoded RGBA), each with `frame`'s `model` replaced by its own, and reads
/// the target back, rows top to bottom.
///
/// # Safety
/// `gl` must be current on this thread, and the programs and samplers made in it.
pub unsafe fn draw(
    gl: &glow::Context,
    programs: &Programs<'_>,
    frame: &Frame,
    background: [f32; 4],
    objects: &[Drawn<'_, '_>],
) -> Result<RgbaImage, HostError> {
    let (width, height) = frame.viewport;
    // SAFETY: `gl` is current (the caller's promise); every object made here is
    // deleted before returning.
    unsafe {
        let largest = gl.get_parameter_i32(glow::MAX_RENDERBUFFER_SIZE);
        if width == 0
            || height == 0
            || width as i64 > largest as i64
            || height as i64 > largest as i64
        {
            return Err(HostError::Gl(format!(
                "a {width}x{height} frame does not fit this GL, whose renderbuffers are at \
                 most {largest}x{largest}; render at a smaller resolution"
            )));
        }
        let target = Target::new(gl, width as i32, height as i32)?;
        let result = draw_into(gl, &target, programs, frame, background, objects);
        target.delete(gl);
        result
    }
}

unsafe fn draw_into(
    gl: &glow::Context,
    target: &Target,
    programs: &Programs<'_>,
    frame: &Frame,
    background: [f32; 4],
    objects: &[Drawn<'_, '_>],
) -> Result<RgbaImage, HostError> {
    let Programs {
        passes,
        samplers,
        conventions,
    } = *programs;
    // SAFETY: `gl` is current and `target` is its framebuffer (the caller's promise).
    unsafe {
        gl.bind_framebuffer(glow::FRAMEBUFFER, Some(target.framebuffer));
        gl.viewport(0, 0, target.width, target.height);
        // GL dithers colour writes by default; the other targets never do, and the
        // shaders' output should land in the target as it is.
        gl.disable(glow::DITHER);
        gl.disable(glow::BLEND);
        gl.disable(glow::SCISSOR_TEST);
        // The GLSL maps WebGPU's depth 0..1 to GL's -1..1 itself (`z * 2 - w`), so the
        // default depth range gives back the depth WebGPU would store.
        gl.depth_range_f32(0.0, 1.0);
        // Meshes are counter-clockwise seen from the front in WebGPU's clip space. A
        // vertex stage that negates y (naga's `ADJUST_COORDINATE_SPACE`) mirrors the
        // triangles on screen, so in GL's window space front faces are then clockwise;
        // the manifest says which.
        gl.front_face(conventions.front_face);
        gl.color_mask(true, true, true, true);
        gl.depth_mask(true);
        let [r, g, b, a] = background;
        gl.clear_color(r, g, b, a);
        gl.clear_depth_f32(1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        check_error(gl, "clearing the target")?;

        for drawn in objects {
            let object = drawn.object;
            let frame = Frame {
                model: object.model,
                ..*frame
            };
            let Some(uploaded) = ObjectGl::upload(gl, passes, drawn, &frame)? else {
                continue;
            };
            let mut result = Ok(());
            for (pass, buffers) in passes.iter().zip(&uploaded.passes) {
                result = draw_pass(gl, pass, samplers, &uploaded, buffers);
                if result.is_err() {
                    break;
                }
            }
            uploaded.delete(gl);
            result.map_err(|e| match e {
                HostError::Gl(why) => HostError::Gl(format!("object `{}`: {why}", drawn.name)),
                other => other,
            })?;
        }

        let mut pixels = vec![0u8; target.width as usize * target.height as usize * 4];
        gl.pixel_store_i32(glow::PACK_ALIGNMENT, 1);
        gl.read_pixels(
            0,
            0,
            target.width,
            target.height,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelPackData::Slice(Some(&mut pixels)),
        );
        gl.bind_framebuffer(glow::FRAMEBUFFER, None);
        check_error(gl, "reading the frame back")?;
        if !conventions.y_flip {
            let row = target.width as usize * 4;
            pixels = pixels.chunks_exact(row).rev().flatten().copied().collect();
        }
        Ok(
            RgbaImage::from_raw(target.width as u32, target.height as u32, pixels)
                .expect("the buffer holds width * height RGBA pixels"),
        )
    }
}

/// One pass of one object: program, buffers, textures with their samplers, vertex
/// attributes, the pass's culling, depth test, depth writes and blending, and the draw.
unsafe fn draw_pass(
    gl: &glow::Context,
    pass: &PassProgram,
    samplers: &SamplerObjects,
    object: &ObjectGl,
    buffers: &PassBuffers,
) -> Result<(), HostError> {
    // SAFETY: `gl` is current and every object used was made in it (the caller's
    // promise).
    unsafe {
        gl.use_program(Some(pass.program));
        for (block, &ubo) in pass.blocks.iter().zip(&buffers.blocks) {
            gl.bind_buffer_base(glow::UNIFORM_BUFFER, block.binding_point, Some(ubo));
        }
        for texture in &pass.textures {
            gl.active_texture(glow::TEXTURE0 + texture.unit);
            gl.bind_texture(glow::TEXTURE_2D, Some(object.texture(&texture.name)));
            let sampler = texture.sampler.and_then(|key| samplers.get(key));
            gl.bind_sampler(texture.unit, sampler);
        }

        let vao = gl
            .create_vertex_array()
            .map_err(|e| HostError::Gl(format!("glGenVertexArrays failed: {e}")))?;
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(buffers.vertices));
        for attribute in &pass.attributes {
            gl.enable_vertex_attrib_array(attribute.location);
            gl.vertex_attrib_pointer_f32(
                attribute.location,
                attribute.components,
                glow::FLOAT,
                false,
                pass.stride,
                attribute.offset,
            );
        }
        gl.bind_buffer(glow::ELEMENT_ARRAY_BUFFER, Some(object.indices));

        match pass.cull {
            Some(face) => {
                gl.enable(glow::CULL_FACE);
                gl.cull_face(face);
            }
            None => gl.disable(glow::CULL_FACE),
        }
        match pass.depth_test {
            Some(function) => {
                gl.enable(glow::DEPTH_TEST);
                gl.depth_func(function);
            }
            None => gl.disable(glow::DEPTH_TEST),
        }
        // With GL's depth test off nothing is written either, as in WebGPU without a
        // depth comparison.
        gl.depth_mask(pass.depth_write);
        if pass.blend_alpha {
            // `Blend::Alpha`: colour `src * a + dst * (1 - a)`, alpha
            // `a + dst_alpha * (1 - a)`, as the wgpu pipelines blend.
            gl.enable(glow::BLEND);
            gl.blend_equation(glow::FUNC_ADD);
            gl.blend_func_separate(
                glow::SRC_ALPHA,
                glow::ONE_MINUS_SRC_ALPHA,
                glow::ONE,
                glow::ONE_MINUS_SRC_ALPHA,
            );
        } else {
            gl.disable(glow::BLEND);
        }
        gl.draw_elements(glow::TRIANGLES, object.index_count, glow::UNSIGNED_INT, 0);

        gl.bind_vertex_array(None);
        gl.delete_vertex_array(vao);
        for texture in &pass.textures {
            gl.bind_sampler(texture.unit, None);
        }
        gl.disable(glow::BLEND);
        gl.use_program(None);
        check_error(gl, &format!("drawing pass `{}`", pass.name))
    }
}

/// The colour and depth renderbuffers and the framebuffer object that holds them.
struct Target {
    framebuffer: glow::Framebuffer,
    color: glow::Renderbuffer,
    depth: glow::Renderbuffer,
    width: i32,
    height: i32,
}

impl Target {
    unsafe fn new(gl: &glow::Context, width: i32, height: i32) -> Result<Target, HostError> {
        let gl_error = |e: String| HostError::Gl(format!("creating the frame's target: {e}"));
        // SAFETY: `gl` is current (the caller's promise).
        unsafe {
            let framebuffer = gl.create_framebuffer().map_err(gl_error)?;
            let color = gl.create_renderbuffer().map_err(gl_error)?;
            let depth = gl.create_renderbuffer().map_err(gl_error)?;
            let target = Target {
                framebuffer,
                color,
                depth,
                width,
                height,
            };
            gl.bind_framebuffer(glow::FRAMEBUFFER, Some(framebuffer));
            // Linear RGBA8: the passes write display-encoded colour themselves (the
            // manifest's `color_encoding`, checked when each pass is built).
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(color));
            gl.renderbuffer_storage(glow::RENDERBUFFER, glow::RGBA8, width, height);
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::COLOR_ATTACHMENT0,
                glow::RENDERBUFFER,
                Some(color),
            );
            // The same 32-bit float depth as the other renderers, so the passes of
            // touching objects resolve their depth tests alike.
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(depth));
            gl.renderbuffer_storage(glow::RENDERBUFFER, glow::DEPTH_COMPONENT32F, width, height);
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::DEPTH_ATTACHMENT,
                glow::RENDERBUFFER,
                Some(depth),
            );
            gl.bind_renderbuffer(glow::RENDERBUFFER, None);
            let status = gl.check_framebuffer_status(glow::FRAMEBUFFER);
            gl.bind_framebuffer(glow::FRAMEBUFFER, None);
            if status != glow::FRAMEBUFFER_COMPLETE {
                target.delete(gl);
                return Err(HostError::Gl(format!(
                    "the RGBA8 + DEPTH_COMPONENT32F framebuffer is incomplete (status \
                     0x{status:04X})"
                )));
            }
            if let Err(e) = check_error(gl, "creating the frame's target") {
                target.delete(gl);
                return Err(e);
            }
            Ok(target)
        }
    }

    unsafe fn delete(&self, gl: &glow::Context) {
        // SAFETY: the caller's promise that `gl` made these and is current.
        unsafe {
            gl.delete_framebuffer(self.framebuffer);
            gl.delete_renderbuffer(self.color);
            gl.delete_renderbuffer(self.depth);
        }
    }
}

/// One pass's buffers for one object: the vertex buffer its inputs read, and its
/// uniform blocks' buffers in the pass's block order.
struct PassBuffers {
    vertices: glow::Buffer,
    blocks: Vec<glow::Buffer>,
}

/// One object on the GL side: its indices, its buffers per pass, and its maps by name.
struct ObjectGl {
    indices: glow::Buffer,
    index_count: i32,
    passes: Vec<PassBuffers>,
    textures: BTreeMap<String, glow::Texture>,
}

impl ObjectGl {
    /// Uploads what `passes` read of `drawn` under `frame`: per pass the vertex data by
    /// semantic and every uniform block from the frame and the object's parameters, then
    /// each texture the passes sample, by name. `None` for a mesh without triangles,
    /// which draws nothing. The error names the object and the input it lacks.
    unsafe fn upload(
        gl: &glow::Context,
        passes: &[PassProgram],
        drawn: &Drawn<'_, '_>,
        frame: &Frame,
    ) -> Result<Option<ObjectGl>, HostError> {
        let object = drawn.object;
        let mesh = object.mesh;
        if mesh.indices.is_empty() {
            return Ok(None);
        }
        let name = drawn.name;
        let refuse = |what: String| HostError::Scene(format!("object `{name}`: {what}"));
        check_parameters(passes.iter().map(|p| &p.interface), &object.parameters).map_err(|e| {
            refuse(format!(
                "{e}; give only the parameters the shader folder's program has"
            ))
        })?;
        let mut maps: Vec<(&str, &Texture2d)> = Vec::new();
        for texture in passes.iter().flat_map(|p| &p.textures) {
            if maps.iter().any(|(n, _)| *n == texture.name) {
                continue;
            }
            let Some(&map) = object.textures.get(&texture.name) else {
                let given: Vec<&str> = object.textures.keys().map(String::as_str).collect();
                return Err(refuse(format!(
                    "the program samples the texture `{0}`, but the object gives no map of \
                     that name (it gives: {1}); give it one, in a scene as \
                     `[object.program] maps.{0} = ...`",
                    texture.name,
                    if given.is_empty() {
                        "none".to_owned()
                    } else {
                        given.join(", ")
                    }
                )));
            };
            // Each map is uploaded in the format of its own encoding; the shaders must
            // expect that encoding, or sampling would decode it wrongly.
            if map.color_space() != texture.color_space {
                return Err(refuse(format!(
                    "its map `{}` is stored {}, but interface.json says the shaders read it \
                     as {}; give a map in that colour space",
                    texture.name,
                    space_name(map.color_space()),
                    space_name(texture.color_space)
                )));
            }
            maps.push((&texture.name, map));
        }
        let mut blocks = Vec::new();
        let mut vertices = Vec::new();
        for pass in passes {
            let bytes = pass
                .blocks
                .iter()
                .map(|b| uniform_bytes(&b.manifest, frame, &object.parameters))
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| refuse(format!("pass `{}`: {e}", pass.name)))?;
            blocks.push(bytes);
            let (data, _, _) = vertex_bytes(mesh, &pass.interface.vertex_attributes)
                .map_err(|e| refuse(format!("pass `{}`: {e}", pass.name)))?;
            vertices.push(data);
        }

        let fail = |what: String| HostError::Gl(format!("object `{name}`: {what}"));
        let index_count = i32::try_from(mesh.indices.len())
            .map_err(|_| fail("more indices than GL can draw at once".to_owned()))?;
        // SAFETY: `gl` is current (the caller's promise); on failure what was made is
        // deleted.
        unsafe {
            let buffer = |target, bytes: &[u8]| {
                let buffer = gl
                    .create_buffer()
                    .map_err(|e| fail(format!("glGenBuffers failed: {e}")))?;
                gl.bind_buffer(target, Some(buffer));
                gl.buffer_data_u8_slice(target, bytes, glow::STATIC_DRAW);
                gl.bind_buffer(target, None);
                Ok::<_, HostError>(buffer)
            };
            let index_bytes: Vec<u8> = mesh.indices.iter().flat_map(|i| i.to_le_bytes()).collect();
            let mut uploaded = ObjectGl {
                indices: buffer(glow::ELEMENT_ARRAY_BUFFER, &index_bytes)?,
                index_count,
                passes: Vec::new(),
                textures: BTreeMap::new(),
            };
            let result = (|| {
                for (data, blocks) in vertices.iter().zip(&blocks) {
                    let mut pass = PassBuffers {
                        vertices: buffer(glow::ARRAY_BUFFER, data)?,
                        blocks: Vec::new(),
                    };
                    let made = blocks.iter().try_for_each(|bytes| {
                        pass.blocks.push(buffer(glow::UNIFORM_BUFFER, bytes)?);
                        Ok::<_, HostError>(())
                    });
                    uploaded.passes.push(pass);
                    made?;
                }
                for (name, map) in &maps {
                    let texture = upload_texture(gl, map)
                        .map_err(|e| fail(format!("its map `{name}`: {e}")))?;
                    uploaded.textures.insert((*name).to_owned(), texture);
                }
                check_error(gl, &format!("uploading object `{name}`"))
            })();
            match result {
                Ok(()) => Ok(Some(uploaded)),
                Err(e) => {
                    uploaded.delete(gl);
                    Err(e)
                }
            }
        }
    }

    fn texture(&self, name: &str) -> glow::Texture {
        *self
            .textures
            .get(name)
            .expect("every texture the passes sample is uploaded")
    }

    unsafe fn delete(&self, gl: &glow::Context) {
        // SAFETY: the caller's promise that `gl` made these and is current.
        unsafe {
            gl.delete_buffer(self.indices);
            for pass in &self.passes {
                gl.delete_buffer(pass.vertices);
                for &buffer in &pass.blocks {
                    gl.delete_buffer(buffer);
                }
            }
            for &texture in self.textures.values() {
                gl.delete_texture(texture);
            }
        }
    }
}

/// The manifest's spelling of a colour space, for messages.
fn space_name(space: ColorSpace) -> &'static str {
    match space {
        ColorSpace::Srgb => "srgb",
        ColorSpace::Linear => "linear",
    }
}

/// A map as a one-level texture: `GL_SRGB8_ALPHA8` for sRGB maps, so sampling decodes
/// to linear before filtering as the `*_srgb` formats of the other targets do, and
/// `GL_RGBA8` for linear ones. Rows go up top row first: GL's `t = 0` is the first
/// row given, which is where WebGPU's `v = 0` is too.
unsafe fn upload_texture(gl: &glow::Context, texture: &Texture2d) -> Result<glow::Texture, String> {
    let (width, height) = (texture.width() as i32, texture.height() as i32);
    let internal = match texture.color_space() {
        ColorSpace::Srgb => glow::SRGB8_ALPHA8,
        ColorSpace::Linear => glow::RGBA8,
    };
    let rgba8 = texture.to_rgba8().into_raw();
    // SAFETY: `gl` is current (the caller's promise).
    unsafe {
        let largest = gl.get_parameter_i32(glow::MAX_TEXTURE_SIZE);
        if width > largest || height > largest {
            return Err(format!(
                "{width}x{height} texels; this GL's textures are at most {largest}x{largest}"
            ));
        }
        let id = gl.create_texture()?;
        gl.bind_texture(glow::TEXTURE_2D, Some(id));
        gl.tex_storage_2d(glow::TEXTURE_2D, 1, internal, width, height);
        gl.pixel_store_i32(glow::UNPACK_ALIGNMENT, 1);
        gl.tex_sub_image_2d(
            glow::TEXTURE_2D,
            0,
            0,
            0,
            width,
            height,
            glow::RGBA,
            glow::UNSIGNED_BYTE,
            glow::PixelUnpackData::Slice(Some(&rgba8)),
        );
        // The texture's own state, for a texture no sampler object is bound with: the
        // nearest texel, and the one level it has.
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_MIN_FILTER,
            glow::NEAREST as i32,
        );
        gl.tex_parameter_i32(
            glow::TEXTURE_2D,
            glow::TEXTURE_MAG_FILTER,
            glow::NEAREST as i32,
        );
        gl.bind_texture(glow::TEXTURE_2D, None);
        Ok(id)
    }
}
