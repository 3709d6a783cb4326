//! A goal that outlasts its timeout is cancelled on the robot before the timeout is reported.
//! The robot here is a slow Push action server written directly on ros2-client, as a robot's
//! driver would be: it accepts the goal, never finishes it, and records the cancel request.

use std::sync::mpsc;
use std::time::{Duration, Instant};

use nalgebra::{Point2, Vector2};
use pile::robot::PushCommand;
use pile::robot::ros2::msgs::{Progress, PushGoal, PushResult};
use pile::robot::ros2::{CancelOutcome, Ros2Config, Ros2Error, Ros2Robot, action_server_qos};
use ros2_client::action::{AsyncActionServer, GoalEndStatus};
use ros2_client::{ActionTypeName, Context, ContextOptions, Name, NodeName, NodeOptions};
use ros2_client::{ServiceMapping, action::GoalId};
use smol::future::FutureExt;

/// What the slow robot saw.
#[derive(Debug)]
enum Seen {
    Executing(GoalId),
    /// A cancel request and the goals it names that this server is executing.
    Cancel(Vec<GoalId>),
    Goal,
}

fn domain() -> u16 {
    200 + (std::process::id() % 30) as u16
}

/// Serves `/pile/push` on `domain` until `stop` passes: accepts, never finishes, cancels on
/// request.
fn slow_robot(domain: u16, seen: mpsc::Sender<Seen>, stop: Instant) {
    let ctx = Context::with_options(ContextOptions::new().domain_id(domain)).unwrap();
    let mut node = ctx
        .new_node(
            NodeName::new("/", "slow_robot").unwrap(),
            NodeOptions::new().enable_rosout(false),
        )
        .unwrap();
    let spinner = node.spinner().unwrap();
    std::thread::spawn(move || {
        let _ = smol::block_on(spinner.spin());
    });
    let server = AsyncActionServer::new(
        node.create_action_server::<PushGoal, PushResult, Progress>(
            ServiceMapping::Enhanced,
            &Name::parse("/pile/push").unwrap(),
            &ActionTypeName::new("pile_msgs", "Push"),
            action_server_qos(),
        )
        .unwrap(),
    );
    smol::block_on(async {
        let until_stop = || async {
            smol::Timer::at(stop).await;
            None
        };
        let mut executing = None;
        loop {
            enum Next<G, C> {
                Goal(G),
                Cancel(C),
            }
            let next = async { Some(Next::Goal(server.receive_new_goal().await)) }
                .or(async { Some(Next::Cancel(server.receive_cancel_request().await)) })
                .or(until_stop())
                .await;
            match next {
                None => break,
                Some(Next::Goal(handle)) => {
                    let _ = seen.send(Seen::Goal);
                    let accepted = server.accept_goal(handle.unwrap()).await.unwrap();
                    let exec = server.start_executing_goal(accepted).await.unwrap();
                    let _ = seen.send(Seen::Executing(exec.goal_id()));
                    executing = Some(exec);
                }
                Some(Next::Cancel(handle)) => {
                    let handle = handle.unwrap();
                    let _ = seen.send(Seen::Cancel(handle.goals().collect()));
                    server
                        .respond_to_cancel_requests(&handle, handle.goals())
                        .await
                        .unwrap();
                    if let Some(exec) = executing.take() {
                        let result = PushResult {
                            success: false,
                            message: "cancelled".into(),
                            contact: false,
                            duration: 0.0,
                        };
                        let _ = server
                            .send_result_response(exec, GoalEndStatus::Canceled, result)
                            .or(async {
                                smol::Timer::after(Duration::from_secs(5)).await;
                                Ok(())
                            })
                            .await;
                    }
                }
            }
        }
    });
    node.stop_spinner();
}

#[test]
fn a_push_that_times_out_is_cancelled_on_the_robot_then_nothing_more_is_sent() {
    let domain = domain();
    let (tx, rx) = mpsc::channel();
    let stop = Instant::now() + Duration::from_secs(60);
    let robot_thread = std::thread::spawn(move || slow_robot(domain, tx, stop));

    let mut config = Ros2Config::pr2();
    config.domain_id = Some(domain);
    config.connect_timeout = Duration::from_secs(30);
    config.push_timeout = Duration::from_secs(2);
    config.cancel_timeout = Duration::from_secs(10);
    let mut robot = Ros2Robot::connect(config).unwrap();
    let push = PushCommand {
        start: Point2::new(-0.1, 0.0),
        direction: Vector2::new(1.0, 0.0),
        length: 0.05,
        height: 0.015,
    };
    let t = Instant::now();
    let err = robot.try_push(&push).unwrap_err();
    eprintln!("{err} after {:?}", t.elapsed());
    match &err {
        Ros2Error::GoalTimeout {
            action: "push",
            stage: "result",
            cancel: CancelOutcome::Accepted,
            ..
        } => {}
        other => panic!("{other}"),
    }
    assert!(
        err.to_string()
            .contains("push result timed out after 2s; the robot accepted the cancel request"),
        "{err}"
    );

    // The robot executed one goal and was asked to cancel exactly that one.
    let wait = |what: &str| {
        rx.recv_timeout(Duration::from_secs(10))
            .unwrap_or_else(|_| panic!("the robot saw no {what}"))
    };
    assert!(matches!(wait("goal"), Seen::Goal));
    let Seen::Executing(goal) = wait("execution") else {
        panic!("expected the goal to execute")
    };
    match wait("cancel request") {
        Seen::Cancel(goals) => assert_eq!(goals, vec![goal]),
        other => panic!("{other:?}"),
    }

    // The episode is over: nothing more reaches the robot.
    let err = robot.try_push(&push).unwrap_err();
    assert!(matches!(err, Ros2Error::AfterFailure(_)), "{err}");
    assert!(robot.failure().unwrap().contains("cancel"));
    std::thread::sleep(Duration::from_millis(500));
    assert!(rx.try_recv().is_err(), "a goal was sent after the failure");
    drop(robot);
    drop(rx);
    // The robot thread stops at `stop`; do not wait for it longer than needed.
    let _ = robot_thread;
}
