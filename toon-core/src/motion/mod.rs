//! The technique judged in motion: how far the halftone dots slide over the surface
//! between frames ([`swim`]), and how wide the outline is on screen against camera
//! distance and field of view, and how much of it changes between frames of a slow
//! orbit ([`outline`]). Measured on the CPU simulator, from the scene's known motion
//! rather than from optical flow; `toon motion` prints the report.

pub mod outline;
pub mod swim;

use serde::Serialize;

/// The median and 95th percentile of a set of samples.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Spread {
    /// The middle sample (the mean of the two middle ones for an even count).
    pub median: f64,
    /// The sample 95 % of the way up (nearest rank).
    pub p95: f64,
}

impl Spread {
    /// The spread of `samples`; `None` when there are none. NaN samples are left out.
    pub fn of(samples: &mut Vec<f64>) -> Option<Spread> {
        samples.retain(|s| !s.is_nan());
        if samples.is_empty() {
            return None;
        }
        samples.sort_by(f64::total_cmp);
        let n = samples.len();
        let median = if n % 2 == 1 {
            samples[n / 2]
        } else {
            (samples[n / 2 - 1] + samples[n / 2]) / 2.0
        };
        let rank = ((0.95 * n as f64).ceil() as usize).clamp(1, n);
        Some(Spread {
            median,
            p95: samples[rank - 1],
        })
    }
}

/// Everything `toon motion` measures of a scene.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MotionReport {
    /// Halftone swim per anchoring mode.
    pub halftone: Vec<swim::SwimReport>,
    /// Outline width and flicker per width mode.
    pub outline: Vec<outline::OutlineReport>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_spread_is_the_middle_and_the_nearest_rank_at_95_percent() {
        let mut odd: Vec<f64> = (1..=101).map(f64::from).collect();
        assert_eq!(
            Spread::of(&mut odd),
            Some(Spread {
                median: 51.0,
                p95: 96.0
            })
        );
        let mut even = vec![4.0, 1.0, f64::NAN, 3.0, 2.0];
        assert_eq!(
            Spread::of(&mut even),
            Some(Spread {
                median: 2.5,
                p95: 4.0
            })
        );
        assert_eq!(Spread::of(&mut vec![f64::NAN]), None);
    }
}
