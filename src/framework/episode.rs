//! The pile interaction loop of Fig. 3: observe, TaskIncomplete, SelectTarget, SelectAction,
//! execute, EvaluateAction, UpdateState; until the task is complete or a limit is reached.
//!
//! A failure of perception, planning, the robot or the strategy ends the episode cleanly:
//! the error is recorded in the trace, no further motion is sent, and the summary covers
//! everything up to it.

use std::collections::BTreeSet;
use std::time::Instant;

use nalgebra::Point3;

use super::state::{
    History, Last, LoopContext, Tracked, bounds, crop, footprint, heights, other_footprints,
    top_near,
};
use super::timing::Timings;
use super::trace::{EvaluationRow, Event, TraceSink, UnitRow};
use crate::builtins::PerceptionKind;
use crate::eval::{Action, Decision, Interpreter};
use crate::experiment::{GraspRecord, Summary};
use crate::observation::Observation;
use crate::perception::{
    self, EvaluateParams, Evidence, LikelihoodModel, Module, MotionClass, SceneState,
    SegmentParams, Target, Topology, View, evaluate, segment,
};
use crate::planning::{Footprint, GraspPlan, GraspPlanner, PushPlan, PushPlanner};
use crate::robot::{GraspCommand, PushCommand, Robot};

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
    /// Evaluation; its module comes from the strategy's `perception` clause.
    pub evaluate: EvaluateParams,
    /// Likelihood model.
    pub model: LikelihoodModel,
    /// Push planner.
    pub push: PushPlanner,
    /// Grasp planner.
    pub grasp: GraspPlanner,
    /// An item belongs to a unit (for scoring) when it covers this fraction of its pixels.
    pub item_fraction: f64,
    /// Radius around the grasp centre whose highest point sets the grasp height, metres.
    pub grasp_probe: f64,
}

impl EpisodeOptions {
    /// Defaults with the strategy's perception options applied.
    pub fn for_strategy(interp: &Interpreter, seed: u64) -> EpisodeOptions {
        let mut evaluate = EvaluateParams::default();
        let strategy = interp.strategy();
        evaluate.module = match strategy.perception.kind {
            PerceptionKind::Shape => Module::Shape,
            PerceptionKind::Sparse | PerceptionKind::None => Module::Sparse,
        };
        let option = |name| interp.perception_option(name);
        if let Some(n) = option("transforms") {
            evaluate.rigid.max_transforms = n as usize;
        }
        if let Some(n) = option("features") {
            evaluate.features.max_corners = n as i32;
        }
        if let Some(r) = option("match_radius") {
            evaluate.dense.radius = r as f32;
        }
        if let Some(n) = option("rotations") {
            evaluate.shape.perturbations = n as usize;
        }
        if let Some(a) = option("max_rotation") {
            evaluate.shape.max_angle_deg = a.to_degrees();
        }
        evaluate.rigid.seed = seed;
        evaluate.shape.seed = seed;
        EpisodeOptions {
            max_cycles: 200,
            max_robot_seconds: 6.0 * 3600.0,
            seed,
            segment: SegmentParams::default(),
            evaluate,
            model: LikelihoodModel::shipped(),
            push: PushPlanner::default(),
            grasp: GraspPlanner::default(),
            item_fraction: 0.05,
            grasp_probe: 0.02,
        }
    }
}

/// What an episode produced.
#[derive(Debug, Clone)]
pub struct EpisodeResult {
    /// Table II rows.
    pub summary: Summary,
    /// Every grasp with its Table I class (empty without ground truth).
    pub grasps: Vec<GraspRecord>,
    /// Wall time per stage.
    pub timings: Timings,
    /// The last observation and its units, for pictures.
    pub last_observation: Option<(Observation, SceneState)>,
}

/// A planned action, for pictures and the trace.
#[derive(Debug, Clone, Copy)]
pub enum Planned {
    /// A push.
    Push(PushPlan),
    /// A grasp.
    Grasp(GraspPlan),
}

/// Observes each decision's observation (for `--images`): called before the action runs.
pub trait Observer {
    /// The observation of `cycle`, its units, the target and the plan.
    fn decided(
        &mut self,
        cycle: u32,
        observation: &Observation,
        scene: &SceneState,
        target: perception::UnitId,
        plan: &Planned,
    );
}

impl Observer for () {
    fn decided(
        &mut self,
        _: u32,
        _: &Observation,
        _: &SceneState,
        _: perception::UnitId,
        _: &Planned,
    ) {
    }
}

/// Why the loop stopped early.
struct Stop {
    code: Option<String>,
    message: String,
}

impl Stop {
    fn new(code: &str, error: &dyn std::fmt::Display) -> Stop {
        Stop {
            code: Some(code.to_string()),
            message: error.to_string(),
        }
    }
}

/// Runs one episode of `interp`'s strategy on `robot`, recording every stage in `sink`.
///
/// Fails only when the trace cannot be written; every other failure ends the episode with
/// an `error` event and `summary.end == "error"`.
pub fn run_episode(
    interp: &Interpreter,
    robot: &mut dyn Robot,
    options: &EpisodeOptions,
    scene_name: &str,
    sink: &mut dyn TraceSink,
    observer: &mut dyn Observer,
) -> std::io::Result<EpisodeResult> {
    let mut run = Run {
        interp,
        options,
        timings: Timings::default(),
        tracked: None,
        last: Last::default(),
        history: History::default(),
        grasps: Vec::new(),
        lost: BTreeSet::new(),
        current: None,
        unreachable: BTreeSet::new(),
    };
    let items = robot.ground_truth().map_or(0, |t| t.item_count()) as u32;
    let params = interp
        .params()
        .map(|(n, v)| match v {
            crate::check::program::Literal::Number(x) => format!("{n}={x}"),
            crate::check::program::Literal::Bool(b) => format!("{n}={b}"),
        })
        .collect();
    let perception = format!("{:?}", interp.strategy().perception.kind).to_lowercase();
    sink.record(&Event::Start {
        strategy: interp.strategy().name.clone(),
        scene: scene_name.to_string(),
        seed: options.seed,
        params,
        perception,
    })?;
    let end = match run.cycles(robot, sink, observer) {
        Ok(end) => end,
        Err(Failure::Trace(e)) => return Err(e),
        Err(Failure::Stop(stop)) => {
            sink.record(&Event::Error {
                cycle: run.history.cycles,
                code: stop.code,
                message: stop.message,
            })?;
            "error"
        }
    };
    let summary = Summary::new(
        items,
        &run.grasps,
        run.history.pushes,
        run.lost.len() as u32,
        robot.elapsed(),
        run.history.cycles,
        end,
    );
    let summary = match robot.ground_truth() {
        Some(_) => summary,
        None => summary.without_ground_truth(run.history.counted, run.history.grasps),
    };
    sink.record(&Event::End {
        summary: summary.clone(),
    })?;
    Ok(EpisodeResult {
        summary,
        grasps: run.grasps,
        timings: run.timings,
        last_observation: run.current,
    })
}

enum Failure {
    Trace(std::io::Error),
    Stop(Stop),
}

impl From<crate::robot::RobotError> for Failure {
    fn from(e: crate::robot::RobotError) -> Failure {
        Failure::Stop(Stop::new("pile::robot", &e))
    }
}

impl From<perception::PerceptionError> for Failure {
    fn from(e: perception::PerceptionError) -> Failure {
        Failure::Stop(Stop::new("pile::perception", &e))
    }
}

impl From<crate::planning::PlanError> for Failure {
    fn from(e: crate::planning::PlanError) -> Failure {
        use miette::Diagnostic;
        let code = e.code().map_or("pile::plan".to_string(), |c| c.to_string());
        Failure::Stop(Stop::new(&code, &e))
    }
}

fn trace(r: std::io::Result<()>) -> Result<(), Failure> {
    r.map_err(Failure::Trace)
}

struct Run<'a, 'p> {
    interp: &'a Interpreter<'p>,
    options: &'a EpisodeOptions,
    timings: Timings,
    tracked: Option<Tracked>,
    last: Last,
    history: History,
    grasps: Vec<GraspRecord>,
    lost: BTreeSet<u32>,
    current: Option<(Observation, SceneState)>,
    /// Units of the current observation that no push can reach.
    unreachable: BTreeSet<perception::UnitId>,
}

impl Run<'_, '_> {
    fn observe(&mut self, robot: &mut dyn Robot) -> Result<(Observation, SceneState), Failure> {
        self.unreachable.clear();
        let t = Instant::now();
        let observation = robot.observe()?;
        self.timings.observe += t.elapsed();
        let t = Instant::now();
        // Only the workspace holds the pile: the arrangement area and the rest of the table
        // are not spatial units.
        let w = robot.workspace();
        let mut params = self.options.segment.clone();
        params.workspace = Some(crop(&w));
        let scene = segment(&observation, &params)?;
        self.timings.segment += t.elapsed();
        Ok((observation, scene))
    }

    fn cycles(
        &mut self,
        robot: &mut dyn Robot,
        sink: &mut dyn TraceSink,
        observer: &mut dyn Observer,
    ) -> Result<&'static str, Failure> {
        let (obs, scene) = self.observe(robot)?;
        self.current = Some((obs, scene));
        loop {
            let (obs, scene) = self.current.clone().expect("an observation");
            let cycle = self.history.cycles + 1;
            trace(sink.record(&Event::Observe {
                cycle,
                time: robot.elapsed(),
                units: unit_rows(&scene),
            }))?;
            if cycle > self.options.max_cycles {
                return Ok("cycle_limit");
            }
            if robot.elapsed() > self.options.max_robot_seconds {
                return Ok("time_limit");
            }
            if super::interrupt::requested() {
                return Ok("interrupted");
            }
            let t = Instant::now();
            let decision = {
                let ctx =
                    LoopContext::new(&scene, self.tracked.as_ref(), &self.last, &self.history)
                        .without(self.unreachable.iter().copied());
                self.interp.decide(&ctx)
            };
            self.timings.decide += t.elapsed();
            let decision = decision.map_err(|e| {
                let located = e.located(&self.interp.program().sources);
                Failure::Stop(Stop {
                    code: Some(code_of(&located)),
                    message: render_plain(&located),
                })
            })?;
            let Decision::Act {
                target,
                kept,
                confident,
                action,
            } = decision
            else {
                // Units are left that no push can reach: not done.
                return Ok(if self.unreachable.is_empty() {
                    "done"
                } else {
                    "unreachable"
                });
            };
            self.history.cycles = cycle;
            let target = perception::UnitId(target.0);
            if self.tracked.as_ref().is_none_or(|t| t.unit != target) {
                self.tracked = Some(Tracked::new(target));
            }
            let why = if kept {
                let t = self.tracked.as_ref().expect("tracked");
                format!("{} pushes, ratio {:.2}", t.pushes, t.ratio.ratio)
            } else {
                let area = scene.unit(target).map_or(0.0, |u| u.footprint_area);
                format!("{:.1} cm2 of {} units", area * 1e4, scene.units.len())
            };
            trace(sink.record(&Event::Target {
                cycle,
                unit: target.0,
                kept,
                why,
            }))?;
            let unit = scene
                .unit(target)
                .expect("the strategy chose a unit of the scene");
            let others = other_footprints(&scene, target);
            let others: Vec<&Footprint> = others.iter().collect();
            let bounds = bounds(&robot.workspace());
            match action {
                Action::Push(push) => {
                    let seed = self.options.seed ^ (u64::from(cycle) << 32);
                    let plan = match self.options.push.plan(
                        &footprint(unit),
                        heights(unit),
                        &others,
                        &bounds,
                        &push,
                        seed,
                    ) {
                        Ok(plan) => plan,
                        Err(e @ crate::planning::PlanError::NoFeasiblePush { .. }) => {
                            // No push of this unit stays in the workspace (a unit at its edge):
                            // the strategy decides again without it until the scene changes.
                            trace(sink.record(&Event::Act {
                                cycle,
                                confident,
                                action: "skip".into(),
                                plan: format!(
                                    "{e}; unit {} is left out until the scene changes",
                                    target.0
                                ),
                            }))?;
                            self.unreachable.insert(target);
                            if self.tracked.as_ref().is_some_and(|t| t.unit == target) {
                                self.tracked = None;
                            }
                            continue;
                        }
                        Err(e) => return Err(e.into()),
                    };
                    let text = format!(
                        "from ({:.3}, {:.3}) m toward {:.0} deg, {:.1} cm (target moves {:.1} cm) at {:.1} cm{}",
                        plan.start.x,
                        plan.start.y,
                        plan.direction.y.atan2(plan.direction.x).to_degrees(),
                        plan.length * 100.0,
                        plan.motion * 100.0,
                        plan.height * 100.0,
                        if plan.boxed_in {
                            "; boxed in: from the freest side"
                        } else {
                            ""
                        }
                    );
                    trace(sink.record(&Event::Act {
                        cycle,
                        confident,
                        action: "push".into(),
                        plan: text,
                    }))?;
                    observer.decided(cycle, &obs, &scene, target, &Planned::Push(plan));
                    let command = PushCommand {
                        start: plan.start,
                        direction: plan.direction,
                        length: plan.length,
                        height: plan.height,
                    };
                    let t = Instant::now();
                    robot.push(&command)?;
                    self.timings.act += t.elapsed();
                    self.history.pushes += 1;
                    let (after_obs, after_scene) = self.observe(robot)?;
                    self.after_push(
                        cycle,
                        (&obs, &scene),
                        (&after_obs, &after_scene),
                        target,
                        sink,
                    )?;
                    self.current = Some((after_obs, after_scene));
                }
                Action::Grasp(grasp) => {
                    // The fingers go down to half the height of what lies under the grasp
                    // centre (to the table over a gap), not of the unit's highest point.
                    let print = footprint(unit);
                    let under = top_near(unit, print.centroid, self.options.grasp_probe);
                    let plan = self.options.grasp.plan(&print, under, &grasp);
                    let opening = plan.opening.min(robot.max_opening());
                    let text = format!(
                        "at ({:.3}, {:.3}) m, closing along {:.0} deg, opening {:.1} cm (unit {:.1} cm wide)",
                        plan.center.x,
                        plan.center.y,
                        plan.yaw.to_degrees(),
                        opening * 100.0,
                        plan.width * 100.0
                    );
                    trace(sink.record(&Event::Act {
                        cycle,
                        confident,
                        action: "grasp".into(),
                        plan: text,
                    }))?;
                    observer.decided(cycle, &obs, &scene, target, &Planned::Grasp(plan));
                    let in_target = robot
                        .ground_truth()
                        .map(|t| t.items_in_pixels(&unit.cloud.pixels, self.options.item_fraction));
                    let command = GraspCommand {
                        center: Point3::new(plan.center.x, plan.center.y, plan.height),
                        yaw: plan.yaw,
                        opening,
                    };
                    let t = Instant::now();
                    let report = robot.grasp_and_place(&command)?;
                    self.timings.act += t.elapsed();
                    let counted = !report.fingers_closed_fully;
                    self.history.grasps += 1;
                    self.history.counted += u32::from(counted);
                    let (outcome, target_items, grasped_items) =
                        match (in_target, robot.ground_truth()) {
                            (Some(items), Some(truth)) => {
                                let record = GraspRecord::new(
                                    cycle,
                                    items,
                                    truth.last_grasp_placed(),
                                    counted,
                                );
                                let out = (
                                    Some(record.outcome),
                                    record.target_items.iter().copied().collect(),
                                    record.grasped_items.iter().copied().collect(),
                                );
                                self.grasps.push(record);
                                out
                            }
                            _ => (None, Vec::new(), Vec::new()),
                        };
                    trace(sink.record(&Event::Grasp {
                        cycle,
                        counted,
                        final_opening: report.final_opening,
                        outcome,
                        target_items,
                        grasped_items,
                    }))?;
                    let (after_obs, after_scene) = self.observe(robot)?;
                    self.after_grasp(counted, (&obs, &scene), (&after_obs, &after_scene), target);
                    self.current = Some((after_obs, after_scene));
                }
            }
            if let Some(truth) = robot.ground_truth() {
                let lost: Vec<u32> = truth.lost_items().difference(&self.lost).copied().collect();
                if !lost.is_empty() {
                    self.lost.extend(lost.iter().copied());
                    trace(sink.record(&Event::Lost { cycle, items: lost }))?;
                }
            }
        }
    }

    /// EvaluateAction and UpdateState after a push.
    fn after_push(
        &mut self,
        cycle: u32,
        before: (&Observation, &SceneState),
        after: (&Observation, &SceneState),
        target: perception::UnitId,
        sink: &mut dyn TraceSink,
    ) -> Result<(), Failure> {
        let t = Instant::now();
        let evidence = if self.interp.strategy().perception.kind == PerceptionKind::None {
            let topology = perception::matching::match_target(
                before,
                after,
                target,
                &self.options.evaluate.matching,
            );
            Evidence::none(topology)
        } else {
            let b = View {
                observation: before.0,
                scene: before.1,
            };
            let a = View {
                observation: after.0,
                scene: after.1,
            };
            evaluate(b, a, Target::Unit(target), &self.options.evaluate)?
        };
        self.timings.evaluate += t.elapsed();
        let assessed = if self.interp.strategy().perception.kind == PerceptionKind::None {
            None
        } else {
            self.options.model.assess(&evidence)
        };
        let translation = evidence.translation();
        let mut last = Last {
            action: "push".into(),
            topology: topology_name(&evidence.topology).into(),
            matched: evidence.topology.after_unit().is_some(),
            removed: false,
            counted: false,
            ratio: assessed.map_or(1.0, |(_, r)| r),
            match_fraction: evidence.best().map_or(0.0, |b| b.match_fraction),
            translation: translation.unwrap_or(0.0),
            rotation: evidence.rotation_deg().map_or(0.0, f64::to_radians),
            motion: match assessed {
                None => "still",
                Some((MotionClass::Small, _)) => "small",
                Some((MotionClass::Large, _)) => "large",
            }
            .into(),
        };
        match (evidence.topology.after_unit(), self.tracked.as_mut()) {
            (Some(after_unit), Some(tracked)) => {
                tracked.unit = after_unit;
                tracked.pushes += 1;
                tracked.pushes_since_grasp += 1;
                if let Some((_, r)) = assessed {
                    tracked.ratio.push(r);
                }
            }
            _ => {
                self.tracked = None;
                self.history.resets += 1;
                last.matched = false;
            }
        }
        let cumulative = self.tracked.as_ref().map_or(1.0, |t| t.ratio.ratio);
        let evaluation = EvaluationRow {
            topology: last.topology.clone(),
            matched_unit: evidence.topology.after_unit().map(|u| u.0),
            translation,
            rotation_deg: evidence.rotation_deg(),
            match_fraction: evidence.best().map(|b| b.match_fraction),
            candidates: evidence.candidates.len() as u32,
            motion: last.motion.clone(),
            ratio: last.ratio,
            cumulative_ratio: cumulative,
        };
        self.last = last;
        trace(sink.record(&Event::Evaluate { cycle, evaluation }))
    }

    /// UpdateState after a grasp: a counted item removes the target; otherwise the target is
    /// matched again (or reset) and the next grasp waits for more pushes.
    fn after_grasp(
        &mut self,
        counted: bool,
        before: (&Observation, &SceneState),
        after: (&Observation, &SceneState),
        target: perception::UnitId,
    ) {
        let mut last = Last {
            action: "grasp".into(),
            counted,
            ..Last::default()
        };
        if counted {
            last.removed = true;
            last.topology = "vanished".into();
            self.tracked = None;
        } else {
            let topology = perception::matching::match_target(
                before,
                after,
                target,
                &self.options.evaluate.matching,
            );
            last.topology = topology_name(&topology).into();
            match (topology.after_unit(), self.tracked.as_mut()) {
                (Some(after_unit), Some(tracked)) => {
                    tracked.unit = after_unit;
                    tracked.grasps += 1;
                    tracked.pushes_since_grasp = 0;
                    last.matched = true;
                }
                _ => {
                    self.tracked = None;
                    self.history.resets += 1;
                }
            }
        }
        self.last = last;
    }
}

/// The language's topology symbol for perception's outcome (`unmoved` is a match).
fn topology_name(topology: &Topology) -> &'static str {
    match topology {
        Topology::Matched { .. } | Topology::Unmoved { .. } | Topology::Scene => "matched",
        Topology::Vanished => "vanished",
        Topology::Split { .. } => "split",
        Topology::Merged { .. } => "merged",
    }
}

fn unit_rows(scene: &SceneState) -> Vec<UnitRow> {
    scene
        .units
        .iter()
        .map(|u| UnitRow {
            id: u.id.0,
            points: u.point_count() as u32,
            area: u.footprint_area,
            height: u.height,
            x: u.centroid.x,
            y: u.centroid.y,
        })
        .collect()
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
