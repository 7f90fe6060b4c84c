//! Node reaching, Algorithm 3.1, with the active robots and nodes of Definitions
//! 3.4–3.5. Memoryless: recomputed from the current (sensed) positions each step.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

use super::node_index::NodeIndex;
use super::nodes::{NodeShape, predecessor};

/// What Algorithm 3.1 tells a follower to do.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum Goal {
    /// No node to go to (the leader, a broken robot, or no nodes).
    #[default]
    None,
    /// Case 1: within r_a of its nearest node whose predecessor is active — hold it,
    /// linear pull `k_ip1^j` (3.26).
    Hold(usize),
    /// Case 2: within r_a of its nearest node whose predecessor is free — move up to
    /// the predecessor, linear pull `k_ip2^j`.
    MoveUp(usize),
    /// Case 3: farther than r_a from its nearest node, which is free — constant-
    /// magnitude pull `k_ip3^j` towards it.
    Pull(usize),
    /// Case 4: farther than r_a from its nearest node, which is taken — the same pull
    /// towards the nearest free node.
    PullFree(usize),
}

impl Goal {
    /// The node the robot is driven to.
    pub fn node(self) -> Option<usize> {
        match self {
            Goal::None => None,
            Goal::Hold(j) | Goal::MoveUp(j) | Goal::Pull(j) | Goal::PullFree(j) => Some(j),
        }
    }
}

/// The nearest node to `p` other than node 0 (the leader's), which Algorithm 3.1 starts from.
pub fn nearest_follower_node(index: &NodeIndex, nodes: &[Vec2], p: Vec2) -> Option<(usize, f64)> {
    index.nearest(nodes, p, |j| j != 0)
}

/// Definitions 3.4–3.5: `active[j]` if some alive robot is within `r_a` of node j
/// (a robot is active at most at its nearest node). Node 0 is the leader's position.
/// `nearest[i]` gets robot i's `nearest_follower_node` (None for a broken robot), which
/// `goal` reuses: one query per robot for both.
pub fn active_nodes(
    index: &NodeIndex,
    nodes: &[Vec2],
    pos: &[Vec2],
    alive: &[bool],
    r_a: f64,
    active: &mut Vec<bool>,
    nearest: &mut Vec<Option<(usize, f64)>>,
) {
    active.clear();
    active.resize(nodes.len(), false);
    nearest.clear();
    nearest.resize(pos.len(), None);
    let Some(&q0) = nodes.first() else { return };
    for ((p, a), near) in pos.iter().zip(alive).zip(nearest.iter_mut()) {
        if !*a {
            continue;
        }
        *near = nearest_follower_node(index, nodes, *p);
        // The nearest of all nodes: node 0 unless another is strictly nearer (ties go to
        // the lower index, as in every query).
        let d0 = (p - q0).norm();
        let (j, d) = match *near {
            Some((j, d)) if d < d0 => (j, d),
            _ => (0, d0),
        };
        if d < r_a {
            active[j] = true;
        }
    }
}

/// `settled[j]`: node j is one of the free nodes left once every holder has moved up
/// (case 2 of Algorithm 3.1): an arm, line or ring with f free nodes ends with its
/// last f nodes free, whichever nodes are free now.
pub fn settled_free_nodes(shape: NodeShape, active: &[bool], settled: &mut Vec<bool>) {
    let n = active.len();
    settled.clear();
    settled.resize(n, false);
    for tail in (1..n).rev() {
        // The last node of a chain: no node has it as predecessor (successors are j + 1).
        if tail + 1 < n && predecessor(shape, n, tail + 1) == Some(tail) {
            continue;
        }
        let chain = |from: usize| std::iter::successors(Some(from), |&j| predecessor(shape, n, j).filter(|&p| p != 0));
        let free = chain(tail).filter(|&j| !active[j]).count();
        for j in chain(tail).take(free) {
            settled[j] = true;
        }
    }
}

/// Rebuilds `free` over the nodes case 4 may send a robot to: on the circle the
/// settled nodes ([`settled_free_nodes`]) while there are any, else the free nodes;
/// never node 0.
pub fn free_index(shape: NodeShape, nodes: &[Vec2], active: &[bool], settled: &[bool], free: &mut NodeIndex) {
    // [choice] on the circle case 4 goes to the nearest of the nodes left free once the
    // holders have moved up (case 2): a hole nearer the leader runs round the ring as they
    // move up, away from a robot chasing it from outside, and settles at the chain's end.
    let ring = matches!(shape, NodeShape::Circle { .. });
    if ring && (1..nodes.len()).any(|j| settled[j]) {
        free.rebuild_subset(nodes, |j| j != 0 && settled[j]);
    } else {
        free.rebuild_for_shape(shape, nodes, |j| j != 0 && !active[j]);
    }
}

/// Algorithm 3.1 for a follower at `p` whose `nearest_follower_node` is `nearest`: node 0
/// (the leader's) is never a follower's goal. With every other node taken, the robot is pulled to its nearest node anyway
/// (robot–robot repulsion keeps it clear of the holder). `free` indexes the
/// candidate nodes of case 4 (see [`free_index`]).
pub fn goal(shape: NodeShape, nearest: Option<(usize, f64)>, free: &NodeIndex, nodes: &[Vec2], active: &[bool], p: Vec2, r_a: f64) -> Goal {
    let n = nodes.len();
    let Some((jm1, dist)) = nearest else {
        return Goal::None;
    };
    if dist <= r_a {
        return match predecessor(shape, n, jm1) {
            Some(pred) if !active[pred] => Goal::MoveUp(pred),
            _ => Goal::Hold(jm1),
        };
    }
    if !active[jm1] {
        return Goal::Pull(jm1);
    }
    match free.nearest(nodes, p, |_| true) {
        Some((jm2, _)) => Goal::PullFree(jm2),
        None => Goal::Pull(jm1),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;

    trait Positions {
        fn positions(self) -> Vec<usize>;
    }
    impl<'a, I: Iterator<Item = &'a bool>> Positions for I {
        fn positions(self) -> Vec<usize> {
            self.enumerate().filter(|(_, b)| **b).map(|(j, _)| j).collect()
        }
    }

    fn line(n: usize) -> Vec<Vec2> {
        (0..n).map(|j| vec2(-60.0 * j as f64, 0.0)).collect()
    }

    fn index(q: &[Vec2]) -> NodeIndex {
        let mut i = NodeIndex::default();
        i.rebuild(q, 60.0);
        i
    }

    fn near(q: &[Vec2], p: Vec2) -> Option<(usize, f64)> {
        nearest_follower_node(&index(q), q, p)
    }

    fn free(shape: NodeShape, q: &[Vec2], act: &[bool], settled: &[bool]) -> NodeIndex {
        let mut i = NodeIndex::default();
        free_index(shape, q, act, settled, &mut i);
        i
    }
    const SHAPE: NodeShape = NodeShape::LineEnd { delta: 0.0 };

    #[test]
    fn four_cases_of_algorithm_3_1() {
        let q = line(4);
        // Node 1's predecessor (0, the leader) is active: hold.
        let act = [true, false, false, false];
        assert_eq!(goal(SHAPE, near(&q, vec2(-65.0, 5.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, vec2(-65.0, 5.0), 25.0), Goal::Hold(1));
        // Near node 2 whose predecessor 1 is free: move up to 1.
        assert_eq!(goal(SHAPE, near(&q, vec2(-118.0, 0.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, vec2(-118.0, 0.0), 25.0), Goal::MoveUp(1));
        // Far from everything, nearest node free: pull to it.
        assert_eq!(goal(SHAPE, near(&q, vec2(-120.0, 100.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, vec2(-120.0, 100.0), 25.0), Goal::Pull(2));
        // Nearest node taken: pull to the nearest free one.
        let act = [true, true, true, false];
        assert_eq!(goal(SHAPE, near(&q, vec2(-120.0, 100.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, vec2(-120.0, 100.0), 25.0), Goal::PullFree(3));
    }

    #[test]
    fn settled_free_nodes_are_the_ends_of_each_chain() {
        let mut settled = Vec::new();
        // Ring of 9 (chain 1..8): nodes 2 and 8 free now; after the move-ups 7 and 8 are.
        let mut act = [true; 9];
        act[2] = false;
        act[8] = false;
        settled_free_nodes(NodeShape::Circle { radius: 65.8 }, &act, &mut settled);
        assert_eq!(settled.iter().positions(), vec![7, 8]);
        // V of 9: arms 1..4 and 5..8; one free node on the right arm, two on the left.
        let mut act = [true; 9];
        act[1] = false;
        act[5] = false;
        act[7] = false;
        settled_free_nodes(NodeShape::V { phi: 2.0 }, &act, &mut settled);
        assert_eq!(settled.iter().positions(), vec![4, 7, 8]);
        settled_free_nodes(NodeShape::V { phi: 2.0 }, &[true; 9], &mut settled);
        assert!(settled.iter().all(|s| !s), "a full formation leaves nothing free");
    }

    #[test]
    fn case_4_on_the_ring_goes_to_a_settled_node() {
        let q: Vec<Vec2> = (0..9).map(|j| vec2(65.8 * (0.7 * j as f64).cos(), 65.8 * (0.7 * j as f64).sin())).collect();
        let ring = NodeShape::Circle { radius: 65.8 };
        let mut act = [true; 9];
        act[3] = false;
        act[8] = false;
        let mut settled = Vec::new();
        settled_free_nodes(ring, &act, &mut settled);
        // Outside node 4 (held; node 3, its predecessor, is free and nearer than node 8).
        let p = q[4] * (110.0 / 65.8);
        assert_eq!(goal(ring, near(&q, p), &free(ring, &q, &act, &[false; 9]), &q, &act, p, 25.0), Goal::PullFree(3), "literal case 4");
        assert_eq!(goal(ring, near(&q, p), &free(ring, &q, &act, &settled), &q, &act, p, 25.0), Goal::PullFree(7));
    }

    #[test]
    fn active_nodes_by_radius() {
        let q = line(3);
        let mut act = Vec::new();
        active_nodes(&index(&q), &q, &[vec2(0.0, 0.0), vec2(-60.0, 24.0), vec2(-120.0, 26.0)], &[true, true, true], 25.0, &mut act, &mut Vec::new());
        assert_eq!(act, vec![true, true, false]);
        active_nodes(&index(&q), &q, &[vec2(0.0, 0.0), vec2(-60.0, 0.0)], &[true, false], 25.0, &mut act, &mut Vec::new());
        assert_eq!(act, vec![true, false, false], "a broken robot activates nothing");
    }
}
