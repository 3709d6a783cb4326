//! The stages of one interaction cycle (paper Fig. 3), each a function with typed inputs
//! and outputs: observe → decide → plan → act → evaluate → update (the last in
//! [`LoopState`](super::state::LoopState)). `run_episode` is the loop that calls them;
//! training (`pile train`) records its push sequences through the same functions.

use std::time::Instant;

use nalgebra::{Point2, Vector2};

use super::context::LoopContext;
use super::geometry::{bounds, crop, footprint, heights, other_footprints, top_near};
use super::observer::{Observer, Stage};
use super::state::LoopState;
use super::trace::{ActRow, GraspRow, PushRow, UnitRow};
use crate::eval::{
    ContextSnapshot, Decision, Explanation, GraspAction, Interpreter, PushAction, RuntimeError,
};
use crate::observation::Observation;
use crate::perception::matching::{MatchParams, match_target};
use crate::perception::{
    EvaluateParams, Evidence, PerceptionError, Placement, PlacementParams, SceneState,
    SegmentParams, SpatialUnit, Target, Topology, View, evaluate, segment,
};
use crate::planning::{
    Footprint, GraspPlan, GraspPlanner, PlanError, PushPlan, PushPlanner, Surroundings,
};
use crate::robot::{GraspReport, Robot, RobotError, Workspace};
use crate::vocab::{PerceptionKind, UnitId};

/// An observation with its spatial units: what every stage after `observe` works on.
#[derive(Debug, Clone)]
pub struct Perceived {
    /// The RGB-D frame.
    pub observation: Observation,
    /// Its spatial units inside the workspace.
    pub scene: SceneState,
}

impl Perceived {
    /// Perception's view of it.
    pub fn view(&self) -> View<'_> {
        View {
            observation: &self.observation,
            scene: &self.scene,
        }
    }

    /// The units as the trace shows them.
    pub fn unit_rows(&self) -> Vec<UnitRow> {
        self.scene
            .units
            .iter()
            .map(|u| UnitRow {
                id: u.id,
                points: u.point_count() as u32,
                area: u.footprint_area,
                height: u.height,
                x: u.centroid.x,
                y: u.centroid.y,
            })
            .collect()
    }
}

/// A planned action, for observers and the trace.
#[derive(Debug, Clone, Copy)]
pub enum Planned {
    /// A push.
    Push(PushPlan),
    /// A grasp (its opening already capped by the gripper).
    Grasp(GraspPlan),
}

impl Planned {
    /// The plan as the trace records it.
    pub fn row(&self) -> ActRow {
        match self {
            Planned::Push(p) => ActRow::Push(PushRow {
                start: [p.start.x, p.start.y],
                contact: [p.contact.x, p.contact.y],
                direction_deg: p.direction_deg(),
                length: p.length,
                motion: p.motion,
                height: p.height,
                boxed_in: p.boxed_in,
            }),
            Planned::Grasp(g) => ActRow::Grasp(GraspRow {
                center: [g.center.x, g.center.y],
                height: g.height,
                yaw_deg: g.yaw.to_degrees(),
                opening: g.opening,
                width: g.width,
            }),
        }
    }
}

/// A failure in a stage: it ends the episode (or a training sequence).
#[derive(Debug, thiserror::Error)]
pub enum StageError {
    /// The robot refused or failed.
    #[error(transparent)]
    Robot(#[from] RobotError),
    /// Perception failed on an observation.
    #[error(transparent)]
    Perception(#[from] PerceptionError),
    /// No action could be planned.
    #[error(transparent)]
    Plan(#[from] PlanError),
}

impl StageError {
    /// The diagnostic code the trace records.
    pub fn code(&self) -> String {
        use miette::Diagnostic;
        match self {
            StageError::Robot(_) => "pile::robot".into(),
            StageError::Perception(_) => "pile::perception".into(),
            StageError::Plan(e) => e.code().map_or("pile::plan".into(), |c| c.to_string()),
        }
    }
}

/// Runs `f`, telling `observer` how long it took.
fn timed<T>(observer: &mut dyn Observer, stage: Stage, f: impl FnOnce() -> T) -> T {
    let t = Instant::now();
    let out = f();
    observer.stage(stage, t.elapsed());
    out
}

/// Observe: capture an RGB-D frame and segment it into spatial units. Only the workspace
/// holds the pile: the arrangement area and the rest of the table are not units.
pub fn observe(
    robot: &mut dyn Robot,
    params: &SegmentParams,
    observer: &mut dyn Observer,
) -> Result<Perceived, StageError> {
    let observation = timed(observer, Stage::Observe, || robot.observe())?;
    let mut params = params.clone();
    params.workspace = Some(crop(&robot.workspace()));
    let scene = timed(observer, Stage::Segment, || segment(&observation, &params))?;
    Ok(Perceived { observation, scene })
}

/// A decision with what it was made on and why (the trace's `decide` event).
#[derive(Debug, Clone)]
pub struct Decided {
    /// What the strategy decided.
    pub decision: Decision,
    /// Everything it could read, as plain data.
    pub context: ContextSnapshot,
    /// Every clause it evaluated, part by part.
    pub explanation: Explanation,
}

/// Decide: the strategy's clauses on the scene and the loop's state (units that no push can
/// reach are left out), explained, with the context as plain data.
pub fn decide(
    interp: &Interpreter,
    scene: &SceneState,
    state: &LoopState,
    observer: &mut dyn Observer,
) -> Result<Decided, RuntimeError> {
    timed(observer, Stage::Decide, || {
        let ctx = LoopContext::new(scene, state);
        let (decision, explanation) = interp.decide_explained(&ctx)?;
        Ok(Decided {
            decision,
            context: ctx.snapshot(),
            explanation,
        })
    })
}

/// What a push plan needs of the target's memory.
#[derive(Debug, Clone, Copy, Default)]
pub struct PushHistory<'a> {
    /// Pushes in a row that left the target where it was: such a push is not repeated as it
    /// was (see [`PushPlanner::plan_retry`]).
    pub retry: u32,
    /// Unit directions of the pushes tried on it since it was chosen (`direction: untried`).
    pub tried: &'a [Vector2<f64>],
    /// The match fraction of its last push with evidence (0 without).
    pub last_match: f64,
}

/// Plan a push of `target` among the other units, inside `workspace`, by the action's
/// direction policy (see [`PushPlanner::plan_around`]).
pub fn plan_push(
    planner: &PushPlanner,
    scene: &SceneState,
    target: UnitId,
    push: &PushAction,
    workspace: &Workspace,
    seed: u64,
    history: PushHistory,
) -> Result<PushPlan, PlanError> {
    let unit = scene
        .unit(target)
        .expect("the strategy chose a unit of the scene");
    let others = other_footprints(scene, target);
    let others: Vec<&Footprint> = others.iter().collect();
    let around = Surroundings {
        others: &others,
        workspace: &bounds(workspace),
        pile_centre: pile_centre(scene),
        tried: history.tried,
        last_match: history.last_match,
    };
    planner.plan_around(
        &footprint(unit),
        heights(unit),
        &around,
        push,
        seed,
        history.retry,
    )
}

/// The centre of everything on the table: the units' centroids weighted by footprint area.
fn pile_centre(scene: &SceneState) -> Point2<f64> {
    let (mut sum, mut area) = (Vector2::zeros(), 0.0);
    for u in &scene.units {
        sum += Vector2::new(u.centroid.x, u.centroid.y) * u.footprint_area;
        area += u.footprint_area;
    }
    if area > 0.0 {
        Point2::from(sum / area)
    } else {
        Point2::origin()
    }
}

/// Plan a grasp of `unit`. The fingers go down to half the height of what lies under the
/// grasp centre (to the table over a gap), not of the unit's highest point; the opening is
/// capped by the gripper's.
pub fn plan_grasp(
    planner: &GraspPlanner,
    probe: f64,
    unit: &SpatialUnit,
    grasp: &GraspAction,
    max_opening: f64,
) -> GraspPlan {
    let print = footprint(unit);
    let under = top_near(unit, print.centroid, probe);
    let mut plan = planner.plan(&print, under, grasp);
    plan.opening = plan.opening.min(max_opening);
    plan
}

/// Act: push as planned.
pub fn push(
    robot: &mut dyn Robot,
    plan: &PushPlan,
    observer: &mut dyn Observer,
) -> Result<(), RobotError> {
    timed(observer, Stage::Push, || robot.push(&(*plan).into())).map(|_| ())
}

/// Act: grasp as planned and place what was lifted in the arrangement area.
pub fn grasp(
    robot: &mut dyn Robot,
    plan: &GraspPlan,
    observer: &mut dyn Observer,
) -> Result<GraspReport, RobotError> {
    timed(observer, Stage::Grasp, || {
        robot.grasp_and_place(&(*plan).into())
    })
}

/// Count by perception after a grasp whose fingers closed fully: the robot looks at the
/// arrangement slot where it released (`at`), and an item that arrived there since the
/// `previous` look is counted. `None` when the robot cannot look there.
pub fn look_at_placement(
    robot: &mut dyn Robot,
    at: Point2<f64>,
    previous: Option<&Placement>,
    params: &PlacementParams,
    observer: &mut dyn Observer,
) -> Result<Option<(Placement, bool)>, StageError> {
    let Some(obs) = timed(observer, Stage::Observe, || robot.look_at_placement(at))? else {
        return Ok(None);
    };
    let look = timed(observer, Stage::Segment, || {
        Placement::look(&obs, at, params)
    })?;
    let arrived = look.arrived(previous);
    Ok(Some((look, arrived)))
}

/// Evaluate a push of `target`: match it in the after observation and, unless the strategy
/// has `perception none`, collect the evidence that it moved as one rigid item.
pub fn evaluate_push(
    before: &Perceived,
    after: &Perceived,
    target: UnitId,
    perception: PerceptionKind,
    params: &EvaluateParams,
    observer: &mut dyn Observer,
) -> Result<Evidence, PerceptionError> {
    timed(observer, Stage::Evaluate, || match perception {
        PerceptionKind::None => Ok(Evidence::none(rematch(
            before,
            after,
            target,
            &params.matching,
        ))),
        PerceptionKind::Sparse | PerceptionKind::Shape => {
            evaluate(before.view(), after.view(), Target::Unit(target), params)
        }
    })
}

/// Match `target` between two observations (after a grasp that counted nothing).
pub fn rematch(
    before: &Perceived,
    after: &Perceived,
    target: UnitId,
    params: &MatchParams,
) -> Topology {
    match_target(
        (&before.observation, &before.scene),
        (&after.observation, &after.scene),
        target,
        params,
    )
}
