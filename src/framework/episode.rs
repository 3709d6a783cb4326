//! The pile interaction loop of Fig. 3: observe, TaskIncomplete, SelectTarget, SelectAction,
//! execute, EvaluateAction, UpdateState; until the task is complete or a limit is reached.
//! Each step is a stage of [`cycle`](super::cycle); this file only sequences them.
//!
//! A failure of perception, planning, the robot or the strategy ends the episode cleanly:
//! the error is recorded in the trace, no further motion is sent, and the summary covers
//! everything up to it.

use super::context::LoopContext;
use super::cycle::{self, Perceived, Planned, StageError};
use super::observer::Observer;
use super::reload::{Reload, Reloader, StrategySource, param_texts};
use super::state::LoopState;
use super::summary::Summary;
use super::trace::{self, ActRow, Event};
use crate::eval::{Action, Decision, Interpreter, PushAction, RuntimeError};
use crate::perception::{
    EvaluateParams, LikelihoodModel, Placement, PlacementParams, SegmentParams, SpatialUnit,
};
use crate::planning::{GraspPlan, GraspPlanner, PlanError, PushPlanner};
use crate::robot::Robot;
use crate::vocab::{EndReason, PerceptionKind, UnitId};

/// Settings of one episode.
#[derive(Debug, Clone)]
pub struct EpisodeOptions {
    /// Most interaction cycles.
    pub max_cycles: u32,
    /// Most robot time, seconds.
    pub max_robot_seconds: f64,
    /// Seed of the loop's own random choices (random pushes, RANSAC).
    pub seed: u64,
    /// Segmentation.
    pub segment: SegmentParams,
    /// Evaluation; its module and options come from the strategy's `perception` clause.
    pub evaluate: EvaluateParams,
    /// Likelihood model.
    pub model: LikelihoodModel,
    /// Push planner.
    pub push: PushPlanner,
    /// Grasp planner.
    pub grasp: GraspPlanner,
    /// Radius around the grasp centre whose highest point sets the grasp height, metres.
    pub grasp_probe: f64,
    /// Counting by perception when the fingers closed fully (robots that can look at the
    /// arrangement area).
    pub placement: PlacementParams,
    /// Grasps of a unit too wide for the gripper that are refused while the loop follows it
    /// (each for a test push that may split it); the next is made as the strategy decided:
    /// two items that move as one may still come away one at a time, and the pile must end.
    /// 10 was chosen on the design heaps against 3 and no limit (`docs/results.md`).
    pub max_refusals: u32,
}

/// The cycle limit of `pile run`, `pile demo` and `pile eval` unless told otherwise.
pub const DEFAULT_MAX_CYCLES: u32 = 200;

impl EpisodeOptions {
    /// Defaults with the strategy's perception clause applied.
    pub fn for_strategy(interp: &Interpreter, seed: u64) -> EpisodeOptions {
        EpisodeOptions {
            max_cycles: DEFAULT_MAX_CYCLES,
            max_robot_seconds: 6.0 * 3600.0,
            seed,
            segment: SegmentParams::default(),
            evaluate: super::evaluate_params(interp, seed),
            model: LikelihoodModel::shipped(),
            push: PushPlanner::default(),
            grasp: GraspPlanner::default(),
            grasp_probe: 0.02,
            placement: PlacementParams::default(),
            max_refusals: 10,
        }
    }
}

/// What an episode produced.
#[derive(Debug, Clone)]
pub struct EpisodeResult {
    /// Table II rows.
    pub summary: Summary,
    /// The last observation and its units, for pictures.
    pub last_observation: Option<Perceived>,
}

/// Why the loop stopped early.
struct Stop {
    code: String,
    message: String,
}

impl From<StageError> for Stop {
    fn from(e: StageError) -> Stop {
        Stop {
            code: e.code(),
            message: e.to_string(),
        }
    }
}

/// How a run of cycles can end: normally, on a failure in a stage, or when the trace
/// cannot be written (the only failure that is not an episode's end but an error).
enum Failure {
    Trace(std::io::Error),
    Stop(Stop),
}

macro_rules! stage_failures {
    ($($error:ty),*) => {
        $(impl From<$error> for Failure {
            fn from(e: $error) -> Failure {
                Failure::Stop(Stop::from(StageError::from(e)))
            }
        })*
    };
}

stage_failures!(
    StageError,
    crate::robot::RobotError,
    crate::perception::PerceptionError,
    PlanError
);

/// Runs one episode of `interp`'s strategy on `robot`; `observer` sees every stage and every
/// trace event (compose several with [`Observers`](super::Observers)).
///
/// Fails only when the trace cannot be written; every other failure ends the episode with
/// an `error` event and [`EndReason::Error`].
pub fn run_episode(
    interp: &Interpreter,
    robot: &mut dyn Robot,
    options: &EpisodeOptions,
    scene_name: &str,
    observer: &mut dyn Observer,
) -> std::io::Result<EpisodeResult> {
    run_episode_watched(interp, robot, options, scene_name, observer, &mut ())
}

/// [`run_episode`], asking `reloader` before every decision for a new strategy: one it gives
/// decides from then on (the loop's state carries over; its perception clause sets the
/// evaluation of the pushes after it), and the trace records a `reload` event.
pub fn run_episode_watched(
    interp: &Interpreter,
    robot: &mut dyn Robot,
    options: &EpisodeOptions,
    scene_name: &str,
    observer: &mut dyn Observer,
    reloader: &mut dyn Reloader,
) -> std::io::Result<EpisodeResult> {
    observer.event(&Event::Start {
        format: trace::FORMAT,
        strategy: interp.strategy().name.clone(),
        scene: scene_name.to_string(),
        seed: options.seed,
        params: param_texts(interp),
        perception: interp.strategy().perception.kind,
        source: StrategySource::of(interp),
    })?;
    let mut run = Run {
        given: interp,
        reloaded: None,
        evaluate: options.evaluate.clone(),
        reloader,
        options,
        state: LoopState::default(),
        current: None,
        placement: None,
    };
    let end = match run.cycles(robot, observer) {
        Ok(end) => end,
        Err(Failure::Trace(e)) => return Err(e),
        Err(Failure::Stop(stop)) => {
            observer.event(&Event::Error {
                cycle: run.state.history.cycles,
                code: Some(stop.code),
                message: stop.message,
            })?;
            EndReason::Error
        }
    };
    let h = &run.state.history;
    let mut summary = Summary {
        counted: h.counted,
        grasp_attempts: h.grasps,
        pushes: h.pushes,
        robot_seconds: robot.elapsed(),
        cycles: h.cycles,
        end,
        ..Summary::default()
    };
    observer.ending(&mut summary, robot);
    let summary = summary.rated();
    observer.event(&Event::End {
        summary: summary.clone(),
    })?;
    Ok(EpisodeResult {
        summary,
        last_observation: run.current,
    })
}

struct Run<'a, 'p> {
    /// The strategy the episode started with.
    given: &'a Interpreter<'p>,
    /// The strategy `reloader` gave last, if any: it decides instead.
    reloaded: Option<Box<Reload>>,
    /// Evaluation of pushes: the options', or set by the reloaded strategy's perception.
    evaluate: EvaluateParams,
    reloader: &'a mut dyn Reloader,
    options: &'a EpisodeOptions,
    state: LoopState,
    current: Option<Perceived>,
    /// The last look at the arrangement area.
    placement: Option<Placement>,
}

fn record(observer: &mut dyn Observer, event: Event) -> Result<(), Failure> {
    observer.event(&event).map_err(Failure::Trace)
}

impl Run<'_, '_> {
    /// The strategy deciding now.
    fn interp(&self) -> Interpreter<'_> {
        match &self.reloaded {
            Some(r) => r.interpreter(self.given.limits()),
            None => self.given.clone(),
        }
    }

    /// A new strategy from the reloader, if it has one: it decides from `cycle` on.
    fn reload(&mut self, cycle: u32, observer: &mut dyn Observer) -> Result<(), Failure> {
        let Some(new) = self.reloader.poll() else {
            return Ok(());
        };
        let reloaded = Box::new(new);
        let interp = reloaded.interpreter(self.given.limits());
        self.evaluate = super::evaluate_params(&interp, self.options.seed);
        let event = Event::Reload {
            cycle,
            strategy: interp.strategy().name.clone(),
            params: param_texts(&interp),
            source: StrategySource::of(&interp),
        };
        drop(interp);
        self.reloaded = Some(reloaded);
        record(observer, event)
    }

    fn observe(
        &mut self,
        robot: &mut dyn Robot,
        observer: &mut dyn Observer,
    ) -> Result<Perceived, Failure> {
        self.state.observed();
        let now = cycle::observe(robot, &self.options.segment, observer)?;
        observer.observed(self.state.history.cycles + 1, robot.elapsed(), &now);
        Ok(now)
    }

    fn cycles(
        &mut self,
        robot: &mut dyn Robot,
        observer: &mut dyn Observer,
    ) -> Result<EndReason, Failure> {
        let first = self.observe(robot, observer)?;
        self.current = Some(first);
        loop {
            let now = self.current.take().expect("an observation");
            let cycle = self.state.history.cycles + 1;
            let units = now.unit_rows();
            self.current = Some(now);
            record(
                observer,
                Event::Observe {
                    cycle,
                    time: robot.elapsed(),
                    units,
                },
            )?;
            if cycle > self.options.max_cycles {
                return Ok(EndReason::CycleLimit);
            }
            if robot.elapsed() > self.options.max_robot_seconds {
                return Ok(EndReason::TimeLimit);
            }
            // SIGINT / SIGTERM: stop between cycles, with an `end` event in the trace.
            if super::interrupt::requested() {
                return Ok(EndReason::Interrupted);
            }
            self.reload(cycle, observer)?;
            let now = self.current.take().expect("an observation");
            let next = self.cycle(cycle, &now, robot, observer);
            // A cycle that failed before observing again leaves `now` as the last observation.
            self.current = Some(match next {
                Ok(Step::Next(after)) => *after,
                Ok(Step::Again) => {
                    // Nothing moved: decide again on the same observation.
                    self.current = Some(now);
                    continue;
                }
                Ok(Step::End(end)) => {
                    self.current = Some(now);
                    return Ok(end);
                }
                Err(e) => {
                    self.current = Some(now);
                    return Err(e);
                }
            });
            let lost = observer.acted(cycle, robot);
            for event in lost {
                record(observer, event)?;
            }
        }
    }

    /// One cycle on the observation `now`: decide, plan, act, observe again, evaluate and
    /// update.
    fn cycle(
        &mut self,
        cycle: u32,
        now: &Perceived,
        robot: &mut dyn Robot,
        observer: &mut dyn Observer,
    ) -> Result<Step, Failure> {
        let decided = cycle::decide(&self.interp(), &now.scene, &self.state, observer)
            .map_err(|e| self.strategy_failure(e))?;
        let decision = decided.decision.clone();
        record(
            observer,
            Event::Decide {
                cycle,
                context: Box::new(decided.context),
                decision: decided.decision,
                explanation: decided.explanation,
            },
        )?;
        let Decision::Act {
            target,
            kept,
            confident,
            action,
        } = decision
        else {
            // Units are left that no push can reach: not done.
            return Ok(Step::End(if self.state.unreachable.is_empty() {
                EndReason::Done
            } else {
                EndReason::Unreachable
            }));
        };
        self.state.history.cycles = cycle;
        let reason = self.state.target(target, kept, &now.scene);
        record(
            observer,
            Event::Target {
                cycle,
                unit: target,
                kept,
                reason,
            },
        )?;
        let unit = now
            .scene
            .unit(target)
            .expect("the strategy chose a unit of the scene");
        let o = self.options;
        let chosen = self.graspable(cycle, (target, unit), action, now, robot, observer)?;
        match chosen {
            Chosen::Push(push) => {
                let seed = o.seed ^ (u64::from(cycle) << 32);
                let workspace = robot.workspace();
                let memory = self.state.memory.get(target);
                let history = cycle::PushHistory {
                    retry: memory.unmoved,
                    tried: &memory.directions,
                    last_match: memory.last_match,
                };
                let plan = match cycle::plan_push(
                    &o.push, &now.scene, target, &push, &workspace, seed, history,
                ) {
                    Ok(plan) => plan,
                    Err(e @ PlanError::NoFeasiblePush { .. }) => {
                        // No push of this unit stays in the workspace (a unit at its edge): the
                        // strategy decides again without it until the scene changes.
                        let act = ActRow::Skip {
                            unit: target,
                            reason: e.to_string(),
                        };
                        record(
                            observer,
                            Event::Act {
                                cycle,
                                confident,
                                act,
                            },
                        )?;
                        self.state.unreachable(target);
                        return Ok(Step::Again);
                    }
                    Err(e) => return Err(e.into()),
                };
                let planned = Planned::Push(plan);
                let act = planned.row();
                record(
                    observer,
                    Event::Act {
                        cycle,
                        confident,
                        act,
                    },
                )?;
                observer.decided(cycle, now, target, &planned);
                self.state.memory.of(target).directions.push(plan.direction);
                cycle::push(robot, &plan, observer)?;
                self.state.push_made();
                let after = self.observe(robot, observer)?;
                let kind = self.interp().strategy().perception.kind;
                let evidence =
                    cycle::evaluate_push(now, &after, target, kind, &self.evaluate, observer)?;
                let model = (kind != PerceptionKind::None).then_some(&o.model);
                let evaluation = self
                    .state
                    .pushed(&evidence, model, &now.scene, &after.scene);
                record(observer, Event::Evaluate { cycle, evaluation })?;
                Ok(Step::Next(Box::new(after)))
            }
            Chosen::Grasp(plan) => {
                let planned = Planned::Grasp(plan);
                let act = planned.row();
                record(
                    observer,
                    Event::Act {
                        cycle,
                        confident,
                        act,
                    },
                )?;
                observer.decided(cycle, now, target, &planned);
                observer.grasping(cycle, unit, robot);
                let report = cycle::grasp(robot, &plan, observer)?;
                let mut counted = !report.fingers_closed_fully;
                // Fingers that close fully can still carry a thin item: look where it went.
                let (mut placement, mut looked) = (false, false);
                if !counted
                    && let Some((look, arrived)) = cycle::look_at_placement(
                        robot,
                        report.placed_at,
                        self.placement.as_ref(),
                        &o.placement,
                        observer,
                    )?
                {
                    (counted, placement, looked) = (arrived, arrived, true);
                    self.placement = Some(look);
                }
                self.state.grasp_made(counted);
                let truth = observer.grasped(cycle, counted, robot);
                record(
                    observer,
                    Event::Grasp {
                        cycle,
                        counted,
                        placement,
                        looked,
                        final_opening: report.final_opening,
                        truth,
                    },
                )?;
                let after = self.observe(robot, observer)?;
                let topology = (!counted)
                    .then(|| cycle::rematch(now, &after, target, &self.evaluate.matching));
                self.state
                    .grasped(counted, topology.as_ref(), &now.scene, &after.scene);
                Ok(Step::Next(Box::new(after)))
            }
        }
    }

    /// `action` (a grasp with its plan), unless it is a grasp of a unit wider than the
    /// gripper opens: the fingers would land on the unit instead of closing around it (on
    /// the design heaps none of 29 such grasps held one item), so the strategy's test action
    /// is made instead, and the trace says so, up to `max_refusals` times for one unit. A
    /// strategy whose test action is not a push grasps anyway.
    fn graspable(
        &mut self,
        cycle: u32,
        (target, unit): (UnitId, &SpatialUnit),
        action: Action,
        now: &Perceived,
        robot: &dyn Robot,
        observer: &mut dyn Observer,
    ) -> Result<Chosen, Failure> {
        let grasp = match action {
            Action::Push(push) => return Ok(Chosen::Push(push)),
            Action::Grasp(grasp) => grasp,
        };
        let o = self.options;
        let max_opening = robot.max_opening();
        let plan = cycle::plan_grasp(&o.grasp, o.grasp_probe, unit, &grasp, max_opening);
        if o.grasp.fits(&plan, max_opening)
            || self.state.memory.get(target).refused >= o.max_refusals
        {
            return Ok(Chosen::Grasp(plan));
        }
        let ctx = LoopContext::new(&now.scene, &self.state);
        match self.interp().action(&ctx, target, false) {
            Ok(Action::Push(push)) => {
                self.state.memory.of(target).refused += 1;
                record(
                    observer,
                    Event::GraspRefused {
                        cycle,
                        unit: target,
                        width: plan.width,
                        max_opening,
                    },
                )?;
                Ok(Chosen::Push(push))
            }
            Ok(Action::Grasp(_)) => Ok(Chosen::Grasp(plan)),
            Err(e) => Err(self.strategy_failure(e)),
        }
    }

    fn strategy_failure(&self, e: RuntimeError) -> Failure {
        let located = e.located(&self.interp().program().sources);
        Failure::Stop(Stop {
            code: code_of(&located),
            message: render_plain(&located),
        })
    }
}

/// The action a cycle carries out: a push, or a grasp with its plan, made once by
/// `graspable` (which turns a grasp of a unit wider than the gripper opens into a push).
enum Chosen {
    Push(PushAction),
    Grasp(GraspPlan),
}

/// What a cycle leads to.
enum Step {
    /// The action was made and this is the observation after it.
    Next(Box<Perceived>),
    /// Nothing was done (the target was unreachable): decide again on the same observation.
    Again,
    /// The strategy is done.
    End(EndReason),
}

fn code_of(d: &crate::diagnostic::Located) -> String {
    use miette::Diagnostic;
    d.code()
        .map_or_else(|| "pile::run".into(), |c| c.to_string())
}

/// A run-time diagnostic as plain text: message, location and help (the trace has no
/// terminal to draw on).
fn render_plain(d: &crate::diagnostic::Located) -> String {
    use miette::Diagnostic;
    let mut s = format!("{} at {}", d, d.location());
    if let Some(help) = d.help() {
        s.push_str(&format!("; help: {help}"));
    }
    s
}
