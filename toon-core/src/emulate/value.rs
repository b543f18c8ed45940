//! What goes into and comes out of an emulated quad: per-lane values, and the
//! resources bound to the module's globals (or to a function's handle parameters).

use crate::dsl::lanes::{Boolx4, F32x4, I32x4, U32x4, Vec2x4, Vec3x4, Vec4x4};
use crate::dsl::texture::{Sampler, Texture2d};
use glam::{Vec2, Vec3, Vec4};

/// One scalar component of a quad: lane 0 upper-left, 1 upper-right, 2 lower-left,
/// 3 lower-right (the GPU's order, as in [`crate::dsl::lanes`]).
pub type Quad = [f64; 4];

/// A value of a quad, shaped like its naga type. Integers and booleans are held as
/// `f64` too (exact for 32-bit integers; `false` is 0, `true` 1), so one lane type
/// serves every scalar.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// A scalar.
    Scalar(Quad),
    /// A vector's components, `x` first.
    Vector(Vec<Quad>),
    /// A matrix's columns, each a vector's components.
    Matrix(Vec<Vec<Quad>>),
    /// A struct's members in declaration order.
    Struct(Vec<Value>),
}

impl Value {
    /// The same scalar in every lane.
    pub fn splat(x: f64) -> Value {
        Value::Scalar([x; 4])
    }

    /// The scalar components in memory order (members, columns, then components).
    pub fn components(&self) -> Vec<Quad> {
        let mut out = Vec::new();
        self.flatten_into(&mut out);
        out
    }

    pub(crate) fn flatten_into(&self, out: &mut Vec<Quad>) {
        match self {
            Value::Scalar(l) => out.push(*l),
            Value::Vector(v) => out.extend_from_slice(v),
            Value::Matrix(m) => m.iter().for_each(|c| out.extend_from_slice(c)),
            Value::Struct(members) => members.iter().for_each(|m| m.flatten_into(out)),
        }
    }

    /// The lanes of a scalar.
    pub fn as_scalar(&self) -> Option<Quad> {
        match self {
            Value::Scalar(l) => Some(*l),
            _ => None,
        }
    }

    /// The components of a vector.
    pub fn as_vector(&self) -> Option<&[Quad]> {
        match self {
            Value::Vector(v) => Some(v),
            _ => None,
        }
    }

    /// The members of a struct.
    pub fn as_struct(&self) -> Option<&[Value]> {
        match self {
            Value::Struct(m) => Some(m),
            _ => None,
        }
    }

    /// Lane `lane` of every component, in memory order, as `f32` (what a target with
    /// f32 storage would hold).
    pub fn lane_f32(&self, lane: usize) -> Vec<f32> {
        self.components().iter().map(|c| c[lane] as f32).collect()
    }
}

fn lanes32(x: [f32; 4]) -> Quad {
    x.map(f64::from)
}

impl From<f32> for Value {
    fn from(x: f32) -> Value {
        Value::splat(f64::from(x))
    }
}

impl From<F32x4> for Value {
    fn from(x: F32x4) -> Value {
        Value::Scalar(lanes32(x.0))
    }
}

impl From<I32x4> for Value {
    fn from(x: I32x4) -> Value {
        Value::Scalar(x.0.map(f64::from))
    }
}

impl From<U32x4> for Value {
    fn from(x: U32x4) -> Value {
        Value::Scalar(x.0.map(f64::from))
    }
}

impl From<Boolx4> for Value {
    fn from(x: Boolx4) -> Value {
        Value::Scalar(x.0.map(|b| f64::from(u8::from(b))))
    }
}

macro_rules! vector_values {
    ($($V:ty, $L:ty { $($c:ident),+ });+ $(;)?) => {$(
        impl From<$V> for Value {
            fn from(v: $V) -> Value {
                Value::Vector(vec![$([f64::from(v.$c); 4]),+])
            }
        }
        impl From<$L> for Value {
            fn from(v: $L) -> Value {
                Value::Vector(vec![$(lanes32(v.$c.0)),+])
            }
        }
    )+};
}

vector_values! {
    Vec2, Vec2x4 { x, y };
    Vec3, Vec3x4 { x, y, z };
    Vec4, Vec4x4 { x, y, z, w };
}

/// What a resource is bound to: a module global, or a handle parameter of the function
/// run on its own (a standalone `#[shader]` function takes its textures as parameters).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum ResourceSlot {
    /// `@group(group) @binding(binding)`.
    Global {
        /// The bind group.
        group: u32,
        /// The binding within it.
        binding: u32,
    },
    /// The function's parameter at this index (counting every parameter).
    Argument(u32),
}

impl std::fmt::Display for ResourceSlot {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            ResourceSlot::Global { group, binding } => {
                write!(f, "group {group}, binding {binding}")
            }
            ResourceSlot::Argument(i) => write!(f, "parameter {i}"),
        }
    }
}

/// One bound resource.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Resource<'a> {
    /// A uniform block's bytes, as the GPU gets them (`UniformBlock::to_bytes`).
    Uniform(&'a [u8]),
    Texture(&'a Texture2d),
    Sampler(Sampler),
}

/// The most resources one [`Bindings`] holds; enough for any pass toon builds (the toon
/// pass binds seven). A fixed array, so that binding per quad allocates nothing.
pub const MAX_BINDINGS: usize = 16;

/// The resources a run reads: uniform blocks as bytes, textures and samplers.
#[derive(Clone, Copy, Debug)]
pub struct Bindings<'a> {
    entries: [Option<(ResourceSlot, Resource<'a>)>; MAX_BINDINGS],
    /// A slot that did not fit, reported when a run looks resources up.
    pub(crate) overflow: Option<ResourceSlot>,
}

impl Default for Bindings<'_> {
    fn default() -> Self {
        Self::new()
    }
}

impl<'a> Bindings<'a> {
    /// Nothing bound.
    pub const fn new() -> Self {
        Bindings {
            entries: [None; MAX_BINDINGS],
            overflow: None,
        }
    }

    fn set(&mut self, slot: ResourceSlot, resource: Resource<'a>) {
        for entry in self.entries.iter_mut() {
            match entry {
                Some((s, r)) if *s == slot => {
                    *r = resource;
                    return;
                }
                None => {
                    *entry = Some((slot, resource));
                    return;
                }
                _ => {}
            }
        }
        self.overflow.get_or_insert(slot);
    }

    /// Binds a uniform block's bytes (in the layout the module declares: what
    /// `UniformBlock::to_bytes` writes for a block the module holds whole, or the
    /// `prune::Repack` of them for a cut-down block).
    pub fn uniform(mut self, group: u32, binding: u32, bytes: &'a [u8]) -> Self {
        self.set(
            ResourceSlot::Global { group, binding },
            Resource::Uniform(bytes),
        );
        self
    }

    /// Binds a texture.
    pub fn texture(mut self, group: u32, binding: u32, texture: &'a Texture2d) -> Self {
        self.set(
            ResourceSlot::Global { group, binding },
            Resource::Texture(texture),
        );
        self
    }

    /// Binds a sampler.
    pub fn sampler(mut self, group: u32, binding: u32, sampler: Sampler) -> Self {
        self.set(
            ResourceSlot::Global { group, binding },
            Resource::Sampler(sampler),
        );
        self
    }

    /// Binds a texture to the handle parameter at `index` of a function run on its own.
    pub fn texture_argument(mut self, index: u32, texture: &'a Texture2d) -> Self {
        self.set(ResourceSlot::Argument(index), Resource::Texture(texture));
        self
    }

    /// Binds a sampler to the handle parameter at `index` of a function run on its own.
    pub fn sampler_argument(mut self, index: u32, sampler: Sampler) -> Self {
        self.set(ResourceSlot::Argument(index), Resource::Sampler(sampler));
        self
    }

    pub(crate) fn get(&self, slot: ResourceSlot) -> Option<Resource<'a>> {
        self.entries
            .iter()
            .map_while(|e| e.as_ref())
            .find(|(s, _)| *s == slot)
            .map(|&(_, r)| r)
    }
}
