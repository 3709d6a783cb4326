//! Typed identifiers.

/// A spatial unit of one observation: its index in perception's `SceneState`, the id the
/// strategy's values carry, and the `unit` of trace events. Units are renumbered by every
/// observation; the loop's matcher says which unit of the next one a tracked unit became.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(transparent)]
pub struct UnitId(pub u32);

impl std::fmt::Display for UnitId {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}", self.0)
    }
}
