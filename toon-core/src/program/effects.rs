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
    /// Which of the technique's effects are on: a set, each effect one flag. A single
    /// effect is a set of one (`Effects::HALFTONE`); a set is a feature set and the key
    /// of a program variant.
    ///
    /// Sets order as their keys list the effects, outline first: the flags are bits
    /// from the most significant down, so a set with the outline sorts after every set
    /// without it, and so on.
    #[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
    pub struct Effects: u8 {
        /// The inverted-hull outline pass.
        const OUTLINE = 1 << 5;
        /// Halftone dots in the shadows, with their cutoff and camera fade.
        const HALFTONE = 1 << 4;
        /// The shading layer (ramp or N·L, with the halftone) soft-lit over the albedo.
        /// Without it the albedo shows as it is, which is what soft light of a constant
        /// 0.5 layer gives.
        const SOFT_LIGHT = 1 << 3;
        /// The emission map, added on top.
        const EMISSION = 1 << 2;
        /// The light ramp; without it the shading layer is plain N·L.
        const RAMP = 1 << 1;
        /// The display gamma `pow(c, 1/2.2)` at the end; without it the colour is
        /// written linear (for an sRGB target that encodes by itself).
        const GAMMA = 1 << 0;
    }
}

/// Each effect and its name in scene files, variant keys and file names, in key order.
const NAMES: [(Effects, &str); 6] = [
    (Effects::OUTLINE, "outline"),
    (Effects::HALFTONE, "halftone"),
    (Effects::SOFT_LIGHT, "softlight"),
    (Effects::EMISSION, "emission"),
    (Effects::RAMP, "ramp"),
    (Effects::GAMMA, "gamma"),
];

impl Default for Effects {
    /// Every effect on: the full program.
    fn default() -> Self {
        Effects::ALL
    }
}

impl Effects {
    /// Every effect on.
    pub const ALL: Effects = Effects::all();

    /// Each effect on its own, in key order.
    pub const EACH: [Effects; 6] = [
        Effects::OUTLINE,
        Effects::HALFTONE,
        Effects::SOFT_LIGHT,
        Effects::EMISSION,
        Effects::RAMP,
        Effects::GAMMA,
    ];

    /// The effect named `name` in a scene file (`outline`, `halftone`, `softlight`,
    /// `emission`, `ramp`, `gamma`); an unknown name is an error that lists them.
    pub fn named(name: &str) -> Result<Effects, String> {
        NAMES
            .iter()
            .find(|(_, n)| *n == name)
            .map(|&(e, _)| e)
            .ok_or_else(|| {
                format!(
                    "unknown effect `{name}`; the effects are: {}",
                    NAMES.map(|(_, n)| n).join(", ")
                )
            })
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

    /// The effects that are on, each on its own, in key order.
    pub fn list(self) -> Vec<Effects> {
        Effects::EACH
            .into_iter()
            .filter(|&e| self.contains(e))
            .collect()
    }

    /// The same set with `effect` off.
    pub fn without(self, effect: Effects) -> Effects {
        self.difference(effect).normalized()
    }

    /// The halftone and the ramp only shape the shading layer, which only soft light
    /// shows: without soft light they are off too.
    pub fn normalized(self) -> Effects {
        if self.contains(Effects::SOFT_LIGHT) {
            self
        } else {
            self.difference(Effects::HALFTONE | Effects::RAMP)
        }
    }

    /// The variant key: the effects that are on, joined by `-` (`none` when none is).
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
    ///   curve the identity); turn them off with the material's `effects` list.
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
        effects.normalized()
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
            .map(Effects::named)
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
