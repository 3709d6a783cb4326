//! `pile serve-sim`: the simulator served as a ROS 2 robot. It publishes each frame on the
//! colour, depth, camera info and camera pose topics when the capture service is called, and
//! executes Push and GraspAndPlace goals on a [`SimRobot`].

use std::path::Path;
use std::time::{Duration, Instant};

use nalgebra::{Point2, Point3, Vector2};
use ros2_client::action::{AsyncActionServer, GoalEndStatus};
use ros2_client::{ActionTypeName, Publisher, Server, ServiceMapping, ServiceTypeName};
use smol::future::FutureExt;

use super::image::{camera_info, depth_image, pose, rgb_image};
use super::msgs::{
    CameraInfo, CaptureRequest, CaptureResponse, GraspGoal, GraspResult, Header, Image, Point,
    PoseStamped, Progress, PushGoal, PushResult, Time,
};
use super::node::{SpunNode, action_server_qos, latched, msg_type, name, service_qos, within};
use super::{Ros2Config, Ros2Error};
use crate::robot::sim::SimRobot;
use crate::robot::{GraspCommand, PushCommand, Robot};

/// When `serve-sim` stops and what it serves under.
#[derive(Debug, Clone)]
pub struct ServeOptions {
    /// Topic, action and service names (and the domain id) to serve; see
    /// [`Ros2Config::serve_sim`].
    pub names: Ros2Config,
    /// Stop after this many handled requests (captures + goals); `None` = no limit.
    pub max_requests: Option<u64>,
    /// Stop after this much wall time; `None` = until interrupted.
    pub max_duration: Option<Duration>,
}

impl Default for ServeOptions {
    fn default() -> Self {
        ServeOptions {
            names: Ros2Config::serve_sim(),
            max_requests: None,
            max_duration: None,
        }
    }
}

/// The optical frame id the served images carry, and the table frame of the pose.
pub const CAMERA_FRAME: &str = "head_mount_kinect_rgb_optical_frame";
/// Frame id of the table frame.
pub const TABLE_FRAME: &str = "table";

/// Why [`SimServer::run`] stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ServeStop {
    /// It handled `max_requests` requests.
    MaxRequests,
    /// `max_duration` passed.
    MaxDuration,
}

/// What [`SimServer::run`] did.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ServeReport {
    /// Requests handled: captures and goals (rejected ones included).
    pub requests: u64,
    /// Why it stopped.
    pub stopped: ServeStop,
}

/// The simulator as a ROS 2 robot: its node, publishers, capture service and action servers,
/// created by [`SimServer::new`] and served by [`SimServer::run`].
pub struct SimServer {
    sim: SimRobot,
    options: ServeOptions,
    color: Publisher<Image>,
    depth: Publisher<Image>,
    info: Publisher<CameraInfo>,
    pose: Option<Publisher<PoseStamped>>,
    capture: Server<CaptureRequest, CaptureResponse>,
    push: AsyncActionServer<PushGoal, PushResult, Progress>,
    grasp: AsyncActionServer<GraspGoal, GraspResult, Progress>,
    // Dropped last: the endpoints above belong to its participant.
    sn: SpunNode,
}

/// Serves `scene` with `seed` as a ROS 2 robot until a limit of `options` (or forever).
///
/// Goals outside the scene's workspace are rejected; a goal the simulator fails is aborted.
pub fn serve_sim(
    scene: &Path,
    seed: u64,
    options: &ServeOptions,
) -> Result<ServeReport, Ros2Error> {
    let sim = SimRobot::from_file(scene, Some(seed))?;
    SimServer::new(sim, options.clone())?.run()
}

impl SimServer {
    /// Creates the node and every endpoint for `sim`; nothing is served until [`SimServer::run`].
    pub fn new(sim: SimRobot, options: ServeOptions) -> Result<SimServer, Ros2Error> {
        let cfg = &options.names;
        let mut sn = SpunNode::new(cfg.domain(), "pile_serve_sim")?;
        let node = &mut sn.node;
        let qos = latched().reliability(ros2_client::qos::Reliability::Reliable {
            when_full: ros2_client::qos::WhenFull::Wait(Duration::from_secs(5)),
        });
        macro_rules! publisher {
            ($topic:expr, $pkg:expr, $ty:expr, $t:ty) => {{
                let topic = node
                    .create_topic(&name($topic)?, msg_type($pkg, $ty), &qos)
                    .map_err(Ros2Error::setup)?;
                node.create_publisher::<$t>(&topic, None)
                    .map_err(Ros2Error::setup)?
            }};
        }
        let color = publisher!(&cfg.color_topic, "sensor_msgs", "Image", Image);
        let depth = publisher!(&cfg.depth_topic, "sensor_msgs", "Image", Image);
        let info = publisher!(
            &cfg.camera_info_topic,
            "sensor_msgs",
            "CameraInfo",
            CameraInfo
        );
        let pose = match &cfg.camera_pose_topic {
            Some(t) => Some(publisher!(t, "geometry_msgs", "PoseStamped", PoseStamped)),
            None => None,
        };
        let capture_name = cfg
            .capture_service
            .as_deref()
            .unwrap_or(super::CAPTURE_SERVICE);
        let (rq, rs) = service_qos();
        let capture = node
            .create_server::<CaptureRequest, CaptureResponse>(
                ServiceMapping::Enhanced,
                &name(capture_name)?,
                &ServiceTypeName::new("pile_msgs", "Capture"),
                rq,
                rs,
            )
            .map_err(Ros2Error::setup)?;
        let push = AsyncActionServer::new(
            node.create_action_server::<PushGoal, PushResult, Progress>(
                ServiceMapping::Enhanced,
                &name(&cfg.push_action)?,
                &ActionTypeName::new("pile_msgs", "Push"),
                action_server_qos(),
            )
            .map_err(Ros2Error::setup)?,
        );
        let grasp = AsyncActionServer::new(
            node.create_action_server::<GraspGoal, GraspResult, Progress>(
                ServiceMapping::Enhanced,
                &name(&cfg.grasp_action)?,
                &ActionTypeName::new("pile_msgs", "GraspAndPlace"),
                action_server_qos(),
            )
            .map_err(Ros2Error::setup)?,
        );
        Ok(SimServer {
            sim,
            options,
            color,
            depth,
            info,
            pose,
            capture,
            push,
            grasp,
            sn,
        })
    }

    /// The ROS domain it serves on.
    pub fn domain(&self) -> u16 {
        self.sn.node.domain_id()
    }

    /// The simulated robot behind it.
    pub fn sim(&self) -> &SimRobot {
        &self.sim
    }

    /// Serves requests one at a time until a limit of the options.
    pub fn run(self) -> Result<ServeReport, Ros2Error> {
        self.run_observed(&mut |_, _| {})
    }

    /// [`SimServer::run`], calling `on_frame` with the robot time (the frame's stamp) and
    /// the observation of every frame it publishes (`pile serve-sim --record`).
    pub fn run_observed(
        self,
        on_frame: &mut dyn FnMut(f64, &crate::observation::Observation),
    ) -> Result<ServeReport, Ros2Error> {
        self.serve(on_frame)
    }

    fn serve(
        self,
        on_frame: &mut dyn FnMut(f64, &crate::observation::Observation),
    ) -> Result<ServeReport, Ros2Error> {
        let SimServer {
            mut sim,
            options,
            color,
            depth,
            info,
            pose: pose_pub,
            capture,
            push,
            grasp,
            sn: _,
        } = self;
        let started = Instant::now();
        let end = options.max_duration.map(|d| started + d);
        let mut handled = 0u64;
        let mut last_stamp: Option<Time> = None;
        smol::block_on(async {
            let mut stopped = ServeStop::MaxRequests;
            while options.max_requests.is_none_or(|m| handled < m) {
                let tick = Instant::now() + Duration::from_millis(500);
                let wake = end.map_or(tick, |e| e.min(tick));
                let event = async { Event::Capture(capture.async_receive_request().await) }
                    .or(async { Event::Push(push.receive_new_goal().await) })
                    .or(async { Event::Grasp(grasp.receive_new_goal().await) })
                    .or(async {
                        smol::Timer::at(wake).await;
                        Event::Tick
                    })
                    .await;
                match event {
                    Event::Tick => {
                        if end.is_some_and(|e| Instant::now() >= e) {
                            stopped = ServeStop::MaxDuration;
                            break;
                        }
                        continue;
                    }
                    Event::Capture(req) => {
                        let (id, _req) = req.map_err(Ros2Error::comm)?;
                        let obs = sim.observe()?;
                        // Stamps identify frames: keep them strictly increasing.
                        let mut stamp = Time::from_seconds(obs.stamp);
                        if let Some(l) =
                            last_stamp.filter(|l| (l.sec, l.nanosec) >= (stamp.sec, stamp.nanosec))
                        {
                            stamp = Time::from_seconds(l.seconds() + 1e-6);
                        }
                        last_stamp = Some(stamp);
                        on_frame(stamp.seconds(), &obs);
                        if let (Some(p), Some(cp)) = (&pose_pub, &obs.camera_pose) {
                            p.async_publish(PoseStamped {
                                header: Header {
                                    stamp,
                                    frame_id: TABLE_FRAME.into(),
                                },
                                pose: pose(cp),
                            })
                            .await
                            .map_err(Ros2Error::comm)?;
                        }
                        info.async_publish(camera_info(&obs.intrinsics, stamp, CAMERA_FRAME))
                            .await
                            .map_err(Ros2Error::comm)?;
                        depth
                            .async_publish(depth_image(&obs, stamp, CAMERA_FRAME))
                            .await
                            .map_err(Ros2Error::comm)?;
                        color
                            .async_publish(rgb_image(&obs, stamp, CAMERA_FRAME))
                            .await
                            .map_err(Ros2Error::comm)?;
                        capture
                            .async_send_response(id, CaptureResponse { stamp })
                            .await
                            .map_err(Ros2Error::comm)?;
                    }
                    Event::Push(handle) => {
                        let handle = handle.map_err(Ros2Error::comm)?;
                        let Some(g) = push.get_new_goal(handle.clone()) else {
                            continue;
                        };
                        let command = PushCommand {
                            start: Point2::new(g.start.x, g.start.y),
                            direction: Vector2::new(g.direction.x, g.direction.y),
                            length: g.length,
                            height: g.height,
                        };
                        if command.validate(&sim.workspace()).is_err() {
                            push.reject_goal(handle).await.map_err(Ros2Error::comm)?;
                        } else {
                            let accepted =
                                push.accept_goal(handle).await.map_err(Ros2Error::comm)?;
                            let exec = push
                                .start_executing_goal(accepted)
                                .await
                                .map_err(Ros2Error::comm)?;
                            let (back, report) = moving(
                                sim,
                                move |s| s.push(&command),
                                || push.publish_feedback(exec.clone(), Progress { progress: 0.5 }),
                            )
                            .await?;
                            sim = back;
                            let (status, result) = match report {
                                Ok(r) => (
                                    GoalEndStatus::Succeeded,
                                    PushResult {
                                        success: true,
                                        message: String::new(),
                                        contact: r.contact,
                                        duration: r.duration,
                                    },
                                ),
                                Err(e) => (
                                    GoalEndStatus::Aborted,
                                    PushResult {
                                        success: false,
                                        message: e.to_string(),
                                        contact: false,
                                        duration: 0.0,
                                    },
                                ),
                            };
                            let _ = within(
                                Duration::from_secs(10),
                                push.send_result_response(exec, status, result),
                            )
                            .await;
                        }
                    }
                    Event::Grasp(handle) => {
                        let handle = handle.map_err(Ros2Error::comm)?;
                        let Some(g) = grasp.get_new_goal(handle.clone()) else {
                            continue;
                        };
                        let command = GraspCommand {
                            center: Point3::new(g.center.x, g.center.y, g.center.z),
                            yaw: g.yaw,
                            opening: g.opening,
                        };
                        if command
                            .validate(&sim.workspace(), sim.max_opening())
                            .is_err()
                        {
                            grasp.reject_goal(handle).await.map_err(Ros2Error::comm)?;
                        } else {
                            let accepted =
                                grasp.accept_goal(handle).await.map_err(Ros2Error::comm)?;
                            let exec = grasp
                                .start_executing_goal(accepted)
                                .await
                                .map_err(Ros2Error::comm)?;
                            let (back, report) = moving(
                                sim,
                                move |s| s.grasp_and_place(&command),
                                || grasp.publish_feedback(exec.clone(), Progress { progress: 0.5 }),
                            )
                            .await?;
                            sim = back;
                            let (status, result) = match report {
                                Ok(r) => (
                                    GoalEndStatus::Succeeded,
                                    GraspResult {
                                        success: true,
                                        message: String::new(),
                                        fingers_closed_fully: r.fingers_closed_fully,
                                        final_opening: r.final_opening,
                                        placed_at: Point {
                                            x: r.placed_at.x,
                                            y: r.placed_at.y,
                                            z: 0.0,
                                        },
                                        duration: r.duration,
                                    },
                                ),
                                Err(e) => (
                                    GoalEndStatus::Aborted,
                                    GraspResult {
                                        success: false,
                                        message: e.to_string(),
                                        fingers_closed_fully: false,
                                        final_opening: 0.0,
                                        placed_at: Point::default(),
                                        duration: 0.0,
                                    },
                                ),
                            };
                            let _ = within(
                                Duration::from_secs(10),
                                grasp.send_result_response(exec, status, result),
                            )
                            .await;
                        }
                    }
                }
                handled += 1;
            }
            // Let the last replies reach their reader before the participant goes away.
            smol::Timer::after(Duration::from_millis(500)).await;
            Ok(ServeReport {
                requests: handled,
                stopped,
            })
        })
    }
}

/// How often a moving robot sends feedback: a client that heard it once and then hears
/// nothing for its feedback timeout knows the robot is gone.
const FEEDBACK_PERIOD: Duration = Duration::from_millis(200);

/// Runs one motion of the simulated robot on a worker thread, as a real robot's controller
/// runs beside its ROS node, and sends feedback with `beat` every [`FEEDBACK_PERIOD`] until
/// the motion ends. Gives the robot back with the motion's outcome.
async fn moving<T, B, E>(
    sim: SimRobot,
    motion: impl FnOnce(&mut SimRobot) -> T + Send + 'static,
    beat: impl Fn() -> B,
) -> Result<(SimRobot, T), Ros2Error>
where
    T: Send + 'static,
    B: std::future::Future<Output = Result<(), E>>,
{
    let (done, finished) = smol::channel::bounded::<()>(1);
    let worker = std::thread::Builder::new()
        .name("serve-sim-motion".into())
        .spawn(move || {
            let mut sim = sim;
            let out = motion(&mut sim);
            let _ = done.send_blocking(());
            (sim, out)
        })
        .map_err(Ros2Error::setup)?;
    loop {
        // A feedback that cannot be sent (the client went away) does not stop the motion.
        let _ = beat().await;
        if within(FEEDBACK_PERIOD, finished.recv()).await.is_some() {
            break;
        }
    }
    worker
        .join()
        .map_err(|_| Ros2Error::Setup("the simulated robot's motion panicked".into()))
}

enum Event<C, G, H> {
    Capture(C),
    Push(G),
    Grasp(H),
    Tick,
}
