//! `placement`: did a grasp deliver an item? A look at the arrangement slot where the gripper
//! released, for counting where finger closure cannot tell (issue 12, item 5).
//!
//! The paper counts an item when the fingers do not close fully. A crayon or a straw 1 cm
//! thick can be carried between fingertips that read closed, so the count misses it. Looking
//! at where the item was released settles it: a unit there that the previous look did not
//! have is an item the gripper brought. Slots are 10 cm apart and each grasp releases at a
//! fresh one, so a unit near the slot is the delivered item unless an earlier item rolled
//! there, which the previous look rules out.

use nalgebra::Point2;

use crate::observation::Observation;

use super::error::PerceptionError;
use super::segment::{PlaneSource, SegmentParams, segment};
use super::units::SceneState;

/// Parameters of [`Placement::look`].
#[derive(Debug, Clone, PartialEq)]
pub struct PlacementParams {
    /// A unit whose centroid lies within this distance of the release point (metres) was
    /// released there: the fingers open 7 cm above the table, so an item lands within a few
    /// centimetres, and neighbouring slots are 10 cm away.
    pub radius: f64,
    /// Points lower than this are table: a crayon lying down is 1.2 cm high.
    pub min_height: f32,
    /// A smaller cluster is noise (a thin item seen from 80 cm covers a few hundred pixels).
    pub min_points: usize,
}

impl Default for PlacementParams {
    fn default() -> Self {
        PlacementParams {
            radius: 0.04,
            min_height: 0.005,
            min_points: 30,
        }
    }
}

/// What a look at the arrangement area found at a release point.
#[derive(Debug, Clone, PartialEq)]
pub struct Placement {
    /// The units of the whole view (kept for the next look, whose release point is another).
    pub scene: SceneState,
    /// The release point looked at (table frame).
    pub at: Point2<f64>,
    /// How near the release point a unit's centroid must lie (`PlacementParams::radius`).
    pub radius: f64,
}

impl Placement {
    /// Segments `obs` (which must carry its camera pose: the table plane is known) and tells
    /// whether a unit lies at the release point `at` (table frame).
    pub fn look(
        obs: &Observation,
        at: Point2<f64>,
        params: &PlacementParams,
    ) -> Result<Placement, PerceptionError> {
        let mut seg = SegmentParams {
            plane_source: PlaneSource::Known,
            min_height: params.min_height,
            ..SegmentParams::default()
        };
        seg.cluster.min_points = params.min_points;
        Ok(Placement {
            scene: segment(obs, &seg)?,
            at,
            radius: params.radius,
        })
    }

    /// A unit of this look lies at `at`: its centroid within `radius` on the table.
    pub fn occupied(&self, at: Point2<f64>) -> bool {
        self.scene
            .units
            .iter()
            .any(|u| (u.centroid.xy() - at).norm() <= self.radius)
    }

    /// The item arrived: this look's release point is occupied and was not at the
    /// `previous` look (`None`: no look before).
    pub fn arrived(&self, previous: Option<&Placement>) -> bool {
        self.occupied(self.at) && !previous.is_some_and(|p| p.occupied(self.at))
    }
}
