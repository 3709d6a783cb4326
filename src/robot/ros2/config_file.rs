//! The robot configuration file (`pile run --robot ros2 --robot-config FILE`, and
//! `pile serve-sim --robot-config FILE`): a TOML file that starts from a preset and overrides
//! any [`Ros2Config`] field. Unknown keys and impossible values are errors naming the file.
//!
//! ```toml
//! preset = "serve-sim"            # or "pr2" (the default)
//! color_topic = "/camera/color/image_raw"
//! capture_service = ""            # "" = none (a streaming camera)
//! [timeouts]                      # seconds
//! connect = 20
//! [workspace]                     # table frame, metres
//! x = [-0.3, 0.3]
//! ```

use std::path::Path;
use std::time::Duration;

use nalgebra::{Isometry3, Quaternion, Translation3, UnitQuaternion};
use serde::Deserialize;

use super::{Ros2Config, Ros2Error, SensorQos};
use crate::robot::Workspace;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct File {
    preset: Option<Preset>,
    domain_id: Option<u16>,
    node_name: Option<String>,
    color_topic: Option<String>,
    depth_topic: Option<String>,
    camera_info_topic: Option<String>,
    camera_pose_topic: Option<String>,
    push_action: Option<String>,
    grasp_action: Option<String>,
    capture_service: Option<String>,
    sensor_qos: Option<Qos>,
    max_opening: Option<f64>,
    timeouts: Option<Timeouts>,
    workspace: Option<WorkspaceFile>,
    camera_pose: Option<PoseFile>,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "kebab-case")]
enum Preset {
    Pr2,
    ServeSim,
}

#[derive(Deserialize, Clone, Copy)]
#[serde(rename_all = "snake_case")]
enum Qos {
    SensorData,
    Latched,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct Timeouts {
    connect: Option<f64>,
    image: Option<f64>,
    max_image_age: Option<f64>,
    pair_tolerance: Option<f64>,
    push: Option<f64>,
    grasp: Option<f64>,
    cancel: Option<f64>,
    accept: Option<f64>,
    feedback: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WorkspaceFile {
    #[serde(default, deserialize_with = "opt_exactly")]
    x: Option<[f64; 2]>,
    #[serde(default, deserialize_with = "opt_exactly")]
    y: Option<[f64; 2]>,
    z_max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PoseFile {
    /// The camera optical frame's origin in the table frame, metres.
    #[serde(deserialize_with = "exactly")]
    translation: [f64; 3],
    /// Its orientation, as ROS writes quaternions: x, y, z, w.
    #[serde(deserialize_with = "exactly")]
    rotation_xyzw: [f64; 4],
}

/// An array of exactly `N` numbers (serde's fixed arrays let toml drop extra values).
fn exactly<'de, D: serde::Deserializer<'de>, const N: usize>(d: D) -> Result<[f64; N], D::Error> {
    let v = Vec::<f64>::deserialize(d)?;
    <[f64; N]>::try_from(v.as_slice()).map_err(|_| {
        serde::de::Error::invalid_length(v.len(), &format!("exactly {N} numbers").as_str())
    })
}

fn opt_exactly<'de, D: serde::Deserializer<'de>, const N: usize>(
    d: D,
) -> Result<Option<[f64; N]>, D::Error> {
    exactly(d).map(Some)
}

impl Ros2Config {
    /// Reads a robot configuration file; see the module documentation of the format.
    pub fn load(path: &Path) -> Result<Ros2Config, Ros2Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Ros2Error::Config {
            file: path.display().to_string(),
            message: format!("cannot read it: {e}"),
        })?;
        Ros2Config::from_toml(&text, &path.display().to_string())
    }

    /// Parses a robot configuration; `file` names it in errors.
    pub fn from_toml(text: &str, file: &str) -> Result<Ros2Config, Ros2Error> {
        let err = |message: String| Ros2Error::Config {
            file: file.to_string(),
            message,
        };
        let f: File = toml::from_str(text).map_err(|e| err(e.to_string().trim().to_string()))?;
        let mut c = match f.preset.unwrap_or(Preset::Pr2) {
            Preset::Pr2 => Ros2Config::pr2(),
            Preset::ServeSim => Ros2Config::serve_sim(),
        };
        if let Some(d) = f.domain_id {
            if d > 232 {
                return Err(err(format!("domain_id {d} is not a ROS domain (0 to 232)")));
            }
            c.domain_id = Some(d);
        }
        let names = [
            (f.node_name, &mut c.node_name, "node_name"),
            (f.color_topic, &mut c.color_topic, "color_topic"),
            (f.depth_topic, &mut c.depth_topic, "depth_topic"),
            (
                f.camera_info_topic,
                &mut c.camera_info_topic,
                "camera_info_topic",
            ),
            (f.push_action, &mut c.push_action, "push_action"),
            (f.grasp_action, &mut c.grasp_action, "grasp_action"),
        ];
        for (value, field, key) in names {
            if let Some(v) = value {
                if v.trim().is_empty() {
                    return Err(err(format!("{key} must not be empty")));
                }
                *field = v;
            }
        }
        // An empty string switches the optional ones off.
        let optional = |v: String| (!v.trim().is_empty()).then_some(v);
        if let Some(v) = f.camera_pose_topic {
            c.camera_pose_topic = optional(v);
        }
        if let Some(v) = f.capture_service {
            c.capture_service = optional(v);
        }
        if let Some(q) = f.sensor_qos {
            c.sensor_qos = match q {
                Qos::SensorData => SensorQos::SensorData,
                Qos::Latched => SensorQos::Latched,
            };
        }
        if let Some(m) = f.max_opening {
            if !(m.is_finite() && m > 0.0 && m <= 0.5) {
                return Err(err(format!("max_opening {m} m is not a gripper opening")));
            }
            c.max_opening = m;
        }
        if let Some(t) = f.timeouts {
            let fields = [
                (t.connect, &mut c.connect_timeout, "connect"),
                (t.image, &mut c.image_timeout, "image"),
                (t.max_image_age, &mut c.max_image_age, "max_image_age"),
                (t.pair_tolerance, &mut c.pair_tolerance, "pair_tolerance"),
                (t.push, &mut c.push_timeout, "push"),
                (t.grasp, &mut c.grasp_timeout, "grasp"),
                (t.cancel, &mut c.cancel_timeout, "cancel"),
                (t.accept, &mut c.accept_timeout, "accept"),
                (t.feedback, &mut c.feedback_timeout, "feedback"),
            ];
            for (value, field, key) in fields {
                if let Some(s) = value {
                    *field = Duration::try_from_secs_f64(s)
                        .ok()
                        .filter(|d| !d.is_zero() && s <= 86_400.0)
                        .ok_or_else(|| {
                            err(format!(
                                "timeouts.{key} = {s}: give seconds, more than 0 and at most a day"
                            ))
                        })?;
                }
            }
        }
        if let Some(w) = f.workspace {
            let d = c.workspace;
            let [x_min, x_max] = w.x.unwrap_or([d.x_min, d.x_max]);
            let [y_min, y_max] = w.y.unwrap_or([d.y_min, d.y_max]);
            let z_max = w.z_max.unwrap_or(d.z_max);
            let ordered = |a: f64, b: f64| a.is_finite() && b.is_finite() && a < b;
            if !ordered(x_min, x_max) || !ordered(y_min, y_max) || !ordered(0.0, z_max) {
                return Err(err(
                    "workspace: x and y must be [min, max] with min < max, and z_max above 0"
                        .into(),
                ));
            }
            c.workspace = Workspace {
                x_min,
                x_max,
                y_min,
                y_max,
                z_max,
            };
        }
        if let Some(p) = f.camera_pose {
            let [x, y, z] = p.translation;
            let [qx, qy, qz, qw] = p.rotation_xyzw;
            let q = Quaternion::new(qw, qx, qy, qz);
            let n = q.norm();
            if !(p.translation.iter().all(|v| v.is_finite()) && n.is_finite() && n > 1e-6) {
                return Err(err(
                    "camera_pose: translation must be finite and rotation_xyzw a non-zero quaternion"
                        .into(),
                ));
            }
            c.camera_pose = Some(Isometry3::from_parts(
                Translation3::new(x, y, z),
                UnitQuaternion::from_quaternion(q),
            ));
        }
        Ok(c)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_empty_file_is_the_pr2() {
        let c = Ros2Config::from_toml("", "x.toml").unwrap();
        assert_eq!(c.color_topic, Ros2Config::pr2().color_topic);
        assert_eq!(c.capture_service, None);
    }

    #[test]
    fn fields_override_the_preset() {
        let c = Ros2Config::from_toml(
            "preset = \"serve-sim\"\ncamera_pose_topic = \"\"\ndomain_id = 5\n\
             [timeouts]\nconnect = 2.5\n[workspace]\nx = [-0.2, 0.25]\n\
             [camera_pose]\ntranslation = [0, 0, 1]\nrotation_xyzw = [1, 0, 0, 0]\n",
            "x.toml",
        )
        .unwrap();
        assert_eq!(
            c.capture_service.as_deref(),
            Some(super::super::CAPTURE_SERVICE)
        );
        assert_eq!(c.camera_pose_topic, None);
        assert_eq!(c.domain_id, Some(5));
        assert_eq!(c.connect_timeout, Duration::from_millis(2500));
        assert_eq!((c.workspace.x_min, c.workspace.x_max), (-0.2, 0.25));
        assert_eq!(c.workspace.y_max, Workspace::DEFAULT.y_max);
        let pose = c.camera_pose.unwrap();
        assert!((pose.translation.z - 1.0).abs() < 1e-12);
    }

    #[test]
    fn the_shipped_files_are_the_presets() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("ros2");
        for (file, preset) in [
            ("pr2.toml", Ros2Config::pr2()),
            ("serve-sim.toml", Ros2Config::serve_sim()),
        ] {
            let c = Ros2Config::load(&dir.join(file)).unwrap();
            assert_eq!(format!("{c:?}"), format!("{preset:?}"), "{file}");
        }
        let e = Ros2Config::load(&dir.join("absent.toml")).unwrap_err();
        assert!(e.to_string().contains("absent.toml: cannot read it"), "{e}");
    }

    #[test]
    fn mistakes_name_the_file_and_the_key() {
        for (text, needle) in [
            ("colour_topic = \"/a\"", "colour_topic"),
            ("preset = \"pr3\"", "pr3"),
            ("[timeouts]\npush = -1", "timeouts.push"),
            ("[workspace]\nx = [0.3, -0.3]", "workspace"),
            ("domain_id = 300", "domain_id"),
            ("sensor_qos = \"fast\"", "fast"),
            (
                "[camera_pose]\ntranslation = [0, 0, 1]\nrotation_xyzw = [0, 0, 0, 0]",
                "camera_pose",
            ),
        ] {
            let e = Ros2Config::from_toml(text, "robot.toml")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("robot.toml: "), "{e}");
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
