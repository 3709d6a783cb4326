//! A simulated episode's trace read back for replay on the simulator: its events, the
//! scene and seed of its start event, and the robot commands of its pushes and grasps.
//! The same scene and seed give the same pile and, command for command, the same physics.
//! Shared by the `replay_truth`, `comoving` and `causes` examples, each of which uses a part.
#![allow(dead_code)]
use std::path::{Path, PathBuf};

use nalgebra::{Point2, Point3, Vector2};
use pile::robot::sim::SimRobot;
use pile::robot::{GraspCommand, PushCommand};
use serde_json::Value;

/// One action of the trace that moves items.
pub enum Move {
    Push(PushCommand),
    Grasp(GraspCommand),
}

/// A trace's events, with the scene name and seed of its start event.
pub struct Trace {
    /// The file, for messages.
    pub path: String,
    /// Every event, line `i + 1` of the file.
    pub events: Vec<Value>,
    /// The scene's name (`scenes/NAME.toml` by default).
    pub scene: String,
    /// The episode's seed.
    pub seed: u64,
}

impl Trace {
    /// Reads a `pile run --trace` or `pile eval` trace: JSON lines, the first the start event.
    pub fn read(path: &str) -> Result<Trace, String> {
        let text =
            std::fs::read_to_string(path).map_err(|e| format!("cannot read trace {path}: {e}"))?;
        let events: Vec<Value> = text
            .lines()
            .enumerate()
            .map(|(i, l)| {
                serde_json::from_str(l)
                    .map_err(|e| format!("{path}:{}: not a trace event: {e}", i + 1))
            })
            .collect::<Result<_, _>>()?;
        let start = events
            .first()
            .filter(|e| e["event"] == "start")
            .ok_or_else(|| format!("{path}: the first line is not the trace's start event"))?;
        let (Some(scene), Some(seed)) = (start["scene"].as_str(), start["seed"].as_u64()) else {
            return Err(format!("{path}:1: the start event names no scene or seed"));
        };
        Ok(Trace {
            path: path.to_string(),
            scene: scene.to_string(),
            seed,
            events,
        })
    }

    /// The simulated robot on `scene` (default `scenes/NAME.toml`) with the trace's seed, and
    /// the scene file it read.
    pub fn robot(&self, scene: Option<&Path>) -> Result<(SimRobot, PathBuf), String> {
        let scene = scene.map_or_else(
            || PathBuf::from(format!("scenes/{}.toml", self.scene)),
            Path::to_path_buf,
        );
        let robot = SimRobot::from_file(&scene, Some(self.seed))
            .map_err(|e| format!("{}: scene {}: {e}", self.path, scene.display()))?;
        Ok((robot, scene))
    }

    /// The push or grasp that event `i` commands, if it is one (a `skip` act is a push the
    /// planner had none for, and moves nothing).
    pub fn move_at(&self, i: usize) -> Result<Option<Move>, String> {
        let e = &self.events[i];
        if e["event"] != "act" {
            return Ok(None);
        }
        let num = |v: &Value, key: &str| {
            v.as_f64().ok_or_else(|| {
                format!(
                    "{}:{}: `{key}` is missing or not a number",
                    self.path,
                    i + 1
                )
            })
        };
        Ok(if e["action"] == "push" {
            let d = num(&e["direction_deg"], "direction_deg")?.to_radians();
            Some(Move::Push(PushCommand {
                start: Point2::new(num(&e["start"][0], "start")?, num(&e["start"][1], "start")?),
                direction: Vector2::new(d.cos(), d.sin()),
                length: num(&e["length"], "length")?,
                height: num(&e["height"], "height")?,
            }))
        } else if e["action"] == "grasp" {
            Some(Move::Grasp(GraspCommand {
                center: Point3::new(
                    num(&e["center"][0], "center")?,
                    num(&e["center"][1], "center")?,
                    num(&e["height"], "height")?,
                ),
                yaw: num(&e["yaw_deg"], "yaw_deg")?.to_radians(),
                opening: num(&e["opening"], "opening")?,
            }))
        } else {
            None
        })
    }

    /// The ground truth of the grasp event after event `i` (its `truth`), if there is one.
    pub fn grasp_truth_after(&self, i: usize) -> Option<&Value> {
        self.events[i + 1..]
            .iter()
            .find(|e| e["event"] == "grasp")
            .map(|e| &e["truth"])
    }

    /// Event `i`'s place in the file, for messages.
    pub fn at(&self, i: usize) -> String {
        format!("{}:{}", self.path, i + 1)
    }
}

/// The item ids of a truth's list `key` (`target_items`, `grasped_items`).
pub fn item_ids(truth: &Value, key: &str) -> Vec<u64> {
    truth[key]
        .as_array()
        .map(|a| a.iter().filter_map(Value::as_u64).collect())
        .unwrap_or_default()
}
