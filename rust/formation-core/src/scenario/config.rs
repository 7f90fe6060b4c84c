//! The scenario file schema of `shared/spec/scenario-format.md`, as serde structs.
//! Unknown keys are rejected everywhere (`deny_unknown_fields`); ranges are checked in
//! `validate.rs`, which names the offending field.

use serde::{Deserialize, Serialize};

pub type P2 = [f64; 2];

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ScenarioConfig {
    pub name: String,
    #[serde(default)]
    pub description: String,
    #[serde(default = "default_dt")]
    pub dt: f64,
    pub duration: f64,
    #[serde(default)]
    pub seed: u64,
    pub controller: ControllerKind,
    pub robots: RobotsConfig,
    #[serde(default)]
    pub targets: Vec<TargetConfig>,
    #[serde(default)]
    pub obstacles: Vec<ObstacleConfig>,
    #[serde(default)]
    pub formation: Option<FormationConfig>,
    /// Partial override of the controller's gains by their documented names.
    #[serde(default)]
    pub gains: toml::Table,
    #[serde(default)]
    pub noise: NoiseConfig,
    #[serde(default)]
    pub options: OptionsConfig,
    /// How figures of this scenario are drawn (snapshot times, axis limits).
    #[serde(default)]
    pub figure: FigureConfig,
    /// What the dissertation reports for this experiment, as checkable expectations.
    #[serde(default)]
    pub expect: Vec<ExpectConfig>,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FigureConfig {
    /// Times at which the formation is drawn (labelled `t=70s`), s.
    #[serde(default)]
    pub snapshots: Vec<f64>,
    #[serde(default)]
    pub xlim: Option<[f64; 2]>,
    #[serde(default)]
    pub ylim: Option<[f64; 2]>,
}

/// One reported behaviour: a statistic of a per-step quantity over a time window, held
/// against the number the source reports by the tolerance rule of `expect.rs`, or
/// bounded by explicit `min` / `max` (a user's own claim).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ExpectConfig {
    /// What the dissertation reports, in words.
    pub claim: String,
    /// Where it reports it, e.g. "Fig. 3.13".
    #[serde(default)]
    pub source: String,
    pub quantity: Quantity,
    #[serde(default = "default_stat")]
    pub stat: Stat,
    /// `[t0, t1]`, s; default the whole run.
    #[serde(default)]
    pub window: Option<[f64; 2]>,
    /// Threshold of the `first_time_*` / `last_time_*` statistics.
    #[serde(default)]
    pub level: Option<f64>,
    /// Robot index for per-robot quantities.
    #[serde(default)]
    pub robot: Option<usize>,
    /// Robot subset of `centroid_*`, `spacing_deviation` and `neighbour_distance`
    /// (default: every robot); only the alive ones count.
    #[serde(default)]
    pub robots: Option<Vec<usize>>,
    /// Group (target) index for `group_size` and `leader` (its virtual leader).
    #[serde(default)]
    pub group: Option<usize>,
    /// The spacing `spacing_deviation` is measured from, m.
    #[serde(default)]
    pub spacing: Option<f64>,
    /// The direction `heading_error` and `line_angle` are measured from, rad
    /// counter-clockwise from +x (β_d for the collinear heading).
    #[serde(default)]
    pub angle: Option<f64>,
    /// The number the source reports, in the statistic's unit (s for times, m, m/s, rad,
    /// or a count); the bound follows from it by the tolerance rule (`expect::tolerance`).
    #[serde(default)]
    pub reported: Option<f64>,
    /// How the statistic is held against `reported`: within the tolerance either side
    /// (`about`), at most `reported` + tolerance (`at_most`, "by ~70 s", "→ 0"), or at
    /// least `reported` − tolerance (`at_least`).
    #[serde(default)]
    pub compare: Compare,
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
    /// How the claim is read, where the source's statement needs a reading.
    #[serde(default)]
    pub note: String,
    /// Why a profile departs from the claim (measured: the claim fails under it at some
    /// seeds), per profile.
    #[serde(default)]
    pub departs: Departs,
}

/// How a statistic is held against the reported number.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Compare {
    #[default]
    About,
    AtMost,
    AtLeast,
}

impl Compare {
    pub fn name(self) -> &'static str {
        match self {
            Compare::About => "about",
            Compare::AtMost => "at_most",
            Compare::AtLeast => "at_least",
        }
    }
}

/// The reason each profile departs from a claim, if it does.
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Departs {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dissertation: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robust: Option<String>,
}

impl Departs {
    pub fn of(&self, p: Profile) -> Option<&str> {
        match p {
            Profile::Dissertation => self.dissertation.as_deref(),
            Profile::Robust => self.robust.as_deref(),
        }
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Quantity {
    /// The controller's tracking error (diagnostics), m.
    TrackingError,
    /// The controller's formation error (diagnostics), m.
    FormationError,
    /// Distance from the tracked point (robot / leader / centroid) to its target, m.
    TargetDistance,
    /// Distance from robot `robot` to the target of its group, m.
    RobotTargetDistance,
    /// Largest speed of an alive robot, m/s.
    MaxSpeed,
    /// Speed of robot `robot`, m/s.
    RobotSpeed,
    /// Smallest distance between two alive robots (of `robots` if given) now, m.
    MinRobotDistance,
    /// Largest distance between two alive robots (of `robots` if given) now, m: the
    /// swarm's extent, or with `robots = [i, j]` the distance between robots i and j.
    MaxRobotDistance,
    /// Smallest obstacle clearance of an alive robot now, m.
    MinObstacleClearance,
    /// Index of the formation leader (of group `group`'s virtual leader if given).
    Leader,
    /// Alive robots in group `group`.
    GroupSize,
    /// Number of groups with at least one robot.
    Groups,
    /// Alive robots with role Free.
    FreeRobots,
    /// 1 if robot `robot` is a leader or member (not free), else 0.
    Member,
    /// Swarm-wide desired spacing r_αk (4.23), m.
    RAlphaK,
    /// Sum of rotational directions c^or over robots and obstacles in range (+ clockwise).
    RotationDirection,
    /// Collision onsets so far (cumulative).
    Collisions,
    /// Obstacle penetration onsets so far (cumulative).
    Penetrations,
    /// x of the centroid of the alive robots (of `robots` if given), m.
    CentroidX,
    /// y of the centroid of the alive robots (of `robots` if given), m.
    CentroidY,
    /// Largest |nearest-neighbour distance − `spacing`| over the alive robots, neighbours
    /// and robots both taken from `robots` if given, m.
    SpacingDeviation,
    /// Distance from robot `robot` to its nearest other alive robot (of `robots` if given), m.
    NeighbourDistance,
    /// |v_i − v_t| of robot `robot` and the target of its group, m/s.
    TargetRelativeSpeed,
    /// α of Fig. 3.24: angle between the leader's bearing from its target and the line
    /// through the target at `angle` (β_d), in [0, π/2] rad.
    HeadingError,
    /// Angle between the line of virtual nodes 0–1 and the direction `angle`, folded
    /// into [0, π/2] rad (a line has no sense).
    LineAngle,
    /// Largest distance of an alive robot from the line through virtual nodes 0 and 1, m.
    LineDeviation,
    /// A fingerprint of the node each robot holds or heads for: only its `changes` and
    /// `first_change` mean something (node re-assignments, e.g. swaps).
    NodeAssignment,
    /// 1 while the controller's success criterion holds (the target reached or encircled
    /// within `options.reach_tolerance`), else 0.
    Reached,
    /// Connected parts of the link graph (the diagnostics' neighbour sets) over the alive
    /// robots: 1 when every robot is linked to the others, directly or through others.
    LinkComponents,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Stat {
    Max,
    Min,
    Mean,
    Final,
    /// First time in the window the quantity is below `level`.
    FirstTimeBelow,
    FirstTimeAbove,
    /// Last time in the window the quantity is above `level`.
    LastTimeAbove,
    LastTimeBelow,
    /// Number of times the quantity changes value in the window.
    Changes,
    /// First time in the window the quantity differs from its value at the window start.
    FirstChange,
}

fn default_stat() -> Stat {
    Stat::Max
}

fn default_dt() -> f64 {
    0.1
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ControllerKind {
    /// No controller: zero acceleration unless an external action is given.
    None,
    Single,
    Shape,
    Collinear,
    Cooperative,
    Adaptive,
    SensorNetwork,
}

impl ControllerKind {
    pub const ALL: [ControllerKind; 7] = [
        ControllerKind::None,
        ControllerKind::Single,
        ControllerKind::Shape,
        ControllerKind::Collinear,
        ControllerKind::Cooperative,
        ControllerKind::Adaptive,
        ControllerKind::SensorNetwork,
    ];

    pub fn name(self) -> &'static str {
        match self {
            ControllerKind::None => "none",
            ControllerKind::Single => "single",
            ControllerKind::Shape => "shape",
            ControllerKind::Collinear => "collinear",
            ControllerKind::Cooperative => "cooperative",
            ControllerKind::Adaptive => "adaptive",
            ControllerKind::SensorNetwork => "sensor_network",
        }
    }
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotsConfig {
    #[serde(default)]
    pub positions: Option<Vec<P2>>,
    #[serde(default)]
    pub spawn: Option<SpawnConfig>,
    #[serde(default = "default_max_speed")]
    pub max_speed: f64,
    #[serde(default = "default_max_accel")]
    pub max_accel: f64,
    /// Body radius: pairs closer than `2 radius` collide; obstacle clearance below
    /// `radius` is a penetration.
    #[serde(default = "default_radius")]
    pub radius: f64,
    #[serde(default)]
    pub breaks: Vec<BreakConfig>,
    /// Given start positions may put a robot inside an obstacle or two robots closer than
    /// the collision distance (tests of degenerate states); otherwise that is an error.
    #[serde(default)]
    pub allow_overlap: bool,
}

fn default_max_speed() -> f64 {
    3.0
}
fn default_max_accel() -> f64 {
    20.0
}
fn default_radius() -> f64 {
    1.0
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SpawnConfig {
    pub count: usize,
    pub min: P2,
    pub max: P2,
    #[serde(default)]
    pub min_separation: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BreakConfig {
    pub robot: usize,
    pub at: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TargetConfig {
    #[serde(default)]
    pub start: Option<P2>,
    #[serde(default)]
    pub velocity: Option<P2>,
    #[serde(default)]
    pub sine: Option<SineConfig>,
    #[serde(default)]
    pub waypoints: Option<Vec<P2>>,
    #[serde(default)]
    pub speed: Option<f64>,
    #[serde(default)]
    pub appear_at: f64,
    #[serde(default)]
    pub disappear_at: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SineConfig {
    pub amplitude: P2,
    pub omega: f64,
    #[serde(default)]
    pub phase: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ObstacleConfig {
    #[serde(default)]
    pub circle: Option<CircleConfig>,
    #[serde(default)]
    pub rectangle: Option<RectangleConfig>,
    #[serde(default)]
    pub segment: Option<SegmentConfig>,
    #[serde(default)]
    pub polygon: Option<PolygonConfig>,
    #[serde(default)]
    pub u_shape: Option<UShapeConfig>,
    #[serde(default)]
    pub wall: Option<WallConfig>,
    #[serde(default)]
    pub velocity: Option<P2>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CircleConfig {
    pub center: P2,
    pub radius: f64,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RectangleConfig {
    pub min: P2,
    pub max: P2,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentConfig {
    pub a: P2,
    pub b: P2,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolygonConfig {
    pub points: Vec<P2>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Opening {
    North,
    South,
    East,
    West,
}

/// A U of three rectangles filling a `depth` × `width` box centred at `center`: the base
/// on the side away from `opening`, two arms of length `depth` along the opening
/// direction, every wall `thickness` thick (see `expand.rs`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UShapeConfig {
    pub center: P2,
    pub width: f64,
    pub depth: f64,
    pub thickness: f64,
    pub opening: Opening,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WallConfig {
    pub a: P2,
    pub b: P2,
    pub thickness: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum FormationShape {
    #[serde(rename = "v")]
    V,
    #[serde(rename = "line_end")]
    LineEnd,
    #[serde(rename = "line_centered")]
    LineCentered,
    #[serde(rename = "circle")]
    Circle,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FormationConfig {
    #[serde(default = "default_shape")]
    pub shape: FormationShape,
    /// φ_d for the V-shape; δ_d for lines.
    #[serde(default)]
    pub angle: Option<f64>,
    /// Node spacing d.
    #[serde(default)]
    pub spacing: Option<f64>,
    /// β_d, the held heading of the collinear formation (3.58)–(3.63).
    #[serde(default)]
    pub heading: Option<f64>,
    /// φ(t) as a piecewise-linear schedule of `[t, angle]` pairs (3.14).
    #[serde(default)]
    pub angle_schedule: Vec<[f64; 2]>,
    /// Switch from the V/line to the circle around the target when the leader is within
    /// r_t of it (3.15)–(3.17).
    #[serde(default = "default_true")]
    pub encircle: bool,
}

fn default_shape() -> FormationShape {
    FormationShape::V
}
pub(crate) fn default_true() -> bool {
    true
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct NoiseConfig {
    #[serde(default)]
    pub position_std: f64,
    #[serde(default)]
    pub velocity_std: f64,
}

/// How rotational directions are chosen (Table 2.1 or a fixed turn).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RotationRule {
    /// Table 2.1 / (2.28)–(2.29): pass on the side the target moves to.
    Target,
    Clockwise,
    CounterClockwise,
}

/// Split rule when a new target appears (Algorithm 5.1, §5.5).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum SplitMode {
    Count(usize),
    Named(SplitName),
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum SplitName {
    Line,
    Balanced,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleSharing {
    /// (4.29) literally: every robot applies the sum of all robots' obstacle terms.
    Sum,
    /// The sum divided by the number of alive robots (spec §3 [choice]).
    Mean,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OptionsConfig {
    /// Which controller: the dissertation's laws as printed (default) or those laws plus
    /// the engineered rules of [`Rules`] (`docs/controller.md`).
    #[serde(default)]
    pub profile: Profile,
    /// Each engineered rule on or off, overriding the profile's setting for it.
    #[serde(default)]
    pub rules: RulesConfig,
    /// false: plain potential fields, no rotational field (Fig. 2.12).
    #[serde(default = "default_true")]
    pub rotational_field: bool,
    #[serde(default = "default_rotation_rule")]
    pub rotation_rule: RotationRule,
    /// Δt of Table 2.1: how far ahead the target position C is predicted, s.
    #[serde(default = "default_horizon")]
    pub prediction_horizon: f64,
    /// Speed below which a robot inside r_β counts as trapped, m/s: Algorithm 2.1 then
    /// takes its fallback magnitude (the reading that keeps the fallback alive).
    #[serde(default = "default_trap_speed")]
    pub trap_speed: f64,
    /// `rules.escape_traps`: a robot inside r_β that has come less than this closer to
    /// its goal over `trap_window` seconds is trapped too, and it escapes until it is
    /// this much closer than where it was trapped, m (`controller/escape.rs`).
    #[serde(default = "default_trap_progress")]
    pub trap_progress: f64,
    /// `rules.escape_traps`: the window of `trap_progress`, s; also how long an escaping
    /// robot may be out of every obstacle's range before it gives up the escape.
    #[serde(default = "default_trap_window")]
    pub trap_window: f64,
    /// `rules.escape_traps`: how far, in multiples of r_β, an escaping robot keeps
    /// following its obstacle.
    #[serde(default = "default_escape_reach")]
    pub escape_reach: f64,
    /// `rules.cap_leader_speed`: the formation leader (ch. 3) keeps its speed below this
    /// fraction of `robots.max_speed` (without the rule it has no effect).
    #[serde(default = "default_leader_speed_fraction")]
    pub leader_speed_fraction: f64,
    /// `rules.hand_over_on_stall`: a leader with an obstacle in r_β is hindered only once
    /// it has made less than this progress over `stall_window` seconds, m (0 hands over at
    /// the obstacle, as Algorithm 3.2 prints; without the rule it has no effect).
    #[serde(default = "default_stall_progress")]
    pub stall_progress: f64,
    #[serde(default = "default_stall_window")]
    pub stall_window: f64,
    #[serde(default = "default_split")]
    pub split: SplitMode,
    #[serde(default = "default_sharing")]
    pub share_obstacles: ObstacleSharing,
    /// Tolerance of "reached" (tracking error below it), m.
    #[serde(default = "default_reach_tolerance")]
    pub reach_tolerance: f64,
    /// Tolerance of "formed" (formation error below it), m.
    #[serde(default = "default_formation_tolerance")]
    pub formation_tolerance: f64,
    /// Finish when reached (the env's success termination); `run` ignores it.
    #[serde(default)]
    pub stop_on_success: bool,
}

impl OptionsConfig {
    /// The engineered rules in force: the profile's, with `[options.rules]` applied.
    pub fn rules(&self) -> Rules {
        self.rules.resolve(self.profile)
    }
}

/// The controller profile (`options.profile`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Profile {
    /// The laws as printed, plus only the readings the print forces.
    #[default]
    Dissertation,
    /// The dissertation's laws plus every engineered rule of [`Rules`].
    Robust,
}

impl Profile {
    pub const ALL: [Profile; 2] = [Profile::Dissertation, Profile::Robust];

    pub fn name(self) -> &'static str {
        match self {
            Profile::Dissertation => "dissertation",
            Profile::Robust => "robust",
        }
    }
}

macro_rules! rules {
    ($($(#[doc = $doc:literal])+ $name:ident,)+) => {
        /// The engineered rules: behaviour the dissertation does not describe, each on under
        /// the `robust` profile and off under `dissertation` unless `[options.rules]` says
        /// otherwise. `docs/controller.md` says what each buys.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
        pub struct Rules {
            $($(#[doc = $doc])+ pub $name: bool,)+
        }

        /// `[options.rules]`: a rule named here is set as given, the others follow the profile.
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
        #[serde(deny_unknown_fields)]
        pub struct RulesConfig {
            $($(#[doc = $doc])+ #[serde(default, skip_serializing_if = "Option::is_none")] pub $name: Option<bool>,)+
        }

        impl Rules {
            /// Every rule's name, in the order of the docs' table.
            pub const NAMES: &'static [&'static str] = &[$(stringify!($name)),+];
            /// Every rule's one-line description.
            pub const DOCS: &'static [&'static str] = &[$(concat!($($doc),+)),+];

            /// Every rule on (`robust`) or off (`dissertation`).
            pub const fn all(on: bool) -> Self {
                Self { $($name: on,)+ }
            }

            /// The rule called `name`, if there is one.
            pub fn get(&self, name: &str) -> Option<bool> {
                match name {
                    $(stringify!($name) => Some(self.$name),)+
                    _ => None,
                }
            }

            /// Sets the rule called `name`; false if there is none.
            pub fn set(&mut self, name: &str, on: bool) -> bool {
                match name {
                    $(stringify!($name) => { self.$name = on; true })+
                    _ => false,
                }
            }
        }

        impl RulesConfig {
            pub fn resolve(&self, profile: Profile) -> Rules {
                let base = Rules::all(profile == Profile::Robust);
                Rules { $($name: self.$name.unwrap_or(base.$name),)+ }
            }

            /// Sets the rule called `name` regardless of the profile; false if there is none.
            pub fn set(&mut self, name: &str, on: bool) -> bool {
                match name {
                    $(stringify!($name) => { self.$name = Some(on); true })+
                    _ => false,
                }
            }
        }
    };
}

rules! {
    /// A robot trapped at an obstacle (slow, or making no progress towards its goal for
    /// `trap_window`) or walled off by robots in case 4 of Algorithm 3.1 follows the
    /// boundary round it with its turn latched, until it has gained `trap_progress`.
    escape_traps,
    /// An escape that has not taken the robot `trap_progress` from where it was
    /// `trap_window` seconds before ends (and may start afresh with a new turn).
    end_stalled_escapes,
    /// The formation leader keeps below `leader_speed_fraction` of `robots.max_speed`, so
    /// its virtual nodes stay slower than the robots that must reach them.
    cap_leader_speed,
    /// A leader at an obstacle hands over only once it has stalled (`stall_progress` over
    /// `stall_window`, doubling with each hand-over), and a deposed leader waits a window.
    hand_over_on_stall,
    /// A rotational push gives way to a robot it would drive the robot into, and at a
    /// concave corner the turn into the other obstacle is dropped.
    give_way,
    /// The collinear leader drops the orientation term near an obstacle after the lead
    /// was handed on there, until a leader has got past it.
    release_heading,
    /// Link attraction (chapter 4) only between Gabriel-graph neighbours; every robot in
    /// range still repels.
    gabriel_links,
    /// On the circle two robots contending for one node are sent apart, case 4 sends one
    /// robot per free node and to the ring's last free nodes, and a robot at the edge of
    /// r_a moves up at once.
    ring_contention,
    /// In the collinear formation two holders of one node are sent apart, and a walled-off
    /// follower goes round the robot most in its way, in the sense free of other robots.
    crowd_at_target,
    /// The ring held at its floor radius r_τ^min passes through the leader (centred
    /// beyond the target) instead of round the target with the leader inside it.
    ring_through_leader,
    /// The other robots' shared obstacle terms (4.30) never push a robot into an obstacle
    /// it senses itself.
    shield_own_obstacle,
    /// A robot between obstacles on opposite sides (a gap narrower than two detection
    /// ranges) drops the part of their repulsion that holds it back from its goal
    /// (adaptive and sensor-network laws, whose obstacle terms repel only).
    pass_gaps,
    /// Sensors of different groups (chapter 5) only repel each other; the link's
    /// attraction acts within a group.
    separate_groups,
}

/// Options that were replaced by the profile and its rules: the key, and what to write
/// instead.
pub const REPLACED_OPTIONS: &[(&str, &str)] = &[
    ("literal_algorithm", "Algorithm 2.1 always runs as the dissertation profile reads it; remove the key"),
    ("literal_push", "`options.rules.give_way = false` (literal_push = true) or `true` (false)"),
    ("literal_links", "`options.rules.gabriel_links = false` (literal_links = true) or `true` (false)"),
    ("literal_circle", "`options.rules.ring_contention = false` (literal_circle = true) or `true` (false)"),
    ("literal_at_target", "`options.rules.crowd_at_target = false` (literal_at_target = true) or `true` (false)"),
    ("literal_heading", "`options.rules.release_heading = false` (literal_heading = true) or `true` (false)"),
    ("literal_membership", "membership always counts only members, the reading Fig. 5.1 forces; remove the key"),
    ("trap_stall", "`options.rules.end_stalled_escapes = true | false`"),
];

fn default_rotation_rule() -> RotationRule {
    RotationRule::Target
}
fn default_horizon() -> f64 {
    5.0
}
fn default_trap_progress() -> f64 {
    5.0
}
fn default_trap_window() -> f64 {
    20.0
}
fn default_escape_reach() -> f64 {
    2.0
}
fn default_leader_speed_fraction() -> f64 {
    0.6
}
fn default_trap_speed() -> f64 {
    0.05
}
fn default_stall_progress() -> f64 {
    5.0
}
fn default_stall_window() -> f64 {
    10.0
}
fn default_split() -> SplitMode {
    SplitMode::Named(SplitName::Line)
}
fn default_sharing() -> ObstacleSharing {
    ObstacleSharing::Sum
}
fn default_reach_tolerance() -> f64 {
    5.0
}
fn default_formation_tolerance() -> f64 {
    5.0
}

impl Default for OptionsConfig {
    fn default() -> Self {
        toml::from_str("").expect("all option fields have defaults")
    }
}
