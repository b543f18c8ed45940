//! The program's numeric choices: how the halftone dot's edge is anti-aliased, which
//! curve encodes the display colour, how the light ramp is filtered, and whether the
//! shading functions are the stable defaults or the chapter's literal code. The
//! defaults are the technique's; the others are the variants `toon accuracy` measures
//! against a reference (`toon_core::accuracy`, `docs/numerics.md`).
//!
//! All but the ramp filter are shader code: `toon_fs` takes a [`Numerics`] as a
//! `#[specialize]` parameter, so a choice lowers only its own functions. The ramp
//! filter is the state of the ramp's sampler (binding 7), which hosts set; the shader
//! is the same.

use std::fmt;

use crate::dsl::texture::{Filter, Sampler};
use crate::program::interface::bindings;

/// How the halftone dot's edge is anti-aliased (`shading::screen_halftone` and the
/// forms in `shading::variants`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum HalftoneAa {
    /// No anti-aliasing: a hard step at the radius.
    Step,
    /// The chapter's width `length(ddx(dist) - ddy(dist))`.
    Difference,
    /// `fwidth(dist)`.
    Fwidth,
    /// `smoothstep` over the gradient length `length(vec2(ddx(dist), ddy(dist)))`.
    Gradient,
    /// The pixel's coverage: the distance to the edge over the gradient length, as a
    /// one-pixel linear ramp (`shading::halftone`). The default: closer to the
    /// supersampled reference than every form but 16x supersampling, for one pattern
    /// evaluation (`docs/accuracy.md`).
    #[default]
    Coverage,
    /// The hard step at 4 points inside the pixel, averaged.
    Supersample4,
    /// The hard step at 16 points inside the pixel, averaged.
    Supersample16,
}

/// Which curve turns the linear result into display colour.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum GammaCurve {
    /// `pow(c, 1 / 2.2)` (`shading::gamma_convert`).
    #[default]
    Pow22,
    /// The exact sRGB encoding (`shading::variants::gamma_srgb`).
    Srgb,
    /// `sqrt(c)`, gamma 2.0 (`shading::variants::gamma_sqrt`).
    Sqrt,
}

/// How the light ramp is read.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum RampFilter {
    /// Nearest texel: the ramp's steps stay hard.
    #[default]
    Nearest,
    /// Bilinear between the two nearest texels (clamped at the ends).
    Linear,
}

/// Which forms of the shading functions `toon_fs` calls.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Forms {
    /// The stable forms of `shading` (finite and in range for every input), with the
    /// anti-aliasing form and display curve of [`Numerics`].
    #[default]
    Stable,
    /// The chapter's literal code (`shading::paper`): its `softlight`, `screen_halftone`
    /// (with its `rotate_uv`, `halftone` and `|ddx(d) - ddy(d)|` width), `ramp_sample`,
    /// `camera_fade` and `gamma_convert`. These are not stable (NaN for some inputs);
    /// [`Numerics::halftone_aa`] and [`Numerics::gamma`] are not read, since the
    /// chapter's functions fix both.
    Paper,
}

impl Forms {
    /// Both, the default first.
    pub const ALL: [Forms; 2] = [Forms::Stable, Forms::Paper];
}

impl fmt::Display for Forms {
    /// `stable` or `paper`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Forms::Stable => "stable",
            Forms::Paper => "paper",
        })
    }
}

/// One choice of each.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Numerics {
    /// The halftone's anti-aliasing.
    pub halftone_aa: HalftoneAa,
    /// The display curve.
    pub gamma: GammaCurve,
    /// The ramp's filter.
    pub ramp_filter: RampFilter,
    /// The stable shading functions or the chapter's literal ones.
    pub forms: Forms,
}

impl HalftoneAa {
    /// Every form: the hard step, the four that anti-alias one evaluation of the pattern
    /// (the default is the last of them), then the two supersampled ones.
    pub const ALL: [HalftoneAa; 7] = [
        HalftoneAa::Step,
        HalftoneAa::Difference,
        HalftoneAa::Fwidth,
        HalftoneAa::Gradient,
        HalftoneAa::Coverage,
        HalftoneAa::Supersample4,
        HalftoneAa::Supersample16,
    ];
}

impl GammaCurve {
    /// Every curve, the default first.
    pub const ALL: [GammaCurve; 3] = [GammaCurve::Pow22, GammaCurve::Srgb, GammaCurve::Sqrt];
}

impl Numerics {
    /// The state of the ramp's sampler (binding 7) for this choice.
    pub const fn ramp_sampler_state(self) -> Sampler {
        match self.ramp_filter {
            RampFilter::Nearest => bindings::RAMP_SAMPLER_STATE,
            RampFilter::Linear => Sampler {
                filter: Filter::Linear,
                ..bindings::RAMP_SAMPLER_STATE
            },
        }
    }

    /// Whether the shader code is the default's (the ramp filter is sampler state).
    pub fn default_shader(self) -> bool {
        self.forms == Forms::default()
            && self.halftone_aa == HalftoneAa::default()
            && self.gamma == GammaCurve::default()
    }
}

impl fmt::Display for Numerics {
    /// `halftone_aa/gamma/ramp_filter` in lower case, e.g. `coverage/pow22/nearest`,
    /// for the stable forms; `paper/ramp_filter`, e.g. `paper/nearest`, for the
    /// chapter's, which fix the anti-aliasing and the curve themselves. Two numerics
    /// with the same text build the same shader.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let lower = |d: &dyn fmt::Debug| format!("{d:?}").to_lowercase();
        match self.forms {
            Forms::Stable => write!(
                f,
                "{}/{}/{}",
                lower(&self.halftone_aa),
                lower(&self.gamma),
                lower(&self.ramp_filter)
            ),
            Forms::Paper => write!(f, "{}/{}", self.forms, lower(&self.ramp_filter)),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dsl::texture::AddressMode;

    #[test]
    fn the_default_is_coverage_pow22_nearest_and_only_the_filter_changes_the_ramp_sampler() {
        let n = Numerics::default();
        assert_eq!(n.to_string(), "coverage/pow22/nearest");
        assert!(n.default_shader());
        assert_eq!(n.ramp_sampler_state(), bindings::RAMP_SAMPLER_STATE);
        let linear = Numerics {
            ramp_filter: RampFilter::Linear,
            ..n
        };
        assert!(linear.default_shader());
        let s = linear.ramp_sampler_state();
        assert_eq!(s.filter, Filter::Linear);
        assert_eq!(s.address_u, AddressMode::ClampToEdge);
    }

    #[test]
    fn every_choice_builds_a_valid_program_and_only_its_own_function() {
        use crate::program::effects::Effects;
        use crate::program::{toon_module_for, toon_module_with};
        let names = |m: &naga::Module| -> Vec<String> {
            m.functions
                .iter()
                .filter_map(|(_, f)| f.name.clone())
                .collect()
        };
        for halftone_aa in HalftoneAa::ALL {
            for gamma in GammaCurve::ALL {
                let n = Numerics {
                    halftone_aa,
                    gamma,
                    ..Numerics::default()
                };
                let module =
                    toon_module_with(Effects::ALL, n).unwrap_or_else(|e| panic!("{n}: {e}"));
                let functions = names(&module);
                let has = |f: &str| functions.iter().any(|g| g == f);
                assert_eq!(
                    has("screen_halftone_16x"),
                    halftone_aa == HalftoneAa::Supersample16,
                    "{n}: {functions:?}"
                );
                assert_eq!(
                    has("screen_halftone_step"),
                    halftone_aa == HalftoneAa::Step,
                    "{n}"
                );
                // The default anti-aliasing and curve are the program's own forms of
                // `screen_halftone` and `gamma_convert` (`program::forms`).
                assert_eq!(has("pattern"), halftone_aa == HalftoneAa::Coverage, "{n}");
                assert_eq!(has("gamma_srgb"), gamma == GammaCurve::Srgb, "{n}");
                assert_eq!(has("display"), gamma == GammaCurve::Pow22, "{n}");
            }
        }
        // The chapter's literal forms: its own halftone (no helper of the stable one,
        // none of the other anti-aliasing forms) and no stable guard of the ramp.
        let paper = Numerics {
            forms: Forms::Paper,
            ..Numerics::default()
        };
        assert!(!paper.default_shader());
        assert_eq!(paper.to_string(), "paper/nearest");
        let functions = names(&toon_module_with(Effects::ALL, paper).unwrap());
        let has = |f: &str| functions.iter().any(|g| g == f);
        for f in [
            "screen_halftone",
            "halftone",
            "rotate_uv",
            "softlight",
            "gamma_convert",
        ] {
            assert!(has(f), "paper: {f} missing from {functions:?}");
        }
        for f in [
            "halftone_uv",
            "halftone_edge",
            "ramp_coordinate",
            "smoothstep_stable",
        ] {
            assert!(!has(f), "paper: {f} in {functions:?}");
        }
        // The default choice is the program every other path builds.
        let default = toon_module_with(Effects::ALL, Numerics::default()).unwrap();
        assert_eq!(
            names(&default),
            names(&toon_module_for(Effects::ALL).unwrap())
        );
    }
}
