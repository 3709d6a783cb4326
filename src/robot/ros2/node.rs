//! DDS plumbing shared by the backend and `serve-sim`: a node with its spinner thread, the
//! QoS profiles of each endpoint, ROS names, and bounded waits.

use std::future::Future;
use std::thread::JoinHandle;
use std::time::Duration;

use ros2_client::action::{ActionClientQosPolicies, ActionServerQosPolicies};
use ros2_client::{
    Context, ContextOptions, MessageTypeName, Name, Node, NodeName, NodeOptions, QosProfile,
    qos::{Durability, History},
};
use smol::future::FutureExt;

use super::Ros2Error;

/// A node whose spinner (discovery, matching events) runs on its own thread until drop.
pub struct SpunNode {
    /// The node.
    pub node: Node,
    context: Context,
    spinner: Option<JoinHandle<()>>,
}

impl SpunNode {
    /// Creates a participant on `domain` and a node `name` in namespace `/`.
    pub fn new(domain: u16, name: &str) -> Result<SpunNode, Ros2Error> {
        let ctx = Context::with_options(ContextOptions::new().domain_id(domain))
            .map_err(Ros2Error::setup)?;
        let mut node = ctx
            .new_node(
                NodeName::new("/", name).map_err(Ros2Error::setup)?,
                NodeOptions::new().enable_rosout(false),
            )
            .map_err(Ros2Error::setup)?;
        let spinner = node.spinner().map_err(Ros2Error::setup)?;
        let handle = std::thread::Builder::new()
            .name(format!("ros2-spin-{name}"))
            .spawn(move || {
                let _ = smol::block_on(spinner.spin());
            })
            .map_err(Ros2Error::setup)?;
        Ok(SpunNode {
            node,
            context: ctx,
            spinner: Some(handle),
        })
    }
}

impl SpunNode {
    /// True when discovery knows a remote reader of `reader_topic` and a remote writer of
    /// `writer_topic` (DDS topic names, e.g. `rq/pile/captureRequest`). A fallback for
    /// `wait_for_service`, whose match events can be missed on a loaded machine.
    pub fn discovered(&self, reader_topic: &str, writer_topic: &str) -> bool {
        let dp = self.context.domain_participant();
        dp.discovered_readers()
            .iter()
            .any(|r| r.subscription_topic_data.topic_name() == reader_topic)
            && dp
                .discovered_writers()
                .iter()
                .any(|w| w.publication_topic_data.topic_name == writer_topic)
    }
}

/// The DDS request and reply topic names of the ROS 2 service `service` ("/a/b").
pub fn service_topics(service: &str) -> (String, String) {
    let base = service.trim_start_matches('/');
    (format!("rq/{base}Request"), format!("rr/{base}Reply"))
}

impl Drop for SpunNode {
    fn drop(&mut self) {
        self.node.stop_spinner();
        if let Some(h) = self.spinner.take() {
            let _ = h.join();
        }
    }
}

/// Parses an absolute or relative ROS name ("/a/b" or "b").
pub fn name(full: &str) -> Result<Name, Ros2Error> {
    let full = if full.starts_with('/') {
        full.to_string()
    } else {
        format!("/{full}")
    };
    Name::parse(&full).map_err(|e| Ros2Error::Setup(format!("bad ROS name `{full}`: {e:?}")))
}

/// `sensor_msgs/Image` etc.
pub fn msg_type(package: &str, name: &str) -> MessageTypeName {
    MessageTypeName::new(package, name)
}

/// Frames: reliable, transient-local, last sample only, so that a subscriber that matches
/// after the frame was published still gets it (a volatile first sample can be lost).
pub fn latched() -> QosProfile {
    QosProfile::publisher_default()
        .durability(Durability::TransientLocal)
        .history(History::KeepLast { depth: 1 })
}

/// Requests and replies of services and actions: reliable and volatile, as ROS 2 has them.
fn service() -> QosProfile {
    QosProfile::publisher_default()
        .durability(Durability::Volatile)
        .history(History::KeepLast { depth: 10 })
}

/// Action client QoS matching the ROS 2 defaults (status latched, the rest volatile).
pub fn action_client_qos() -> ActionClientQosPolicies {
    ActionClientQosPolicies {
        goal_service: service(),
        result_service: service(),
        cancel_service: service(),
        feedback_subscription: service(),
        status_subscription: latched(),
    }
}

/// Action server QoS matching [`action_client_qos`].
pub fn action_server_qos() -> ActionServerQosPolicies {
    ActionServerQosPolicies {
        goal_service: service(),
        result_service: service(),
        cancel_service: service(),
        feedback_publisher: service(),
        status_publisher: latched(),
    }
}

/// Service QoS (request, response).
pub fn service_qos() -> (QosProfile, QosProfile) {
    (service(), service())
}

/// Runs `fut` for at most `limit`; `None` if the time ran out.
pub async fn within<T>(limit: Duration, fut: impl Future<Output = T>) -> Option<T> {
    async { Some(fut.await) }
        .or(async {
            smol::Timer::after(limit).await;
            None
        })
        .await
}
