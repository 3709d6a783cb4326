//! The symbols that travel from a strategy to the trace: what an action was, what it did to
//! its target, how the target moved, how a push chooses its direction, why an episode ended.
//!
//! Each enum is declared once, with the name it has in the language, in JSON and in text;
//! the checker, the interpreter, the loop and the trace all use these types, and no symbol is
//! compared as a string outside (de)serialisation.

use std::fmt;

use super::types::Family;

/// Declares a symbol enum: its variants with their one written name, `ALL`, `name()`,
/// `from_name()`, `Display`, and serde through the same names.
macro_rules! symbols {
    (
        $(#[$meta:meta])*
        pub enum $name:ident $(in $family:ident)? {
            $($(#[$vmeta:meta])* $variant:ident = $text:literal,)*
        }
    ) => {
        $(#[$meta])*
        #[derive(
            Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize,
            serde::Deserialize,
        )]
        pub enum $name {
            $($(#[$vmeta])* #[serde(rename = $text)] $variant,)*
        }

        impl $name {
            /// Every variant, in declaration order.
            pub const ALL: &[$name] = &[$($name::$variant),*];

            /// The name as written in strategies, traces and JSON.
            pub fn name(self) -> &'static str {
                match self {
                    $($name::$variant => $text,)*
                }
            }

            /// The variant written `name`.
            pub fn from_name(name: &str) -> Option<$name> {
                match name {
                    $($text => Some($name::$variant),)*
                    _ => None,
                }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                f.write_str(self.name())
            }
        }

        $(impl From<$name> for Symbol {
            fn from(value: $name) -> Symbol {
                Symbol::$family(value)
            }
        })?
    };
}

symbols! {
    /// What an action was (the language's `last.action`): `none` before the first action.
    pub enum ActionKind in ActionKind {
        /// No action yet (the first cycle).
        None = "none",
        /// A test action: a straight-line push.
        Push = "push",
        /// A complete action: a grasp.
        Grasp = "grasp",
    }
}

symbols! {
    /// What the last action did to the target's spatial unit (`last.topology`).
    pub enum Topology in Topology {
        /// The target's unit was found again as one unit.
        Matched = "matched",
        /// The target's unit is gone (removed, or knocked out of view).
        Vanished = "vanished",
        /// The target's unit became several units.
        Split = "split",
        /// The target's unit joined another unit.
        Merged = "merged",
        /// No target is being tracked (first cycle, or it could not be matched).
        Reset = "reset",
    }
}

symbols! {
    /// How far the best rigid transform moved the target (`last.motion`).
    pub enum Motion in Motion {
        /// The target did not move measurably (or there was no evidence).
        Still = "still",
        /// A small translation (the paper's first motion class).
        Small = "small",
        /// A large translation (the paper's second motion class).
        Large = "large",
    }
}

symbols! {
    /// How a push chooses its direction (`push(..., direction: away)`).
    pub enum Direction in Direction {
        /// The paper's planner: toward the centroid through the boundary point with the largest
        /// forward and smallest backward clearance.
        Away = "away",
        /// Through a seeded random footprint boundary point toward the centroid.
        Random = "random",
        /// Along the footprint's principal (long) axis, through the centroid.
        Along = "along",
        /// Across the principal axis (along the short one), through the centroid.
        Across = "across",
        /// Toward the most free space ahead (the largest forward clearance).
        Free = "free",
        /// Away from the centre of everything on the table.
        Outward = "outward",
        /// The contact whose direction is farthest from those already tried on the unit.
        Untried = "untried",
        /// Along the unit's weakest joint (a neck or a height step, where two touching
        /// items meet), through the middle of its smaller side: the sides shear apart.
        Joint = "joint",
        /// At the table-frame angle given by the push's `angle` option.
        Angle = "angle",
    }
}

symbols! {
    /// Why an episode ended.
    pub enum EndReason {
        /// The strategy's task is complete (`incomplete when` turned false).
        Done = "done",
        /// Only units that no push can reach were left.
        Unreachable = "unreachable",
        /// The cycle limit was reached.
        CycleLimit = "cycle_limit",
        /// The robot-time limit was reached.
        TimeLimit = "time_limit",
        /// A failure of perception, planning, the robot or the strategy.
        Error = "error",
        /// SIGINT or SIGTERM: the episode stopped between cycles.
        Interrupted = "interrupted",
        /// The episode could not run to any end (`pile eval` records it with its error).
        Failed = "failed",
    }
}

symbols! {
    /// The perception module of a strategy (`perception sparse | shape | none`).
    pub enum PerceptionKind {
        /// Harris corners, Lucas-Kanade flow, cascaded RANSAC, dense evaluation (Sec. V).
        Sparse = "sparse",
        /// Centroid and principal-axes alignment with random rotations (Sec. VI-D).
        Shape = "shape",
        /// Segmentation only: no motion evidence.
        None = "none",
    }
}

// A summary built field by field starts as a finished episode; the loop always sets it.
#[allow(clippy::derivable_impls)]
impl Default for EndReason {
    fn default() -> Self {
        EndReason::Done
    }
}

/// An enum symbol of the language: a value of one of the symbol families.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize)]
#[serde(untagged)]
pub enum Symbol {
    /// `none`, `push`, `grasp`.
    ActionKind(ActionKind),
    /// `matched`, `vanished`, `split`, `merged`, `reset`.
    Topology(Topology),
    /// `still`, `small`, `large`.
    Motion(Motion),
    /// `away`, `random`.
    Direction(Direction),
}

impl Symbol {
    /// Every symbol of every family, family by family.
    pub fn all() -> impl Iterator<Item = Symbol> {
        let a = ActionKind::ALL.iter().map(|&s| Symbol::from(s));
        let t = Topology::ALL.iter().map(|&s| Symbol::from(s));
        let m = Motion::ALL.iter().map(|&s| Symbol::from(s));
        let d = Direction::ALL.iter().map(|&s| Symbol::from(s));
        a.chain(t).chain(m).chain(d)
    }

    /// The symbol written `name` (names are unique across families).
    pub fn from_name(name: &str) -> Option<Symbol> {
        Symbol::all().find(|s| s.name() == name)
    }

    /// Its family.
    pub fn family(self) -> Family {
        match self {
            Symbol::ActionKind(_) => Family::ActionKind,
            Symbol::Topology(_) => Family::Topology,
            Symbol::Motion(_) => Family::Motion,
            Symbol::Direction(_) => Family::Direction,
        }
    }

    /// Its name as written.
    pub fn name(self) -> &'static str {
        match self {
            Symbol::ActionKind(s) => s.name(),
            Symbol::Topology(s) => s.name(),
            Symbol::Motion(s) => s.name(),
            Symbol::Direction(s) => s.name(),
        }
    }
}

impl fmt::Display for Symbol {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn serde_names_are_the_language_names() {
        for s in Symbol::all() {
            let json = serde_json::to_string(&s).unwrap();
            assert_eq!(json, format!("\"{}\"", s.name()));
        }
        for e in EndReason::ALL {
            let back: EndReason = serde_json::from_str(&format!("\"{e}\"")).unwrap();
            assert_eq!(back, *e);
        }
    }

    #[test]
    fn names_are_unique_across_families() {
        let names: Vec<&str> = Symbol::all().map(Symbol::name).collect();
        let mut sorted = names.clone();
        sorted.sort_unstable();
        sorted.dedup();
        assert_eq!(sorted.len(), names.len());
        assert_eq!(
            Symbol::from_name("split"),
            Some(Symbol::Topology(Topology::Split))
        );
    }
}
