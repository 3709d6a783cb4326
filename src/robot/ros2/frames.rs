//! Collecting one RGB-D frame from three (or four) topics: colour, depth, camera info and,
//! optionally, the camera pose. Frames are matched by stamp; a frame older than allowed is
//! reported as stale instead of being handed to perception.

use std::time::{Duration, Instant};

use nalgebra::Isometry3;
use ros2_client::Subscription;
use smol::future::FutureExt;

use super::Ros2Error;
use super::image::{decode_depth, decode_rgb, intrinsics, isometry};
use super::msgs::{CameraInfo, Image, PoseStamped, Time};
use crate::observation::Observation;

/// The subscriptions one frame comes from.
pub struct FrameTopics {
    /// Colour images.
    pub color: Subscription<Image>,
    /// Depth images.
    pub depth: Subscription<Image>,
    /// Camera info.
    pub info: Subscription<CameraInfo>,
    /// Camera pose in the table frame, if a topic is configured.
    pub pose: Option<Subscription<PoseStamped>>,
}

/// Which frame to accept.
#[derive(Debug, Clone, Copy)]
pub enum Wanted {
    /// Exactly this stamp (the robot published it on request).
    Stamp(Time),
    /// The newest frame, no older than `max_age` seconds before now and not before
    /// `not_before` (seconds since the epoch: the end of the last motion).
    Fresh {
        /// Oldest acceptable age, seconds.
        max_age: f64,
        /// Earliest acceptable stamp, seconds since the epoch.
        not_before: f64,
        /// Largest colour/depth stamp difference, seconds.
        pair_tolerance: f64,
    },
}

/// The newest samples seen so far; kept across observations (the pose is latched).
#[derive(Default)]
pub struct Latest {
    color: Option<Image>,
    depth: Option<Image>,
    info: Option<CameraInfo>,
    /// The newest camera pose received.
    pub pose: Option<Isometry3<f64>>,
}

enum Event {
    Color(Image),
    Depth(Image),
    Info(Box<CameraInfo>),
    Pose(PoseStamped),
    Failed(String),
    Deadline,
}

impl FrameTopics {
    /// Waits until a complete frame as `wanted` arrives or `timeout` passes. When a pose topic
    /// is configured and no pose has arrived yet, waits up to one more second for it.
    pub async fn collect(
        &self,
        latest: &mut Latest,
        wanted: Wanted,
        timeout: Duration,
    ) -> Result<Observation, Ros2Error> {
        let deadline = Instant::now() + timeout;
        let mut pose_deadline: Option<Instant> = None;
        loop {
            if let Some(frame) = complete(latest, wanted)? {
                let pose_missing = self.pose.is_some() && latest.pose.is_none();
                let grace = *pose_deadline
                    .get_or_insert_with(|| (Instant::now() + Duration::from_secs(1)).min(deadline));
                if !pose_missing || Instant::now() >= grace {
                    return Ok(frame_with_pose(frame, latest.pose));
                }
            }
            let until = pose_deadline.unwrap_or(deadline).min(deadline);
            match self.next_event(until).await {
                Event::Color(m) => latest.color = Some(m),
                Event::Depth(m) => latest.depth = Some(m),
                Event::Info(m) => latest.info = Some(*m),
                Event::Pose(p) => latest.pose = Some(isometry(&p.pose)?),
                Event::Failed(e) => return Err(Ros2Error::Communication(e)),
                Event::Deadline if pose_deadline.is_some() && Instant::now() < deadline => {}
                Event::Deadline => return Err(timed_out(latest, wanted, timeout)),
            }
        }
    }

    async fn next_event(&self, until: Instant) -> Event {
        let fail = |e: ros2_client::ReadError| Event::Failed(format!("{e:?}"));
        async {
            self.color
                .async_take()
                .await
                .map_or_else(fail, |m| Event::Color(m.0))
        }
        .or(async {
            self.depth
                .async_take()
                .await
                .map_or_else(fail, |m| Event::Depth(m.0))
        })
        .or(async {
            self.info
                .async_take()
                .await
                .map_or_else(fail, |m| Event::Info(Box::new(m.0)))
        })
        .or(async {
            match &self.pose {
                Some(p) => p.async_take().await.map_or_else(fail, |m| Event::Pose(m.0)),
                None => std::future::pending().await,
            }
        })
        .or(async {
            smol::Timer::at(until).await;
            Event::Deadline
        })
        .await
    }
}

/// Seconds since the Unix epoch on this machine.
pub fn now_seconds() -> f64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_secs_f64())
        .unwrap_or(0.0)
}

/// The frame in `latest`, if it is complete and acceptable.
fn complete(latest: &Latest, wanted: Wanted) -> Result<Option<Observation>, Ros2Error> {
    let (Some(c), Some(d), Some(i)) = (&latest.color, &latest.depth, &latest.info) else {
        return Ok(None);
    };
    let (cs, ds) = (c.header.stamp, d.header.stamp);
    let ok = match wanted {
        Wanted::Stamp(t) => cs == t && ds == t && i.header.stamp == t,
        Wanted::Fresh {
            max_age,
            not_before,
            pair_tolerance,
        } => {
            (cs.seconds() - ds.seconds()).abs() <= pair_tolerance
                && now_seconds() - cs.seconds() <= max_age
                && cs.seconds() >= not_before
        }
    };
    if !ok {
        return Ok(None);
    }
    let intr = intrinsics(i)?;
    Ok(Some(Observation {
        intrinsics: intr,
        rgb: decode_rgb(c, &intr)?,
        depth: decode_depth(d, &intr)?,
        camera_pose: None,
        stamp: cs.seconds(),
    }))
}

fn frame_with_pose(mut obs: Observation, pose: Option<Isometry3<f64>>) -> Observation {
    obs.camera_pose = pose;
    obs
}

/// A stale frame if one was complete but too old, else a timeout naming what is missing.
fn timed_out(latest: &Latest, wanted: Wanted, waited: Duration) -> Ros2Error {
    if let (Wanted::Fresh { max_age, .. }, Some(c), Some(_), Some(_)) =
        (wanted, &latest.color, &latest.depth, &latest.info)
    {
        return Ros2Error::StaleImage {
            age: now_seconds() - c.header.stamp.seconds(),
            max_age,
        };
    }
    let missing: Vec<&str> = [
        ("colour image", latest.color.is_none()),
        ("depth image", latest.depth.is_none()),
        ("camera info", latest.info.is_none()),
    ]
    .iter()
    .filter(|(_, m)| *m)
    .map(|(w, _)| *w)
    .collect();
    let what = if missing.is_empty() {
        "a frame with the requested stamp".to_string()
    } else {
        missing.join(", ")
    };
    Ros2Error::Timeout { what, waited }
}
