//! The semantics the derives accept are `Semantic::ALL`, each with the types
//! `Semantic::wgsl_types` gives, and what a derive declares reaches the module
//! builder's declarations.

use toon_core::dsl::*;
use toon_core::ir::declare::{Semantic, SemanticKind};
use toon_core::ir::ShaderStruct;

/// Every vertex semantic, each on its first type.
#[derive(ShaderIo, Clone, Copy, Debug, Default, PartialEq)]
pub struct AllInputs {
    #[location(0)]
    #[semantic(POSITION)]
    pub position: Vec3,
    #[location(1)]
    #[semantic(NORMAL)]
    pub normal: Vec3,
    #[location(2)]
    #[semantic(TANGENT)]
    pub tangent: Vec4,
    #[location(3)]
    #[semantic(TEXCOORD_0)]
    pub uv0: Vec2,
    #[location(4)]
    #[semantic(TEXCOORD_1)]
    pub uv1: Vec2,
    #[location(5)]
    #[semantic(COLOR_0)]
    pub color: Vec3,
    #[location(6)]
    #[semantic(JOINTS_0)]
    pub joints: Vec4,
    #[location(7)]
    #[semantic(WEIGHTS_0)]
    pub weights: Vec4,
    #[location(8)]
    #[semantic(_SMOOTH_NORMAL)]
    pub smooth_normal: Vec3,
}

/// Every uniform semantic.
#[derive(Uniform, Clone, Copy, Debug, PartialEq)]
pub struct AllUniforms {
    #[semantic(MODEL)]
    pub model: Mat4,
    #[semantic(VIEW)]
    pub view: Mat4,
    #[semantic(PROJECTION)]
    pub projection: Mat4,
    #[semantic(MODELVIEW)]
    pub model_view: Mat4,
    #[semantic(MODELVIEWPROJECTION)]
    pub mvp: Mat4,
    #[semantic(VIEWPROJECTION)]
    pub view_projection: Mat4,
    #[semantic(MODELINVERSE)]
    pub model_inverse: Mat4,
    #[semantic(VIEWINVERSE)]
    pub view_inverse: Mat4,
    #[semantic(PROJECTIONINVERSE)]
    pub projection_inverse: Mat4,
    #[semantic(MODELVIEWINVERSE)]
    pub model_view_inverse: Mat4,
    #[semantic(MODELVIEWPROJECTIONINVERSE)]
    pub mvp_inverse: Mat4,
    #[semantic(MODELINVERSETRANSPOSE)]
    pub normal_matrix: Mat3,
    #[semantic(MODELVIEWINVERSETRANSPOSE)]
    pub view_normal_matrix: Mat3,
    #[semantic(VIEWPORT)]
    pub viewport: Vec4,
    #[semantic(VIEWPORT_SIZE)]
    pub viewport_size: Vec2,
    #[semantic(CAMERA_POSITION)]
    pub camera: Vec3,
    #[semantic(LIGHT_DIRECTION)]
    pub light_direction: Vec3,
    #[semantic(LIGHT_COLOR)]
    pub light_color: Vec3,
    #[semantic(AMBIENT_COLOR)]
    pub ambient: Vec3,
    #[semantic(TIME)]
    pub time: f32,
    #[color(srgb)]
    pub tint: Vec4,
}

#[test]
fn the_derives_accept_exactly_the_closed_list_with_its_types() {
    let declared: Vec<Semantic> = AllInputs::MEMBERS
        .iter()
        .chain(AllUniforms::MEMBERS)
        .filter_map(|m| m.semantic)
        .filter(|s| !matches!(s, Semantic::Custom(_)))
        .collect();
    assert_eq!(
        declared,
        Semantic::ALL,
        "one field per semantic, in the list's order"
    );
    for member in AllInputs::MEMBERS.iter().chain(AllUniforms::MEMBERS) {
        let Some(semantic) = member.semantic else {
            continue;
        };
        let types = semantic.wgsl_types();
        assert!(
            types.is_empty() || types.contains(&member.wgsl),
            "{semantic} on a {}",
            member.wgsl
        );
        let expected = if AllInputs::MEMBERS.iter().any(|m| m.name == member.name) {
            SemanticKind::Vertex
        } else {
            SemanticKind::Uniform
        };
        assert_eq!(semantic.kind(), expected, "{semantic}");
    }
    assert_eq!(
        AllInputs::MEMBERS[8].semantic,
        Some(Semantic::Custom("_SMOOTH_NORMAL"))
    );
    let tint = AllUniforms::MEMBERS.last().unwrap();
    assert_eq!(tint.color, Some(toon_core::dsl::texture::ColorSpace::Srgb));
    assert_eq!(tint.semantic, None, "a colour is a parameter");
}

#[shader(vertex)]
pub fn declared_vs(
    v: AllInputs,
    #[location(9)]
    #[semantic(COLOR_0)]
    tint: Vec4,
    #[uniform(binding = 0)] u: AllUniforms,
) -> Vec4 {
    u.mvp * vec4(v.position.x, v.position.y, v.position.z, 1.0) + tint * 0.0
}

#[test]
fn the_module_builder_collects_what_the_source_declares() {
    let mut mb = toon_core::ir::ModuleBuilder::new();
    declared_vs::ir(&mut mb);
    let declarations = mb.declarations();
    assert_eq!(
        declarations
            .member("AllInputs", "smooth_normal")
            .unwrap()
            .semantic,
        Some(Semantic::Custom("_SMOOTH_NORMAL"))
    );
    assert_eq!(
        declarations.member("AllUniforms", "time").unwrap().semantic,
        Some(Semantic::Time)
    );
    assert_eq!(
        declarations.inputs[&("declared_vs".to_owned(), "tint".to_owned())],
        Semantic::Color0
    );
    // `AllUniforms` has no `Default`, so no default bytes are recorded.
    assert_eq!(declarations.structs["AllUniforms"].default_bytes, None);
}
