//! Ground truth about the simulated items: for scoring (Table I), never for perception.

/// Identifies one item instance in a simulated scene (its index in scene order).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
pub struct ItemId(pub u16);

/// Why an item counts as lost (Table I, vii).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum LostReason {
    /// It fell off the table.
    FellOffTable,
    /// It was pushed or dragged out of the workspace (but not placed in the arrangement area).
    LeftWorkspace,
    /// It left the camera's field of view.
    OutOfView,
    /// It was lifted by a grasp but not delivered to the arrangement area.
    DroppedInTransit,
}

/// Where an item is, as far as scoring is concerned.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub enum ItemState {
    /// On the table inside the workspace: still part of the pile problem.
    InPile,
    /// Delivered to the arrangement area by grasp number `grasp` (1-based).
    Arranged {
        /// Which grasp-and-place delivered it.
        grasp: u32,
    },
    /// Discarded from the workspace.
    Lost(LostReason),
}

/// Ground truth of one item.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ItemTruth {
    /// Its id.
    pub id: ItemId,
    /// Name from the scene, numbered (`"can #2"`).
    pub name: String,
    /// Centre of mass, table frame, metres.
    pub position: [f64; 3],
    /// Scoring state.
    pub state: ItemState,
}

/// Ground truth of one grasp-and-place: what physically happened to which item.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct GraspTruth {
    /// Items that were off the table and between the fingers at the top of the lift.
    pub lifted: Vec<ItemId>,
    /// Items that ended this grasp in the arrangement area.
    pub placed: Vec<ItemId>,
    /// Items that became lost during this grasp.
    pub lost: Vec<ItemId>,
}

/// Per-pixel item ids of a rendered frame (ground truth, kept apart from `Observation`).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InstanceImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Row-major; 0 = table or nothing, `k + 1` = item `ItemId(k)`.
    pub ids: Vec<u16>,
}

impl InstanceImage {
    /// The item seen at pixel (u, v), if any.
    pub fn item_at(&self, u: u32, v: u32) -> Option<ItemId> {
        match self.ids[(v * self.width + u) as usize] {
            0 => None,
            k => Some(ItemId(k - 1)),
        }
    }

    /// Number of pixels showing `item`.
    pub fn pixel_count(&self, item: ItemId) -> usize {
        self.ids.iter().filter(|&&k| k == item.0 + 1).count()
    }
}
