//! Errors of the ROS 2 backend and of `serve-sim`.

use std::time::Duration;

use thiserror::Error;

/// Why the ROS 2 backend could not observe, push or grasp.
///
/// Every variant but [`Ros2Error::Robot`] ends the episode: the backend sends no motion after
/// it (see [`Ros2Robot`](super::Ros2Robot)).
#[derive(Debug, Error)]
pub enum Ros2Error {
    /// Creating the DDS participant, a node, a topic or an endpoint failed.
    #[error("ROS 2 set-up failed: {0}")]
    Setup(String),
    /// Nobody serves the action or service within the connect timeout.
    #[error("no {what} `{name}` on ROS domain {domain} after {waited:?}")]
    NotConnected {
        /// "action server" or "capture service".
        what: &'static str,
        /// The ROS name.
        name: String,
        /// The ROS domain id.
        domain: u16,
        /// How long the backend waited.
        waited: Duration,
    },
    /// A request got no answer in time (the robot went away, or is too slow).
    #[error("{what} timed out after {waited:?}")]
    Timeout {
        /// What was waited for ("push result", "colour image", ...).
        what: String,
        /// How long.
        waited: Duration,
    },
    /// An accepted (or possibly accepted) goal did not finish in time. Before reporting it,
    /// pile asked the robot to cancel the goal; `cancel` says how that went.
    #[error("{action} {stage} timed out after {waited:?}; {cancel}")]
    GoalTimeout {
        /// "push" or "grasp_and_place".
        action: &'static str,
        /// "goal response" or "result".
        stage: &'static str,
        /// How long pile waited.
        waited: Duration,
        /// The answer to the cancel request.
        cancel: CancelOutcome,
    },
    /// The robot sent feedback on a goal and then went silent for longer than the feedback
    /// timeout (it died or lost the network mid-motion). pile asked it to cancel the goal.
    #[error(
        "the robot went silent during {action}: no feedback for {waited:?} after it had sent some; {cancel}"
    )]
    Silent {
        /// "push" or "grasp_and_place".
        action: &'static str,
        /// The silence.
        waited: Duration,
        /// The answer to the cancel request.
        cancel: CancelOutcome,
    },
    /// The robot refused the goal.
    #[error("the robot rejected the {action} goal")]
    Rejected {
        /// "push" or "grasp_and_place".
        action: &'static str,
    },
    /// The robot accepted the goal but did not carry it out.
    #[error("{action} failed on the robot ({status}): {message}")]
    Failed {
        /// "push" or "grasp_and_place".
        action: &'static str,
        /// The goal's end status.
        status: String,
        /// The robot's message.
        message: String,
    },
    /// The newest complete frame is older than allowed.
    #[error("stale image: the newest frame is {age:.3} s old (at most {max_age:.3} s allowed)")]
    StaleImage {
        /// Age of the newest frame, seconds.
        age: f64,
        /// The configured bound, seconds.
        max_age: f64,
    },
    /// A message could not be used (size, encoding, calibration).
    #[error("bad message: {0}")]
    BadMessage(String),
    /// DDS reported an error while reading or writing.
    #[error("DDS communication failed: {0}")]
    Communication(String),
    /// An earlier failure ended the episode; nothing more is sent.
    #[error("the episode ended after an earlier failure ({0}); nothing more is sent")]
    AfterFailure(String),
    /// The command was refused locally (workspace guard, malformed), before anything was sent.
    #[error(transparent)]
    Robot(#[from] crate::robot::RobotError),
    /// A robot configuration file could not be used.
    #[error("{file}: {message}")]
    Config {
        /// The file.
        file: String,
        /// What is wrong, naming the key.
        message: String,
    },
    /// The simulator behind `serve-sim` failed to load.
    #[error(transparent)]
    Sim(#[from] crate::robot::sim::SimError),
}

/// What became of the cancel request pile sends after a goal timed out.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum CancelOutcome {
    /// The robot accepted it: the goal is being cancelled.
    Accepted,
    /// The robot answered but cancels nothing (unknown or finished goal, or it refuses).
    Refused(String),
    /// No answer in time (the robot may be gone).
    NoAnswer(Duration),
    /// The request could not be sent.
    Failed(String),
}

impl std::fmt::Display for CancelOutcome {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            CancelOutcome::Accepted => write!(f, "the robot accepted the cancel request"),
            CancelOutcome::Refused(why) => write!(f, "the robot refused to cancel it ({why})"),
            CancelOutcome::NoAnswer(d) => write!(f, "the cancel request got no answer in {d:?}"),
            CancelOutcome::Failed(e) => write!(f, "the cancel request could not be sent: {e}"),
        }
    }
}

impl Ros2Error {
    /// Wraps any displayable DDS/ros2-client error as [`Ros2Error::Communication`].
    pub(crate) fn comm(e: impl std::fmt::Debug) -> Ros2Error {
        Ros2Error::Communication(format!("{e:?}"))
    }

    /// Wraps a creation error as [`Ros2Error::Setup`].
    pub(crate) fn setup(e: impl std::fmt::Debug) -> Ros2Error {
        Ros2Error::Setup(format!("{e:?}"))
    }
}
