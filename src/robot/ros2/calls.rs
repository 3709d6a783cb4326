//! One bounded request: an action goal (connect, goal response, result) or a service call.
//! Each wait has its own limit, so a robot that went away is an error, never a hang.

use std::time::{Duration, Instant};

use ros2_client::action::ActionClient;
use ros2_client::action_msgs::GoalStatusEnum;
use std::future::Future;

use ros2_client::{Client, Message};

use super::Ros2Error;
use super::node::{SpunNode, service_topics, within};

/// A result with `success = false` is a failure of `action`.
pub fn check_success(action: &'static str, success: bool, message: &str) -> Result<(), Ros2Error> {
    if success {
        Ok(())
    } else {
        Err(Ros2Error::Failed {
            action,
            status: "succeeded, success = false".into(),
            message: message.into(),
        })
    }
}

/// Sends one goal and waits for its result: connect, goal response and result each bounded.
pub async fn run_goal<G, R, F>(
    sn: &SpunNode,
    client: &ActionClient<G, R, F>,
    goal: G,
    (action, action_name): (&'static str, &str),
    connect: Duration,
    timeout: Duration,
) -> Result<R, Ros2Error>
where
    G: Message + Clone + 'static,
    R: Message + Clone + 'static,
    F: Message + 'static,
{
    let node = &sn.node;
    let ready = || async {
        client.goal_client().wait_for_service(node).await;
        client.result_client().wait_for_service(node).await;
    };
    let services = [
        format!("{action_name}/_action/send_goal"),
        format!("{action_name}/_action/get_result"),
    ];
    if !await_server(sn, &services, ready, connect).await {
        return Err(Ros2Error::NotConnected {
            what: "action server",
            name: action_name.to_string(),
            domain: node.domain_id(),
            waited: connect,
        });
    }
    let start = Instant::now();
    let (goal_id, response) = within(timeout, client.async_send_goal(goal))
        .await
        .ok_or_else(|| Ros2Error::Timeout {
            what: format!("{action} goal response"),
            waited: timeout,
        })?
        .map_err(Ros2Error::comm)?;
    if !response.accepted {
        return Err(Ros2Error::Rejected { action });
    }
    let left = timeout.saturating_sub(start.elapsed());
    let (status, result) = within(left, client.async_request_result(goal_id))
        .await
        .ok_or_else(|| Ros2Error::Timeout {
            what: format!("{action} result"),
            waited: timeout,
        })?
        .map_err(Ros2Error::comm)?;
    if status != GoalStatusEnum::Succeeded {
        return Err(Ros2Error::Failed {
            action,
            status: format!("{status:?}"),
            message: String::new(),
        });
    }
    Ok(result)
}

/// Calls a service once, with a bounded wait for the server and for the reply.
pub async fn call<Q, S>(
    sn: &SpunNode,
    client: &Client<Q, S>,
    request: Q,
    service: &str,
    connect: Duration,
    timeout: Duration,
) -> Result<S, Ros2Error>
where
    Q: Message + Clone + 'static,
    S: Message + 'static,
{
    let node = &sn.node;
    let services = [service.to_string()];
    if !await_server(sn, &services, || client.wait_for_service(node), connect).await {
        return Err(Ros2Error::NotConnected {
            what: "capture service",
            name: service.to_string(),
            domain: node.domain_id(),
            waited: connect,
        });
    }
    within(timeout, client.async_call_service(request))
        .await
        .ok_or_else(|| Ros2Error::Timeout {
            what: format!("{service} reply"),
            waited: timeout,
        })?
        .map_err(Ros2Error::comm)
}

/// Waits up to `limit` until every one of `services` has a server: by ros2-client's match
/// events (`matched`), or, should those have been missed, by what discovery has seen.
async fn await_server<Fut: Future<Output = ()>>(
    sn: &SpunNode,
    services: &[String],
    matched: impl Fn() -> Fut,
    limit: Duration,
) -> bool {
    let end = Instant::now() + limit;
    loop {
        if within(Duration::from_millis(200), matched())
            .await
            .is_some()
        {
            return true;
        }
        let discovered = services.iter().all(|s| {
            let (rq, rr) = service_topics(s);
            sn.discovered(&rq, &rr)
        });
        if discovered {
            // DDS matches the endpoints as it discovers them; give it a moment to finish.
            smol::Timer::after(Duration::from_millis(200)).await;
            return true;
        }
        if Instant::now() >= end {
            return false;
        }
    }
}
