//! Uniform blocks cut down to the members a program reads.
//!
//! A program variant that leaves an effect out also leaves that effect's parameters
//! unread. [`used_members`] finds, per uniform binding, the struct members the shaders
//! read; [`keep_members`] rewrites a module so the block's struct holds only those,
//! laid out afresh by WGSL's uniform rules. Passes drawn with one bind group must agree
//! on the layout of a shared block, so a program takes the union over its passes and
//! gives every pass the same cut.
//!
//! The DSL reads a uniform member as `AccessIndex { base: GlobalVariable }` then
//! `Load`; a `Load` of the whole block (a block passed on by value) counts as reading
//! every member.

use std::collections::{BTreeMap, BTreeSet};

use naga::{AddressSpace, Expression, Handle, Module, StructMember, Type, TypeInner};

/// The members each uniform block's struct has read, by `(group, binding)`; `None`
/// where the whole block is read.
pub type UsedMembers = BTreeMap<(u32, u32), Option<BTreeSet<u32>>>;

/// The uniform struct members `module` reads.
pub fn used_members(module: &Module) -> UsedMembers {
    let mut used: UsedMembers = BTreeMap::new();
    let blocks: BTreeMap<Handle<naga::GlobalVariable>, (u32, u32)> = module
        .global_variables
        .iter()
        .filter(|(_, g)| g.space == AddressSpace::Uniform)
        .filter(|(_, g)| matches!(module.types[g.ty].inner, TypeInner::Struct { .. }))
        .filter_map(|(h, g)| g.binding.as_ref().map(|b| (h, (b.group, b.binding))))
        .collect();
    for &key in blocks.values() {
        used.entry(key).or_insert_with(|| Some(BTreeSet::new()));
    }
    let functions = module
        .functions
        .iter()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter().map(|ep| &ep.function));
    for function in functions {
        let block_of = |h: Handle<Expression>| match function.expressions[h] {
            Expression::GlobalVariable(g) => blocks.get(&g).copied(),
            _ => None,
        };
        for (_, expression) in function.expressions.iter() {
            match *expression {
                Expression::AccessIndex { base, index } => {
                    if let Some(key) = block_of(base) {
                        if let Some(Some(set)) = used.get_mut(&key) {
                            set.insert(index);
                        }
                    }
                }
                Expression::Load { pointer } => {
                    if let Some(key) = block_of(pointer) {
                        used.insert(key, None);
                    }
                }
                _ => {}
            }
        }
    }
    used
}

/// The union of two passes' [`used_members`].
pub fn union(mut a: UsedMembers, b: UsedMembers) -> UsedMembers {
    for (key, members) in b {
        match (a.get_mut(&key), members) {
            (None, members) => {
                a.insert(key, members);
            }
            (Some(slot), None) => *slot = None,
            (Some(Some(set)), Some(more)) => set.extend(more),
            (Some(None), Some(_)) => {}
        }
    }
    a
}

/// Rewrites every uniform block of `module` listed in `keep` to a struct of only the
/// kept members (in their order, offsets by WGSL's uniform layout) and renumbers the
/// member reads. Blocks read whole (`None`) or not listed stay as they are. Returns
/// whether any block was cut.
pub fn keep_members(module: &mut Module, keep: &UsedMembers) -> bool {
    let mut layouter = naga::proc::Layouter::default();
    if layouter.update(module.to_ctx()).is_err() {
        return false;
    }
    let mut renumber: BTreeMap<Handle<naga::GlobalVariable>, BTreeMap<u32, u32>> = BTreeMap::new();
    let blocks: Vec<_> = module
        .global_variables
        .iter()
        .filter(|(_, g)| g.space == AddressSpace::Uniform)
        .filter_map(|(h, g)| g.binding.as_ref().map(|b| (h, (b.group, b.binding), g.ty)))
        .collect();
    for (handle, key, ty) in blocks {
        let Some(Some(kept)) = keep.get(&key) else {
            continue;
        };
        let TypeInner::Struct { ref members, .. } = module.types[ty].inner else {
            continue;
        };
        if kept.len() == members.len() {
            continue;
        }
        let mut offset = 0u32;
        let mut align = 16u32;
        let mut new_members = Vec::new();
        let mut map = BTreeMap::new();
        for (old, member) in members.iter().enumerate() {
            if !kept.contains(&(old as u32)) {
                continue;
            }
            let layout = layouter[member.ty];
            let member_align = layout.alignment.round_up(1);
            offset = layout.alignment.round_up(offset);
            map.insert(old as u32, new_members.len() as u32);
            new_members.push(StructMember {
                offset,
                ..member.clone()
            });
            offset += layout.size;
            align = align.max(member_align);
        }
        let span = offset.div_ceil(align) * align;
        let name = module.types[ty].name.clone();
        let new_ty = module.types.insert(
            Type {
                name,
                inner: TypeInner::Struct {
                    members: new_members,
                    span: span.max(16),
                },
            },
            module.types.get_span(ty),
        );
        module.global_variables[handle].ty = new_ty;
        renumber.insert(handle, map);
    }
    if renumber.is_empty() {
        return false;
    }
    let functions = module
        .functions
        .iter_mut()
        .map(|(_, f)| f)
        .chain(module.entry_points.iter_mut().map(|ep| &mut ep.function));
    for function in functions {
        let bases: BTreeMap<Handle<Expression>, Handle<naga::GlobalVariable>> = function
            .expressions
            .iter()
            .filter_map(|(h, e)| match *e {
                Expression::GlobalVariable(g) if renumber.contains_key(&g) => Some((h, g)),
                _ => None,
            })
            .collect();
        for (_, expression) in function.expressions.iter_mut() {
            if let Expression::AccessIndex { base, index } = expression {
                if let Some(g) = bases.get(base) {
                    *index = renumber[g][index];
                }
            }
        }
    }
    true
}

/// How a host turns a block's bytes in the full layout (`UniformBlock::to_bytes`) into
/// the bytes of a cut-down block: each kept member copied to its new offset.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Repack {
    /// The cut block's size in bytes.
    pub size: u32,
    /// `(from, to, len)` byte ranges.
    pub copies: Vec<(u32, u32, u32)>,
}

impl Repack {
    /// The plan for the uniform block at `(group, binding)` from its struct in `full`
    /// to its struct in `cut`, matching members by name; `None` when both are the same
    /// or either module lacks the block.
    pub fn plan(full: &Module, cut: &Module, group: u32, binding: u32) -> Option<Repack> {
        let block = |m: &Module| {
            m.global_variables
                .iter()
                .find(|(_, g)| {
                    g.space == AddressSpace::Uniform
                        && g.binding
                            .as_ref()
                            .is_some_and(|b| (b.group, b.binding) == (group, binding))
                })
                .map(|(_, g)| g.ty)
        };
        let (full_ty, cut_ty) = (block(full)?, block(cut)?);
        let (
            TypeInner::Struct {
                members: full_members,
                ..
            },
            TypeInner::Struct {
                members: cut_members,
                span,
            },
        ) = (&full.types[full_ty].inner, &cut.types[cut_ty].inner)
        else {
            return None;
        };
        if full_members == cut_members {
            return None;
        }
        let copies = cut_members
            .iter()
            .map(|m| {
                let from = full_members
                    .iter()
                    .find(|f| f.name == m.name)
                    .expect("a cut block keeps members of the full one");
                (
                    from.offset,
                    m.offset,
                    cut.types[m.ty].inner.size(cut.to_ctx()),
                )
            })
            .collect();
        Some(Repack {
            size: *span,
            copies,
        })
    }

    /// `full` (the block's bytes in the full layout) in the cut layout.
    pub fn apply(&self, full: &[u8]) -> Vec<u8> {
        let mut out = vec![0; self.size as usize];
        for &(from, to, len) in &self.copies {
            let (from, to, len) = (from as usize, to as usize, len as usize);
            out[to..to + len].copy_from_slice(&full[from..from + len]);
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SOURCE: &str = r#"
        struct Params { a: vec3<f32>, b: f32, c: vec4<f32>, d: f32 }
        @group(0) @binding(0) var<uniform> params: Params;
        @fragment fn fs() -> @location(0) vec4<f32> { return params.c * params.d; }
    "#;

    #[test]
    fn a_block_keeps_only_the_members_read_relaid_out() {
        let mut module = naga::front::wgsl::parse_str(SOURCE).unwrap();
        let full = module.clone();
        let used = used_members(&module);
        assert_eq!(used[&(0, 0)], Some(BTreeSet::from([2, 3])));
        keep_members(&mut module, &used);
        naga::compact::compact(&mut module, naga::compact::KeepUnused::No);
        crate::ir::validate(&module, naga::valid::Capabilities::default()).expect("still valid");
        let plan = Repack::plan(&full, &module, 0, 0).expect("the block was cut");
        // c (16 bytes) moves from 16 to 0, d from 32 to 16; the size rounds to 32.
        assert_eq!(plan.copies, vec![(16, 0, 16), (32, 16, 4)]);
        assert_eq!(plan.size, 32);
        let bytes: Vec<u8> = (0..48).collect();
        let cut = plan.apply(&bytes);
        assert_eq!(&cut[0..16], &bytes[16..32]);
        assert_eq!(&cut[16..20], &bytes[32..36]);
        let text = naga::back::wgsl::write_string(
            &module,
            &crate::ir::validate(&module, naga::valid::Capabilities::default()).unwrap(),
            naga::back::wgsl::WriterFlags::empty(),
        )
        .unwrap();
        assert!(
            !text.contains("a: vec3") && text.contains("c: vec4"),
            "{text}"
        );
    }

    #[test]
    fn a_block_read_whole_is_kept_whole() {
        let source = r#"
            struct Params { a: vec4<f32>, b: vec4<f32> }
            @group(0) @binding(0) var<uniform> params: Params;
            fn first(p: Params) -> vec4<f32> { return p.a; }
            @fragment fn fs() -> @location(0) vec4<f32> { return first(params); }
        "#;
        let module = naga::front::wgsl::parse_str(source).unwrap();
        assert_eq!(used_members(&module)[&(0, 0)], None);
    }
}
