//! `toon animate` end to end: the frames and the GIF on both backends, an orbit and a
//! path file, and the errors it refuses with.

mod common;

use std::path::Path;

use common::*;
use image::codecs::gif::GifDecoder;
use image::{AnimationDecoder, RgbaImage};

/// The numbered frames in `dir`, decoded.
fn frames(dir: &Path, count: usize) -> Vec<RgbaImage> {
    (0..count)
        .map(|i| {
            image::open(dir.join(format!("frame-{i:04}.png")))
                .unwrap_or_else(|e| panic!("frame {i}: {e}"))
                .to_rgba8()
        })
        .collect()
}

/// The GIF's frames, decoded.
fn gif_frames(dir: &Path) -> Vec<RgbaImage> {
    let file = std::fs::File::open(dir.join("animation.gif")).expect("animation.gif");
    GifDecoder::new(std::io::BufReader::new(file))
        .expect("a GIF")
        .into_frames()
        .map(|f| f.expect("a frame").into_buffer())
        .collect()
}

/// `toon render` of the same scene and size, for comparison with frame 0.
fn still(backend: &str, size: [&str; 2], extra: &[&str], dir: &Path) -> RgbaImage {
    let out = dir.join("still.png");
    let mut args = vec![
        "render",
        "--backend",
        backend,
        "--width",
        size[0],
        "--height",
        size[1],
    ];
    args.extend_from_slice(extra);
    args.extend_from_slice(&["--out", out.to_str().unwrap()]);
    assert_success(&toon(&args));
    image::open(&out).unwrap().to_rgba8()
}

fn animate(backend: &str, motion: &[&str], frames: &str, dir: &Path) {
    let mut args = vec![
        "animate",
        "--backend",
        backend,
        "--width",
        "96",
        "--height",
        "54",
        "--frames",
        frames,
    ];
    args.extend_from_slice(motion);
    args.extend_from_slice(&["--out", dir.to_str().unwrap()]);
    assert_success(&toon(&args));
}

#[test]
fn an_orbit_writes_every_frame_and_a_gif_of_them_on_both_backends() {
    for backend in ["cpu", "gpu"] {
        let dir = scratch_dir("cli_animate", &format!("orbit-{backend}"));
        animate(backend, &["--orbit", "90"], "4", &dir);
        let pngs = frames(&dir, 4);
        assert!(!dir.join("frame-0004.png").exists());
        // Frame 0 is the scene as it is: the same picture `toon render` makes.
        assert_eq!(
            pngs[0],
            still(backend, ["96", "54"], &[], &dir),
            "{backend}"
        );
        // The camera moves, so every frame differs from the one before.
        for pair in pngs.windows(2) {
            assert_ne!(pair[0], pair[1], "{backend}: two frames alike");
        }
        // The GIF holds the four frames at the same size; quantising to 256 colours
        // changes few of toon's flat colours, so each GIF frame is nearest its own PNG.
        let gif = gif_frames(&dir);
        assert_eq!(gif.len(), 4, "{backend}");
        let distance = |a: &RgbaImage, b: &RgbaImage| -> u64 {
            a.as_raw()
                .iter()
                .zip(b.as_raw())
                .map(|(x, y)| u64::from(x.abs_diff(*y)))
                .sum()
        };
        for (i, frame) in gif.iter().enumerate() {
            assert_eq!(frame.dimensions(), (96, 54));
            let nearest = (0..4).min_by_key(|&j| distance(frame, &pngs[j])).unwrap();
            assert_eq!(nearest, i, "{backend}: GIF frame {i}");
        }
    }
}

#[test]
fn a_path_file_moves_the_keyed_object_and_holds_the_camera() {
    let dir = scratch_dir("cli_animate", "path");
    let path = dir.join("path.toml");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        &path,
        "[[object]]\nname = \"near sphere\"\ntime = 0\n\
         [[object]]\nname = \"near sphere\"\ntime = 1\ntranslation = [0.4, 0, 0]\n",
    )
    .unwrap();
    animate("cpu", &["--path", path.to_str().unwrap()], "3", &dir);
    let pngs = frames(&dir, 3);
    assert_eq!(pngs[0], still("cpu", ["96", "54"], &[], &dir));
    assert_ne!(pngs[1], pngs[0]);
    assert_ne!(pngs[2], pngs[1]);
}

/// The example in docs/scenes.md is a path file that works.
#[test]
fn the_path_file_docs_scenes_md_shows_animates() {
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/scenes.md")).unwrap();
    let section = &docs[docs.find("## Motion path files").expect("the section")..];
    let start = section.find("```toml\n").expect("a TOML example") + "```toml\n".len();
    let example = &section[start..start + section[start..].find("```").unwrap()];
    let dir = scratch_dir("cli_animate", "docs");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("path.toml");
    std::fs::write(&path, example).unwrap();
    animate("cpu", &["--path", path.to_str().unwrap()], "2", &dir);
    let pngs = frames(&dir, 2);
    assert_ne!(pngs[0], pngs[1]);
}

#[test]
fn bad_input_is_refused_with_a_message_and_nothing_written() {
    let dir = scratch_dir("cli_animate", "bad");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("path.toml");
    std::fs::write(&path, "[[object]]\nname = \"nobody\"\ntime = 0\n").unwrap();
    let out = dir.join("out");
    let out_arg = out.to_str().unwrap();
    for (args, expect) in [
        (
            vec!["--frames", "2", "--path", path.to_str().unwrap()],
            "object[0].name",
        ),
        (vec!["--frames", "0"], "--frames 0"),
        (vec!["--frames", "2", "--fps", "0"], "--fps 0"),
        (
            vec![
                "--frames",
                "2",
                "--orbit",
                "90",
                "--path",
                path.to_str().unwrap(),
            ],
            "cannot be used with",
        ),
    ] {
        let mut all = vec![
            "animate",
            "--backend",
            "cpu",
            "--width",
            "32",
            "--height",
            "18",
        ];
        all.extend(args);
        all.extend(["--out", out_arg]);
        let output = toon(&all);
        assert!(!output.status.success(), "{all:?} succeeded");
        let why = stderr(&output);
        assert!(why.contains(expect), "{all:?}: {why}");
        assert!(!out.exists(), "{all:?} wrote {}", out.display());
    }
    // An --out that is a file is refused, and the file stays.
    std::fs::write(&out, "mine").unwrap();
    let output = toon(&[
        "animate",
        "--backend",
        "cpu",
        "--frames",
        "1",
        "--out",
        out_arg,
    ]);
    assert!(!output.status.success());
    assert!(stderr(&output).contains("is a file"), "{}", stderr(&output));
    assert_eq!(std::fs::read_to_string(&out).unwrap(), "mine");
}
