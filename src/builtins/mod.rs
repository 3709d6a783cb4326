//! The builtin registry, as data: roots, attributes, symbols, functions, actions and
//! perception modules, each with its signature and documentation.
//!
//! The checker resolves names against these tables, the interpreter dispatches on the ids they
//! carry, and `pile builtins` prints them. Adding a query means adding a row here and a case in
//! the [`crate::eval::DecisionContext`] that answers it.

mod listing;

pub use listing::{listing_json, listing_text, signature};

use crate::perception::EvaluateParams;
pub use crate::vocab::{ActionKind, PerceptionKind, Symbol};
use crate::vocab::{Direction, Family, Motion, Topology, Type};

/// The roots of every query: `scene`, `target`, `last` and `history`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Root {
    /// The current scene state (Fig. 3 SceneState).
    Scene,
    /// The target unit (only in `keep target when`, `confident when`, `complete`, `test`).
    Target,
    /// The last action and what it did.
    Last,
    /// The action history of the episode.
    History,
}

/// Documentation of a root.
pub struct RootSpec {
    /// Name as written.
    pub name: &'static str,
    /// Which root.
    pub root: Root,
    /// Its type.
    pub ty: Type,
    /// What it is.
    pub doc: &'static str,
}

/// The roots.
#[rustfmt::skip]
pub const ROOTS: &[RootSpec] = &[
    RootSpec { name: "scene", root: Root::Scene, ty: Type::Scene, doc: "The current scene state: the spatial units on the table." },
    RootSpec { name: "target", root: Root::Target, ty: Type::Unit, doc: "The target unit. In `keep target when`: the last target; in `confident when`, `complete` and `test`: the target of this cycle. Not available in `incomplete when`, `done when` or `select`." },
    RootSpec { name: "last", root: Root::Last, ty: Type::Last, doc: "The last action and its evaluated result." },
    RootSpec { name: "history", root: Root::History, ty: Type::History, doc: "Counts over the whole episode so far." },
];

/// A field that can be read from a value of some type.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Attr {
    /// `scene.units`
    SceneUnits,
    /// `units.count`
    UnitsCount,
    /// `units.empty`
    UnitsEmpty,
    /// A field of a spatial unit.
    Unit(UnitAttr),
    /// A field of `last`.
    Last(LastAttr),
    /// A field of `history`.
    History(HistoryAttr),
}

/// Fields of a spatial unit, answered by the decision context.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum UnitAttr {
    /// Identifier within the episode.
    Id,
    /// Footprint area on the table plane.
    Area,
    /// Highest point above the table.
    Height,
    /// Extent across the principal axis.
    Width,
    /// Extent along the principal axis.
    Length,
    /// Centroid x in the table frame.
    X,
    /// Centroid y in the table frame.
    Y,
    /// Number of cloud points.
    Points,
    /// Gap to the nearest other unit.
    Clearance,
    /// Pushes on this unit while it was the target.
    Pushes,
    /// Grasp attempts on this unit while it was the target.
    Grasps,
    /// Pushes since the last grasp attempt on it.
    PushesSinceGrasp,
    /// Cumulative likelihood ratio of singulation.
    Ratio,
    /// Whether the strategy gave up on it as a target.
    GivenUp,
    /// Times the strategy gave up on it as a target.
    Drops,
    /// Pushes in a row that left it where it was or moved it too little to measure.
    Unmoved,
    /// Match fraction of its last push with evidence.
    LastMatch,
    /// How narrow its footprint is at its weakest joint.
    Neck,
    /// Height step across its weakest joint.
    Step,
    /// Candidate transforms its last push found.
    Candidates,
    /// Product of its last two single-push ratios.
    Trend,
}

impl UnitAttr {
    /// Whether the field is a bool (the context answers 0 or 1).
    pub fn is_bool(self) -> bool {
        self == UnitAttr::GivenUp
    }
}

/// Fields of `last`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum LastAttr {
    /// What the last action was.
    Action,
    /// What it did to the target's unit.
    Topology,
    /// Whether the target was matched after it.
    Matched,
    /// Whether it removed the target (a grasp that lifted something).
    Removed,
    /// Whether it counted an item (fingers did not close fully, or it was seen at its slot).
    Counted,
    /// Single-push likelihood ratio.
    Ratio,
    /// Dense match fraction of the best transform.
    MatchFraction,
    /// Translation of the best transform.
    Translation,
    /// Rotation of the best transform.
    Rotation,
    /// Motion class of the best transform.
    Motion,
}

/// Fields of `history`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum HistoryAttr {
    /// Pushes in the episode.
    Pushes,
    /// Grasp attempts in the episode.
    Grasps,
    /// Items counted.
    Counted,
    /// Interaction cycles.
    Cycles,
    /// Target resets (topology changes or lost targets).
    Resets,
}

/// One readable field.
pub struct AttrSpec {
    /// Type the field is read from.
    pub owner: Type,
    /// Field name.
    pub name: &'static str,
    /// Id.
    pub attr: Attr,
    /// Field type.
    pub ty: Type,
    /// Whether the value comes from perception's evidence (meaningless with `perception none`).
    pub evidence: bool,
    /// What it means, with its unit.
    pub doc: &'static str,
}

macro_rules! attrs {
    ($($owner:expr, $name:literal, $attr:expr, $ty:expr, $ev:literal, $doc:literal;)*) => {
        &[$(AttrSpec { owner: $owner, name: $name, attr: $attr, ty: $ty, evidence: $ev, doc: $doc }),*]
    };
}

/// Every field.
pub const ATTRS: &[AttrSpec] = attrs![
    Type::Scene, "units", Attr::SceneUnits, Type::Units, false, "The spatial units on the table, in a stable order.";
    Type::Units, "count", Attr::UnitsCount, Type::Count, false, "How many units.";
    Type::Units, "empty", Attr::UnitsEmpty, Type::Bool, false, "Whether there is no unit.";
    Type::Unit, "id", Attr::Unit(UnitAttr::Id), Type::Count, false, "The unit's identifier (stable while it is tracked).";
    Type::Unit, "area", Attr::Unit(UnitAttr::Area), Type::Area, false, "Footprint area on the table plane (the paper's pile size).";
    Type::Unit, "height", Attr::Unit(UnitAttr::Height), Type::Length, false, "Highest point above the table.";
    Type::Unit, "width", Attr::Unit(UnitAttr::Width), Type::Length, false, "Footprint extent across its principal axis.";
    Type::Unit, "length", Attr::Unit(UnitAttr::Length), Type::Length, false, "Footprint extent along its principal axis.";
    Type::Unit, "x", Attr::Unit(UnitAttr::X), Type::Length, false, "Centroid x in the table frame.";
    Type::Unit, "y", Attr::Unit(UnitAttr::Y), Type::Length, false, "Centroid y in the table frame.";
    Type::Unit, "points", Attr::Unit(UnitAttr::Points), Type::Count, false, "Number of cloud points in the unit.";
    Type::Unit, "clearance", Attr::Unit(UnitAttr::Clearance), Type::Length, false, "Gap between its footprint and the nearest other unit's (very large when alone).";
    Type::Unit, "pushes", Attr::Unit(UnitAttr::Pushes), Type::Count, false, "Pushes on this unit since it was last selected as the target (remembered while the loop can follow the unit; 0 for a unit never pushed).";
    Type::Unit, "grasps", Attr::Unit(UnitAttr::Grasps), Type::Count, false, "Grasp attempts on this unit since it was last selected as the target.";
    Type::Unit, "pushes_since_grasp", Attr::Unit(UnitAttr::PushesSinceGrasp), Type::Count, false, "Pushes on it since its last grasp attempt (all its pushes if none).";
    Type::Unit, "ratio", Attr::Unit(UnitAttr::Ratio), Type::Number, true, "Cumulative likelihood ratio P(single)/P(multiple) over its pushes since it was last selected (1 without evidence).";
    Type::Unit, "given_up", Attr::Unit(UnitAttr::GivenUp), Type::Bool, false, "Whether the strategy gave up on this unit as a target (`keep target when` turned false) since the loop began to follow it. A split or merge starts a unit's memory afresh.";
    Type::Unit, "drops", Attr::Unit(UnitAttr::Drops), Type::Count, false, "Times the strategy gave up on this unit as a target while the loop followed it (`given_up` is `drops > 0`): among units all given up, the one dropped least often has waited longest. A split or merge starts a unit's memory afresh.";
    Type::Unit, "unmoved", Attr::Unit(UnitAttr::Unmoved), Type::Count, false, "Pushes in a row that left this unit where it was or moved it less than perception can measure.";
    Type::Unit, "last_match", Attr::Unit(UnitAttr::LastMatch), Type::Number, true, "Dense match fraction of the last push on this unit that gave evidence (0 without).";
    Type::Unit, "neck", Attr::Unit(UnitAttr::Neck), Type::Number, false, "How much narrower the footprint is at its weakest joint than its convex hull there, 0-1 (0: convex, as one item is; near 1: two items that barely touch). The joint is where `push(u, direction: joint)` pushes along.";
    Type::Unit, "step", Attr::Unit(UnitAttr::Step), Type::Length, false, "Height step across its weakest joint (two touching items seldom have one height; 0 for a flat top).";
    Type::Unit, "candidates", Attr::Unit(UnitAttr::Candidates), Type::Count, true, "Candidate rigid transforms the last push on it found (sparse and shape-based; several when its parts moved differently, 0 without).";
    Type::Unit, "trend", Attr::Unit(UnitAttr::Trend), Type::Number, true, "Product of the single-push likelihood ratios of its last two pushes with evidence (1 without): above 1 the evidence is turning toward one item, below 1 toward several.";
    Type::Last, "action", Attr::Last(LastAttr::Action), Type::Symbol(Family::ActionKind), false, "The last action: none (first cycle), push or grasp.";
    Type::Last, "topology", Attr::Last(LastAttr::Topology), Type::Symbol(Family::Topology), false, "What it did to the target's unit: matched, vanished, split, merged or reset.";
    Type::Last, "matched", Attr::Last(LastAttr::Matched), Type::Bool, false, "Whether the target's unit was matched in the new observation.";
    Type::Last, "removed", Attr::Last(LastAttr::Removed), Type::Bool, false, "Whether the last action removed the target (a grasp lifted it).";
    Type::Last, "counted", Attr::Last(LastAttr::Counted), Type::Bool, false, "Whether the last grasp counted an item (the fingers did not close fully, or the look at its arrangement slot saw it arrive).";
    Type::Last, "ratio", Attr::Last(LastAttr::Ratio), Type::Number, true, "Likelihood ratio of the last push alone (1 after a grasp).";
    Type::Last, "match_fraction", Attr::Last(LastAttr::MatchFraction), Type::Number, true, "Dense match fraction of the best rigid transform, 0 to 1.";
    Type::Last, "translation", Attr::Last(LastAttr::Translation), Type::Length, true, "Translation of the best rigid transform.";
    Type::Last, "rotation", Attr::Last(LastAttr::Rotation), Type::Angle, true, "Rotation angle of the best rigid transform.";
    Type::Last, "motion", Attr::Last(LastAttr::Motion), Type::Symbol(Family::Motion), true, "Motion class of the best transform: still, small or large.";
    Type::History, "pushes", Attr::History(HistoryAttr::Pushes), Type::Count, false, "Pushes so far in the episode.";
    Type::History, "grasps", Attr::History(HistoryAttr::Grasps), Type::Count, false, "Grasp attempts so far.";
    Type::History, "counted", Attr::History(HistoryAttr::Counted), Type::Count, false, "Items counted so far.";
    Type::History, "cycles", Attr::History(HistoryAttr::Cycles), Type::Count, false, "Interaction cycles so far.";
    Type::History, "resets", Attr::History(HistoryAttr::Resets), Type::Count, false, "Target resets so far (topology changes, lost targets).";
];

/// The fields readable from values of `owner`.
pub fn attrs_of(owner: Type) -> impl Iterator<Item = &'static AttrSpec> {
    ATTRS.iter().filter(move |a| a.owner == owner)
}

/// Documentation of a symbol.
pub struct SymbolSpec {
    /// The symbol.
    pub symbol: Symbol,
    /// What it means.
    pub doc: &'static str,
}

macro_rules! symbols {
    ($($family:ident :: $variant:ident $doc:literal;)*) => {
        &[$(SymbolSpec { symbol: Symbol::$family($family::$variant), doc: $doc }),*]
    };
}

/// Every symbol.
pub const SYMBOLS: &[SymbolSpec] = symbols![
    ActionKind::None "No action yet (the first cycle).";
    ActionKind::Push "A test action: a straight-line push.";
    ActionKind::Grasp "A complete action: a grasp.";
    Topology::Matched "The target's unit was found again as one unit.";
    Topology::Vanished "The target's unit is gone (removed, or knocked out of view).";
    Topology::Split "The target's unit became several units.";
    Topology::Merged "The target's unit joined another unit.";
    Topology::Reset "No target is being tracked (first cycle, or it could not be matched).";
    Motion::Still "The target did not move measurably.";
    Motion::Small "A small translation (the paper's first motion class).";
    Motion::Large "A large translation (the paper's second motion class).";
    Direction::Away "The paper's planner: toward the centroid through the boundary point with the largest forward and smallest backward clearance.";
    Direction::Random "Through a seeded random footprint boundary point toward the centroid.";
    Direction::Along "Along the footprint's principal (long) axis, through the centroid (the freer way of the two).";
    Direction::Across "Across the principal axis, through the centroid: the way a row of touching items shears apart.";
    Direction::Free "Toward the most free space: the contact with the largest forward clearance.";
    Direction::Outward "Away from the centre of everything on the table (the pile's centre).";
    Direction::Untried "The contact whose direction is farthest from every push tried on this unit since it was chosen (away for the first).";
    Direction::Joint "Along the unit's weakest joint (a neck of its footprint or a height step), through the middle of its smaller side, so that the two sides shear apart; across the principal axis when the unit is too small to cut.";
    Direction::Angle "At the table-frame angle of the `angle` option (0deg = +x, 90deg = +y).";
];

/// The symbol called `name`.
pub fn symbol(name: &str) -> Option<Symbol> {
    Symbol::from_name(name)
}

/// What a builtin function computes; the interpreter dispatches on it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum FunctionKind {
    /// Number of units.
    Count,
    /// The unit with the smallest key.
    MinBy,
    /// The unit with the largest key.
    MaxBy,
    /// The units for which the predicate holds.
    Filter,
    /// Whether the predicate holds for some unit.
    Any,
    /// Whether the predicate holds for every unit.
    All,
    /// The smaller of two quantities.
    Min,
    /// The larger of two quantities.
    Max,
    /// Absolute value.
    Abs,
    /// A quantity limited to a range.
    Clamp,
}

/// How a builtin parameter is typed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ParamType {
    /// Exactly this type.
    Exact(Type),
    /// Any numeric type; all `Numeric` parameters of one call share a dimension.
    Numeric,
    /// A lambda `u -> bool` over units.
    Predicate,
    /// A lambda `u -> quantity` over units.
    Key,
}

/// A builtin function.
pub struct FunctionSpec {
    /// Name.
    pub name: &'static str,
    /// Which.
    pub kind: FunctionKind,
    /// Parameter names and types, all positional.
    pub params: &'static [(&'static str, ParamType)],
    /// Result type; `Numeric` means that of the numeric arguments.
    pub ret: ParamType,
    /// What it does.
    pub doc: &'static str,
}

use ParamType::{Exact, Key, Numeric, Predicate};

/// Every builtin function.
#[rustfmt::skip]
pub const FUNCTIONS: &[FunctionSpec] = &[
    FunctionSpec { name: "count", kind: FunctionKind::Count, params: &[("units", Exact(Type::Units))], ret: Exact(Type::Count), doc: "How many units there are (same as `units.count`)." },
    FunctionSpec { name: "min_by", kind: FunctionKind::MinBy, params: &[("units", Exact(Type::Units)), ("key", Key)], ret: Exact(Type::Unit), doc: "The unit whose key is smallest; the first such unit on ties. A run-time error when there is no unit." },
    FunctionSpec { name: "max_by", kind: FunctionKind::MaxBy, params: &[("units", Exact(Type::Units)), ("key", Key)], ret: Exact(Type::Unit), doc: "The unit whose key is largest; the first such unit on ties. A run-time error when there is no unit." },
    FunctionSpec { name: "filter", kind: FunctionKind::Filter, params: &[("units", Exact(Type::Units)), ("predicate", Predicate)], ret: Exact(Type::Units), doc: "The units for which the predicate holds, in order." },
    FunctionSpec { name: "any", kind: FunctionKind::Any, params: &[("units", Exact(Type::Units)), ("predicate", Predicate)], ret: Exact(Type::Bool), doc: "Whether the predicate holds for at least one unit." },
    FunctionSpec { name: "all", kind: FunctionKind::All, params: &[("units", Exact(Type::Units)), ("predicate", Predicate)], ret: Exact(Type::Bool), doc: "Whether the predicate holds for every unit (true for none)." },
    FunctionSpec { name: "min", kind: FunctionKind::Min, params: &[("a", Numeric), ("b", Numeric)], ret: Numeric, doc: "The smaller of two quantities of one dimension." },
    FunctionSpec { name: "max", kind: FunctionKind::Max, params: &[("a", Numeric), ("b", Numeric)], ret: Numeric, doc: "The larger of two quantities of one dimension." },
    FunctionSpec { name: "abs", kind: FunctionKind::Abs, params: &[("x", Numeric)], ret: Numeric, doc: "The absolute value." },
    FunctionSpec { name: "clamp", kind: FunctionKind::Clamp, params: &[("x", Numeric), ("low", Numeric), ("high", Numeric)], ret: Numeric, doc: "`x` limited to `low..high`." },
];

/// The builtin function called `name`.
pub fn function(name: &str) -> Option<&'static FunctionSpec> {
    FUNCTIONS.iter().find(|f| f.name == name)
}

/// A named option of an action or a perception module, with its default.
pub struct OptionSpec {
    /// Name.
    pub name: &'static str,
    /// Type.
    pub ty: Type,
    /// Default, as source text (parsed and checked like a literal). For a perception option
    /// it is also the default of the parameter it sets (a test keeps the two equal).
    pub default: &'static str,
    /// What it does.
    pub doc: &'static str,
    /// The values accepted, inclusive, in SI units: checked for a perception option's
    /// literal or param, at check time and after `--set`; `None` for action options,
    /// which the interpreter checks when it evaluates them.
    pub range: Option<(f64, f64)>,
    /// The perception parameter this option sets (perception options only).
    pub sets: Option<Setter>,
}

/// How a perception option's value (SI units) reaches perception's parameters.
#[derive(Clone, Copy)]
pub struct Setter {
    /// The parameter, as a path into `perception::EvaluateParams`.
    pub param: &'static str,
    /// Sets it.
    pub apply: fn(&mut EvaluateParams, f64),
}

/// A robot action.
pub struct ActionSpec {
    /// Name.
    pub name: &'static str,
    /// Which.
    pub kind: ActionKind,
    /// Named options after the unit argument.
    pub options: &'static [OptionSpec],
    /// What it does.
    pub doc: &'static str,
}

/// Every action.
#[rustfmt::skip]
pub const ACTIONS: &[ActionSpec] = &[
    ActionSpec {
        name: "push",
        kind: ActionKind::Push,
        options: &[
            OptionSpec { name: "max", ty: Type::Length, default: "4cm", doc: "Longest push; the planned length is the boundary-to-centroid distance, capped here (paper: 1-4 cm motions).", sets: None, range: None },
            OptionSpec { name: "direction", ty: Type::Symbol(Family::Direction), default: "away", doc: "How the direction is chosen: away (the paper's clearance rule), random, along, across, free, outward, untried, joint or angle.", sets: None, range: None },
            OptionSpec { name: "height", ty: Type::Length, default: "2cm", doc: "Height of the closed gripper above the table while pushing.", sets: None, range: None },
            OptionSpec { name: "min", ty: Type::Length, default: "1.5cm", doc: "Shortest push: a unit closer to its centroid than this is still pushed this far (at most `max`); `min: 3cm, max: 3cm` pushes exactly 3 cm.", sets: None, range: None },
            OptionSpec { name: "angle", ty: Type::Angle, default: "0deg", doc: "The table-frame direction of `direction: angle` (ignored otherwise).", sets: None, range: None },
        ],
        doc: "push(unit, max: length, direction: direction, height: length, min: length, angle: angle): the test action of Sec. IV, a straight-line push of the closed gripper into the unit; the paper's through a footprint boundary point toward the centroid. Every push is refused that would move the unit or the gripper out of the workspace.",
    },
    ActionSpec {
        name: "grasp",
        kind: ActionKind::Grasp,
        options: &[OptionSpec { name: "opening", ty: Type::Length, default: "9cm", doc: "Gripper opening before closing (PR2: about 9 cm).", sets: None, range: None }],
        doc: "grasp(unit, opening: length): the complete action, a top-down parallel-jaw grasp at the centroid across the narrow axis, then placing in the arrangement area. An item is counted when the fingers do not close fully, or, when they do, when a look at the arrangement slot sees it arrive (simulator).",
    },
];

/// The action called `name`.
pub fn action(name: &str) -> Option<&'static ActionSpec> {
    ACTIONS.iter().find(|a| a.name == name)
}

/// A perception module with its options.
pub struct PerceptionSpec {
    /// Name.
    pub name: &'static str,
    /// Which.
    pub kind: PerceptionKind,
    /// Options (`transforms = 5`); values must be literals or params.
    pub options: &'static [OptionSpec],
    /// What it does.
    pub doc: &'static str,
}

/// Every perception module.
#[rustfmt::skip]
pub const PERCEPTION: &[PerceptionSpec] = &[
    PerceptionSpec {
        name: "sparse",
        kind: PerceptionKind::Sparse,
        options: &[
            OptionSpec { name: "transforms", ty: Type::Count, default: "5", doc: "Candidate rigid transforms from cascaded RANSAC.", sets: Some(Setter { param: "rigid.max_transforms", apply: |p, v| p.rigid.max_transforms = v as usize }), range: Some((1.0, 100.0)) },
            OptionSpec { name: "features", ty: Type::Count, default: "300", doc: "Most Harris corners tracked in the target's pixels.", sets: Some(Setter { param: "features.max_corners", apply: |p, v| p.features.max_corners = v as i32 }), range: Some((1.0, 10_000.0)) },
            OptionSpec { name: "match_radius", ty: Type::Length, default: "6mm", doc: "Neighbourhood in which a moved point finds its match.", sets: Some(Setter { param: "dense.radius", apply: |p, v| p.dense.radius = v as f32 }), range: Some((0.0001, 0.1)) },
            OptionSpec { name: "refine", ty: Type::Count, default: "3", doc: "ICP steps that refine the best candidate motion of a moved unit on the after view (0: none, the paper's).", sets: Some(Setter { param: "refine", apply: |p, v| p.refine = v as usize }), range: Some((0.0, 20.0)) },
            OptionSpec { name: "max_turn", ty: Type::Angle, default: "90deg", doc: "Candidate motions that turn the unit by more than this are not evaluated (a resting ball excepted): a push of a few centimetres turns no unit over or around. 180deg evaluates every candidate.", sets: Some(Setter { param: "max_turn_deg", apply: |p, v| p.max_turn_deg = v.to_degrees() }), range: Some((std::f64::consts::PI / 180.0, std::f64::consts::PI)) },
        ],
        doc: "The paper's module (Sec. V): sparse features tracked by optical flow, rigid transforms by RANSAC, scored by a dense colour-aware match fraction.",
    },
    PerceptionSpec {
        name: "shape",
        kind: PerceptionKind::Shape,
        options: &[
            OptionSpec { name: "rotations", ty: Type::Count, default: "20", doc: "Random rotations tried around the aligned pose.", sets: Some(Setter { param: "shape.perturbations", apply: |p, v| p.shape.perturbations = v as usize }), range: Some((1.0, 1000.0)) },
            OptionSpec { name: "max_rotation", ty: Type::Angle, default: "10deg", doc: "Largest random rotation.", sets: Some(Setter { param: "shape.max_angle_deg", apply: |p, v| p.shape.max_angle_deg = v.to_degrees() }), range: Some((std::f64::consts::PI / 1800.0, std::f64::consts::PI)) },
            OptionSpec { name: "match_radius", ty: Type::Length, default: "6mm", doc: "Neighbourhood in which a moved point finds its match.", sets: Some(Setter { param: "dense.radius", apply: |p, v| p.dense.radius = v as f32 }), range: Some((0.0001, 0.1)) },
            OptionSpec { name: "refine", ty: Type::Count, default: "3", doc: "ICP steps that refine the best candidate motion of a moved unit on the after view (0: none, the paper's).", sets: Some(Setter { param: "refine", apply: |p, v| p.refine = v as usize }), range: Some((0.0, 20.0)) },
            OptionSpec { name: "max_turn", ty: Type::Angle, default: "90deg", doc: "Candidate motions that turn the unit by more than this are not evaluated (a resting ball excepted): a push of a few centimetres turns no unit over or around. 180deg evaluates every candidate.", sets: Some(Setter { param: "max_turn_deg", apply: |p, v| p.max_turn_deg = v.to_degrees() }), range: Some((std::f64::consts::PI / 180.0, std::f64::consts::PI)) },
        ],
        doc: "Shape-based evidence for textureless items (Sec. VI-D): centroid and principal-axes alignment perturbed by small random rotations, scored densely.",
    },
    PerceptionSpec {
        name: "none",
        kind: PerceptionKind::None,
        options: &[],
        doc: "Segmentation only; no motion evidence (ratios stay 1).",
    },
];

impl OptionSpec {
    /// Why `value` (SI units) is not accepted, as "a whole number from 1 to 100", or `None`
    /// when it is.
    pub fn out_of_range(&self, value: f64) -> Option<String> {
        let (low, high) = self.range?;
        let whole = self.ty != Type::Count || value.fract() == 0.0;
        if whole && value >= low && value <= high {
            return None;
        }
        let show = |v: f64| match self.ty {
            Type::Length => format!("{}mm", v * 1000.0),
            Type::Angle => format!("{}deg", (v.to_degrees() * 1000.0).round() / 1000.0),
            _ => format!("{v}"),
        };
        Some(match self.ty {
            Type::Count => format!("a whole number from {} to {}", show(low), show(high)),
            _ => format!("from {} to {}", show(low), show(high)),
        })
    }

    /// `value` (SI units) as the option's type is written, for messages: `4mm`, `10deg`.
    pub fn show(&self, value: f64) -> String {
        match self.ty {
            Type::Length => format!("{}mm", value * 1000.0),
            Type::Angle => format!("{}deg", value.to_degrees()),
            _ => format!("{value}"),
        }
    }
}

/// The perception module called `name`.
pub fn perception(name: &str) -> Option<&'static PerceptionSpec> {
    PERCEPTION.iter().find(|p| p.name == name)
}
