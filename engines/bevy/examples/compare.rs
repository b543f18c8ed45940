//! Compares two PNGs of one size under toon's agreement thresholds, the ones its GPU
//! renderer promises against the CPU simulator (tests/src/compare.rs, where each is
//! argued): at least 99.5 % of pixels with every channel within 2/255 (8-bit
//! quantisation plus one step of the GPU's transcendental bounds), at most 0.05 % off
//! by more than 32/255 (pixels on a hard edge: halftone dot rims, ramp steps, coverage
//! of pixel centres within rounding of a triangle edge).
//!
//! ```text
//! compare [--differ] LABEL A.png B.png
//! ```
//!
//! Prints one line with the figures; exits 0 when both thresholds hold, 1 when one does
//! not, 2 on bad input. With `--differ` the verdict is the other way round: 0 when the
//! two pictures do *not* agree (two frames that must show different things, such as one
//! scene under two lights), 1 when they do.

use std::process::ExitCode;

/// A channel difference (in 1/255 steps) that counts as agreeing.
const WITHIN: u8 = 2;
/// A channel difference (in 1/255 steps) beyond which a pixel is a different colour.
const FAR: u8 = 32;
/// The least share of pixels within [`WITHIN`].
const MIN_WITHIN_SHARE: f64 = 0.995;
/// The largest share of pixels off by more than [`FAR`].
const MAX_FAR_SHARE: f64 = 0.0005;

fn load(path: &str) -> Result<image::RgbaImage, String> {
    image::open(path)
        .map(|i| i.to_rgba8())
        .map_err(|e| format!("`{path}`: {e}"))
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let differ = args.first().is_some_and(|a| a == "--differ");
    if differ {
        args.remove(0);
    }
    let [label, a, b] = args.as_slice() else {
        eprintln!("usage: compare [--differ] LABEL A.png B.png");
        return ExitCode::from(2);
    };
    let (a, b) = match (load(a), load(b)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("compare: {e}");
            return ExitCode::from(2);
        }
    };
    if a.dimensions() != b.dimensions() {
        eprintln!(
            "compare: {label}: the images differ in size ({:?} and {:?})",
            a.dimensions(),
            b.dimensions()
        );
        return ExitCode::FAILURE;
    }
    let total = f64::from(a.width()) * f64::from(a.height());
    let (mut within, mut far, mut worst) = (0usize, 0usize, 0u8);
    for (p, q) in a.pixels().zip(b.pixels()) {
        let diff = (0..4).map(|c| p.0[c].abs_diff(q.0[c])).max().unwrap_or(0);
        worst = worst.max(diff);
        within += usize::from(diff <= WITHIN);
        far += usize::from(diff > FAR);
    }
    let (within, far) = (within as f64 / total, far as f64 / total);
    let agree = within >= MIN_WITHIN_SHARE && far <= MAX_FAR_SHARE;
    let passes = agree != differ;
    println!(
        "{label}: {:.3}% of pixels within {WITHIN}/255 (need >= {:.1}%), {:.4}% off by more \
         than {FAR}/255 (need <= {:.2}%), worst {worst}/255: {}",
        within * 100.0,
        MIN_WITHIN_SHARE * 100.0,
        far * 100.0,
        MAX_FAR_SHARE * 100.0,
        match (differ, passes) {
            (false, true) => "ok",
            (true, true) => "ok, they differ as they must",
            (false, false) => "FAILED",
            (true, false) => "FAILED: they agree, but must differ",
        }
    );
    if passes {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}
