//! The quad twin of a fragment entry point, callable without knowing its signature: what
//! lets a renderer that draws *any* program (`sim::program`) shade with the compiled
//! Rust body instead of interpreting the IR.
//!
//! `#[shader(fragment)]` gives every entry point without `#[specialize]` parameters a
//! [`FragmentTwin`] (in its `entry()`), when its parameters are stage-input structs,
//! uniform blocks, textures and samplers and it returns a `Vec4`. A renderer hands it the
//! draw's bindings once ([`TwinBindings`]); the twin reads its uniform blocks from their
//! bytes, finds its textures and samplers and where each input field's components sit
//! among the packed varyings, and gives back the quad shader. `None` at that point
//! (a binding missing, a block of another size, an input it cannot read) means: run the
//! interpreter instead, which reports what is wrong.

use core::marker::PhantomData;

use crate::dsl::lanes::{F32x4, HasLanes, I32x4, U32x4, Vec2x4, Vec3x4, Vec4x4};
use crate::dsl::texture::{Sampler, Texture2d};
use crate::ir::ReadUniform;

/// What one draw binds, as the fragment twin reads it.
#[derive(Clone, Copy, Debug)]
pub struct TwinBindings<'a> {
    /// Each uniform block's bytes by `(group, binding)`, laid out as the manifest says.
    pub uniforms: &'a [((u32, u32), Vec<u8>)],
    /// Each texture by `(group, binding)`.
    pub textures: &'a [((u32, u32), &'a Texture2d)],
    /// Each sampler's state by `(group, binding)`.
    pub samplers: &'a [((u32, u32), Sampler)],
    /// Where each varying location's components start among the packed varyings of
    /// [`TwinQuad::varyings`].
    pub varyings: &'a [(u32, usize)],
}

impl<'a> TwinBindings<'a> {
    /// The bytes of the block at `(group, binding)`, to read as `T`, or `None` when
    /// none is bound or they are not `T`'s size (a block cut down to a variant's
    /// members).
    pub fn uniform_bytes<T: ReadUniform>(&self, group: u32, binding: u32) -> Option<&'a [u8]> {
        let (_, bytes) = self
            .uniforms
            .iter()
            .find(|(at, _)| *at == (group, binding))?;
        (bytes.len() == T::LAYOUT.size as usize).then_some(bytes.as_slice())
    }

    /// Where location `location`'s components start among the packed varyings.
    pub fn varying(&self, location: u32) -> Option<usize> {
        self.varyings
            .iter()
            .find(|(l, _)| *l == location)
            .map(|(_, at)| *at)
    }
}

/// A resource parameter of a fragment twin: `&Texture2d` or `&Sampler`, found among the
/// draw's bindings.
pub trait TwinHandle {
    /// The resource at `(group, binding)`, or `None`.
    fn bound<'a>(bindings: &TwinBindings<'a>, group: u32, binding: u32) -> Option<&'a Self>;
}

impl TwinHandle for Texture2d {
    fn bound<'a>(bindings: &TwinBindings<'a>, group: u32, binding: u32) -> Option<&'a Self> {
        bindings
            .textures
            .iter()
            .find(|(at, _)| *at == (group, binding))
            .map(|(_, t)| *t)
    }
}

impl TwinHandle for Sampler {
    fn bound<'a>(bindings: &TwinBindings<'a>, group: u32, binding: u32) -> Option<&'a Self> {
        bindings
            .samplers
            .iter()
            .find(|(at, _)| *at == (group, binding))
            .map(|(_, s)| s)
    }
}

/// What the twin sees of one quad: each lane's `@builtin(position)` and the packed,
/// interpolated varyings.
#[derive(Clone, Copy, Debug)]
pub struct TwinQuad<'q> {
    /// Each lane's fragment position: pixel centre, depth, `1/w`.
    pub position: Vec4x4,
    /// The varyings' components, packed by location ([`TwinBindings::varyings`]).
    pub varyings: &'q [F32x4],
}

/// A fragment stage's input struct (`#[derive(ShaderIo)]` implements it): where its
/// fields come from in a quad, and the struct's lanes read from one.
pub trait FragmentInput: HasLanes<4> {
    /// Each field's first component among the packed varyings ([`POSITION_FIELD`] for
    /// the `position` builtin), or `None` when a field is fed by something a quad does
    /// not carry.
    fn layout(bindings: &TwinBindings<'_>) -> Option<Vec<usize>>;

    /// The struct's lanes in `quad`, by `layout`.
    fn read(quad: &TwinQuad<'_>, layout: &[usize]) -> <Self as HasLanes<4>>::Lanes;
}

/// [`FragmentInput::layout`]'s mark for a field that is the fragment position.
pub const POSITION_FIELD: usize = usize::MAX;

/// A field's lanes from its components.
#[diagnostic::on_unimplemented(
    message = "`{Self}` cannot be a field of a stage input or output",
    note = "vertex attributes and varyings are scalars and vectors of `f32`, `i32` and `u32` (and the `bool` of `front_facing`)"
)]
pub trait FromComponents {
    /// The value from `components` (at least as many as it has).
    fn from_components(components: &[F32x4]) -> Self;
}

impl FromComponents for F32x4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        c[0]
    }
}

impl FromComponents for Vec2x4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        Vec2x4 { x: c[0], y: c[1] }
    }
}

impl FromComponents for Vec3x4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        Vec3x4 {
            x: c[0],
            y: c[1],
            z: c[2],
        }
    }
}

impl FromComponents for Vec4x4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        Vec4x4 {
            x: c[0],
            y: c[1],
            z: c[2],
            w: c[3],
        }
    }
}

// Flat integer varyings travel as their values in `f32` (exact below 2^24).
impl FromComponents for I32x4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        I32x4::from_fn(|i| c[0].0[i] as i32)
    }
}

impl FromComponents for U32x4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        U32x4::from_fn(|i| c[0].0[i] as u32)
    }
}

impl FromComponents for crate::dsl::lanes::Boolx4 {
    #[inline]
    fn from_components(c: &[F32x4]) -> Self {
        crate::dsl::lanes::Boolx4::from_fn(|i| c[0].0[i] != 0.0)
    }
}

/// A field's lanes at `layout`'s place in `quad` (the position, or its varyings).
#[doc(hidden)]
#[inline]
pub fn field<T: FromComponents>(quad: &TwinQuad<'_>, at: usize) -> T {
    if at == POSITION_FIELD {
        let p = quad.position;
        T::from_components(&[p.x, p.y, p.z, p.w])
    } else {
        T::from_components(&quad.varyings[at..])
    }
}

/// The quad shader a [`FragmentTwin`] gives for one draw.
pub type QuadShader<'a> = Box<dyn Fn(&TwinQuad<'_>) -> Vec4x4 + Sync + 'a>;

/// A fragment entry point's quad twin, bound to a draw with [`FragmentTwin::bind`].
#[derive(Clone, Copy)]
pub struct FragmentTwin {
    bind: for<'a> fn(&TwinBindings<'a>) -> Option<QuadShader<'a>>,
}

impl FragmentTwin {
    /// The twin that `bind` binds (the `#[shader(fragment)]` macro writes it).
    pub const fn new(bind: for<'a> fn(&TwinBindings<'a>) -> Option<QuadShader<'a>>) -> Self {
        FragmentTwin { bind }
    }

    /// The quad shader for a draw with `bindings`, or `None` when the twin cannot read
    /// them (then the interpreter draws it).
    pub fn bind<'a>(&self, bindings: &TwinBindings<'a>) -> Option<QuadShader<'a>> {
        (self.bind)(bindings)
    }
}

impl core::fmt::Debug for FragmentTwin {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("FragmentTwin")
    }
}

/// One value of a vertex stage's inputs or outputs: a scalar or vector as the four
/// components a vertex attribute or a varying location holds.
#[diagnostic::on_unimplemented(
    message = "`{Self}` cannot be a vertex attribute or a varying",
    note = "vertex attributes and varyings are scalars and vectors of `f32`, `i32` and `u32` (and the `bool` of `front_facing`)"
)]
pub trait VertexValue: Sized {
    /// The value from an attribute's components (missing ones are 0, `w` 1).
    fn from_attribute(c: [f32; 4]) -> Self;
    /// The value of a builtin index (`vertex_index`, `instance_index`).
    fn from_index(index: u32) -> Self {
        Self::from_attribute([index as f32, 0.0, 0.0, 1.0])
    }
    /// The value's components, padded with 0.
    fn to_components(&self) -> [f32; 4];
}

impl VertexValue for f32 {
    fn from_attribute(c: [f32; 4]) -> Self {
        c[0]
    }
    fn to_components(&self) -> [f32; 4] {
        [*self, 0.0, 0.0, 0.0]
    }
}

impl VertexValue for glam::Vec2 {
    fn from_attribute(c: [f32; 4]) -> Self {
        glam::Vec2::new(c[0], c[1])
    }
    fn to_components(&self) -> [f32; 4] {
        [self.x, self.y, 0.0, 0.0]
    }
}

impl VertexValue for glam::Vec3 {
    fn from_attribute(c: [f32; 4]) -> Self {
        glam::Vec3::new(c[0], c[1], c[2])
    }
    fn to_components(&self) -> [f32; 4] {
        [self.x, self.y, self.z, 0.0]
    }
}

impl VertexValue for glam::Vec4 {
    fn from_attribute(c: [f32; 4]) -> Self {
        glam::Vec4::from_array(c)
    }
    fn to_components(&self) -> [f32; 4] {
        self.to_array()
    }
}

// Integer attributes and flat varyings travel as their values in `f32` (exact below
// 2^24), as the interpreter carries them.
impl VertexValue for i32 {
    fn from_attribute(c: [f32; 4]) -> Self {
        c[0] as i32
    }
    fn to_components(&self) -> [f32; 4] {
        [*self as f32, 0.0, 0.0, 0.0]
    }
}

impl VertexValue for u32 {
    fn from_attribute(c: [f32; 4]) -> Self {
        c[0] as u32
    }
    fn from_index(index: u32) -> Self {
        index
    }
    fn to_components(&self) -> [f32; 4] {
        [*self as f32, 0.0, 0.0, 0.0]
    }
}

impl VertexValue for bool {
    fn from_attribute(c: [f32; 4]) -> Self {
        c[0] != 0.0
    }
    fn to_components(&self) -> [f32; 4] {
        [f32::from(u8::from(*self)), 0.0, 0.0, 0.0]
    }
}

/// A vertex stage's input struct (`#[derive(ShaderIo)]` implements it): its fields from
/// the attributes at their locations.
pub trait VertexInput: Sized {
    /// The struct for one vertex: `attribute(location)` gives a location's components,
    /// `index` is the vertex's index. `None` when a field is a builtin a vertex does
    /// not carry.
    fn read(attribute: &mut dyn FnMut(u32) -> [f32; 4], index: u32) -> Option<Self>;
}

/// A vertex stage's output struct (`#[derive(ShaderIo)]` implements it): each field to
/// its location, the position builtin to `None`.
pub trait VertexOutput {
    /// Hands every field to `out`: `(Some(location), components)`, or `(None, clip
    /// position)`.
    fn write(&self, out: &mut dyn FnMut(Option<u32>, [f32; 4]));
}

/// Where a vertex twin writes one vertex: each location's components, or the clip
/// position for `None`.
pub type VertexSink<'s> = dyn FnMut(Option<u32>, [f32; 4]) + 's;

/// The vertex shader a [`VertexTwin`] gives for one draw: one vertex from its
/// attributes (by location) and index, written to the sink; `false` when the vertex
/// cannot be run this way (then the interpreter runs the draw).
pub type VertexShader<'a> =
    Box<dyn Fn(&mut dyn FnMut(u32) -> [f32; 4], u32, &mut VertexSink<'_>) -> bool + Sync + 'a>;

/// A vertex entry point's Rust form, bound to a draw with [`VertexTwin::bind`].
#[derive(Clone, Copy)]
pub struct VertexTwin {
    bind: for<'a> fn(&TwinBindings<'a>) -> Option<VertexShader<'a>>,
}

impl VertexTwin {
    /// The twin that `bind` binds (the `#[shader(vertex)]` macro writes it).
    pub const fn new(bind: for<'a> fn(&TwinBindings<'a>) -> Option<VertexShader<'a>>) -> Self {
        VertexTwin { bind }
    }

    /// The vertex shader for a draw with `bindings`, or `None` when the twin cannot
    /// read them (then the interpreter runs it).
    pub fn bind<'a>(&self, bindings: &TwinBindings<'a>) -> Option<VertexShader<'a>> {
        (self.bind)(bindings)
    }
}

impl core::fmt::Debug for VertexTwin {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str("VertexTwin")
    }
}

/// Gives a twin's uniform block per quad: a copy of the value read once per draw when
/// the type is `Copy`, else the value read again from the block's bytes. Written as
/// `(&&UniformProbe::<T>::new()).take(&value, bytes)` with [`TakeCopy`] and
/// [`TakeRead`] in scope, which picks the first that applies (method resolution tries
/// `&&UniformProbe<T>` before `&UniformProbe<T>`).
#[doc(hidden)]
pub struct UniformProbe<T>(PhantomData<T>);

impl<T> UniformProbe<T> {
    /// The probe.
    #[allow(clippy::new_without_default)]
    pub const fn new() -> Self {
        UniformProbe(PhantomData)
    }
}

/// See [`UniformProbe`].
#[doc(hidden)]
pub trait TakeCopy<T> {
    /// A copy of `value`.
    fn take(&self, value: &T, bytes: &[u8]) -> T;
}

impl<T: Copy> TakeCopy<T> for &UniformProbe<T> {
    #[inline]
    fn take(&self, value: &T, _: &[u8]) -> T {
        *value
    }
}

/// See [`UniformProbe`].
#[doc(hidden)]
pub trait TakeRead<T> {
    /// The value read from `bytes` again.
    fn take(&self, value: &T, bytes: &[u8]) -> T;
}

impl<T: ReadUniform> TakeRead<T> for UniformProbe<T> {
    #[inline]
    fn take(&self, _: &T, bytes: &[u8]) -> T {
        T::read_uniform(bytes)
    }
}
