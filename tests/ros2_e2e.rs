//! End to end over DDS on loopback: `serve_sim` in a child process serves the simulator as a
//! ROS 2 robot, and [`Ros2Robot`] drives it through the `Robot` trait with the same scripted
//! observe/push/grasp sequence as an in-process [`SimRobot`] of the same scene and seed. The
//! frames must be bit-identical and the push and grasp reports equal; then a rejected goal,
//! the end of the episode after it, a frame that does not arrive and a robot that went away
//! are typed errors.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use nalgebra::{Point2, Point3, Vector2};
use pile::observation::Observation;
use pile::robot::ros2::{Ros2Config, Ros2Error, Ros2Robot, ServeOptions, serve_sim};
use pile::robot::sim::SimRobot;
use pile::robot::{GraspCommand, GraspReport, PushCommand, PushReport, Robot};

const SCENE: &str = "scenes/demo.toml";
const SEED: u64 = 11;

#[derive(Debug, Clone, Copy)]
enum Step {
    Observe,
    Push(PushCommand),
    Grasp(GraspCommand),
}

#[derive(Debug)]
enum Outcome {
    Frame(Observation),
    Pushed(PushReport),
    Grasped(GraspReport),
}

/// A per-process domain id, so that parallel test runs do not see each other (100..160;
/// the other ROS 2 tests use 160..230).
fn domain() -> u16 {
    (100 + std::process::id() % 60) as u16
}

/// Observe, push through the pile, observe, grasp at the item nearest the centre, observe.
fn script(sim: &SimRobot) -> Vec<Step> {
    let target = sim
        .items()
        .into_iter()
        .min_by(|a, b| {
            let r = |p: [f64; 3]| p[0].hypot(p[1]);
            r(a.position).total_cmp(&r(b.position))
        })
        .expect("the demo pile has items");
    let push = PushCommand {
        start: Point2::new(-0.12, 0.0),
        direction: Vector2::new(1.0, 0.0),
        length: 0.1,
        height: 0.015,
    };
    let grasp = GraspCommand {
        center: Point3::new(target.position[0], target.position[1], 0.01),
        yaw: 0.3,
        opening: 0.08,
    };
    vec![
        Step::Observe,
        Step::Push(push),
        Step::Observe,
        Step::Grasp(grasp),
        Step::Observe,
    ]
}

fn run(robot: &mut dyn Robot, script: &[Step]) -> Vec<(Outcome, Duration)> {
    script
        .iter()
        .map(|step| {
            let t = Instant::now();
            let out = match step {
                Step::Observe => Outcome::Frame(robot.observe().expect("observe")),
                Step::Push(p) => Outcome::Pushed(robot.push(p).expect("push")),
                Step::Grasp(g) => Outcome::Grasped(robot.grasp_and_place(g).expect("grasp")),
            };
            (out, t.elapsed())
        })
        .collect()
}

fn assert_same(local: &Outcome, remote: &Outcome, i: usize) {
    match (local, remote) {
        (Outcome::Frame(a), Outcome::Frame(b)) => {
            assert_eq!(a.intrinsics, b.intrinsics, "step {i}");
            assert!(a.rgb == b.rgb, "step {i}: colour differs");
            let bits = |o: &Observation| o.depth.iter().map(|d| d.to_bits()).collect::<Vec<_>>();
            assert!(bits(a) == bits(b), "step {i}: depth differs");
            assert!(
                (a.stamp - b.stamp).abs() < 1e-6,
                "step {i}: {} vs {}",
                a.stamp,
                b.stamp
            );
            // Poses travel as f64 fields: they arrive exactly as sent.
            assert!(
                a.camera_pose.is_some(),
                "step {i}: the sim has a camera pose"
            );
            assert_eq!(a.camera_pose, b.camera_pose, "step {i}");
        }
        (Outcome::Pushed(a), Outcome::Pushed(b)) => assert_eq!(a, b, "step {i}"),
        (Outcome::Grasped(a), Outcome::Grasped(b)) => assert_eq!(a, b, "step {i}"),
        _ => panic!("step {i}: {local:?} vs {remote:?}"),
    }
}

/// Kills the child if the test fails before it exits by itself.
struct ChildGuard(Child);

impl Drop for ChildGuard {
    fn drop(&mut self) {
        if let Ok(None) = self.0.try_wait() {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
}

fn wait_exit(child: &mut ChildGuard, limit: Duration) -> std::process::ExitStatus {
    let end = Instant::now() + limit;
    loop {
        if let Some(status) = child.0.try_wait().expect("wait for serve-sim") {
            return status;
        }
        assert!(
            Instant::now() < end,
            "serve-sim did not stop after its last request"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
#[ignore = "the serve-sim process of serve_sim_over_loopback_matches_in_process"]
fn serve_sim_child() {
    let env = |k: &str| std::env::var(k).unwrap_or_else(|_| panic!("{k} not set"));
    let mut names = Ros2Config::serve_sim();
    names.domain_id = Some(env("PILE_ROS2_DOMAIN").parse().unwrap());
    let options = ServeOptions {
        names,
        max_requests: Some(env("PILE_ROS2_REQUESTS").parse().unwrap()),
        max_duration: Some(Duration::from_secs(100)),
    };
    serve_sim(Path::new(SCENE), SEED, &options).expect("serve-sim");
    println!("serve-sim: done");
}

#[test]
fn serve_sim_over_loopback_matches_in_process() {
    let mut sim = SimRobot::from_file(SCENE, Some(SEED)).unwrap();
    let script = script(&sim);
    let local = run(&mut sim, &script);
    let local_elapsed = sim.elapsed();
    let sim_ws = sim.workspace();
    drop(sim);

    let domain = domain();
    // One request per step, plus the goal that is rejected, a capture nobody sees and the
    // frame of a robot that outlives serve-sim.
    let requests = script.len() + 3;
    let child = Command::new(std::env::current_exe().unwrap())
        .args(["serve_sim_child", "--exact", "--ignored", "--nocapture"])
        .env("PILE_ROS2_DOMAIN", domain.to_string())
        .env("PILE_ROS2_REQUESTS", requests.to_string())
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn serve-sim");
    let mut child = ChildGuard(child);

    let mut config = Ros2Config::serve_sim();
    config.domain_id = Some(domain);
    // Wider than the simulator's, so that the simulator's own guard rejects a goal below.
    config.workspace = pile::robot::Workspace {
        x_max: sim_ws.x_max + 0.2,
        ..sim_ws
    };
    config.connect_timeout = Duration::from_secs(40);
    config.image_timeout = Duration::from_secs(30);
    let mut robot = Ros2Robot::connect(config).unwrap();
    let remote = run(&mut robot, &script);
    // The robot's clock over DDS is the simulated time, as in process.
    assert!(
        (robot.elapsed() - local_elapsed).abs() < 1e-6,
        "{} vs {local_elapsed}",
        robot.elapsed()
    );
    // The script is not trivial: the push moves the pile.
    assert!(
        matches!(&local[1].0, Outcome::Pushed(r) if r.contact),
        "{:?}",
        local[1].0
    );
    if let Outcome::Grasped(g) = &local[3].0 {
        eprintln!("grasp: {g:?}");
    }
    for (i, ((l, lt), (r, rt))) in local.iter().zip(&remote).enumerate() {
        assert_same(l, r, i);
        eprintln!("step {i}: in-process {lt:?}, over DDS {rt:?}");
    }

    // A second client, connected while serve-sim is up; it outlives serve-sim below.
    let mut config = Ros2Config::serve_sim();
    config.domain_id = Some(domain);
    config.node_name = "pile_survivor".into();
    config.connect_timeout = Duration::from_secs(5);
    config.push_timeout = Duration::from_secs(3);
    config.cancel_timeout = Duration::from_secs(2);
    let mut survivor = Ros2Robot::connect(config).unwrap();
    survivor.try_observe().expect("serve-sim is up");

    let outside = PushCommand {
        start: Point2::new(sim_ws.x_max + 0.05, 0.0),
        direction: Vector2::new(1.0, 0.0),
        length: 0.05,
        height: 0.015,
    };
    let err = robot.try_push(&outside).unwrap_err();
    assert!(
        matches!(err, Ros2Error::Rejected { action: "push" }),
        "{err}"
    );
    let inside = match script[1] {
        Step::Push(p) => p,
        _ => unreachable!(),
    };
    let err = robot.try_push(&inside).unwrap_err();
    assert!(matches!(err, Ros2Error::AfterFailure(_)), "{err}");
    assert!(robot.failure().unwrap().contains("rejected"));

    // A frame on a topic this robot does not listen to: a timeout naming what is missing.
    let mut config = Ros2Config::serve_sim();
    config.domain_id = Some(domain);
    config.node_name = "pile_blind".into();
    config.color_topic = "/nobody/publishes/this".into();
    config.connect_timeout = Duration::from_secs(40);
    config.image_timeout = Duration::from_secs(3);
    let mut blind = Ros2Robot::connect(config).unwrap();
    let err = blind.try_observe().unwrap_err();
    assert!(
        matches!(&err, Ros2Error::Timeout { what, .. } if what == "colour image"),
        "{err}"
    );
    drop(blind);

    // serve-sim stops after its last request: nothing after the failure reached it.
    let status = wait_exit(&mut child, Duration::from_secs(30));
    assert!(status.success(), "serve-sim failed: {status}");
    let mut out = String::new();
    std::io::Read::read_to_string(child.0.stdout.as_mut().unwrap(), &mut out).unwrap();
    assert!(out.contains("serve-sim: done"), "{out}");

    // The robot went away mid-episode: the next goal fails, bounded, and ends the episode.
    let t = Instant::now();
    let err = survivor.try_push(&inside).unwrap_err();
    assert!(
        matches!(
            err,
            Ros2Error::GoalTimeout { .. } | Ros2Error::NotConnected { .. }
        ),
        "{err}"
    );
    eprintln!("after serve-sim stopped: {err} after {:?}", t.elapsed());
    assert!(t.elapsed() < Duration::from_secs(15), "{:?}", t.elapsed());
    let err = survivor.try_observe().unwrap_err();
    assert!(matches!(err, Ros2Error::AfterFailure(_)), "{err}");

    // The robot is gone: the next episode fails within its connect timeout.
    let mut config = Ros2Config::serve_sim();
    config.domain_id = Some(domain);
    config.node_name = "pile_late".into();
    config.connect_timeout = Duration::from_secs(2);
    let t = Instant::now();
    let mut late = Ros2Robot::connect(config).unwrap();
    let err = late.try_observe().unwrap_err();
    assert!(matches!(err, Ros2Error::NotConnected { .. }), "{err}");
    assert!(t.elapsed() < Duration::from_secs(10));
    let err = late.push(&inside).unwrap_err();
    assert!(err.to_string().contains("earlier failure"), "{err}");
}
