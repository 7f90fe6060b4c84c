//! The mobile sensor network of chapter 5: one group per target with a virtual leader
//! (5.3), membership by energy levels (5.4)–(5.10, Fig. 5.2), free sensors drawn to
//! their leader (5.11), splitting when a target appears (Algorithm 5.1, §5.5) and
//! merging when one disappears (Remark 5.2), all driven by the general controller (5.17):
//! links (4.7) within r_α, obstacle repulsion, the leader pull for free sensors and
//! the capped-linear pull of the sensor's own target (5.15)–(5.16).

use serde::{Deserialize, Serialize};

use super::gains::RobotGains;
use super::swarm::{Neighbourhood, centroid, first_alive, spacing_error};
use super::{Diagnostics, GainSet, Law, Role};
use crate::error::{CoreError, Result};
use crate::field::attract_target::{capped_linear_unit, track};
use crate::field::link_neighbours::{away_from, damped, link, link_repulsion};
use crate::field::pass_gap::repel_obstacles;
use crate::formation::energy::{Membership, MembershipInput};
use crate::formation::groups::Groups;
use crate::formation::split::SplitParams;
use crate::gains;
use crate::math::{Vec2, unit_from};
use crate::scenario::{ScenarioConfig, SplitMode};
use crate::world::World;
use crate::world::lists::per_robot;

gains! {
    /// Table 5.1 with the open constants of Algorithm 5.1.
    pub struct SensorNetworkGains {
        r_alpha0: 20.0, "r_α0", Param, "desired distance between neighbouring sensors, where link attraction and repulsion balance (5.4)";
        lambda: 0.42, "λ", Param, "relative margin of the neighbourhood r_α = (1 + λ) r_α0 and of the level radii r_n = (n + λ) r_α0 (5.4)-(5.6); [choice] λ relative to r_α0";
        r_beta: 25.0, "r_β", Param, "obstacle detection range (5.17)";
        r_tau: 100.0, "r_τ", Param, "target approach radius: linear attraction inside, constant outside (5.16)";
        target_attraction: 6.0, "k_ip^t", Gain, "attraction of the sensor's own target (5.16)";
        leader_attraction: 7.0, "k_ip^l", Gain, "constant attraction of a free sensor towards its virtual leader (5.11)";
        link_repulsion: 80.0, "k_ip^1j", Gain, "inverse-square term of the neighbour link (5.17)";
        link_attraction: 7.0, "k_ip^2j", Gain, "linear term of the neighbour link (5.17)";
        obstacle_repulsion: 90.0, "k_ip^1o", Gain, "inverse-cube obstacle repulsion (5.17)";
        obstacle_repulsion_linear: 8.0, "k_ip^2o", Gain, "linear obstacle repulsion (5.17)";
        link_damping: 1.8, "k_iv^j", Gain, "damping relative to the neighbours' velocities (5.17)";
        target_damping: 1.8, "k_iv^t", Gain, "damping relative to the target velocity (5.15)";
        obstacle_damping: 1.8, "k_iv^o", Gain, "damping relative to the obstacle velocity (5.17)";
        leader_damping: 1.8, "k_iv^l", Gain, "damping of a free sensor relative to its leader's velocity (5.11)";
        split_test_offset: 10.0, "Δ", Param, "offset of the test point D = p_t1 + (Δ, Δ) of Algorithm 5.1; the source leaves it open, [choice] 10 m";
    }
}

impl SensorNetworkGains {
    /// r_α = (1 + λ) r_α0 (5.4).
    pub fn r_alpha(&self) -> f64 {
        (1.0 + self.lambda) * self.r_alpha0
    }

    pub fn check(&self) -> Result<()> {
        for (name, v) in [("r_alpha0", self.r_alpha0), ("r_beta", self.r_beta), ("r_tau", self.r_tau), ("split_test_offset", self.split_test_offset)] {
            if !(v > 0.0) {
                return Err(CoreError::bad_value(format!("gains.{name}"), v, "must be > 0"));
            }
        }
        if !(self.lambda > 0.0 && self.lambda < 1.0) {
            return Err(CoreError::bad_value("gains.lambda", self.lambda, "must be in (0, 1): r_α0 < r_α < 2 r_α0 (Definition 5.1)"));
        }
        Ok(())
    }
}

/// Points closer than this to the split line count as on it (f(x, y) = 0), m.
const SPLIT_LINE_TOLERANCE: f64 = 1e-9;

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SensorNetworkLaw {
    split: SplitMode,
    /// `rules.separate_groups`.
    separate_groups: bool,
    /// `rules.pass_gaps`.
    #[serde(default)]
    pass_gaps: bool,
    reach_tolerance: f64,
    groups: Groups,
    member: Vec<bool>,
    /// Each sensor's group at the last update (a member of another group is free in a new one).
    #[serde(default)]
    last_group: Vec<i32>,
    level: Vec<i32>,
    membership: Membership,
    hood: Neighbourhood,
    /// True-position centroid sums per group, for the tracking error.
    sums: Vec<(Vec2, usize)>,
    /// Presence of each target now (reused buffer).
    present: Vec<bool>,
}

impl Law for SensorNetworkLaw {
    type Gains = SensorNetworkGains;

    fn prefetch(&self) {
        self.hood.prefetch();
        crate::prefetch::slices!(self.member, self.last_group, self.level, self.sums);
    }

    fn new(cfg: &ScenarioConfig, world: &World) -> Result<Self> {
        SensorNetworkGains::from_table(&cfg.gains, cfg.controller.name())?.check()?;
        let (n, m) = (world.n_robots(), world.spec.targets.len());
        Ok(Self {
            separate_groups: cfg.options.rules().separate_groups,
            pass_gaps: cfg.options.rules().pass_gaps,
            split: cfg.options.split,
            reach_tolerance: cfg.options.reach_tolerance,
            groups: Groups::new(n, m),
            member: vec![false; n],
            last_group: vec![-1; n],
            level: vec![0; n],
            membership: Membership::with_capacity(n),
            hood: Neighbourhood::with_capacity(n),
            sums: vec![(Vec2::zeros(), 0); m],
            present: Vec::with_capacity(m),
        })
    }

    fn reset(&mut self, world: &World, gains: RobotGains<'_, SensorNetworkGains>, diag: &mut Diagnostics) {
        self.groups.clear();
        self.member.fill(false);
        self.update(world, gains, diag);
    }

    fn control(&mut self, world: &World, gains: RobotGains<'_, SensorNetworkGains>, _diag: &mut Diagnostics, u: &mut [Vec2]) {
        let (p, v) = (&world.est_pos, &world.est_vel);
        let group = &self.groups.group;
        let this = &*self;
        per_robot(&world.alive, u, |i| {
            let g = &gains[i];
            let gi = group[i];
            let mut ui = Vec2::zeros();
            // Links (4.7) with every neighbour in r_α, as (5.2) and (5.17) print;
            // `rules.separate_groups`: other groups' sensors only repel (a link across
            // groups holds split groups together).
            for &j in this.hood.of(i) {
                let j = j as usize;
                let d = (p[i] - p[j]).norm();
                let away = away_from(p[i], p[j], i, j);
                ui += if !this.separate_groups || (group[j] == gi && gi >= 0) {
                    damped(link(d, away, g.r_alpha0, g.r_alpha(), g.link_repulsion, g.link_attraction), v[i], v[j], g.link_damping)
                } else {
                    link_repulsion(d, away, g.r_alpha0, g.link_repulsion, g.link_attraction)
                };
            }
            // Obstacle repulsion with damping (5.17); `rules.pass_gaps` at a gap's mouth.
            let goal = (gi >= 0 && world.targets[gi as usize].present).then(|| world.est_target_pos[gi as usize] - p[i]);
            repel_obstacles(world, p[i], v[i], g.r_beta, g.obstacle_repulsion, g.obstacle_repulsion_linear, g.obstacle_damping, this.pass_gaps, goal, &mut ui);
            if gi >= 0 && this.groups.present[gi as usize] && world.targets[gi as usize].present {
                let k = gi as usize;
                // (5.11): free sensors are pulled towards their virtual leader.
                let l = this.groups.leader[k];
                if !this.member[i] && l >= 0 && l as usize != i {
                    let l = l as usize;
                    ui -= unit_from(p[i], p[l]) * g.leader_attraction + (v[i] - v[l]) * g.leader_damping;
                }
                // (5.15)–(5.16): the own target.
                let (pt, vt, at) = (world.est_target_pos[k], world.est_target_vel[k], world.targets[k].acc);
                ui += track(capped_linear_unit(p[i], pt, g.target_attraction, g.r_tau), v[i], vt, at, g.target_damping);
            }
            ui
        });
    }

    fn update(&mut self, world: &World, gains: RobotGains<'_, SensorNetworkGains>, diag: &mut Diagnostics) {
        let g0 = first_alive(&world.alive, gains);
        self.present.clear();
        self.present.extend(world.targets.iter().map(|t| t.present));
        let prm = SplitParams { test_offset: g0.split_test_offset, line_tolerance: SPLIT_LINE_TOLERANCE };
        self.last_group.clear();
        self.last_group.extend_from_slice(&self.groups.group);
        self.groups.apply_events(&world.est_pos, &world.alive, &world.est_target_pos, &self.present, self.split, &prm);
        self.groups.choose_leaders(&world.est_pos, &world.alive, &world.est_target_pos, &self.member, &self.last_group);
        self.hood.build(&world.est_pos, &world.alive, g0.r_alpha());
        let hood = &self.hood;
        let of = |i: usize| hood.of(i);
        let inp = MembershipInput {
            pos: &world.est_pos,
            alive: &world.alive,
            group: &self.groups.group,
            leader: &self.groups.leader,
            neighbours: &of,
            r_alpha0: g0.r_alpha0,
            lambda: g0.lambda,
            // Counting only members is the reading Fig. 5.1's text forces (`formation/energy.rs`).
            literal: false,
        };
        self.membership.classify(&inp, &mut self.level, &mut self.member);
        self.diagnose(world, &g0, diag);
    }
}

impl SensorNetworkLaw {
    fn diagnose(&mut self, world: &World, g0: &SensorNetworkGains, diag: &mut Diagnostics) {
        let group = &self.groups.group;
        for i in 0..world.n_robots() {
            let gi = group[i];
            let leads = gi >= 0 && self.groups.leader[gi as usize] == i as i32;
            diag.role[i] = if !world.alive[i] {
                Role::Broken
            } else if leads {
                Role::Leader
            } else if self.member[i] {
                Role::Active
            } else {
                Role::Free
            };
            diag.group[i] = gi;
            diag.energy_level[i] = self.level[i];
        }
        diag.group_leader.copy_from_slice(&self.groups.leader);
        self.hood.write(diag, |i, j| group[i] == group[j] && group[i] >= 0);
        diag.r_alpha_k = g0.r_alpha0;
        diag.r_alpha = g0.r_alpha();
        diag.formation_error = spacing_error(&world.pos, &world.alive, &self.hood, g0.r_alpha0, |i, j| group[i] == group[j] && group[i] >= 0);
        // Tracking: each present, non-empty group's centroid against its target (truth).
        self.sums.fill((Vec2::zeros(), 0));
        for i in 0..world.n_robots() {
            if world.alive[i] && group[i] >= 0 {
                let s = &mut self.sums[group[i] as usize];
                s.0 += world.pos[i];
                s.1 += 1;
            }
        }
        let (mut worst, mut tracked) = (0.0f64, 0usize);
        diag.tracking_point = centroid(&world.pos, &world.alive, |_| true).unwrap_or_default();
        for (k, (s, n)) in self.sums.iter().enumerate() {
            if *n > 0 && world.targets[k].present {
                let c = s / *n as f64;
                if tracked == 0 {
                    diag.tracking_point = c;
                }
                worst = worst.max((c - world.targets[k].pos).norm());
                tracked += 1;
            }
        }
        diag.tracking_error = if tracked > 0 { worst } else { f64::NAN };
        diag.reached = tracked > 0 && worst < self.reach_tolerance;
    }
}
