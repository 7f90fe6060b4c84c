//! Node reaching, Algorithm 3.1, with the active robots and nodes of Definitions
//! 3.4–3.5. Memoryless: recomputed from the current (sensed) positions each step.

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

use super::node_index::{NodeIndex, scan_from};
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
        *near = if index.scans_all(nodes.len()) { scan_from(nodes, 1, *p) } else { nearest_follower_node(index, nodes, *p) };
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

/// No robot claims the node (see [`claim_nodes`]).
pub const UNCLAIMED: u32 = u32::MAX;

/// `rules.ring_contention`: on the circle a robot within this many r_a of its free nearest node, whose
/// predecessor is free too, moves up at once: case 2 drives a robot at the edge of r_a
/// out of it, case 3 pulls it back, and it chatters there while the predecessor stays free.
pub const MOVE_UP_BAND: f64 = 1.5;

/// `claim[j]`: the robot nearest node j among those within `reach` of it whose nearest
/// follower node it is (ties: lower index), else [`UNCLAIMED`]. `nearest` is
/// `active_nodes`' output; robot `skip` (the leader) claims nothing.
pub fn claim_nodes(nearest: &[Option<(usize, f64)>], skip: usize, reach: f64, claim: &mut [u32]) {
    claim.fill(UNCLAIMED);
    for (i, near) in nearest.iter().enumerate() {
        let Some((j, d)) = *near else { continue };
        if i == skip || d > reach {
            continue;
        }
        let c = claim[j];
        if c == UNCLAIMED || d < nearest[c as usize].map_or(f64::INFINITY, |(_, e)| e) {
            claim[j] = i as u32;
        }
    }
}

/// Rebuilds `free` over the nodes case 4 may send a robot to: on the circle the
/// settled nodes ([`settled_free_nodes`]) while there are any, else the free nodes;
/// never node 0.
pub fn free_index(shape: NodeShape, nodes: &[Vec2], active: &[bool], settled: &[bool], free: &mut NodeIndex) {
    // `rules.ring_contention` (empty `settled` without it): on the circle case 4 goes to the nearest of the nodes left free once the
    // holders have moved up (case 2): a hole nearer the leader runs round the ring as they
    // move up, away from a robot chasing it from outside, and settles at the chain's end.
    let ring = matches!(shape, NodeShape::Circle { .. });
    if ring && (1..nodes.len()).any(|j| settled[j]) {
        free.rebuild_subset(nodes, |j| j != 0 && settled[j]);
    } else {
        free.rebuild_for_shape(shape, nodes, |j| j != 0 && !active[j]);
    }
}

/// The contention rules of the circle for [`goal`]: [`claim_nodes`]' output and the
/// robot's repulsion radius r_r.
#[derive(Clone, Copy, Debug)]
pub struct Contest<'a> {
    pub claim: &'a [u32],
    pub r_r: f64,
    pub ring: bool,
}

/// Algorithm 3.1 for follower `i` at `pos[i]` whose `nearest_follower_node` is `nearest`:
/// node 0 (the leader's) is never a follower's goal. With every other node taken, the
/// robot is pulled to its nearest node anyway (robot–robot repulsion keeps it clear of
/// the holder). `free` indexes the candidate nodes of case 4 (see [`free_index`]);
/// `contest` adds the circle's contention rules (None: the algorithm as printed).
#[allow(clippy::too_many_arguments)]
pub fn goal(
    shape: NodeShape,
    nearest: Option<(usize, f64)>,
    free: &NodeIndex,
    nodes: &[Vec2],
    active: &[bool],
    pos: &[Vec2],
    i: usize,
    r_a: f64,
    contest: Option<Contest>,
) -> Goal {
    let (n, p) = (nodes.len(), pos[i]);
    let Some((jm1, dist)) = nearest else {
        return Goal::None;
    };
    let free_pred = |j: usize| predecessor(shape, n, j).filter(|&q| !active[q]);
    if dist <= r_a {
        // `rules.ring_contention` / `rules.crowd_at_target` (a `contest`): on the circle and in the collinear formation, of two robots within r_a
        // of one node the nearer holds it and the other goes on to the nearest free node
        // (case 4): both held it 20 m either side, kept apart by their repulsion, while
        // another node stayed free.
        let taken = contest.is_some_and(|c| c.claim[jm1] != UNCLAIMED && c.claim[jm1] != i as u32);
        if let Some((jm2, _)) = free.nearest(nodes, p, |k| k != jm1).filter(|_| taken) {
            return Goal::PullFree(jm2);
        }
        return free_pred(jm1).map_or(Goal::Hold(jm1), Goal::MoveUp);
    }
    // `rules.ring_contention`: a free node that a nearer robot within r_r of this one also goes to
    // counts as taken (case 4): both pulled to it, they stop where their repulsion
    // balances the pulls, both outside r_a, and neither ever takes it.
    let mine = contest.filter(|c| c.ring).is_none_or(|c| {
        let k = c.claim[jm1];
        k == UNCLAIMED || k == i as u32 || (pos[k as usize] - p).norm() > c.r_r
    });
    if mine && !active[jm1] {
        // Never up to node 0: it is the leader's (off the leader on a ring wider than r_τ).
        return match free_pred(jm1).filter(|&q| q != 0) {
            Some(q) if contest.is_some_and(|c| c.ring) && dist <= MOVE_UP_BAND * r_a => Goal::MoveUp(q),
            _ => Goal::Pull(jm1),
        };
    }
    match free.nearest(nodes, p, |k| mine || k != jm1) {
        Some((jm2, _)) => Goal::PullFree(jm2),
        None => Goal::Pull(jm1),
    }
}

/// Case 4 with one robot per free node (`rules.ring_contention`): a free node that a robot goes to in
/// case 2 or 3 stays its own, of the robots case 4 sends to one free node the nearest
/// keeps it, and each other one in index order takes the nearest free node no robot goes
/// to yet (or keeps its own when there is none). `chase` is scratch space, one per node.
pub fn spread_case_4(goals: &mut [Goal], pos: &[Vec2], nodes: &[Vec2], free: &NodeIndex, chase: &mut [u32]) {
    chase.fill(UNCLAIMED);
    for (i, g) in goals.iter().enumerate() {
        if let Goal::Pull(j) | Goal::MoveUp(j) = *g {
            chase[j] = i as u32;
        }
    }
    let mut losers = false;
    for (i, g) in goals.iter().enumerate() {
        let Goal::PullFree(j) = *g else { continue };
        let c = chase[j];
        // A case-4 rival nearer the node than this robot, or one in case 2 or 3, keeps it.
        let rival = c != UNCLAIMED
            && (!matches!(goals[c as usize], Goal::PullFree(_)) || (pos[c as usize] - nodes[j]).norm_squared() <= (pos[i] - nodes[j]).norm_squared());
        if !rival {
            chase[j] = i as u32;
        }
        losers |= c != UNCLAIMED;
    }
    if !losers {
        return;
    }
    for (i, g) in goals.iter_mut().enumerate() {
        let Goal::PullFree(j) = *g else { continue };
        if chase[j] == i as u32 {
            continue;
        }
        if let Some((k, _)) = free.nearest(nodes, pos[i], |k| chase[k] == UNCLAIMED) {
            chase[k] = i as u32;
            *g = Goal::PullFree(k);
        }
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
        assert_eq!(goal(SHAPE, near(&q, vec2(-65.0, 5.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, &[vec2(-65.0, 5.0)], 0, 25.0, None), Goal::Hold(1));
        // Near node 2 whose predecessor 1 is free: move up to 1.
        assert_eq!(
            goal(SHAPE, near(&q, vec2(-118.0, 0.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, &[vec2(-118.0, 0.0)], 0, 25.0, None),
            Goal::MoveUp(1)
        );
        // Far from everything, nearest node free: pull to it.
        assert_eq!(
            goal(SHAPE, near(&q, vec2(-120.0, 100.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, &[vec2(-120.0, 100.0)], 0, 25.0, None),
            Goal::Pull(2)
        );
        // Nearest node taken: pull to the nearest free one.
        let act = [true, true, true, false];
        assert_eq!(
            goal(SHAPE, near(&q, vec2(-120.0, 100.0)), &free(SHAPE, &q, &act, &[false; 4]), &q, &act, &[vec2(-120.0, 100.0)], 0, 25.0, None),
            Goal::PullFree(3)
        );
    }

    #[test]
    fn settled_free_nodes_are_the_ends_of_each_chain() {
        let mut settled = Vec::new();
        // Ring of 9 (chain 1..8): nodes 2 and 8 free now; after the move-ups 7 and 8 are.
        let mut act = [true; 9];
        act[2] = false;
        act[8] = false;
        settled_free_nodes(NodeShape::Circle { radius: 65.8, through_leader: true }, &act, &mut settled);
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
        let ring = NodeShape::Circle { radius: 65.8, through_leader: true };
        let mut act = [true; 9];
        act[3] = false;
        act[8] = false;
        let mut settled = Vec::new();
        settled_free_nodes(ring, &act, &mut settled);
        // Outside node 4 (held; node 3, its predecessor, is free and nearer than node 8).
        let p = q[4] * (110.0 / 65.8);
        assert_eq!(goal(ring, near(&q, p), &free(ring, &q, &act, &[false; 9]), &q, &act, &[p], 0, 25.0, None), Goal::PullFree(3), "literal case 4");
        assert_eq!(goal(ring, near(&q, p), &free(ring, &q, &act, &settled), &q, &act, &[p], 0, 25.0, None), Goal::PullFree(7));
    }

    #[test]
    fn of_two_robots_pulled_to_one_free_node_the_nearer_claims_it() {
        let q = line(4);
        // Robot 3 holds node 1. Robot 1 is 28 m from node 2, robot 2 39 m from it (46 m
        // from node 1); they are 46 m apart.
        let pos = [vec2(0.0, 0.0), vec2(-140.0, 20.0), vec2(-95.0, 30.0), vec2(-60.0, 0.0)];
        let (mut act, mut nearest, mut claim) = (Vec::new(), Vec::new(), vec![0; 4]);
        active_nodes(&index(&q), &q, &pos, &[true; 4], 25.0, &mut act, &mut nearest);
        assert_eq!((nearest[1].unwrap().0, nearest[2].unwrap().0), (2, 2));
        claim_nodes(&nearest, 0, 45.0, &mut claim);
        assert_eq!(claim, vec![UNCLAIMED, 3, 1, UNCLAIMED], "the leader claims nothing; the nearer robot claims node 2");
        let f = free(SHAPE, &q, &act, &[false; 4]);
        let c = |r_r| Some(Contest { claim: &claim, r_r, ring: true });
        assert_eq!(goal(SHAPE, nearest[1], &f, &q, &act, &pos, 1, 25.0, c(45.0)), Goal::Pull(2));
        // Within r_r of the claimant the other goes to the nearest other free node ...
        assert_eq!(goal(SHAPE, nearest[2], &f, &q, &act, &pos, 2, 25.0, c(50.0)), Goal::PullFree(3));
        // ... farther off it is not in its way and keeps going.
        assert_eq!(goal(SHAPE, nearest[2], &f, &q, &act, &pos, 2, 25.0, c(45.0)), Goal::Pull(2));
        // Beyond `reach` nobody claims.
        claim_nodes(&nearest, 0, 20.0, &mut claim);
        assert_eq!(claim, vec![UNCLAIMED, 3, UNCLAIMED, UNCLAIMED]);
    }

    #[test]
    fn of_two_robots_within_r_a_of_one_ring_node_the_nearer_holds_it() {
        let ring = NodeShape::Circle { radius: 65.8, through_leader: true };
        let q: Vec<Vec2> = (0..9).map(|j| vec2(65.8 * (0.7 * j as f64).cos(), 65.8 * (0.7 * j as f64).sin())).collect();
        // Robots 1 and 2 stand 19 m and 20 m either side of node 3 (both within r_a);
        // robots 3 and 8 hold nodes 1 and 2, the others their own: node 8 is free.
        let side = vec2(-q[3].y, q[3].x) / 65.8;
        let mut pos: Vec<Vec2> = q.clone();
        pos[1] = q[3] + side * 19.0;
        pos[2] = q[3] - side * 20.0;
        pos[3] = q[1];
        pos[8] = q[2];
        let (mut act, mut nearest, mut claim) = (Vec::new(), Vec::new(), vec![0; 9]);
        active_nodes(&index(&q), &q, &pos, &[true; 9], 25.0, &mut act, &mut nearest);
        assert_eq!((nearest[1].unwrap().0, nearest[2].unwrap().0), (3, 3));
        claim_nodes(&nearest, 0, 45.0, &mut claim);
        assert_eq!(claim[3], 1, "the nearer robot claims node 3");
        let f = free(ring, &q, &act, &[false; 9]);
        let c = Some(Contest { claim: &claim, r_r: 45.0, ring: true });
        assert_eq!(goal(ring, nearest[1], &f, &q, &act, &pos, 1, 25.0, c), Goal::Hold(3));
        assert_eq!(goal(ring, nearest[2], &f, &q, &act, &pos, 2, 25.0, c), Goal::PullFree(8), "the other goes to the free node");
        // As printed, both hold it.
        assert_eq!(goal(ring, nearest[2], &f, &q, &act, &pos, 2, 25.0, None), Goal::Hold(3));
    }

    #[test]
    fn off_the_circle_only_the_rule_for_two_holders_applies() {
        let q = line(5);
        // Robots 1 and 2 stand 19 m and 20 m either side of node 2 (both within r_a),
        // robot 3 holds node 1: nodes 3 and 4 are free.
        let pos = [vec2(0.0, 0.0), q[2] + vec2(0.0, 19.0), q[2] - vec2(0.0, 20.0), q[1], vec2(-150.0, 200.0)];
        let (mut act, mut nearest, mut claim) = (Vec::new(), Vec::new(), vec![0; 5]);
        active_nodes(&index(&q), &q, &pos, &[true; 5], 25.0, &mut act, &mut nearest);
        claim_nodes(&nearest, 0, 45.0, &mut claim);
        let f = free(SHAPE, &q, &act, &[false; 5]);
        let c = Some(Contest { claim: &claim, r_r: 45.0, ring: false });
        assert_eq!(goal(SHAPE, nearest[1], &f, &q, &act, &pos, 1, 25.0, c), Goal::Hold(2));
        assert_eq!(goal(SHAPE, nearest[2], &f, &q, &act, &pos, 2, 25.0, c), Goal::PullFree(3), "the farther holder goes on");
        assert_eq!(goal(SHAPE, nearest[2], &f, &q, &act, &pos, 2, 25.0, None), Goal::Hold(2), "as printed");
        // Robot 4, far off, has node 3 as its nearest: a claim of node 3 by a robot
        // within r_r would count on the circle; off it robot 4 is pulled there (case 3).
        let mut claim3 = claim.clone();
        claim3[3] = 2;
        let near4 = Some((3, (pos[4] - q[3]).norm()));
        let c3 = |ring| Some(Contest { claim: &claim3, r_r: 300.0, ring });
        assert_eq!(goal(SHAPE, near4, &f, &q, &act, &pos, 4, 25.0, c3(false)), Goal::Pull(3));
        assert_eq!(goal(SHAPE, near4, &f, &q, &act, &pos, 4, 25.0, c3(true)), Goal::PullFree(4));
    }

    #[test]
    fn a_robot_just_outside_r_a_moves_up_to_a_free_predecessor() {
        let ring = NodeShape::Circle { radius: 65.8, through_leader: true };
        let q: Vec<Vec2> = (0..9).map(|j| vec2(65.8 * (0.7 * j as f64).cos(), 65.8 * (0.7 * j as f64).sin())).collect();
        let mut act = [true; 9];
        act[3] = false;
        act[4] = false;
        let f = free(ring, &q, &act, &[false; 9]);
        let at = |r: f64| [q[4] + (q[4] / 65.8) * r];
        let c = Some(Contest { claim: &[UNCLAIMED; 9], r_r: 45.0, ring: true });
        // 30 m outside node 4 (free), whose predecessor 3 is free: move up to 3.
        assert_eq!(goal(ring, Some((4, 30.0)), &f, &q, &act, &at(30.0), 0, 25.0, c), Goal::MoveUp(3));
        // Farther than 1.5 r_a: pulled to node 4 (case 3).
        assert_eq!(goal(ring, Some((4, 40.0)), &f, &q, &act, &at(40.0), 0, 25.0, c), Goal::Pull(4));
        // As printed: case 3.
        assert_eq!(goal(ring, Some((4, 30.0)), &f, &q, &act, &at(30.0), 0, 25.0, None), Goal::Pull(4));
    }

    #[test]
    fn case_4_sends_one_robot_to_each_free_node() {
        let q = line(5);
        let act = [true, true, false, false, false];
        let f = free(SHAPE, &q, &act, &[false; 5]);
        // Robots 1 and 2 both sent to node 2 (robot 2 nearer), robot 3 goes to node 4 in case 3.
        let pos = [vec2(0.0, 0.0), vec2(-120.0, 80.0), vec2(-120.0, 60.0), vec2(-240.0, 30.0)];
        let mut goals = [Goal::None, Goal::PullFree(2), Goal::PullFree(2), Goal::Pull(4)];
        let mut chase = vec![0; 5];
        spread_case_4(&mut goals, &pos, &q, &f, &mut chase);
        assert_eq!(goals, [Goal::None, Goal::PullFree(3), Goal::PullFree(2), Goal::Pull(4)], "node 4 stays robot 3's");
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
