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

/// One effect of the technique.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Effect {
    /// The inverted-hull outline pass.
    Outline,
    /// Halftone dots in the shadows, with their cutoff and camera fade.
    Halftone,
    /// The shading layer (ramp or N·L, with the halftone) soft-lit over the albedo.
    /// Without it the albedo shows as it is, which is what soft light of a constant 0.5
    /// layer gives.
    SoftLight,
    /// The emission map, added on top.
    Emission,
    /// The light ramp; without it the shading layer is plain N·L.
    Ramp,
    /// The display gamma `pow(c, 1/2.2)` at the end; without it the colour is written
    /// linear (for an sRGB target that encodes by itself).
    Gamma,
}

impl Effect {
    /// Every effect, in key order.
    pub const ALL: [Effect; 6] = [
        Effect::Outline,
        Effect::Halftone,
        Effect::SoftLight,
        Effect::Emission,
        Effect::Ramp,
        Effect::Gamma,
    ];

    /// The name in scene files, variant keys and file names.
    pub const fn name(self) -> &'static str {
        match self {
            Effect::Outline => "outline",
            Effect::Halftone => "halftone",
            Effect::SoftLight => "softlight",
            Effect::Emission => "emission",
            Effect::Ramp => "ramp",
            Effect::Gamma => "gamma",
        }
    }
}

impl fmt::Display for Effect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Effect {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        Effect::ALL
            .into_iter()
            .find(|e| e.name() == s)
            .ok_or_else(|| {
                format!(
                    "unknown effect `{s}`; the effects are: {}",
                    Effect::ALL.map(Effect::name).join(", ")
                )
            })
    }
}

/// Which effects are on: a feature set, and the key of a program variant.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Effects {
    /// [`Effect::Outline`].
    pub outline: bool,
    /// [`Effect::Halftone`].
    pub halftone: bool,
    /// [`Effect::SoftLight`].
    pub soft_light: bool,
    /// [`Effect::Emission`].
    pub emission: bool,
    /// [`Effect::Ramp`].
    pub ramp: bool,
    /// [`Effect::Gamma`].
    pub gamma: bool,
}

impl Default for Effects {
    /// Every effect on: the full program.
    fn default() -> Self {
        Effects::ALL
    }
}

impl Effects {
    /// Every effect on.
    pub const ALL: Effects = Effects {
        outline: true,
        halftone: true,
        soft_light: true,
        emission: true,
        ramp: true,
        gamma: true,
    };

    /// Exactly the effects in `list`, made consistent ([`Effects::normalized`]).
    pub fn from_list(list: &[Effect]) -> Effects {
        let has = |e| list.contains(&e);
        Effects {
            outline: has(Effect::Outline),
            halftone: has(Effect::Halftone),
            soft_light: has(Effect::SoftLight),
            emission: has(Effect::Emission),
            ramp: has(Effect::Ramp),
            gamma: has(Effect::Gamma),
        }
        .normalized()
    }

    /// Whether `effect` is on.
    pub const fn has(self, effect: Effect) -> bool {
        match effect {
            Effect::Outline => self.outline,
            Effect::Halftone => self.halftone,
            Effect::SoftLight => self.soft_light,
            Effect::Emission => self.emission,
            Effect::Ramp => self.ramp,
            Effect::Gamma => self.gamma,
        }
    }

    /// The effects that are on, in key order.
    pub fn list(self) -> Vec<Effect> {
        Effect::ALL.into_iter().filter(|&e| self.has(e)).collect()
    }

    /// The same set with `effect` off.
    pub fn without(self, effect: Effect) -> Effects {
        let mut e = self;
        match effect {
            Effect::Outline => e.outline = false,
            Effect::Halftone => e.halftone = false,
            Effect::SoftLight => e.soft_light = false,
            Effect::Emission => e.emission = false,
            Effect::Ramp => e.ramp = false,
            Effect::Gamma => e.gamma = false,
        }
        e.normalized()
    }

    /// The halftone and the ramp only shape the shading layer, which only soft light
    /// shows: without soft light they are off too.
    pub fn normalized(self) -> Effects {
        Effects {
            halftone: self.halftone && self.soft_light,
            ramp: self.ramp && self.soft_light,
            ..self
        }
    }

    /// The variant key: the effects that are on, joined by `-` (`none` when none is).
    pub fn key(self) -> String {
        let names: Vec<&str> = self.list().into_iter().map(Effect::name).collect();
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
    ///   curve the identity); turn them off with the material's `effects` list.
    pub fn of_material(material: &Material, ramp: &Texture2d, emission: &Texture2d) -> Effects {
        let halftone = material.ht_cutoff <= material.ht_scale;
        let ramp_is_neutral =
            (0..ramp.height()).all(|y| (0..ramp.width()).all(|x| ramp.texel(x, y).x == 1.0));
        Effects {
            outline: material.outline_max_offset > 0.0,
            halftone,
            soft_light: halftone || !ramp_is_neutral,
            emission: material.emission_intensity != 0.0 && !is_black(emission),
            ramp: true,
            gamma: true,
        }
        .normalized()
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
            .map(str::parse)
            .collect::<Result<Vec<Effect>, _>>()?;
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
        for effect in Effect::ALL {
            let set = Effects::ALL.without(effect);
            assert_eq!(set.key().parse::<Effects>().unwrap(), set);
            assert!(!set.has(effect));
        }
        assert_eq!(Effects::from_list(&[]).key(), "none");
        assert!("outline-glow"
            .parse::<Effects>()
            .unwrap_err()
            .contains("glow"));
    }

    #[test]
    fn without_soft_light_the_shading_layer_effects_are_off() {
        let set = Effects::ALL.without(Effect::SoftLight);
        assert!(!set.halftone && !set.ramp && set.emission && set.outline);
    }
}
