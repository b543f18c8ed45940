//! The technique's effects, and which of them a material uses.
//!
//! A material's [`Effects`] pick its program variant: the toon pass's fragment entry
//! point is built for them (`toon_fs` takes them as a `#[specialize]` parameter, so an
//! effect that is off lowers to nothing), and the outline pass exists only for
//! materials with an outline. [`Effects::of_material`] turns an effect off exactly when
//! it cannot change the picture, so deriving a variant never changes an image: the
//! variant computes, bit for bit on the CPU, what the full program computes for that
//! material.

use std::fmt;
use std::str::FromStr;

use super::interface::Material;
use crate::dsl::Texture2d;

bitflags::bitflags! {
    /// Which of the technique's effects are on, and the options they are drawn with: a
    /// set, each effect or option one flag. A single effect is a set of one
    /// (`Effects::HALFTONE`); a set is a feature set and the key of a program variant.
    ///
    /// The options go beyond the chapter (`docs/motion.md`): how the halftone's dots are
    /// anchored ([`Effects::ROUND`], [`Effects::OBJECT`]; neither is the chapter's
    /// screen pattern) and how the outline's width is measured ([`Effects::PIXELS`];
    /// without it, the chapter's world units) and biased in depth
    /// ([`Effects::DEPTH_OFFSET`]). An option counts only with its effect on
    /// ([`Effects::normalized`]).
    ///
    /// Sets order as their keys list the flags, outline first: the flags are bits from
    /// the most significant down, so a set with the outline sorts after every set
    /// without it, and so on.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
    pub struct Effects: u16 {
        /// The inverted-hull outline pass.
        const OUTLINE = 1 << 10;
        /// Halftone dots in the shadows, with their cutoff and camera fade.
        const HALFTONE = 1 << 9;
        /// The shading layer (ramp or N·L, with the halftone) soft-lit over the albedo.
        /// Without it the albedo shows as it is, which is what soft light of a constant
        /// 0.5 layer gives.
        const SOFT_LIGHT = 1 << 8;
        /// The emission map, added on top.
        const EMISSION = 1 << 7;
        /// The light ramp; without it the shading layer is plain N·L.
        const RAMP = 1 << 6;
        /// The display gamma `pow(c, 1/2.2)` at the end; without it the colour is
        /// written linear (for an sRGB target that encodes by itself).
        const GAMMA = 1 << 5;
        /// Halftone option: the screen pattern with round dots on any aspect ratio
        /// (one cell size in both axes, `repeat_rate` cells per frame height), where the
        /// chapter's normalises each axis and so stretches its dots by the aspect ratio.
        const ROUND = 1 << 4;
        /// Halftone option: the pattern anchored to the object: its origin is the
        /// object's projected pivot and its scale follows the object's distance, so
        /// that the dots move and scale with the object and stay round on screen.
        const OBJECT = 1 << 3;
        /// Outline option: the width in pixels on screen (the material's outline
        /// offsets read as pixels), whatever the distance, field of view or resolution.
        const PIXELS = 1 << 2;
        /// Outline option: the hull pushed back along the view ray by the material's
        /// `outline_depth_offset`.
        const DEPTH_OFFSET = 1 << 1;
        /// Outline option: an outline narrower on screen than the material's
        /// `outline_fade_width` pixels is drawn that wide and blended in by its own
        /// width over that, so that it fades out instead of flickering.
        const THIN_FADE = 1 << 0;
    }
}

/// Each flag and its name in scene files, variant keys and file names, in key order.
const NAMES: [(Effects, &str); 11] = [
    (Effects::OUTLINE, "outline"),
    (Effects::HALFTONE, "halftone"),
    (Effects::SOFT_LIGHT, "softlight"),
    (Effects::EMISSION, "emission"),
    (Effects::RAMP, "ramp"),
    (Effects::GAMMA, "gamma"),
    (Effects::ROUND, "round"),
    (Effects::OBJECT, "object"),
    (Effects::PIXELS, "pixels"),
    (Effects::DEPTH_OFFSET, "depthoffset"),
    (Effects::THIN_FADE, "thinfade"),
];

/// How the halftone's dots are placed: the chapter's screen pattern, or one of
/// [`Effects`]' halftone options. Its name is the scene file's `halftone_anchor`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum HalftoneAnchor {
    /// The chapter's: the normalized screen position, each axis on its own.
    #[default]
    Screen,
    /// [`Effects::ROUND`].
    Round,
    /// [`Effects::OBJECT`].
    Object,
}

impl HalftoneAnchor {
    /// Every anchoring, in the order `toon motion` reports them.
    pub const ALL: [HalftoneAnchor; 3] = [
        HalftoneAnchor::Screen,
        HalftoneAnchor::Round,
        HalftoneAnchor::Object,
    ];

    /// Its name: `screen`, `round` or `object`.
    pub fn name(self) -> &'static str {
        match self {
            HalftoneAnchor::Screen => "screen",
            HalftoneAnchor::Round => "round",
            HalftoneAnchor::Object => "object",
        }
    }

    /// The anchoring named `name`; an unknown name is an error that lists them.
    pub fn named(name: &str) -> Result<HalftoneAnchor, String> {
        one_named(
            &HalftoneAnchor::ALL,
            HalftoneAnchor::name,
            name,
            "halftone anchor",
        )
    }

    /// Its flag (none for the chapter's).
    pub fn flag(self) -> Effects {
        match self {
            HalftoneAnchor::Screen => Effects::empty(),
            HalftoneAnchor::Round => Effects::ROUND,
            HalftoneAnchor::Object => Effects::OBJECT,
        }
    }
}

/// How the outline's width is measured: the chapter's object units, or pixels
/// ([`Effects::PIXELS`]). Its name is the scene file's `outline_width`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum OutlineWidth {
    /// The chapter's: pushed along the averaged normals in object units.
    #[default]
    World,
    /// [`Effects::PIXELS`].
    Pixels,
}

impl OutlineWidth {
    /// Every width mode, in the order `toon motion` reports them.
    pub const ALL: [OutlineWidth; 2] = [OutlineWidth::World, OutlineWidth::Pixels];

    /// Its name: `world` or `pixels`.
    pub fn name(self) -> &'static str {
        match self {
            OutlineWidth::World => "world",
            OutlineWidth::Pixels => "pixels",
        }
    }

    /// The width mode named `name`; an unknown name is an error that lists them.
    pub fn named(name: &str) -> Result<OutlineWidth, String> {
        one_named(
            &OutlineWidth::ALL,
            OutlineWidth::name,
            name,
            "outline width",
        )
    }

    /// Its flag (none for the chapter's).
    pub fn flag(self) -> Effects {
        match self {
            OutlineWidth::World => Effects::empty(),
            OutlineWidth::Pixels => Effects::PIXELS,
        }
    }
}

/// The one of `all` whose `name_of` is `name`; an unknown name is an error that names
/// `what` was asked for and lists the valid names.
fn one_named<T: Copy>(
    all: &[T],
    name_of: fn(T) -> &'static str,
    name: &str,
    what: &str,
) -> Result<T, String> {
    all.iter()
        .copied()
        .find(|&t| name_of(t) == name)
        .ok_or_else(|| {
            let names: Vec<&str> = all.iter().map(|&t| name_of(t)).collect();
            format!(
                "unknown {what} `{name}`; the valid ones are: {}",
                names.join(", ")
            )
        })
}

impl Default for Effects {
    /// Every effect on: the full program.
    fn default() -> Self {
        Effects::ALL
    }
}

impl Effects {
    /// Every effect on, with the chapter's options: the full program.
    pub const ALL: Effects = Effects::OUTLINE
        .union(Effects::HALFTONE)
        .union(Effects::SOFT_LIGHT)
        .union(Effects::EMISSION)
        .union(Effects::RAMP)
        .union(Effects::GAMMA);

    /// The halftone's options.
    pub const HALFTONE_OPTIONS: Effects = Effects::ROUND.union(Effects::OBJECT);

    /// The outline's options.
    pub const OUTLINE_OPTIONS: Effects = Effects::PIXELS
        .union(Effects::DEPTH_OFFSET)
        .union(Effects::THIN_FADE);

    /// Each effect on its own, in key order.
    pub const EACH: [Effects; 6] = [
        Effects::OUTLINE,
        Effects::HALFTONE,
        Effects::SOFT_LIGHT,
        Effects::EMISSION,
        Effects::RAMP,
        Effects::GAMMA,
    ];

    /// The effect named `name` in a scene file's `effects` list (`outline`,
    /// `halftone`, `softlight`, `emission`, `ramp`, `gamma`); an unknown name is an
    /// error that lists them. Options have keys of their own (`halftone_anchor`,
    /// `outline_width`, `outline_depth_offset`, `outline_fade_width`).
    pub fn named(name: &str) -> Result<Effects, String> {
        Effects::EACH
            .into_iter()
            .find(|e| e.name() == Some(name))
            .ok_or_else(|| {
                format!(
                    "unknown effect `{name}`; the effects are: {}",
                    Effects::EACH
                        .map(|e| e.name().unwrap_or_default())
                        .join(", ")
                )
            })
    }

    /// The flag named `name` in a variant key: an effect or an option.
    fn flag_named(name: &str) -> Result<Effects, String> {
        NAMES
            .iter()
            .find(|(_, n)| *n == name)
            .map(|&(e, _)| e)
            .ok_or_else(|| {
                format!(
                    "unknown effect or option `{name}`; they are: {}",
                    NAMES.map(|(_, n)| n).join(", ")
                )
            })
    }

    /// The options in the set (none for the chapter's program).
    pub fn options(self) -> Effects {
        self.intersection(Effects::HALFTONE_OPTIONS | Effects::OUTLINE_OPTIONS)
    }

    /// How the set's halftone dots are anchored.
    pub fn halftone_anchor(self) -> HalftoneAnchor {
        if self.contains(Effects::OBJECT) {
            HalftoneAnchor::Object
        } else if self.contains(Effects::ROUND) {
            HalftoneAnchor::Round
        } else {
            HalftoneAnchor::Screen
        }
    }

    /// How the set's outline width is measured.
    pub fn outline_width(self) -> OutlineWidth {
        if self.contains(Effects::PIXELS) {
            OutlineWidth::Pixels
        } else {
            OutlineWidth::World
        }
    }

    /// The same set drawn with `anchor` (its effects unchanged).
    pub fn with_halftone_anchor(self, anchor: HalftoneAnchor) -> Effects {
        (self.difference(Effects::HALFTONE_OPTIONS) | anchor.flag()).normalized()
    }

    /// The same set drawn with `width` (its effects unchanged).
    pub fn with_outline_width(self, width: OutlineWidth) -> Effects {
        (self.difference(Effects::PIXELS) | width.flag()).normalized()
    }

    /// The name of a single effect; `None` for a set of none or of several.
    pub fn name(self) -> Option<&'static str> {
        NAMES.iter().find(|(e, _)| *e == self).map(|&(_, n)| n)
    }

    /// Exactly the effects in `list`, made consistent ([`Effects::normalized`]).
    pub fn from_list(list: &[Effects]) -> Effects {
        list.iter()
            .fold(Effects::empty(), |set, &e| set | e)
            .normalized()
    }

    /// The effects and options that are on, each on its own, in key order.
    pub fn list(self) -> Vec<Effects> {
        NAMES
            .into_iter()
            .map(|(e, _)| e)
            .filter(|&e| self.contains(e))
            .collect()
    }

    /// The same set with `effect` off.
    pub fn without(self, effect: Effects) -> Effects {
        self.difference(effect).normalized()
    }

    /// The halftone and the ramp only shape the shading layer, which only soft light
    /// shows: without soft light they are off too. An option counts only with its
    /// effect on, and object anchoring's dots are round already, so it leaves out
    /// [`Effects::ROUND`].
    pub fn normalized(self) -> Effects {
        let mut set = if self.contains(Effects::SOFT_LIGHT) {
            self
        } else {
            self.difference(Effects::HALFTONE | Effects::RAMP)
        };
        if !set.contains(Effects::HALFTONE) {
            set.remove(Effects::HALFTONE_OPTIONS);
        }
        if set.contains(Effects::OBJECT) {
            set.remove(Effects::ROUND);
        }
        if !set.contains(Effects::OUTLINE) {
            set.remove(Effects::OUTLINE_OPTIONS);
        }
        set
    }

    /// The variant key: the effects and options that are on, joined by `-` (`none`
    /// when none is).
    pub fn key(self) -> String {
        let names: Vec<&str> = self.list().into_iter().filter_map(Effects::name).collect();
        if names.is_empty() {
            "none".to_owned()
        } else {
            names.join("-")
        }
    }

    /// The effects a material can show: each is off exactly when, with these
    /// parameters and maps, it cannot change a pixel (see `docs/scenes.md`):
    ///
    /// - outline: off when `outline_max_offset <= 0` (the hull is not pushed out, so
    ///   the toon pass covers it everywhere);
    /// - halftone: off when `ht_cutoff > ht_scale` (no dot size `(1 - n·l) * ht_scale`
    ///   reaches the cutoff, so the dots are multiplied by 0);
    /// - emission: off when `emission_intensity == 0` or the emission map is black;
    /// - soft light: off when the shading layer is a constant 0.5 (a ramp whose red
    ///   channel is 1 everywhere, no halftone), since soft light of 0.5 leaves the
    ///   albedo unchanged;
    /// - ramp and gamma: on (no parameter makes an 8-bit ramp equal N·L, or the gamma
    ///   curve the identity); turn them off with the material's `effects` list;
    /// - the depth offset: on when `outline_depth_offset > 0`;
    /// - the thin outline's fade: on when `outline_fade_width > 0`.
    ///
    /// The other options are the material's choice (`halftone_anchor`,
    /// `outline_width`), not its parameters'.
    pub fn of_material(material: &Material, ramp: &Texture2d, emission: &Texture2d) -> Effects {
        let halftone = material.ht_cutoff <= material.ht_scale;
        let ramp_is_neutral =
            (0..ramp.height()).all(|y| (0..ramp.width()).all(|x| ramp.texel(x, y).x == 1.0));
        let mut effects = Effects::RAMP | Effects::GAMMA;
        effects.set(Effects::OUTLINE, material.outline_max_offset > 0.0);
        effects.set(Effects::HALFTONE, halftone);
        effects.set(Effects::SOFT_LIGHT, halftone || !ramp_is_neutral);
        effects.set(
            Effects::EMISSION,
            material.emission_intensity != 0.0 && !is_black(emission),
        );
        (effects | Effects::parameter_options(material)).normalized()
    }

    /// The options a material's parameters turn on, whether its effects are derived or
    /// listed: the depth offset where `outline_depth_offset > 0`, the thin outline's
    /// fade where `outline_fade_width > 0`.
    pub fn parameter_options(material: &Material) -> Effects {
        let mut options = Effects::empty();
        options.set(Effects::DEPTH_OFFSET, material.outline_depth_offset > 0.0);
        options.set(Effects::THIN_FADE, material.outline_fade_width > 0.0);
        options
    }
}

/// Whether every texel's colour is 0 (alpha does not matter: emission uses `.xyz`).
fn is_black(texture: &Texture2d) -> bool {
    (0..texture.height()).all(|y| {
        (0..texture.width()).all(|x| {
            let t = texture.texel(x, y);
            t.x == 0.0 && t.y == 0.0 && t.z == 0.0
        })
    })
}

impl fmt::Display for Effects {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.key())
    }
}

impl FromStr for Effects {
    type Err = String;

    /// Reads a key back (`outline-halftone-...`, or `none`).
    fn from_str(s: &str) -> Result<Self, String> {
        if s == "none" {
            return Ok(Effects::from_list(&[]));
        }
        let list = s
            .split('-')
            .map(Effects::flag_named)
            .collect::<Result<Vec<Effects>, _>>()?;
        Ok(Effects::from_list(&list))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_read_back_and_list_the_effects_in_order() {
        assert_eq!(
            Effects::ALL.key(),
            "outline-halftone-softlight-emission-ramp-gamma"
        );
        for effect in Effects::EACH {
            let set = Effects::ALL.without(effect);
            assert_eq!(set.key().parse::<Effects>().unwrap(), set);
            assert!(!set.contains(effect));
        }
        assert_eq!(Effects::from_list(&[]).key(), "none");
        assert!("outline-glow"
            .parse::<Effects>()
            .unwrap_err()
            .contains("glow"));
    }

    #[test]
    fn options_read_back_from_keys_and_count_only_with_their_effect() {
        let set = Effects::ALL | Effects::OBJECT | Effects::PIXELS | Effects::DEPTH_OFFSET;
        assert_eq!(
            set.key(),
            "outline-halftone-softlight-emission-ramp-gamma-object-pixels-depthoffset"
        );
        assert_eq!(set.key().parse::<Effects>().unwrap(), set);
        assert_eq!(set.halftone_anchor(), HalftoneAnchor::Object);
        assert_eq!(set.outline_width(), OutlineWidth::Pixels);
        // Object anchoring's dots are round already.
        assert_eq!((set | Effects::ROUND).normalized(), set);
        // Without their effects, the options go.
        assert_eq!(
            set.without(Effects::HALFTONE).halftone_anchor(),
            HalftoneAnchor::Screen
        );
        assert_eq!(
            set.without(Effects::OUTLINE),
            Effects::ALL.without(Effects::OUTLINE) | Effects::OBJECT
        );
        for anchor in HalftoneAnchor::ALL {
            assert_eq!(HalftoneAnchor::named(anchor.name()), Ok(anchor));
            assert_eq!(
                Effects::ALL.with_halftone_anchor(anchor).halftone_anchor(),
                anchor
            );
        }
        for width in OutlineWidth::ALL {
            assert_eq!(OutlineWidth::named(width.name()), Ok(width));
            assert_eq!(
                Effects::ALL.with_outline_width(width).outline_width(),
                width
            );
        }
        assert!(HalftoneAnchor::named("uv")
            .unwrap_err()
            .contains("screen, round, object"));
        // Options are not effects: the `effects` list does not take them.
        assert!(Effects::named("object").is_err());
    }

    #[test]
    fn without_soft_light_the_shading_layer_effects_are_off() {
        let set = Effects::ALL.without(Effects::SOFT_LIGHT);
        assert_eq!(set, Effects::OUTLINE | Effects::EMISSION | Effects::GAMMA);
    }

    #[test]
    fn sets_order_as_their_keys_list_the_effects() {
        // The order the variants of a scene come in: by outline, then halftone, ...
        assert!(Effects::OUTLINE > (Effects::ALL - Effects::OUTLINE));
        assert!(Effects::ALL.without(Effects::GAMMA) < Effects::ALL);
        assert_eq!(Effects::HALFTONE.name(), Some("halftone"));
        assert_eq!((Effects::HALFTONE | Effects::RAMP).name(), None);
    }
}
