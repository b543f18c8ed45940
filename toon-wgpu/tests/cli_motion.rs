//! `toon motion` end to end: the JSON a user reads, measured on the slide scene, and the
//! errors it refuses with.

mod common;

use common::*;

#[test]
fn motion_reports_the_swim_the_width_spread_and_the_flicker_as_json() {
    let output = toon(&[
        "motion",
        "--scene",
        "../scenes/motion/slide.toml",
        "--path",
        "../scenes/motion/slide-path.toml",
        "--width",
        "480",
        "--height",
        "270",
        "--frames",
        "3",
        "--json",
    ]);
    assert_success(&output);
    let report: serde_json::Value = serde_json::from_str(&stdout(&output)).expect("JSON");
    let screen = &report["halftone"][0];
    assert_eq!(screen["mode"], "screen");
    assert_eq!(screen["frame_pairs"], 2);
    // The sphere slides 0.6 units a frame at 4.1 (its front) to 5.1 units (its centre)
    // from the camera: at 135 / tan 20° = 371 pixels per unit at one unit, 44 to 55
    // pixels. A pattern fixed to the screen swims by all of it.
    let median = screen["swim_px"]["median"].as_f64().expect("a median");
    assert!((43.0..56.0).contains(&median), "{screen}");
    assert!(screen["swim_px"]["p95"].as_f64().unwrap() >= median);
    // The chapter's dots are the frame's aspect ratio wide (480 / 270); round ones and
    // the object's are round, and the object's stay on the sliding sphere.
    let aspect = |h: &serde_json::Value| h["dot_aspect"]["median"].as_f64().unwrap();
    assert!((aspect(screen) - 480.0 / 270.0).abs() < 1e-3, "{screen}");
    let (round, object) = (&report["halftone"][1], &report["halftone"][2]);
    assert_eq!(
        (&round["mode"], &object["mode"]),
        (&"round".into(), &"object".into())
    );
    assert!((aspect(round) - 1.0).abs() < 1e-3, "{round}");
    assert!((aspect(object) - 1.0).abs() < 1e-3, "{object}");
    // Round dots slide with the screen as the chapter's do: the same displacement but
    // for f32 rounding (equal medians, p95s within 3e-6 in `toon motion`); 1e-3 leaves
    // room for another machine's libm.
    let round_median = round["swim_px"]["median"].as_f64().unwrap();
    assert!((round_median - median).abs() < 1e-3 * median, "{round}");
    let object_median = object["swim_px"]["median"].as_f64().unwrap();
    assert!(object_median < 0.5, "{object}");
    let world = &report["outline"][0];
    assert_eq!(world["mode"], "world");
    let widths = world["width_px"].as_array().expect("widths");
    // Six distances at each of two fields of view, all of which fit the frame.
    assert_eq!(widths.len(), 12, "{world}");
    // A push in object units thins with distance: ten times the distance is about a
    // tenth of the width, and the wider field of view halves it again.
    assert!(
        world["widest_over_thinnest"].as_f64().unwrap() > 10.0,
        "{world}"
    );
    let flicker = world["flicker"]["median"]
        .as_f64()
        .expect("a flicker median");
    assert!((0.0..=1.0).contains(&flicker), "{world}");
    // The pixel mode keeps the width the world mode has at the nearest view, within
    // half a pixel (the disc-area estimate's own bound, toon_core::motion::outline).
    let pixels = &report["outline"][1];
    assert_eq!(pixels["mode"], "pixels");
    let setting = pixels["setting"].as_f64().unwrap();
    assert!(
        (setting - widths[0]["width_px"].as_f64().unwrap()).abs() < 1e-3,
        "{pixels}"
    );
    assert!(pixels["max_error_px"].as_f64().unwrap() < 0.5, "{pixels}");
    assert_eq!(pixels["width_px"].as_array().unwrap().len(), 12, "{pixels}");
}

#[test]
fn motion_refuses_too_few_frames_and_a_missing_path_file() {
    for (args, message) in [
        (
            &["motion", "--frames", "1"][..],
            "--frames 1 is outside 2 to",
        ),
        (
            &["motion", "--path", "no-such-path.toml"][..],
            "could not load the path file `no-such-path.toml`",
        ),
    ] {
        let output = toon(args);
        assert!(!output.status.success(), "{args:?}");
        assert!(stderr(&output).contains(message), "{}", stderr(&output));
    }
}
