//! [`Ros2Robot`]: the [`Robot`] trait over ROS 2. Frames come in on topics; pushes and grasps
//! go out as `pile_msgs` action goals, each bounded by a timeout.

use std::time::Instant;

use ros2_client::action::ActionClient;
use ros2_client::{ActionTypeName, Client, ServiceMapping, ServiceTypeName};

use super::calls::{GoalLimits, call, check_success, run_goal};
use super::frames::{FrameTopics, Latest, Wanted, now_seconds};
use super::msgs::{
    CameraInfo, CaptureRequest, CaptureResponse, GraspGoal, GraspResult, Image, Point, PoseStamped,
    Progress, PushGoal, PushResult,
};
use super::node::{SpunNode, action_client_qos, msg_type, name, service_qos};
use super::{Ros2Config, Ros2Error, SensorQos};
use crate::observation::Observation;
use crate::robot::{
    GraspCommand, GraspReport, PushCommand, PushReport, Robot, RobotError, Workspace,
};

/// A robot driven over ROS 2 (a PR2, any arm with an RGB-D camera, or `pile serve-sim`).
///
/// The first failure (timeout, lost connection, rejected or failed goal, stale image) ends
/// the episode: it is returned, kept in [`Ros2Robot::failure`], and every later call returns
/// [`Ros2Error::AfterFailure`] without sending anything. A command refused by the local
/// workspace guard is not a failure: nothing was sent.
pub struct Ros2Robot {
    config: Ros2Config,
    topics: FrameTopics,
    latest: Latest,
    push: ActionClient<PushGoal, PushResult, Progress>,
    grasp: ActionClient<GraspGoal, GraspResult, Progress>,
    capture: Option<Client<CaptureRequest, CaptureResponse>>,
    failure: Option<String>,
    started: Instant,
    robot_clock: f64,
    grasps: u32,
    captures: u32,
    last_motion_end: f64,
    // Dropped last: the endpoints above belong to its participant.
    node: SpunNode,
}

impl Ros2Robot {
    /// Creates the node, its subscriptions and action clients. Does not wait for the robot:
    /// each call waits up to `connect_timeout` for its server.
    pub fn connect(config: Ros2Config) -> Result<Ros2Robot, Ros2Error> {
        let mut sn = SpunNode::new(config.domain(), &config.node_name)?;
        let node = &mut sn.node;
        let qos = match config.sensor_qos {
            SensorQos::Latched => super::node::latched(),
            SensorQos::SensorData => ros2_client::QosProfile::subscription_default(),
        };
        let sub = |topic: &str, ty: &str, pkg: &str| {
            let t = node
                .create_topic(&name(topic)?, msg_type(pkg, ty), &qos)
                .map_err(Ros2Error::setup)?;
            Ok::<_, Ros2Error>(t)
        };
        let (ct, dt, it) = (
            sub(&config.color_topic, "Image", "sensor_msgs")?,
            sub(&config.depth_topic, "Image", "sensor_msgs")?,
            sub(&config.camera_info_topic, "CameraInfo", "sensor_msgs")?,
        );
        let pt = match &config.camera_pose_topic {
            Some(p) => Some(sub(p, "PoseStamped", "geometry_msgs")?),
            None => None,
        };
        let topics = FrameTopics {
            color: node
                .create_subscription::<Image>(&ct, None)
                .map_err(Ros2Error::setup)?,
            depth: node
                .create_subscription::<Image>(&dt, None)
                .map_err(Ros2Error::setup)?,
            info: node
                .create_subscription::<CameraInfo>(&it, None)
                .map_err(Ros2Error::setup)?,
            pose: match pt {
                Some(t) => Some(
                    node.create_subscription::<PoseStamped>(&t, Some(super::node::latched()))
                        .map_err(Ros2Error::setup)?,
                ),
                None => None,
            },
        };
        let push = node
            .create_action_client(
                ServiceMapping::Enhanced,
                &name(&config.push_action)?,
                &ActionTypeName::new("pile_msgs", "Push"),
                action_client_qos(),
            )
            .map_err(Ros2Error::setup)?;
        let grasp = node
            .create_action_client(
                ServiceMapping::Enhanced,
                &name(&config.grasp_action)?,
                &ActionTypeName::new("pile_msgs", "GraspAndPlace"),
                action_client_qos(),
            )
            .map_err(Ros2Error::setup)?;
        let capture = match &config.capture_service {
            Some(s) => {
                let (rq, rs) = service_qos();
                Some(
                    node.create_client(
                        ServiceMapping::Enhanced,
                        &name(s)?,
                        &ServiceTypeName::new("pile_msgs", "Capture"),
                        rq,
                        rs,
                    )
                    .map_err(Ros2Error::setup)?,
                )
            }
            None => None,
        };
        Ok(Ros2Robot {
            config,
            topics,
            latest: Latest::default(),
            push,
            grasp,
            capture,
            failure: None,
            started: Instant::now(),
            robot_clock: 0.0,
            grasps: 0,
            captures: 0,
            last_motion_end: f64::NEG_INFINITY,
            node: sn,
        })
    }

    /// The options in force.
    pub fn config(&self) -> &Ros2Config {
        &self.config
    }

    /// The failure that ended the episode, if any.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    /// [`Robot::observe`] with the typed error.
    pub fn try_observe(&mut self) -> Result<Observation, Ros2Error> {
        self.alive()?;
        let r = self.observe_inner();
        self.record(r)
    }

    /// [`Robot::push`] with the typed error.
    pub fn try_push(&mut self, command: &PushCommand) -> Result<PushReport, Ros2Error> {
        self.alive()?;
        command.validate(&self.config.workspace)?;
        let d = command.direction.normalize();
        let goal = PushGoal {
            start: Point {
                x: command.start.x,
                y: command.start.y,
                z: 0.0,
            },
            direction: Point {
                x: d.x,
                y: d.y,
                z: 0.0,
            },
            length: command.length,
            height: command.height,
        };
        let (node, cfg) = (&self.node, &self.config);
        let r = smol::block_on(run_goal(
            node,
            &self.push,
            goal,
            ("push", &cfg.push_action),
            GoalLimits {
                connect: cfg.connect_timeout,
                timeout: cfg.push_timeout,
                accept: cfg.accept_timeout,
                feedback: cfg.feedback_timeout,
                cancel: cfg.cancel_timeout,
            },
        ))
        .and_then(|r| {
            check_success("push", r.success, &r.message)?;
            Ok(PushReport {
                contact: r.contact,
                duration: r.duration,
            })
        });
        if let Ok(p) = &r {
            self.robot_clock += p.duration;
        }
        self.last_motion_end = now_seconds();
        self.record(r)
    }

    /// [`Robot::grasp_and_place`] with the typed error.
    pub fn try_grasp(&mut self, command: &GraspCommand) -> Result<GraspReport, Ros2Error> {
        self.alive()?;
        command.validate(&self.config.workspace, self.config.max_opening)?;
        let c = command.center;
        let goal = GraspGoal {
            center: Point {
                x: c.x,
                y: c.y,
                z: c.z,
            },
            yaw: command.yaw,
            opening: command.opening,
            place_slot: self.grasps as i32,
        };
        self.grasps += 1;
        let (node, cfg) = (&self.node, &self.config);
        let r = smol::block_on(run_goal(
            node,
            &self.grasp,
            goal,
            ("grasp_and_place", &cfg.grasp_action),
            GoalLimits {
                connect: cfg.connect_timeout,
                timeout: cfg.grasp_timeout,
                accept: cfg.accept_timeout,
                feedback: cfg.feedback_timeout,
                cancel: cfg.cancel_timeout,
            },
        ))
        .and_then(|r| {
            check_success("grasp_and_place", r.success, &r.message)?;
            Ok(GraspReport {
                fingers_closed_fully: r.fingers_closed_fully,
                final_opening: r.final_opening,
                placed_at: nalgebra::Point2::new(r.placed_at.x, r.placed_at.y),
                duration: r.duration,
            })
        });
        if let Ok(g) = &r {
            self.robot_clock += g.duration;
        }
        self.last_motion_end = now_seconds();
        self.record(r)
    }

    fn observe_inner(&mut self) -> Result<Observation, Ros2Error> {
        let cfg = &self.config;
        let wanted = match &self.capture {
            Some(client) => {
                self.captures += 1;
                let service = cfg.capture_service.as_deref().unwrap_or_default();
                let stamp = smol::block_on(call(
                    &self.node,
                    client,
                    CaptureRequest { seq: self.captures },
                    service,
                    cfg.connect_timeout,
                    cfg.image_timeout,
                ))?
                .stamp;
                Wanted::Stamp(stamp)
            }
            None => Wanted::Fresh {
                max_age: cfg.max_image_age.as_secs_f64(),
                not_before: self.last_motion_end,
                pair_tolerance: cfg.pair_tolerance.as_secs_f64(),
            },
        };
        let mut obs = smol::block_on(self.topics.collect(
            &mut self.latest,
            wanted,
            cfg.image_timeout,
        ))?;
        if let Some(p) = cfg.camera_pose {
            obs.camera_pose = Some(p);
        }
        if self.capture.is_some() {
            // An on-demand camera stamps frames with the robot's own clock.
            self.robot_clock = obs.stamp;
        }
        Ok(obs)
    }

    fn alive(&self) -> Result<(), Ros2Error> {
        match &self.failure {
            Some(f) => Err(Ros2Error::AfterFailure(f.clone())),
            None => Ok(()),
        }
    }

    /// Remembers the first failure; local refusals ([`Ros2Error::Robot`]) are not failures.
    fn record<T>(&mut self, r: Result<T, Ros2Error>) -> Result<T, Ros2Error> {
        if let Err(e) = &r
            && !matches!(e, Ros2Error::Robot(_))
            && self.failure.is_none()
        {
            self.failure = Some(e.to_string());
        }
        r
    }
}

impl Robot for Ros2Robot {
    fn observe(&mut self) -> Result<Observation, RobotError> {
        self.try_observe().map_err(into_robot_error)
    }

    fn push(&mut self, command: &PushCommand) -> Result<PushReport, RobotError> {
        self.try_push(command).map_err(into_robot_error)
    }

    fn grasp_and_place(&mut self, command: &GraspCommand) -> Result<GraspReport, RobotError> {
        self.try_grasp(command).map_err(into_robot_error)
    }

    fn workspace(&self) -> Workspace {
        self.config.workspace
    }

    fn max_opening(&self) -> f64 {
        self.config.max_opening
    }

    /// With a capture service, the robot's clock: the stamp of the last frame plus the
    /// durations of the motions since (for `serve-sim`, the simulated robot time). Otherwise
    /// wall time since [`Ros2Robot::connect`].
    fn elapsed(&self) -> f64 {
        if self.capture.is_some() {
            self.robot_clock
        } else {
            self.started.elapsed().as_secs_f64()
        }
    }
}

/// Local refusals keep their [`RobotError`]; everything else becomes [`RobotError::Backend`].
fn into_robot_error(e: Ros2Error) -> RobotError {
    match e {
        Ros2Error::Robot(r) => r,
        other => RobotError::Backend(other.to_string()),
    }
}
