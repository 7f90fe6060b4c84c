//! Sensor merging, §5.2: the virtual leader of a group (5.3), the energy levels around
//! it (5.4)–(5.6) and the member/free decision of Fig. 5.2 with the neighbour counts
//! c_e (5.7)–(5.8) and c_m (5.9)–(5.10).

use serde::{Deserialize, Serialize};

use crate::math::Vec2;

/// (5.3): the sensor of `sensors` nearest `target` (ties: the lowest index).
pub fn virtual_leader(pos: &[Vec2], sensors: impl Iterator<Item = usize>, target: Vec2) -> Option<usize> {
    let mut best: Option<(f64, usize)> = None;
    for i in sensors {
        let d = (pos[i] - target).norm();
        if best.is_none_or(|(bd, _)| d < bd) {
            best = Some((d, i));
        }
    }
    best.map(|(_, i)| i)
}

/// (5.6): `n_i = ceil(d_i^l / r_α0 − λ)`, the level whose ring `r_{n−1} < d ≤ r_n`,
/// `r_n = (n + λ) r_α0` (5.4)–(5.5), holds a sensor at distance `d` from its leader.
/// Any sensor other than the leader is at least in level 1.
#[inline]
pub fn energy_level(d: f64, r_alpha0: f64, lambda: f64) -> i32 {
    let n = (d / r_alpha0 - lambda).ceil();
    if n.is_finite() { n.clamp(1.0, i32::MAX as f64) as i32 } else { i32::MAX }
}

/// Fig. 5.2: level 1 → member; else member if `c_e ≥ 2`, or `c_e = 1` and `c_m ≥ 2`.
#[inline]
pub fn is_member(level: i32, c_e: usize, c_m: usize) -> bool {
    level <= 1 || c_e >= 2 || (c_e == 1 && c_m >= 2)
}

/// What the membership pass reads for one step.
pub struct MembershipInput<'a> {
    pub pos: &'a [Vec2],
    pub alive: &'a [bool],
    /// Group of each sensor (-1: none).
    pub group: &'a [i32],
    /// Virtual leader of each group (-1: the group has no leader now).
    pub leader: &'a [i32],
    /// Neighbours within r_α of each sensor (any group; filtered by group here).
    pub neighbours: &'a dyn Fn(usize) -> &'a [u32],
    pub r_alpha0: f64,
    pub lambda: f64,
    /// false (the law's reading): c_e counts only the neighbours in level n−1 already
    /// found to be members, so a cluster detached from the group (S8–S10 in Fig. 5.1)
    /// stays free as the text says; true counts every neighbour there, which makes S10 a
    /// member (the unit test below), against the text.
    pub literal: bool,
}

/// Levels and membership of every sensor, evaluated level by level outward from the
/// leaders. Buffers are reused between calls.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Membership {
    bucket_start: Vec<u32>,
    order: Vec<u32>,
}

impl Membership {
    pub fn with_capacity(n: usize) -> Self {
        Self { bucket_start: Vec::with_capacity(n + 3), order: Vec::with_capacity(n) }
    }

    /// Fills `level` (0 for leaders and sensors without a leader) and `member`.
    pub fn classify(&mut self, inp: &MembershipInput, level: &mut [i32], member: &mut [bool]) {
        let n = inp.pos.len();
        // A member of level n needs a member of level n−1, so no level above n+1 is one.
        let cap = n + 1;
        for i in 0..n {
            member[i] = false;
            level[i] = 0;
            let g = inp.group[i];
            if !inp.alive[i] || g < 0 || inp.leader[g as usize] < 0 {
                continue;
            }
            let l = inp.leader[g as usize] as usize;
            level[i] = if i == l { 0 } else { energy_level((inp.pos[i] - inp.pos[l]).norm(), inp.r_alpha0, inp.lambda) };
        }
        // Counting sort of the led sensors by level (levels above `cap` are never members).
        self.bucket_start.clear();
        self.bucket_start.resize(cap + 2, 0);
        let led = |i: usize| inp.alive[i] && inp.group[i] >= 0 && inp.leader[inp.group[i] as usize] >= 0;
        for i in 0..n {
            if led(i) && (level[i] as usize) <= cap {
                self.bucket_start[level[i] as usize + 1] += 1;
            }
        }
        for k in 0..=cap {
            self.bucket_start[k + 1] += self.bucket_start[k];
        }
        self.order.clear();
        self.order.resize(self.bucket_start[cap + 1] as usize, 0);
        // Stable placement: ascending index inside each level; `bucket_start` becomes
        // the running cursor of each bucket.
        for i in 0..n {
            if led(i) && (level[i] as usize) <= cap {
                let slot = &mut self.bucket_start[level[i] as usize];
                self.order[*slot as usize] = i as u32;
                *slot += 1;
            }
        }
        for &i in &self.order {
            let i = i as usize;
            let (g, n_i) = (inp.group[i], level[i]);
            if n_i <= 1 {
                member[i] = true;
                continue;
            }
            let (mut c_e, mut c_m) = (0usize, 0usize);
            for &j in (inp.neighbours)(i) {
                let j = j as usize;
                if inp.group[j] != g {
                    continue;
                }
                if level[j] == n_i - 1 && (inp.literal || member[j]) {
                    c_e += 1;
                } else if level[j] == n_i {
                    c_m += 1;
                }
            }
            member[i] = is_member(n_i, c_e, c_m);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::controller::swarm::Neighbourhood;
    use crate::math::vec2;

    /// Fig. 5.1 rebuilt with r_α0 = 20, λ = 0.42 (r_α = 28.4): index k is sensor S(k+1).
    fn figure_5_1() -> Vec<Vec2> {
        [
            (-18.0, -8.0),  // S1, level 1
            (-28.0, 12.0),  // S2, level 2: neighbours S1, S7 in level 1
            (-18.0, 34.0),  // S3, level 2: S7 in level 1, S2 and S4 in level 2
            (6.0, 36.0),    // S4, level 2: S5, S7 in level 1
            (16.0, 12.0),   // S5, level 1
            (0.0, 0.0),     // S6, the virtual leader
            (-8.0, 18.0),   // S7, level 1
            (70.0, 50.0),   // S8, level 4 } a sub-formation detached
            (80.0, 30.0),   // S9, level 4 } from the group
            (95.0, 50.0),   // S10, level 5 }
            (-60.0, -40.0), // S11, alone
            (40.0, -50.0),  // S12, alone
            (-70.0, 40.0),  // S13, alone
            (-6.0, 56.0),   // S14, level 3: S3, S4 in level 2
        ]
        .iter()
        .map(|&(x, y)| vec2(x, y))
        .collect()
    }

    fn classify(pos: &[Vec2], literal: bool) -> (Vec<i32>, Vec<bool>) {
        let n = pos.len();
        let alive = vec![true; n];
        let group = vec![0; n];
        let target = vec2(0.0, -5.0);
        let leader = [virtual_leader(pos, 0..n, target).unwrap() as i32];
        let mut hood = Neighbourhood::with_capacity(n);
        hood.build(pos, &alive, 1.42 * 20.0);
        let of = |i: usize| hood.of(i);
        let inp = MembershipInput { pos, alive: &alive, group: &group, leader: &leader, neighbours: &of, r_alpha0: 20.0, lambda: 0.42, literal };
        let (mut level, mut member) = (vec![0; n], vec![false; n]);
        Membership::with_capacity(n).classify(&inp, &mut level, &mut member);
        assert_eq!(leader[0], 5, "S6 is nearest the target");
        (level, member)
    }

    #[test]
    fn figure_5_1_membership() {
        let pos = figure_5_1();
        let (level, member) = classify(&pos, false);
        assert_eq!(level, vec![1, 2, 2, 2, 1, 0, 1, 4, 4, 5, 4, 3, 4, 3]);
        let members: Vec<usize> = (0..pos.len()).filter(|&i| member[i]).map(|i| i + 1).collect();
        assert_eq!(members, vec![1, 2, 3, 4, 5, 6, 7, 14], "S6 leader; S1, S5, S7 level 1; S2, S3, S4, S14 members");
        // Printed (5.7)–(5.8) count S8, S9 (level 4) for S10 (level 5), which then joins.
        let (_, literal) = classify(&pos, true);
        let members: Vec<usize> = (0..pos.len()).filter(|&i| literal[i]).map(|i| i + 1).collect();
        assert_eq!(members, vec![1, 2, 3, 4, 5, 6, 7, 10, 14]);
    }

    #[test]
    fn levels_follow_ring_radii() {
        // r_n = (n + λ) r_α0: 28.4, 48.4, 68.4 m.
        assert_eq!(energy_level(28.4, 20.0, 0.42), 1);
        assert_eq!(energy_level(28.41, 20.0, 0.42), 2);
        assert_eq!(energy_level(48.4, 20.0, 0.42), 2);
        assert_eq!(energy_level(48.5, 20.0, 0.42), 3);
        assert_eq!(energy_level(0.0, 20.0, 0.42), 1);
        assert_eq!(energy_level(f64::INFINITY, 20.0, 0.42), i32::MAX);
    }

    #[test]
    fn membership_rule_of_figure_5_2() {
        assert!(is_member(1, 0, 0));
        assert!(is_member(3, 2, 0));
        assert!(is_member(3, 1, 2));
        assert!(!is_member(3, 1, 1));
        assert!(!is_member(2, 0, 5));
    }
}
