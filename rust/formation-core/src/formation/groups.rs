//! Groups of a mobile sensor network, §5.2–§5.3: one group per target, its virtual
//! leader (5.3), the split when a target appears (Algorithm 5.1, §5.5) and the
//! hand-over when one disappears (Remark 5.2). Group ids are target indices.

use serde::{Deserialize, Serialize};

use super::split::{SplitParams, split_group};
use crate::math::Vec2;
use crate::scenario::SplitMode;

/// Group of each sensor, the leader of each group, and the scratch the events need.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Groups {
    /// Target index of each sensor's group (-1: none, or broken).
    pub group: Vec<i32>,
    /// Virtual leader of each target's group (-1: no leader now).
    pub leader: Vec<i32>,
    /// Whether each target was present at the last update.
    pub present: Vec<bool>,
    best: Vec<f64>,
    sums: Vec<(Vec2, usize)>,
    sensors: Vec<u32>,
    takes_new: Vec<bool>,
    order: Vec<u32>,
}

impl Groups {
    pub fn new(sensors: usize, targets: usize) -> Self {
        Self {
            group: vec![-1; sensors],
            leader: vec![-1; targets],
            present: vec![false; targets],
            best: vec![0.0; targets],
            sums: vec![(Vec2::zeros(), 0); targets],
            sensors: Vec::with_capacity(sensors),
            takes_new: Vec::with_capacity(sensors),
            order: Vec::with_capacity(sensors),
        }
    }

    /// No groups yet: every sensor is waiting for the first target.
    pub fn clear(&mut self) {
        self.group.fill(-1);
        self.leader.fill(-1);
        self.present.fill(false);
    }

    /// Centroid of each group over the alive sensors (None where empty), into `sums`.
    fn centroids(&mut self, pos: &[Vec2], alive: &[bool]) {
        self.sums.fill((Vec2::zeros(), 0));
        for i in 0..pos.len() {
            if alive[i] && self.group[i] >= 0 {
                let s = &mut self.sums[self.group[i] as usize];
                s.0 += pos[i];
                s.1 += 1;
            }
        }
    }

    fn centroid(&self, g: usize) -> Option<Vec2> {
        let (s, n) = self.sums[g];
        (n > 0).then(|| s / n as f64)
    }

    /// Applies the targets' disappearances, then their appearances, in index order.
    /// `targets` are the sensed target positions, `present` their presence now.
    pub fn apply_events(&mut self, pos: &[Vec2], alive: &[bool], targets: &[Vec2], present: &[bool], mode: SplitMode, prm: &SplitParams) {
        for i in 0..pos.len() {
            if !alive[i] {
                self.group[i] = -1;
            }
        }
        for k in 0..targets.len() {
            if self.present[k] && !present[k] {
                self.present[k] = false;
                self.disappear(k, pos, alive);
            }
        }
        for k in 0..targets.len() {
            if !self.present[k] && present[k] {
                self.present[k] = true;
                self.appear(k, pos, alive, targets, mode, prm);
            }
        }
    }

    /// Remark 5.2: the sensors of target `k` join the remaining group whose centroid is
    /// nearest theirs (as free sensors until the membership pass links them). With no
    /// remaining target they stay where they are.
    fn disappear(&mut self, k: usize, pos: &[Vec2], alive: &[bool]) {
        self.centroids(pos, alive);
        let Some(from) = self.centroid(k) else { return };
        let Some(to) = self.nearest_present_group(from, k) else { return };
        for g in self.group.iter_mut() {
            if *g == k as i32 {
                *g = to as i32;
            }
        }
    }

    /// A new target `k` splits the present group nearest it (Algorithm 5.1 / §5.5);
    /// sensors without a present target (at the start: all) simply take it.
    fn appear(&mut self, k: usize, pos: &[Vec2], alive: &[bool], targets: &[Vec2], mode: SplitMode, prm: &SplitParams) {
        self.centroids(pos, alive);
        let Some(g) = self.nearest_present_group(targets[k], k) else {
            for i in 0..pos.len() {
                let g = self.group[i];
                if alive[i] && (g < 0 || !self.present[g as usize]) {
                    self.group[i] = k as i32;
                }
            }
            return;
        };
        self.sensors.clear();
        self.sensors.extend((0..pos.len() as u32).filter(|&i| self.group[i as usize] == g as i32));
        split_group(mode, pos, &self.sensors, targets[g], targets[k], prm, &mut self.takes_new, &mut self.order);
        for (s, t) in self.sensors.iter().zip(&self.takes_new) {
            if *t {
                self.group[*s as usize] = k as i32;
            }
        }
    }

    /// The present, non-empty group other than `except` whose centroid is nearest `p`.
    fn nearest_present_group(&self, p: Vec2, except: usize) -> Option<usize> {
        let mut best: Option<(f64, usize)> = None;
        for g in 0..self.present.len() {
            if g == except || !self.present[g] {
                continue;
            }
            if let Some(c) = self.centroid(g) {
                let d = (c - p).norm();
                if best.is_none_or(|(bd, _)| d < bd) {
                    best = Some((d, g));
                }
            }
        }
        best.map(|(_, g)| g)
    }

    /// (5.3): the virtual leader of every present group, its member nearest the target.
    /// `member[i]`, `last_group[i]`: sensor i's membership and group at the last update;
    /// it counts as a member if it was one in the group it is in now. Free sensors — not
    /// linked yet, or just handed over by a lost target's group (Remark 5.2) — lead only a
    /// group that has no member yet (its first update, or a new group of a split); else
    /// one returning sensor nearer the target would take the lead and leave every linked
    /// member free.
    pub fn choose_leaders(&mut self, pos: &[Vec2], alive: &[bool], targets: &[Vec2], member: &[bool], last_group: &[i32]) {
        self.leader.fill(-1);
        self.best.fill(f64::INFINITY);
        let group = &self.group;
        let member = |i: usize| member.get(i).copied().unwrap_or(false) && last_group.get(i) == Some(&group[i]);
        // Members first; a group without any then takes its nearest sensor.
        for members_only in [true, false] {
            for i in 0..pos.len() {
                let g = self.group[i];
                if !alive[i] || g < 0 || !self.present[g as usize] || (members_only && !member(i)) {
                    continue;
                }
                let g = g as usize;
                if !members_only && self.leader[g] >= 0 && member(self.leader[g] as usize) {
                    continue;
                }
                let d = (pos[i] - targets[g]).norm();
                if d < self.best[g] {
                    self.best[g] = d;
                    self.leader[g] = i as i32;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::vec2;
    use crate::scenario::SplitName;

    const P: SplitParams = SplitParams { test_offset: 5.0, line_tolerance: 1e-9 };

    #[test]
    fn first_target_takes_all_then_a_new_one_splits_and_a_lost_one_rejoins_nearest() {
        // Three clusters of 4 sensors around x = 0, 200, 400 and three targets.
        let pos: Vec<Vec2> = (0..12).map(|i| vec2((i / 4) as f64 * 200.0 + (i % 2) as f64 * 10.0, ((i % 4) / 2) as f64 * 10.0)).collect();
        let alive = vec![true; 12];
        let targets = [vec2(0.0, 300.0), vec2(200.0, 300.0), vec2(400.0, 300.0)];
        let mut g = Groups::new(12, 3);
        let line = SplitMode::Named(SplitName::Line);
        g.apply_events(&pos, &alive, &targets, &[true, false, false], line, &P);
        assert!(g.group.iter().all(|&x| x == 0));
        // Target 2 appears: the line through the centre (205, 5) and (400, 300) has the
        // old target (0, 300) on its upper-left side; the sensors right of it move.
        g.apply_events(&pos, &alive, &targets, &[true, false, true], line, &P);
        let to_2: Vec<usize> = (0..12).filter(|&i| g.group[i] == 2).collect();
        assert!(!to_2.is_empty() && to_2.iter().all(|&i| pos[i].x >= 200.0), "{to_2:?}");
        assert!((8..12).all(|i| g.group[i] == 2), "the cluster at x = 400 follows target 2");
        // Target 2 disappears: its sensors join the only remaining group.
        g.apply_events(&pos, &alive, &targets, &[true, false, false], line, &P);
        assert!(g.group.iter().all(|&x| x == 0));
    }

    #[test]
    fn lost_group_joins_the_nearest_remaining_one() {
        let pos: Vec<Vec2> = [(0.0, 0.0), (10.0, 0.0), (100.0, 0.0), (110.0, 0.0), (300.0, 0.0), (310.0, 0.0)].iter().map(|&(x, y)| vec2(x, y)).collect();
        let alive = vec![true; 6];
        let targets = [vec2(0.0, 50.0), vec2(100.0, 50.0), vec2(300.0, 50.0)];
        let mut g = Groups::new(6, 3);
        g.group.copy_from_slice(&[0, 0, 1, 1, 2, 2]);
        g.present.fill(true);
        g.apply_events(&pos, &alive, &targets, &[true, false, true], SplitMode::Named(SplitName::Line), &P);
        assert_eq!(g.group, vec![0, 0, 0, 0, 2, 2], "centroid (105, 0) is 100 m from group 0, 200 m from group 2");
        // No member anywhere yet: each group's nearest sensor leads.
        g.choose_leaders(&pos, &alive, &targets, &[false; 6], &[0, 0, 1, 1, 2, 2]);
        assert_eq!(g.leader, vec![0, -1, 4]);
    }

    #[test]
    fn members_lead_and_sensors_handed_over_by_a_lost_group_do_not() {
        // Group 0's members 0-2 trail target 0 at 60-80 m; sensor 3, handed over from the
        // lost group 1, passes 10 m from target 0 on its way back.
        let pos: Vec<Vec2> = [(-60.0, 0.0), (-70.0, 5.0), (-80.0, 0.0), (-10.0, 0.0)].iter().map(|&(x, y)| vec2(x, y)).collect();
        let alive = vec![true; 4];
        let targets = [vec2(0.0, 0.0), vec2(500.0, 0.0)];
        let mut g = Groups::new(4, 2);
        g.group.copy_from_slice(&[0, 0, 0, 0]);
        g.present.copy_from_slice(&[true, false]);
        let member = [true, true, true, true];
        g.choose_leaders(&pos, &alive, &targets, &member, &[0, 0, 0, 1]);
        assert_eq!(g.leader[0], 0, "the member nearest the target, not the free sensor nearer still");
        // Once linked into group 0 (a member there at the last update) it may lead.
        g.choose_leaders(&pos, &alive, &targets, &member, &[0, 0, 0, 0]);
        assert_eq!(g.leader[0], 3);
        // Only sensor 2 is a member: it leads, though sensors 0, 1 and 3 are nearer.
        g.choose_leaders(&pos, &alive, &targets, &[false, false, true, false], &[0, 0, 0, 0]);
        assert_eq!(g.leader[0], 2, "sensor 2 is the only member");
    }
}
