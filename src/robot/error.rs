//! Errors a robot backend reports for a command.

use thiserror::Error;

/// Why a robot refused or failed a command.
#[derive(Debug, Error)]
pub enum RobotError {
    /// The workspace guard refused a motion that would leave the configured workspace.
    #[error("{what} at ({x:.3}, {y:.3}, {z:.3}) m is outside the workspace {workspace}")]
    OutsideWorkspace {
        /// Which part of the command is outside ("push start", "push end", "grasp centre", ...).
        what: &'static str,
        /// Table-frame x of the offending point, metres.
        x: f64,
        /// Table-frame y of the offending point, metres.
        y: f64,
        /// Table-frame z of the offending point, metres.
        z: f64,
        /// The workspace, for the message.
        workspace: String,
    },
    /// The command itself is malformed (zero direction, negative length, NaN, ...).
    #[error("invalid {command} command: {problem}")]
    InvalidCommand {
        /// "push" or "grasp".
        command: &'static str,
        /// What is wrong with it.
        problem: String,
    },
    /// The backend could not carry the command out (simulation failure, ROS 2 action aborted).
    #[error("robot backend failed: {0}")]
    Backend(String),
}
