//! Evaluation in a compute pass: one invocation per argument record, as many records
//! per dispatch as the device's limits allow.

use std::borrow::Cow;

use super::bind::{self, Handles};
use super::entry::{Built, COMPUTE_ENTRY, WORKGROUP};
use crate::gpu::error::GpuError;
use crate::gpu::offscreen::{ErrorScope, Mapping};
use crate::gpu::Gpu;

/// Runs the compute entry of `built` (see [`super::entry::add_compute`]) over `count`
/// argument records packed in `records`, and returns the result words, record after
/// record.
pub(crate) fn run(
    gpu: &Gpu,
    built: &Built,
    handles: &Handles,
    records: &[u32],
    count: usize,
) -> Result<Vec<u32>, GpuError> {
    let device = gpu.device();
    let stride = built.signature.input_stride() as usize;
    let out_words = built.signature.result.words();
    let limits = device.limits();
    let storage = limits
        .max_storage_buffer_binding_size
        .min(limits.max_buffer_size) as usize;
    let per_dispatch = (limits.max_compute_workgroups_per_dimension as usize * WORKGROUP as usize)
        .min(storage / (stride * 4))
        .min(storage / (out_words * 4))
        .max(1);

    let scope = ErrorScope::push(device);
    let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
        label: Some("toon eval compute"),
        source: wgpu::ShaderSource::Naga(Cow::Owned(built.module.clone())),
    });
    let layout = bind::layout(
        device,
        wgpu::ShaderStages::COMPUTE,
        bind::STORAGE_INPUT,
        handles,
    );
    let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("toon eval compute layout"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    let pipeline = device.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
        label: Some("toon eval compute"),
        layout: Some(&pipeline_layout),
        module: &shader,
        entry_point: Some(COMPUTE_ENTRY),
        compilation_options: Default::default(),
        cache: None,
    });
    scope.pop("compute pipeline")?;

    let mut results = Vec::with_capacity(count * out_words);
    let mut start = 0;
    while start < count {
        let n = per_dispatch.min(count - start);
        let scope = ErrorScope::push(device);
        let input = bind::input_buffer(device, &records[start * stride..(start + n) * stride]);
        let bytes = (n * out_words * 4) as u64;
        let output = bind::output_buffer(device, bytes);
        let readback = bind::readback_buffer(device, bytes);
        let group = bind::bind_group(device, &layout, input.as_entire_binding(), &output, handles);
        let mut encoder = device.create_command_encoder(&wgpu::CommandEncoderDescriptor {
            label: Some("toon eval compute"),
        });
        {
            let mut pass = encoder.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("toon eval compute"),
                timestamp_writes: None,
            });
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &group, &[]);
            pass.dispatch_workgroups((n as u32).div_ceil(WORKGROUP), 1, 1);
        }
        encoder.copy_buffer_to_buffer(&output, 0, &readback, 0, bytes);
        let submission = gpu.queue().submit([encoder.finish()]);
        let mapping = Mapping::request(&readback);
        scope.pop("compute dispatch")?;
        results.extend(bind::read_words(device, &readback, mapping, submission)?);
        start += n;
    }
    Ok(results)
}
