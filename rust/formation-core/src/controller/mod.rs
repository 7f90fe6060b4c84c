//! The controllers of chapters 2–5, built from the force fields in `field/` and the
//! formation logic in `formation/`. Each is a `Law`; `Controller` dispatches over them.
//!
//! A step is: `control` (u from the current state, no state change) → world step →
//! `update` (leader hand-over, node assignment, groups, errors). Calling `control`
//! twice gives the same `u`, so environments can query it as a policy.

pub mod adaptive;
pub mod avoid_obstacles;
pub mod collinear;
pub mod cooperative;
pub mod diagnostics;
pub mod escape;
pub mod gains;
pub mod node_formation;
pub mod none;
pub mod sensor_network;
pub mod shape;
pub mod single;
pub mod swarm;
pub mod target_view;

use serde::{Deserialize, Serialize, de::DeserializeOwned};

pub use diagnostics::{Diagnostics, Role};
pub use gains::{GainKind, GainSet, RobotGains};

use crate::error::{CoreError, Result};
use crate::math::Vec2;
use crate::scenario::{ControllerKind, ScenarioConfig};
use crate::world::World;

/// One controller of the dissertation.
pub trait Law: Clone + std::fmt::Debug + Send + Sync + Serialize + DeserializeOwned {
    type Gains: GainSet + Serialize + DeserializeOwned;

    /// Built once per scenario; rejects options that do not fit the world.
    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self>;

    /// Discrete state at t = 0 (e.g. the first leader) and the diagnostics for it.
    fn reset(&mut self, world: &World, gains: RobotGains<'_, Self::Gains>, diag: &mut Diagnostics);

    /// `u` for every robot (zero for broken ones) from the current state and the sensed
    /// estimates; must not change the law's discrete state.
    fn control(&mut self, world: &World, gains: RobotGains<'_, Self::Gains>, diag: &mut Diagnostics, u: &mut [Vec2]);

    /// After a world step: advance the discrete state and refresh the diagnostics,
    /// including tracking error, formation error and `reached`.
    fn update(&mut self, world: &World, gains: RobotGains<'_, Self::Gains>, diag: &mut Diagnostics);

    /// Prefetches the law's per-robot state ([`crate::prefetch`]); nothing by default.
    fn prefetch(&self) {}
}

/// A law with its gains: the scenario's base gains and the effective gains, one row for
/// every robot unless the `gains` action mode scales them per robot (one row each).
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(bound = "")]
pub struct Driven<L: Law> {
    pub law: L,
    pub base: L::Gains,
    eff: Vec<L::Gains>,
    /// 0 in a snapshot from before shared rows, whose `eff` has one row per robot.
    #[serde(default)]
    n_robots: usize,
}

impl<L: Law> Driven<L> {
    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        let base = L::Gains::from_table(&cfg.gains, cfg.controller.name())?;
        Ok(Self { law: L::new(cfg, world)?, base, eff: vec![base], n_robots: world.n_robots() })
    }

    /// Robot i's effective gains, for every i.
    pub fn gains(&self) -> RobotGains<'_, L::Gains> {
        RobotGains::new(&self.eff)
    }

    fn set_multipliers(&mut self, mult: &[f64], per_robot: bool) -> Result<()> {
        let idx = L::Gains::tunable();
        let g = idx.len();
        let n = if self.n_robots > 0 { self.n_robots } else { self.eff.len() };
        let want = if per_robot { n * g } else { g };
        if mult.len() != want {
            return Err(CoreError::action("gain multipliers", format!("expected {want} values, got {}", mult.len())));
        }
        if let Some(bad) = mult.iter().find(|m| !m.is_finite() || **m < 0.0) {
            return Err(CoreError::action("gain multipliers", format!("{bad} is not a finite value >= 0")));
        }
        // Only resized when switching between shared and per-robot rows (never per step).
        self.eff.resize(if per_robot { n.max(1) } else { 1 }, self.base);
        for (r, e) in self.eff.iter_mut().enumerate() {
            let row = if per_robot { &mult[r * g..(r + 1) * g] } else { mult };
            *e = self.base;
            for (k, &i) in idx.iter().enumerate() {
                e.set(i, self.base.get(i) * row[k]);
            }
        }
        Ok(())
    }

    fn clear_multipliers(&mut self) {
        self.eff.truncate(1);
        self.eff[0] = self.base;
    }
}

/// A row of the gains table: name, dissertation symbol, meaning, default, kind.
#[derive(Clone, Debug, PartialEq)]
pub struct GainInfo {
    pub name: &'static str,
    pub symbol: &'static str,
    pub doc: &'static str,
    pub default: f64,
    pub value: f64,
    pub tunable: bool,
}

fn gain_table<G: GainSet>(base: &G) -> Vec<GainInfo> {
    let d = G::default();
    (0..G::NAMES.len())
        .map(|i| GainInfo {
            name: G::NAMES[i],
            symbol: G::SYMBOLS[i],
            doc: G::DOCS[i],
            default: d.get(i),
            value: base.get(i),
            tunable: G::KINDS[i] == GainKind::Gain,
        })
        .collect()
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub enum Controller {
    None(Driven<none::ZeroLaw>),
    Cooperative(Driven<cooperative::CooperativeLaw>),
    Adaptive(Driven<adaptive::AdaptiveLaw>),
    SensorNetwork(Driven<sensor_network::SensorNetworkLaw>),
    Single(Driven<single::SingleLaw>),
    Shape(Driven<shape::ShapeLaw>),
    Collinear(Driven<collinear::CollinearLaw>),
}

/// Runs `$body` with `$d` bound to the `Driven<L>` of whichever law is active.
macro_rules! each {
    ($self:expr, $d:ident => $body:expr) => {
        match $self {
            Controller::None($d) => $body,
            Controller::Cooperative($d) => $body,
            Controller::Adaptive($d) => $body,
            Controller::SensorNetwork($d) => $body,
            Controller::Single($d) => $body,
            Controller::Shape($d) => $body,
            Controller::Collinear($d) => $body,
        }
    };
}

impl Controller {
    pub(crate) fn prefetch(&self) {
        each!(self, d => {
            crate::prefetch::slice(&d.eff);
            d.law.prefetch();
        })
    }

    pub fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        Ok(match cfg.controller {
            ControllerKind::None => Controller::None(Driven::new(cfg, world)?),
            ControllerKind::Cooperative => Controller::Cooperative(Driven::new(cfg, world)?),
            ControllerKind::Adaptive => Controller::Adaptive(Driven::new(cfg, world)?),
            ControllerKind::SensorNetwork => Controller::SensorNetwork(Driven::new(cfg, world)?),
            ControllerKind::Single => Controller::Single(Driven::new(cfg, world)?),
            ControllerKind::Shape => Controller::Shape(Driven::new(cfg, world)?),
            ControllerKind::Collinear => Controller::Collinear(Driven::new(cfg, world)?),
        })
    }

    pub fn reset(&mut self, world: &World, diag: &mut Diagnostics) {
        each!(self, d => d.law.reset(world, RobotGains::new(&d.eff), diag))
    }

    pub fn control(&mut self, world: &World, diag: &mut Diagnostics, u: &mut [Vec2]) {
        each!(self, d => d.law.control(world, RobotGains::new(&d.eff), diag, u))
    }

    pub fn update(&mut self, world: &World, diag: &mut Diagnostics) {
        each!(self, d => d.law.update(world, RobotGains::new(&d.eff), diag))
    }

    /// Scales the tunable gains: one multiplier per tunable gain, or one row per robot.
    pub fn set_gain_multipliers(&mut self, mult: &[f64], per_robot: bool) -> Result<()> {
        each!(self, d => d.set_multipliers(mult, per_robot))
    }

    pub fn clear_gain_multipliers(&mut self) {
        each!(self, d => d.clear_multipliers())
    }

    pub fn gains(&self) -> Vec<GainInfo> {
        each!(self, d => gain_table(&d.base))
    }

    /// Names of the gains the `gains` action mode scales, in order.
    pub fn tunable_gains(&self) -> Vec<&'static str> {
        self.gains().into_iter().filter(|g| g.tunable).map(|g| g.name).collect()
    }
}

/// Checks a `[gains]` table against the gains of a controller kind: unknown names,
/// non-numbers and negative values are errors naming the key (at parse time, so that
/// `load_scenario` rejects what `Simulator` would).
pub fn check_gains(kind: ControllerKind, table: &toml::Table) -> Result<()> {
    let name = kind.name();
    match kind {
        ControllerKind::None => <none::ZeroLaw as Law>::Gains::from_table(table, name).map(|_| ()),
        ControllerKind::Cooperative => <cooperative::CooperativeLaw as Law>::Gains::from_table(table, name).map(|_| ()),
        ControllerKind::Adaptive => <adaptive::AdaptiveLaw as Law>::Gains::from_table(table, name).map(|_| ()),
        ControllerKind::SensorNetwork => <sensor_network::SensorNetworkLaw as Law>::Gains::from_table(table, name).map(|_| ()),
        ControllerKind::Single => <single::SingleLaw as Law>::Gains::from_table(table, name).map(|_| ()),
        ControllerKind::Shape => <shape::ShapeLaw as Law>::Gains::from_table(table, name).map(|_| ()),
        ControllerKind::Collinear => <collinear::CollinearLaw as Law>::Gains::from_table(table, name).map(|_| ()),
    }
}

/// The gains table of a controller kind with its defaults (for docs and the CLI).
pub fn default_gains(kind: ControllerKind) -> Vec<GainInfo> {
    match kind {
        ControllerKind::None => gain_table(&<none::ZeroLaw as Law>::Gains::default()),
        ControllerKind::Cooperative => gain_table(&<cooperative::CooperativeLaw as Law>::Gains::default()),
        ControllerKind::Adaptive => gain_table(&<adaptive::AdaptiveLaw as Law>::Gains::default()),
        ControllerKind::SensorNetwork => gain_table(&<sensor_network::SensorNetworkLaw as Law>::Gains::default()),
        ControllerKind::Single => gain_table(&<single::SingleLaw as Law>::Gains::default()),
        ControllerKind::Shape => gain_table(&<shape::ShapeLaw as Law>::Gains::default()),
        ControllerKind::Collinear => gain_table(&<collinear::CollinearLaw as Law>::Gains::default()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Sim;

    /// Shared multipliers scale every robot's tunable gains alike, per-robot rows each
    /// robot's own; parameters (radii) are never scaled, and clearing restores the base.
    #[test]
    fn multipliers_scale_every_robot_alike_or_each_robot_by_its_row() {
        let text = "name = \"g\"\nduration = 10.0\ncontroller = \"shape\"\n[robots]\npositions = [[0.0, 0.0], [50.0, 0.0], [0.0, 50.0]]\n[[targets]]\nstart = [500.0, 0.0]\n";
        let mut sim = Sim::from_toml(text, None).expect("scenario");
        let Controller::Shape(d) = &mut sim.controller else { panic!("shape controller") };
        let tunable = <shape::ShapeLaw as Law>::Gains::tunable();
        let (g, k) = (tunable.len(), tunable[0]);
        let param = (0..<shape::ShapeLaw as Law>::Gains::NAMES.len()).find(|i| !tunable.contains(i)).expect("a parameter");
        let base = d.base;
        d.set_multipliers(&vec![2.0; g], false).unwrap();
        for i in 0..3 {
            assert_eq!(d.gains()[i].get(k), 2.0 * base.get(k));
            assert_eq!(d.gains()[i].get(param), base.get(param));
        }
        let rows: Vec<f64> = (0..3).flat_map(|r| vec![r as f64 + 0.5; g]).collect();
        d.set_multipliers(&rows, true).unwrap();
        for i in 0..3 {
            assert_eq!(d.gains()[i].get(k), (i as f64 + 0.5) * base.get(k));
        }
        assert!(d.set_multipliers(&rows[..g], true).is_err(), "per-robot rows need one row per robot");
        d.clear_multipliers();
        for i in 0..3 {
            assert_eq!(d.gains()[i].get(k), base.get(k));
        }
    }
}
