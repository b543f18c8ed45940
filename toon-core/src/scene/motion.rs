//! A scene in motion: the scene as it is at one frame of an animation, for `toon
//! animate`. Either the camera orbits its target, or a path file keys the camera and
//! objects over the animation.
//!
//! A path file is TOML: `[[camera]]` keys with `time` (0 to 1 over the animation),
//! `position` and `target`; `[[object]]` keys with the object's `name`, `time`, and a
//! world-space `translation` and a `rotation_y_degrees` about the object's own origin,
//! both added to the scene's placement. Between keys values are interpolated linearly;
//! before the first and after the last key they hold. `docs/scenes.md` has an example.

use std::path::Path as FsPath;

use glam::{Mat4, Quat, Vec3};
use serde::Deserialize;
use toml::Spanned;

use super::error::{Location, SceneError};
use super::Scene;

/// How a scene moves over an animation of some number of frames.
#[derive(Clone, Debug, PartialEq)]
pub enum Motion {
    /// The camera turns `degrees` about its target, around its up axis, over the
    /// animation: frame `i` of `n` at `degrees * i / n`, so that a whole turn loops
    /// without repeating its first frame.
    Orbit {
        /// The angle of the whole orbit (positive: counter-clockwise seen from above).
        degrees: f32,
    },
    /// Keyed camera and object motion ([`MotionPath`]): frame `i` of `n` at time
    /// `i / (n - 1)`, so the first and last keys are both shown.
    Path(MotionPath),
}

impl Motion {
    /// `scene` as it is at frame `frame` of `frames` (`frame < frames`). Objects a path
    /// does not key, and the camera when it keys none, stay where the scene puts them.
    pub fn scene_at(&self, scene: &Scene, frame: u32, frames: u32) -> Scene {
        let mut at = scene.clone();
        match self {
            Motion::Orbit { degrees } => {
                let angle = (degrees * frame as f32 / frames.max(1) as f32).to_radians();
                let camera = &mut at.camera;
                let axis = camera.up.normalize_or(Vec3::Y);
                let offset = camera.position - camera.target;
                camera.position = camera.target + Quat::from_axis_angle(axis, angle) * offset;
            }
            Motion::Path(path) => {
                let time = if frames > 1 {
                    frame as f32 / (frames - 1) as f32
                } else {
                    0.0
                };
                if let Some((position, target)) = sample(&path.camera, time) {
                    at.camera.position = position;
                    at.camera.target = target;
                }
                for track in &path.objects {
                    if let Some((translation, degrees)) = sample(&track.keys, time) {
                        let object = &mut at.objects[track.object];
                        object.transform = Mat4::from_translation(translation)
                            * object.transform
                            * Mat4::from_rotation_y(degrees.to_radians());
                    }
                }
            }
        }
        at
    }
}

/// Keyed motion read from a path file, bound to the objects of one scene.
#[derive(Clone, Debug, PartialEq)]
pub struct MotionPath {
    /// Camera keys: `(time, (position, target))`, times ascending.
    camera: Vec<(f32, (Vec3, Vec3))>,
    /// One track per keyed object.
    objects: Vec<ObjectTrack>,
}

#[derive(Clone, Debug, PartialEq)]
struct ObjectTrack {
    /// The object's index in the scene.
    object: usize,
    /// `(time, (translation, rotation_y_degrees))`, times ascending.
    keys: Vec<(f32, (Vec3, f32))>,
}

impl MotionPath {
    /// Reads the path file at `path` for `scene`. The error names the file, line,
    /// column and key of what is wrong: a time outside 0 to 1 or out of order, a value
    /// that is not finite, or an object the scene does not have.
    pub fn load(path: &FsPath, scene: &Scene) -> Result<Self, SceneError> {
        let text = std::fs::read_to_string(path).map_err(|source| SceneError::Read {
            path: path.to_owned(),
            source,
        })?;
        Self::from_toml_str(&text, &path.display().to_string(), scene)
    }

    /// [`MotionPath::load`] from the text of a path file; `source_name` names it in
    /// errors.
    pub fn from_toml_str(text: &str, source_name: &str, scene: &Scene) -> Result<Self, SceneError> {
        let file: PathFile = toml::from_str(text).map_err(|e| SceneError::Syntax {
            at: Location::at(source_name, text, e.span().map_or(0, |s| s.start)),
            message: e.message().to_owned(),
        })?;
        let value_error =
            |span: std::ops::Range<usize>, key: String, message: &str| SceneError::Value {
                at: Location::at(source_name, text, span.start),
                key,
                message: message.to_owned(),
            };
        let check_time = |time: &Spanned<f32>, key: String, previous: Option<f32>| {
            let t = *time.get_ref();
            if !(0.0..=1.0).contains(&t) {
                return Err(value_error(
                    time.span(),
                    key,
                    "must be from 0 to 1 (the whole animation)",
                ));
            }
            if previous.is_some_and(|p| t <= p) {
                return Err(value_error(
                    time.span(),
                    key,
                    "must be later than the key before it",
                ));
            }
            Ok(t)
        };
        let finite = |v: &Spanned<[f32; 3]>, key: String| {
            let v3 = Vec3::from_array(*v.get_ref());
            if v3.is_finite() {
                Ok(v3)
            } else {
                Err(value_error(v.span(), key, "must be finite"))
            }
        };
        let mut camera = Vec::new();
        for (i, key) in file.camera.iter().enumerate() {
            let time = check_time(
                &key.time,
                format!("camera[{i}].time"),
                camera.last().map(|k: &(f32, _)| k.0),
            )?;
            let position = finite(&key.position, format!("camera[{i}].position"))?;
            let target = finite(&key.target, format!("camera[{i}].target"))?;
            if position == target {
                return Err(value_error(
                    key.target.span(),
                    format!("camera[{i}].target"),
                    "must differ from the position",
                ));
            }
            camera.push((time, (position, target)));
        }
        let mut objects: Vec<ObjectTrack> = Vec::new();
        for (i, key) in file.object.iter().enumerate() {
            let name = key.name.get_ref();
            let object = scene
                .objects
                .iter()
                .position(|o| o.name == *name)
                .ok_or_else(|| {
                    let names: Vec<&str> = scene.objects.iter().map(|o| o.name.as_str()).collect();
                    value_error(
                        key.name.span(),
                        format!("object[{i}].name"),
                        &format!("names no object of the scene; it has: {}", names.join(", ")),
                    )
                })?;
            let track = match objects.iter().position(|t| t.object == object) {
                Some(t) => &mut objects[t],
                None => {
                    objects.push(ObjectTrack {
                        object,
                        keys: Vec::new(),
                    });
                    objects.last_mut().expect("just pushed")
                }
            };
            let time = check_time(
                &key.time,
                format!("object[{i}].time"),
                track.keys.last().map(|k| k.0),
            )?;
            let translation = match &key.translation {
                Some(t) => finite(t, format!("object[{i}].translation"))?,
                None => Vec3::ZERO,
            };
            let degrees = match &key.rotation_y_degrees {
                Some(d) if !d.get_ref().is_finite() => {
                    return Err(value_error(
                        d.span(),
                        format!("object[{i}].rotation_y_degrees"),
                        "must be finite",
                    ))
                }
                Some(d) => *d.get_ref(),
                None => 0.0,
            };
            track.keys.push((time, (translation, degrees)));
        }
        Ok(MotionPath { camera, objects })
    }
}

/// Values that keys interpolate.
trait Lerp: Copy {
    fn lerp(self, other: Self, t: f32) -> Self;
}

impl Lerp for f32 {
    fn lerp(self, other: f32, t: f32) -> f32 {
        self + (other - self) * t
    }
}

impl Lerp for Vec3 {
    fn lerp(self, other: Vec3, t: f32) -> Vec3 {
        Vec3::lerp(self, other, t)
    }
}

impl<A: Lerp, B: Lerp> Lerp for (A, B) {
    fn lerp(self, other: Self, t: f32) -> Self {
        (self.0.lerp(other.0, t), self.1.lerp(other.1, t))
    }
}

/// The keyed value at `time`, or `None` without keys.
fn sample<V: Lerp>(keys: &[(f32, V)], time: f32) -> Option<V> {
    let after = keys.iter().position(|&(t, _)| t > time);
    Some(match after {
        None => keys.last()?.1,
        Some(0) => keys[0].1,
        Some(i) => {
            let (t0, v0) = keys[i - 1];
            let (t1, v1) = keys[i];
            v0.lerp(v1, (time - t0) / (t1 - t0))
        }
    })
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PathFile {
    #[serde(default)]
    camera: Vec<CameraKeyFile>,
    #[serde(default)]
    object: Vec<ObjectKeyFile>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraKeyFile {
    time: Spanned<f32>,
    position: Spanned<[f32; 3]>,
    target: Spanned<[f32; 3]>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ObjectKeyFile {
    name: Spanned<String>,
    time: Spanned<f32>,
    translation: Option<Spanned<[f32; 3]>>,
    rotation_y_degrees: Option<Spanned<f32>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    fn path(text: &str) -> Result<MotionPath, SceneError> {
        MotionPath::from_toml_str(text, "path.toml", &Scene::default_scene())
    }

    #[test]
    fn a_whole_orbit_comes_back_and_keeps_the_distance() {
        let scene = Scene::default_scene();
        let orbit = Motion::Orbit { degrees: 360.0 };
        let distance = |s: &Scene| (s.camera.position - s.camera.target).length();
        let first = orbit.scene_at(&scene, 0, 8);
        assert_eq!(first.camera.position, scene.camera.position);
        let quarter = orbit.scene_at(&scene, 2, 8);
        assert!((distance(&quarter) - distance(&scene)).abs() < 1e-4);
        assert!((quarter.camera.position - scene.camera.position).length() > 0.1);
        let around = Motion::Orbit { degrees: 360.0 }.scene_at(&scene, 8, 8);
        assert!((around.camera.position - scene.camera.position).length() < 1e-4);
    }

    #[test]
    fn keys_interpolate_linearly_and_hold_outside() {
        let scene = Scene::default_scene();
        let name = &scene.objects[0].name;
        let text = format!(
            "[[object]]\nname = \"{name}\"\ntime = 0.25\ntranslation = [0, 0, 0]\n\
             [[object]]\nname = \"{name}\"\ntime = 0.75\ntranslation = [2, 0, 0]\n"
        );
        let motion = Motion::Path(path(&text).unwrap());
        let x = |frame| {
            let at = motion.scene_at(&scene, frame, 5);
            (at.objects[0].transform.w_axis.x - scene.objects[0].transform.w_axis.x).abs()
        };
        // Frames 0..4 at times 0, 0.25, 0.5, 0.75, 1.
        assert_eq!(x(0), 0.0);
        assert!((x(2) - 1.0).abs() < 1e-5);
        assert!((x(4) - 2.0).abs() < 1e-5);
        // The camera is not keyed, so it stays.
        assert_eq!(motion.scene_at(&scene, 3, 5).camera, scene.camera);
    }

    #[test]
    fn bad_path_files_name_the_place_and_the_key() {
        let err = path("[[object]]\nname = \"nobody\"\ntime = 0.0\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.starts_with("path.toml:2:") && err.contains("object[0].name"),
            "{err}"
        );
        let err = path("[[camera]]\ntime = 1.5\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\n")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("camera[0].time") && err.contains("0 to 1"),
            "{err}"
        );
        let err = path(
            "[[camera]]\ntime = 0.5\nposition = [0, 0, 5]\ntarget = [0, 0, 0]\n\
             [[camera]]\ntime = 0.5\nposition = [0, 0, 6]\ntarget = [0, 0, 0]\n",
        )
        .unwrap_err()
        .to_string();
        assert!(
            err.contains("camera[1].time") && err.contains("later"),
            "{err}"
        );
        let err = path("[[camera]]\ntime = 0\nposition = [0, 0, 5]\ntarget = [0, 0, 5]\n")
            .unwrap_err()
            .to_string();
        assert!(err.contains("camera[0].target"), "{err}");
        let err = path("speed = 3\n").unwrap_err().to_string();
        assert!(
            err.starts_with("path.toml:1:") && err.contains("speed"),
            "{err}"
        );
    }
}
