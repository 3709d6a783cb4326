//! One bounded request: an action goal (connect, goal response, result) or a service call.
//! Each wait has its own limit, so a robot that went away is an error, never a hang.

use std::time::{Duration, Instant};

use std::future::Future;

use ros2_client::action::{ActionClient, GoalId, SendGoalRequest};
use ros2_client::action_msgs::GoalStatusEnum;
use ros2_client::builtin_interfaces::Time;
use ros2_client::{Client, Message};

use super::node::{SpunNode, service_topics, within};
use super::{CancelOutcome, Ros2Error};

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

/// How long one goal may take at each stage.
#[derive(Debug, Clone, Copy)]
pub struct GoalLimits {
    /// Waiting for the action server to appear.
    pub connect: Duration,
    /// From sending the goal to its result.
    pub timeout: Duration,
    /// From sending the goal to its acceptance or rejection.
    pub accept: Duration,
    /// Longest silence after the goal's first feedback.
    pub feedback: Duration,
    /// Waiting for the answer to the cancel request after a timeout.
    pub cancel: Duration,
}

/// Sends one goal and waits for its result: connect, goal response and result each bounded.
/// When the goal response or the result does not come in time, asks the robot to cancel the
/// goal (it may have been accepted) before reporting [`Ros2Error::GoalTimeout`]; when the
/// robot's feedback stops for longer than `limits.feedback`, before reporting
/// [`Ros2Error::Silent`].
pub async fn run_goal<G, R, F>(
    sn: &SpunNode,
    client: &ActionClient<G, R, F>,
    goal: G,
    (action, action_name): (&'static str, &str),
    limits: GoalLimits,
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
    if !await_server(sn, &services, ready, limits.connect).await {
        return Err(Ros2Error::NotConnected {
            what: "action server",
            name: action_name.to_string(),
            domain: node.domain_id(),
            waited: limits.connect,
        });
    }
    let timeout = limits.timeout;
    let start = Instant::now();
    // The goal id is chosen here, not inside ros2-client, so that a goal whose response is
    // lost can still be cancelled.
    let goal_id = GoalId::new_random();
    let request = SendGoalRequest { goal_id, goal };
    // A live action server answers a goal at once: a robot that went away is noticed after
    // the accept limit, not the whole motion's.
    let accept = limits.accept.min(timeout);
    let Some(response) = within(accept, client.goal_client().async_call_service(request)).await
    else {
        return Err(Ros2Error::GoalTimeout {
            action,
            stage: "goal response",
            waited: accept,
            cancel: cancel(client, goal_id, limits.cancel).await,
        });
    };
    let response = response.map_err(Ros2Error::comm)?;
    if !response.accepted {
        return Err(Ros2Error::Rejected { action });
    }
    let left = timeout.saturating_sub(start.elapsed());
    let result = match await_result(client, goal_id, left, limits.feedback).await {
        Waited::Done(result) => result,
        Waited::TimedOut => {
            return Err(Ros2Error::GoalTimeout {
                action,
                stage: "result",
                waited: timeout,
                cancel: cancel(client, goal_id, limits.cancel).await,
            });
        }
        Waited::Silent => {
            return Err(Ros2Error::Silent {
                action,
                waited: limits.feedback,
                cancel: cancel(client, goal_id, limits.cancel).await,
            });
        }
    };
    let (status, result) = result.map_err(Ros2Error::comm)?;
    if status != GoalStatusEnum::Succeeded {
        return Err(Ros2Error::Failed {
            action,
            status: format!("{status:?}"),
            message: String::new(),
        });
    }
    Ok(result)
}

/// How waiting for a goal's result ended.
enum Waited<T> {
    Done(T),
    TimedOut,
    /// Feedback came and then stopped.
    Silent,
}

/// Waits up to `limit` for the result of `goal_id`, watching its feedback meanwhile: once
/// one feedback message arrived, a silence longer than `silence` ends the wait.
async fn await_result<G, R, F>(
    client: &ActionClient<G, R, F>,
    goal_id: GoalId,
    limit: Duration,
    silence: Duration,
) -> Waited<Result<(GoalStatusEnum, R), ros2_client::service::CallServiceError<()>>>
where
    G: Message + Clone + 'static,
    R: Message + Clone + 'static,
    F: Message + 'static,
{
    use smol::future::FutureExt;
    use smol::stream::StreamExt;
    let result = async { Waited::Done(client.async_request_result(goal_id).await) };
    let watch = async {
        let mut feedback = std::pin::pin!(client.feedback_stream(goal_id));
        let mut last: Option<Instant> = None;
        loop {
            let tick = Duration::from_millis(100);
            if let Some(Some(Ok(_))) = within(tick, feedback.next()).await {
                last = Some(Instant::now());
            }
            if last.is_some_and(|t| t.elapsed() > silence) {
                return Waited::Silent;
            }
        }
    };
    let timer = async {
        smol::Timer::after(limit).await;
        Waited::TimedOut
    };
    result.or(watch).or(timer).await
}

/// Asks the robot to cancel `goal_id` and waits up to `limit` for the answer.
async fn cancel<G, R, F>(
    client: &ActionClient<G, R, F>,
    goal_id: GoalId,
    limit: Duration,
) -> CancelOutcome
where
    G: Message + Clone + 'static,
    R: Message + Clone + 'static,
    F: Message + 'static,
{
    match within(limit, client.async_cancel_goal(goal_id, Time::ZERO)).await {
        None => CancelOutcome::NoAnswer(limit),
        Some(Err(e)) => CancelOutcome::Failed(format!("{e:?}")),
        Some(Ok(r)) if r.goals_canceling.iter().any(|g| g.goal_id == goal_id) => {
            CancelOutcome::Accepted
        }
        Some(Ok(r)) => CancelOutcome::Refused(format!("{:?}", r.return_code)),
    }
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
