//! The variants `toon accuracy` measures: the default program, and one variant per
//! other choice on each axis.

use std::fmt;

use crate::program::numerics::{Forms, GammaCurve, HalftoneAa, Numerics, RampFilter};

/// The arithmetic a variant's fragment stage computes in.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Arithmetic {
    /// 32-bit floats, as every target computes by default.
    #[default]
    F32,
    /// 16-bit floats throughout the fragment stage: WGSL/SPIR-V `f16` where the device
    /// has it; on the CPU, emulated by rounding every result to binary16.
    F16,
    /// GLSL ES with a `mediump` default: 16 bits except the functions kept `highp`
    /// (`program::toon::HIGHP_FUNCTIONS`) and the declarations shared with the vertex
    /// stage.
    Mediump,
}

/// Which of the program's choices a variant changes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Axis {
    /// None: the default program.
    Default,
    /// The halftone dot's anti-aliasing.
    HalftoneAa,
    /// The arithmetic precision.
    Precision,
    /// The display curve.
    Gamma,
    /// The light ramp's filter.
    RampFilter,
    /// Stability: the stable shading functions or the chapter's literal code.
    Forms,
}

impl fmt::Display for Axis {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Axis::Default => "default",
            Axis::HalftoneAa => "halftone anti-aliasing",
            Axis::Precision => "precision",
            Axis::Gamma => "gamma",
            Axis::RampFilter => "ramp filter",
            Axis::Forms => "stability",
        })
    }
}

/// One way to build and run the program.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Variant {
    /// A short name, e.g. `aa-fwidth`, `f16`.
    pub name: String,
    /// What it changes.
    pub axis: Axis,
    /// Its shader and sampler choices.
    pub numerics: Numerics,
    /// Its arithmetic.
    pub arithmetic: Arithmetic,
    /// What it is, in words.
    pub description: String,
}

impl Variant {
    /// Whether this is the program every other path builds.
    pub fn is_default(&self) -> bool {
        self.axis == Axis::Default
    }
}

/// The default program, then for each axis every choice other than the default's; the
/// last is `paper`, the chapter's literal shading functions in place of the stable ones.
pub fn variants() -> Vec<Variant> {
    let default = Numerics::default();
    let mut out = vec![Variant {
        name: "default".to_owned(),
        axis: Axis::Default,
        numerics: default,
        arithmetic: Arithmetic::F32,
        description: format!("the program as built ({default}, f32)"),
    }];
    for aa in HalftoneAa::ALL {
        if aa != default.halftone_aa {
            out.push(one(
                Axis::HalftoneAa,
                format!("aa-{}", aa_name(aa)),
                Numerics {
                    halftone_aa: aa,
                    ..default
                },
                Arithmetic::F32,
                aa_description(aa),
            ));
        }
    }
    out.push(one(
        Axis::Precision,
        "f16".to_owned(),
        default,
        Arithmetic::F16,
        "16-bit floats in the whole fragment stage",
    ));
    out.push(one(
        Axis::Precision,
        "mediump".to_owned(),
        default,
        Arithmetic::Mediump,
        "GLSL ES mediump, the halftone phase kept highp",
    ));
    for gamma in GammaCurve::ALL {
        if gamma != default.gamma {
            out.push(one(
                Axis::Gamma,
                format!("gamma-{}", lower(gamma)),
                Numerics { gamma, ..default },
                Arithmetic::F32,
                match gamma {
                    GammaCurve::Pow22 => "pow(c, 1/2.2)",
                    GammaCurve::Srgb => "the exact sRGB curve",
                    GammaCurve::Sqrt => "sqrt(c), gamma 2.0",
                },
            ));
        }
    }
    for filter in [RampFilter::Nearest, RampFilter::Linear] {
        if filter != default.ramp_filter {
            out.push(one(
                Axis::RampFilter,
                format!("ramp-{}", lower(filter)),
                Numerics {
                    ramp_filter: filter,
                    ..default
                },
                Arithmetic::F32,
                match filter {
                    RampFilter::Nearest => "the ramp read at the nearest texel",
                    RampFilter::Linear => "the ramp filtered bilinearly",
                },
            ));
        }
    }
    out.push(one(
        Axis::Forms,
        "paper".to_owned(),
        Numerics {
            forms: Forms::Paper,
            ..default
        },
        Arithmetic::F32,
        "the chapter's literal code (shading::paper): its soft light, halftone with the \
         |ddx(d) - ddy(d)| width, ramp, fade and gamma; not stable",
    ));
    out
}

fn one(
    axis: Axis,
    name: String,
    numerics: Numerics,
    arithmetic: Arithmetic,
    description: impl Into<String>,
) -> Variant {
    Variant {
        name,
        axis,
        numerics,
        arithmetic,
        description: description.into(),
    }
}

fn lower(d: impl fmt::Debug) -> String {
    format!("{d:?}").to_lowercase()
}

fn aa_name(aa: HalftoneAa) -> &'static str {
    match aa {
        HalftoneAa::Step => "none",
        HalftoneAa::Difference => "difference",
        HalftoneAa::Fwidth => "fwidth",
        HalftoneAa::Gradient => "gradient",
        HalftoneAa::Coverage => "coverage",
        HalftoneAa::Supersample4 => "4x",
        HalftoneAa::Supersample16 => "16x",
    }
}

fn aa_description(aa: HalftoneAa) -> &'static str {
    match aa {
        HalftoneAa::Step => "no anti-aliasing: a hard step at the dot's edge",
        HalftoneAa::Difference => "the chapter's width |ddx(d) - ddy(d)|",
        HalftoneAa::Fwidth => "width fwidth(d) = |ddx(d)| + |ddy(d)|",
        HalftoneAa::Gradient => "smoothstep over the width length(vec2(ddx(d), ddy(d)))",
        HalftoneAa::Coverage => {
            "the pixel's coverage: (radius - d) / length(vec2(ddx(d), ddy(d))) + 0.5, clamped"
        }
        HalftoneAa::Supersample4 => "the hard step at 4 points per pixel, averaged",
        HalftoneAa::Supersample16 => "the hard step at 16 points per pixel, averaged",
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_default_and_each_other_differs_in_one_thing() {
        let all = variants();
        assert_eq!(all.iter().filter(|v| v.is_default()).count(), 1);
        assert!(all[0].is_default());
        let d = &all[0];
        let mut names: Vec<_> = all.iter().map(|v| v.name.as_str()).collect();
        names.sort_unstable();
        names.dedup();
        assert_eq!(names.len(), all.len(), "names are unique");
        // 6 other anti-aliasing forms, 2 precisions, 2 curves, 1 filter, the paper forms.
        assert_eq!(all.len(), 13);
        for v in &all[1..] {
            let changed = [
                v.numerics.halftone_aa != d.numerics.halftone_aa,
                v.numerics.gamma != d.numerics.gamma,
                v.numerics.ramp_filter != d.numerics.ramp_filter,
                v.numerics.forms != d.numerics.forms,
                v.arithmetic != d.arithmetic,
            ];
            assert_eq!(changed.iter().filter(|&&c| c).count(), 1, "{}", v.name);
        }
    }
}
