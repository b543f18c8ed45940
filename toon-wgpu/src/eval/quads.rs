//! Evaluation in a fragment pass: each 2x2 block of pixels is one quad whose four
//! lanes run the function on the four argument records of that quad, so derivatives
//! are the GPU's own lane differences. Results go to a storage buffer, record by
//! record; the colour target the pass needs is never written.

use std::borrow::Cow;

use super::bind::{self, Handles};
use super::entry::{Built, FRAGMENT_ENTRY, VERTEX_ENTRY};
use crate::gpu::error::GpuError;
use crate::gpu::offscreen::{ErrorScope, Mapping};
use crate::gpu::Gpu;

/// The colour target's format: the pass needs a target; its write mask is empty.
const FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::R8Unorm;

/// Quads per row of the target for a batch of `quads` whose lane records are `stride`
/// words: wide enough that the target is roughly square, at most 256 (512 pixels), and
/// narrow enough that the argument texture (`stride` texels per pixel) fits `max_side`.
pub(crate) fn quads_per_row(quads: usize, stride: u32, max_side: u32) -> u32 {
    let square = (quads as f64).sqrt().ceil() as u32;
    square.clamp(1, 256).min(max_side / (2 * stride)).max(1)
}

/// Runs the fragment entry of `built` (see [`super::entry::add_quads`]) over `quads * 4`
/// lane records packed in `records`, quad after quad, `per_row` quads to a row of the
/// target; returns the result words, lane record after lane record.
pub(crate) fn run(
    gpu: &Gpu,
    built: &Built,
    per_row: u32,
    handles: &Handles,
    records: &[u32],
    quads: usize,
) -> Result<Vec<u32>, GpuError> {
    let device = gpu.device();
    let stride = built.signature.input_stride() as usize;
    let out_words = built.signature.result.words();
    let limits = device.limits();
    let max_rows = (limits.max_texture_dimension_2d / 2) as usize;
    let per_pass = (max_rows * per_row as usize).max(1);

    let scope = ErrorScope::push(device);
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("toon eval quads"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(built.module.clone())),
    });
    let layout = bind::layout(
        device,
        wgpu::ShaderStages::FRAGMENT,
        bind::TEXTURE_INPUT,
        handles,
    );
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("toon eval quads layout"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
        label: Some("toon eval quads"),
        layout: Some(&pipeline_layout),
        vertex: wgpu::VertexState {
            module: &shader,
            entry_point: Some(VERTEX_ENTRY),
            compilation_options: Default::default(),
            buffers: &[],
        },
        primitive: wgpu::PrimitiveState::default(),
        depth_stencil: None,
        multisample: Default::default(),
        fragment: Some(wgpu::FragmentState {
            module: &shader,
            entry_point: Some(FRAGMENT_ENTRY),
            compilation_options: Default::default(),
            targets: &[Some(wgpu::ColorTargetState {
                format: FORMAT,
                blend: None,
                write_mask: wgpu::ColorWrites::empty(),
            })],
        }),
        multiview_mask: None,
        cache: None,
    });
    scope.pop("fragment pipeline")?;

    let lane_stride = stride * 4;
    let mut results = Vec::with_capacity(quads * 4 * out_words);
    let mut start = 0;
    while start < quads {
        let n = per_pass.min(quads - start);
        let rows = n.div_ceil(per_row as usize) as u32;
        let (width, height) = (2 * per_row, 2 * rows);
        let bytes = (n * 4 * out_words * 4) as u64;
        let output = bind::output_buffer(device, bytes);
        let scope = ErrorScope::push(device);
        let input = argument_texture(
            gpu,
            &records[start * lane_stride..(start + n) * lane_stride],
            stride,
            per_row,
            rows,
        );
        let input_view = input.create_view(&wgpu::TextureViewDescriptor::default());
        let group = bind::bind_group(
            device,
            &layout,
            wgpu::BindingResource::TextureView(&input_view),
            &output,
            handles,
        );
        let target = device.create_texture(&wgpu::TextureDescriptor {
            label: Some("toon eval target"),
            size: wgpu::Extent3d {
                width,
                height,
                depth_or_array_layers: 1,
            },
            mip_level_count: 1,
            sample_count: 1,
            dimension: wgpu::TextureDimension::D2,
            format: FORMAT,
            usage: wgpu::TextureUsages::RENDER_ATTACHMENT,
            view_formats: &[],
        });
        let view = target.create_view(&wgpu::TextureViewDescriptor::default());
        let readback = bind::readback_buffer(device, bytes);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("toon eval quads"),
        });
        {
            let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                label: Some("toon eval quads"),
                color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                    view: &view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: wgpu::Operations {
                        load: wgpu::LoadOp::Clear(wgpu::Color::TRANSPARENT),
                        store: wgpu::StoreOp::Store,
                    },
                })],
                depth_stencil_attachment: None,
                timestamp_writes: None,
                occlusion_query_set: None,
                multiview_mask: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.draw(0..3, 0..1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, bytes);
        let submission = gpu.queue().submit([encoder.finish()]);
        let mapping = Mapping::request(&readback);
        scope.pop("fragment pass")?;
        results.extend(bind::read_words(device, &readback, mapping, submission)?);
        start += n;
    }
    Ok(results)
}

/// The `R32Uint` texture the fragment entry reads its arguments from: lane record `r`
/// of quad `q` (stride words) goes to the texels `(x * stride + k, y)` of the lane's
/// pixel (x, y); texels of pixels past the last quad stay 0.
fn argument_texture(
    gpu: &Gpu,
    records: &[u32],
    stride: usize,
    per_row: u32,
    rows: u32,
) -> wgpu::Texture {
    let per_row = per_row as usize;
    let width = 2 * per_row * stride;
    let height = 2 * rows as usize;
    let mut texels = vec![0u32; width * height];
    for (index, record) in records.chunks_exact(stride).enumerate() {
        let (quad, lane) = (index / 4, index % 4);
        let x = 2 * (quad % per_row) + (lane & 1);
        let y = 2 * (quad / per_row) + (lane >> 1);
        let at = y * width + x * stride;
        texels[at..at + stride].copy_from_slice(record);
    }
    let size = wgpu::Extent3d {
        width: width as u32,
        height: height as u32,
        depth_or_array_layers: 1,
    };
    let texture = gpu.device().create_texture(&wgpu::TextureDescriptor {
        label: Some("toon eval arguments"),
        size,
        mip_level_count: 1,
        sample_count: 1,
        dimension: wgpu::TextureDimension::D2,
        format: wgpu::TextureFormat::R32Uint,
        usage: wgpu::TextureUsages::TEXTURE_BINDING | wgpu::TextureUsages::COPY_DST,
        view_formats: &[],
    });
    gpu.queue().write_texture(
        texture.as_image_copy(),
        bytemuck::cast_slice(&texels),
        wgpu::TexelCopyBufferLayout {
            offset: 0,
            bytes_per_row: Some(width as u32 * 4),
            rows_per_image: Some(height as u32),
        },
        size,
    );
    texture
}
