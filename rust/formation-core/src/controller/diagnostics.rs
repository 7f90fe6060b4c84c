//! Per-robot and per-swarm diagnostics every controller fills: roles, nodes, groups,
//! rotational directions, neighbour sets, and the errors the metrics summarise.
//! Sized once per world; refilled in place each step.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[repr(u8)]
pub enum Role {
    /// Not holding a node / not a group member.
    Free = 0,
    /// The formation leader (ch. 3) or a group's virtual leader (ch. 5).
    Leader = 1,
    /// Active at a node (Def. 3.4) or a linked member of a group (Fig. 5.2).
    Active = 2,
    /// Broken: stopped and left the swarm.
    Broken = 3,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Diagnostics {
    pub role: Vec<Role>,
    /// Node index robot i holds or is heading to (-1: none).
    pub node: Vec<i32>,
    /// Virtual node positions q_j, velocities and accelerations (empty if none).
    pub nodes: Vec<Vec2>,
    pub node_vel: Vec<Vec2>,
    pub node_acc: Vec<Vec2>,
    /// Node j has a robot active at it (Def. 3.5).
    pub node_active: Vec<bool>,
    /// The formation leader (-1: none).
    pub leader: i32,
    /// Group (target index) of each robot (ch. 5; 0 elsewhere, -1 when broken).
    pub group: Vec<i32>,
    /// Virtual leader of each target's group (-1: empty group).
    pub group_leader: Vec<i32>,
    /// Energy level n_i (5.6) of each sensor (0 elsewhere).
    pub energy_level: Vec<i32>,
    /// Rotational direction c^or ∈ {-1, 0, +1} per (robot, obstacle), row-major N×M;
    /// 0 when the obstacle is out of range or the rotational field is off.
    pub rot_dir: Vec<i8>,
    /// Rotational magnitude w per (robot, obstacle), N×M.
    pub rot_mag: Vec<f64>,
    /// Neighbour sets N_i^α in CSR form: `neighbours[neighbour_start[i]..neighbour_start[i+1]]`.
    pub neighbour_start: Vec<u32>,
    pub neighbours: Vec<u32>,
    /// Swarm-wide desired spacing r_αk (4.23) and neighbourhood radius r_α (4.24).
    pub r_alpha_k: f64,
    pub r_alpha: f64,
    /// The point whose distance to the target is tracked (robot, leader or centroid).
    pub tracking_point: Vec2,
    /// |tracking distance − goal distance| now, m (NaN if no target is present).
    pub tracking_error: f64,
    /// Robot–node distance or neighbour-spacing deviation now, m (NaN if undefined).
    pub formation_error: f64,
    /// The controller's success criterion holds now.
    pub reached: bool,
}

impl Diagnostics {
    /// Prefetches the per-robot and per-node vectors ([`crate::prefetch`]).
    pub(crate) fn prefetch(&self) {
        crate::prefetch::slices!(
            self.role,
            self.node,
            self.nodes,
            self.node_vel,
            self.node_acc,
            self.node_active,
            self.group,
            self.group_leader,
            self.energy_level,
            self.rot_dir,
            self.rot_mag,
            self.neighbour_start,
            self.neighbours
        );
    }

    pub fn new(n: usize, obstacles: usize, targets: usize) -> Self {
        Self {
            role: vec![Role::Free; n],
            node: vec![-1; n],
            nodes: Vec::with_capacity(n),
            node_vel: Vec::with_capacity(n),
            node_acc: Vec::with_capacity(n),
            node_active: Vec::with_capacity(n),
            leader: -1,
            group: vec![0; n],
            group_leader: vec![-1; targets],
            energy_level: vec![0; n],
            rot_dir: vec![0; n * obstacles],
            rot_mag: vec![0.0; n * obstacles],
            neighbour_start: vec![0; n + 1],
            neighbours: Vec::with_capacity(n * 8),
            r_alpha_k: f64::NAN,
            r_alpha: f64::NAN,
            tracking_point: Vec2::zeros(),
            tracking_error: f64::NAN,
            formation_error: f64::NAN,
            reached: false,
        }
    }

    /// Group sizes per target (alive robots only), written into `out`.
    pub fn group_sizes(&self, alive: &[bool], out: &mut Vec<usize>) {
        out.clear();
        out.resize(self.group_leader.len().max(1), 0);
        for (g, a) in self.group.iter().zip(alive) {
            if *a && *g >= 0 && (*g as usize) < out.len() {
                out[*g as usize] += 1;
            }
        }
    }

    pub fn neighbours_of(&self, i: usize) -> &[u32] {
        &self.neighbours[self.neighbour_start[i] as usize..self.neighbour_start[i + 1] as usize]
    }
}
