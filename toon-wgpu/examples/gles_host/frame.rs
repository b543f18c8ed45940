//! One frame: every object's outline and toon pass into a framebuffer object, read
//! back as an image.
//!
//! The GL state is what each pass's `pipeline` entry in the manifest says (the wgpu
//! renderer's pipelines): an RGBA8 (linear) colour target, since the toon pass writes
//! display-encoded colour itself; a 32-bit float depth buffer cleared to 1.0 with the
//! `GL_LESS` test; per object, the passes in `order` with their culling and depth
//! writes (the outline with front faces culled and depth writes off, then the toon pass
//! with back faces culled and depth writes on).

use glow::HasContext;
use image::RgbaImage;
use toon_core::dsl::ColorSpace;
use toon_core::scene::{Object, Scene};

use toon_core::export::interface::GlslManifest;

use super::feed::{self, BlockData, MapData, SamplerObjects};
use super::program::{check_error, Block, PassProgram};
use super::HostError;

/// What to draw of each object.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RenderOptions {
    /// Whether each object's outline pass is drawn before its toon pass.
    pub outline: bool,
}

impl Default for RenderOptions {
    /// The full look: outline on.
    fn default() -> Self {
        RenderOptions { outline: true }
    }
}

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
    /// The outline pass.
    pub outline: &'a PassProgram,
    /// The toon pass.
    pub toon: &'a PassProgram,
    /// The sampler objects both passes use.
    pub samplers: &'a SamplerObjects,
    /// How the files map clip space to the framebuffer.
    pub conventions: &'a Conventions,
}

/// Draws `scene` and reads it back, rows top to bottom.
///
/// # Safety
/// `gl` must be current on this thread, and the programs and samplers made in it.
pub unsafe fn draw(
    gl: &glow::Context,
    programs: &Programs<'_>,
    scene: &Scene,
    options: &RenderOptions,
) -> Result<RgbaImage, HostError> {
    let (width, height) = (scene.width, scene.height);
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
        let result = draw_into(gl, &target, programs, scene, options);
        target.delete(gl);
        result
    }
}

unsafe fn draw_into(
    gl: &glow::Context,
    target: &Target,
    programs: &Programs<'_>,
    scene: &Scene,
    options: &RenderOptions,
) -> Result<RgbaImage, HostError> {
    let Programs {
        outline,
        toon,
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
        gl.enable(glow::DEPTH_TEST);
        gl.depth_func(glow::LESS);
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
        let bg = scene.background;
        gl.clear_color(bg.x, bg.y, bg.z, bg.w);
        gl.clear_depth_f32(1.0);
        gl.clear(glow::COLOR_BUFFER_BIT | glow::DEPTH_BUFFER_BIT);
        check_error(gl, "clearing the target")?;

        let blocks: Vec<&Block> = toon.blocks.iter().chain(&outline.blocks).collect();
        for object in &scene.objects {
            // Each map is uploaded in the format of its own encoding; the shaders must
            // expect that encoding, or sampling would decode it wrongly.
            for unit in outline.textures.iter().chain(&toon.textures) {
                let stored = unit.map.texture(&object.maps).color_space();
                if stored != unit.color_space {
                    return Err(HostError::Shaders(format!(
                        "object `{}`: its {:?} map is stored {stored:?}, but interface.json \
                         says the shaders read it as {:?}",
                        object.name, unit.map, unit.color_space
                    )));
                }
            }
            let Some(uploaded) = ObjectGl::upload(gl, scene, object, &blocks)? else {
                continue;
            };
            let mut passes = vec![toon];
            if options.outline {
                passes.push(outline);
            }
            passes.sort_by_key(|pass| pass.order);
            let mut result = Ok(());
            for pass in passes {
                result = draw_pass(gl, pass, samplers, &uploaded);
                if result.is_err() {
                    break;
                }
            }
            uploaded.delete(gl);
            result.map_err(|e| match e {
                HostError::Gl(why) => HostError::Gl(format!("object `{}`: {why}", object.name)),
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
/// attributes, the pass's culling and depth writes, and the draw.
unsafe fn draw_pass(
    gl: &glow::Context,
    pass: &PassProgram,
    samplers: &SamplerObjects,
    object: &ObjectGl,
) -> Result<(), HostError> {
    // SAFETY: `gl` is current and every object used was made in it (the caller's
    // promise).
    unsafe {
        gl.use_program(Some(pass.program));
        for block in &pass.blocks {
            gl.bind_buffer_base(
                glow::UNIFORM_BUFFER,
                block.binding_point,
                Some(object.block(block.data)),
            );
        }
        for texture in &pass.textures {
            gl.active_texture(glow::TEXTURE0 + texture.unit);
            gl.bind_texture(glow::TEXTURE_2D, Some(object.texture(texture.map)));
            let sampler = texture.sampler.and_then(|key| samplers.get(key));
            gl.bind_sampler(texture.unit, sampler);
        }

        let vao = gl
            .create_vertex_array()
            .map_err(|e| HostError::Gl(format!("glGenVertexArrays failed: {e}")))?;
        gl.bind_vertex_array(Some(vao));
        gl.bind_buffer(glow::ARRAY_BUFFER, Some(object.vertices));
        for attribute in &pass.attributes {
            gl.enable_vertex_attrib_array(attribute.location);
            gl.vertex_attrib_pointer_f32(
                attribute.location,
                attribute.layout.components,
                glow::FLOAT,
                false,
                feed::VERTEX_STRIDE,
                attribute.layout.offset,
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
        gl.depth_mask(pass.depth_write);
        gl.draw_elements(glow::TRIANGLES, object.index_count, glow::UNSIGNED_INT, 0);

        gl.bind_vertex_array(None);
        gl.delete_vertex_array(vao);
        for texture in &pass.textures {
            gl.bind_sampler(texture.unit, None);
        }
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
            // Linear RGBA8: the toon pass already wrote display-encoded colour.
            gl.bind_renderbuffer(glow::RENDERBUFFER, Some(color));
            gl.renderbuffer_storage(glow::RENDERBUFFER, glow::RGBA8, width, height);
            gl.framebuffer_renderbuffer(
                glow::FRAMEBUFFER,
                glow::COLOR_ATTACHMENT0,
                glow::RENDERBUFFER,
                Some(color),
            );
            // The same 32-bit float depth as the other renderers, so the outline and
            // toon passes of touching objects resolve their depth tests alike.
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

/// One object on the GL side: its mesh, its maps and its two uniform blocks.
struct ObjectGl {
    vertices: glow::Buffer,
    indices: glow::Buffer,
    index_count: i32,
    blocks: Vec<(BlockData, glow::Buffer)>,
    textures: Vec<(MapData, glow::Texture)>,
}

impl ObjectGl {
    /// Uploads `object`, its uniform blocks kept in the ranges that `blocks` (the
    /// passes' blocks, from `interface.json`) state; `None` for a mesh without
    /// triangles, which draws nothing.
    unsafe fn upload(
        gl: &glow::Context,
        scene: &Scene,
        object: &Object,
        blocks: &[&Block],
    ) -> Result<Option<ObjectGl>, HostError> {
        let mesh = &object.mesh;
        if mesh.indices.is_empty() {
            return Ok(None);
        }
        let fail = |what: String| HostError::Gl(format!("object `{}`: {what}", object.name));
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
                vertices: buffer(glow::ARRAY_BUFFER, &mesh.vertex_bytes())?,
                indices: buffer(glow::ELEMENT_ARRAY_BUFFER, &index_bytes)?,
                index_count,
                blocks: Vec::new(),
                textures: Vec::new(),
            };
            let result = (|| {
                for data in [BlockData::Scene, BlockData::Material] {
                    let Some(block) = blocks.iter().find(|b| b.data == data) else {
                        // No pass reads it: nothing to upload.
                        continue;
                    };
                    let bytes = data.bytes(scene, object, &block.manifest);
                    debug_assert_eq!(bytes.len(), data.size() as usize);
                    let ubo = buffer(glow::UNIFORM_BUFFER, &bytes)?;
                    uploaded.blocks.push((data, ubo));
                }
                for map in [
                    MapData::Diffuse,
                    MapData::Ramp,
                    MapData::Emission,
                    MapData::Thickness,
                ] {
                    let texture = upload_texture(gl, map.texture(&object.maps))
                        .map_err(|e| fail(format!("its {map:?} map: {e}")))?;
                    uploaded.textures.push((map, texture));
                }
                check_error(gl, &format!("uploading object `{}`", object.name))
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

    fn block(&self, data: BlockData) -> glow::Buffer {
        self.blocks
            .iter()
            .find(|(d, _)| *d == data)
            .map(|&(_, buffer)| buffer)
            .expect("every block is uploaded")
    }

    fn texture(&self, map: MapData) -> glow::Texture {
        self.textures
            .iter()
            .find(|(m, _)| *m == map)
            .map(|&(_, texture)| texture)
            .expect("every map is uploaded")
    }

    unsafe fn delete(&self, gl: &glow::Context) {
        // SAFETY: the caller's promise that `gl` made these and is current.
        unsafe {
            gl.delete_buffer(self.vertices);
            gl.delete_buffer(self.indices);
            for &(_, buffer) in &self.blocks {
                gl.delete_buffer(buffer);
            }
            for &(_, texture) in &self.textures {
                gl.delete_texture(texture);
            }
        }
    }
}

/// A map as a one-level texture: `GL_SRGB8_ALPHA8` for sRGB maps, so sampling decodes
/// to linear before filtering as the `*_srgb` formats of the other targets do, and
/// `GL_RGBA8` for linear ones. Rows go up top row first: GL's `t = 0` is the first
/// row given, which is where WebGPU's `v = 0` is too.
unsafe fn upload_texture(
    gl: &glow::Context,
    texture: &toon_core::dsl::Texture2d,
) -> Result<glow::Texture, String> {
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
