//! Simulated robot time: what each action costs on a PR2-like robot.

/// Robot time charged per action, seconds. The defaults are chosen so that time per counted
/// item is comparable with the paper's minutes per item (Table II: about 1-3 minutes with
/// 0-9 pushes): a PR2 arm motion planned and executed takes several seconds.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct ActionTimes {
    /// One camera capture plus perception hand-off.
    pub observe: f64,
    /// One push: move to the start, push, retreat.
    pub push: f64,
    /// One grasp: approach, descend, close, lift, carry, release, return.
    pub grasp_and_place: f64,
}

impl Default for ActionTimes {
    fn default() -> Self {
        ActionTimes {
            observe: 3.0,
            push: 12.0,
            grasp_and_place: 40.0,
        }
    }
}

/// Accumulates robot time and counts actions.
#[derive(Debug, Clone, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct RobotClock {
    /// Seconds spent so far.
    pub elapsed: f64,
    /// Observations taken.
    pub observations: u32,
    /// Pushes executed.
    pub pushes: u32,
    /// Grasp-and-place actions executed.
    pub grasps: u32,
    /// Looks at the arrangement area (counting by perception).
    #[serde(default)]
    pub looks: u32,
}

impl RobotClock {
    /// Charges one observation and returns its duration.
    pub fn observe(&mut self, t: &ActionTimes) -> f64 {
        self.observations += 1;
        self.elapsed += t.observe;
        t.observe
    }

    /// Charges one push and returns its duration.
    pub fn push(&mut self, t: &ActionTimes) -> f64 {
        self.pushes += 1;
        self.elapsed += t.push;
        t.push
    }

    /// Charges one look at the arrangement area: the head turns and the camera captures,
    /// as long as an observation.
    pub fn look(&mut self, t: &ActionTimes) -> f64 {
        self.looks += 1;
        self.elapsed += t.observe;
        t.observe
    }

    /// Charges one grasp-and-place and returns its duration.
    pub fn grasp(&mut self, t: &ActionTimes) -> f64 {
        self.grasps += 1;
        self.elapsed += t.grasp_and_place;
        t.grasp_and_place
    }
}
