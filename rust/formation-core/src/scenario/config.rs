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

/// One reported behaviour: a statistic of a per-step quantity over a time window,
/// bounded below and/or above (see `expect.rs`).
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
    #[serde(default)]
    pub min: Option<f64>,
    #[serde(default)]
    pub max: Option<f64>,
    /// Why the bound is what it is, where it departs from the reported number.
    #[serde(default)]
    pub note: String,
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
    /// Smallest distance between two alive robots now, m.
    MinRobotDistance,
    /// Largest distance between two alive robots now (the swarm's extent), m.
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
    /// false: plain potential fields, no rotational field (Fig. 2.12).
    #[serde(default = "default_true")]
    pub rotational_field: bool,
    #[serde(default = "default_rotation_rule")]
    pub rotation_rule: RotationRule,
    /// Δt of Table 2.1: how far ahead the target position C is predicted, s.
    #[serde(default = "default_horizon")]
    pub prediction_horizon: f64,
    /// true: Algorithm 2.1 exactly as printed (fallback only when the discriminant is
    /// negative); false: also when the robot is trapped (spec §1 [choice]).
    #[serde(default)]
    pub literal_algorithm: bool,
    /// Speed below which a robot inside r_β counts as trapped, m/s.
    #[serde(default = "default_trap_speed")]
    pub trap_speed: f64,
    /// A robot inside r_β that has come less than this closer to its goal over
    /// `trap_window` seconds is trapped too (it may be circling in a U), m; it escapes
    /// until it is this much closer than where it was trapped (`controller/escape.rs`).
    #[serde(default = "default_trap_progress")]
    pub trap_progress: f64,
    /// The window of `trap_progress`, s; also how long an escaping robot may be out of
    /// every obstacle's range before it gives up the escape.
    #[serde(default = "default_trap_window")]
    pub trap_window: f64,
    /// An escape that has not taken the robot `trap_progress` from where it was
    /// `trap_window` seconds before ends (default, [choice]; README "Trap detection and
    /// escape"); false keeps it to the goal-progress and out-of-range rules.
    #[serde(default = "crate::yes")]
    pub trap_stall: bool,
    /// How far, in multiples of r_β, an escaping robot keeps following its obstacle.
    #[serde(default = "default_escape_reach")]
    pub escape_reach: f64,
    /// The formation leader (ch. 3) keeps its speed below this fraction of
    /// `robots.max_speed`, so that its virtual nodes stay slower than the robots that
    /// must reach them (the condition of Theorem 3.1) [choice]; 1 turns it off.
    #[serde(default = "default_leader_speed_fraction")]
    pub leader_speed_fraction: f64,
    /// Leader hand-over (Alg. 3.2): a leader that has made less than this progress over
    /// `stall_window` seconds, towards where its target was when the window began,
    /// while an obstacle is in r_β is hindered (default 5 m, [choice] "trapped";
    /// `formation/leader.rs`). 0 disables the progress condition (an obstacle in r_β
    /// suffices, the algorithm as printed).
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
    /// Sensor network membership (Fig. 5.2): true counts every neighbour one energy
    /// level down as (5.7)-(5.8) print; false (default, spec [choice]) only those
    /// already found to be members, so a cluster detached from the group stays free.
    #[serde(default)]
    pub literal_membership: bool,
    /// Node reaching on the circle (Algorithm 3.1): true as printed; false (default, spec
    /// [choice]) with the contention rules of `formation/assign.rs` (claims, one robot
    /// per free node in case 4, moving up from the edge of r_a).
    #[serde(default)]
    pub literal_circle: bool,
    /// Node reaching of the collinear formation (§3.5, Algorithm 3.1), whose leader sits
    /// on the target: true as printed; false (default, spec [choice]) with two followers
    /// within r_a of one node sent apart and a follower walled off beside the leader
    /// taken round the robot most in its way, in the sense free of other robots (README
    /// "Followers in a crowd").
    #[serde(default)]
    pub literal_at_target: bool,
    /// The orientation term −k_l2^t (p_l − p_β) of the collinear leader (3.58): true
    /// always applied, as printed; false (default, spec [choice]) dropped while the lead
    /// has been handed on for hindrance at an obstacle that no leader has got past yet
    /// and the leader has an obstacle within 1.1 r_β (README "Leader hindrance").
    #[serde(default)]
    pub literal_heading: bool,
    /// The rotational push: true summed into `u` always, as (2.17) and (3.2) print;
    /// false (default, spec [choice]) it gives way: in the formation laws (ch. 3) the
    /// push round an obstacle or round the robot walling a follower off is dropped while
    /// a robot within r_r/3 lies in its direction and is closing in, in every law at a
    /// concave corner the turn pointing into the other obstacle is dropped, and in the
    /// cooperative law the other robots' summed terms are not applied towards a robot
    /// within r_α0/2 closing in (README "Giving way").
    #[serde(default)]
    pub literal_push: bool,
    /// Neighbour links of the cooperative and adaptive laws (ch. 4): true links each
    /// robot to every robot within r_α as (4.2) prints; false (default, [choice]) keeps
    /// the repulsion from every robot within the link's zero spacing but the attraction
    /// beyond it only between Gabriel-graph neighbours, so a crowded swarm does not pull
    /// itself together through the second neighbours it gains (README "Links of large
    /// swarms"). The sensor network keeps (5.2) as printed.
    #[serde(default)]
    pub literal_links: bool,
}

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
