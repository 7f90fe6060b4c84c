//! `rgb_array` frames of a task, drawn with tiny-skia (anti-aliased paths into a reused
//! pixmap): obstacles, robot trails, targets, virtual nodes, robots coloured by role
//! or group, the leader ringed, broken robots crossed out. The view is fixed per
//! episode (obstacles, start and the target's whole path), so videos do not jitter.

use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

use crate::controller::Role;
use crate::math::{Vec2, vec2};
use crate::render_text::{draw_text, length_label, nice_length};
use crate::task::Task;
use crate::world::Shape;

const BACKGROUND: [u8; 3] = [250, 250, 247];
const OBSTACLE: [u8; 3] = [118, 118, 128];
const TRAIL: [u8; 3] = [160, 185, 225];
const TARGET: [u8; 3] = [214, 39, 40];
const NODE: [u8; 3] = [44, 160, 44];
const ROBOT: [u8; 3] = [31, 96, 196];
const LEADER: [u8; 3] = [255, 140, 0];
const BROKEN: [u8; 3] = [150, 150, 150];
const LABEL: [u8; 3] = [40, 40, 40];
/// Group colours for sensor networks (group 0 keeps the robot colour).
const GROUPS: [[u8; 3]; 6] = [ROBOT, [148, 103, 189], [23, 190, 207], [140, 86, 75], [227, 119, 194], [188, 189, 34]];

pub struct Renderer {
    pub width: u32,
    pub height: u32,
    pixmap: Pixmap,
    view: Option<(u64, Vec2, Vec2)>,
}

fn paint(c: [u8; 3], alpha: u8) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(c[0], c[1], c[2], alpha);
    p.anti_alias = true;
    p
}

impl Renderer {
    pub fn new(width: u32, height: u32) -> Option<Self> {
        Some(Self { width, height, pixmap: Pixmap::new(width, height)?, view: None })
    }

    /// World bounds of the episode: obstacles, start positions and the target paths.
    fn bounds(task: &Task) -> (Vec2, Vec2) {
        let w = &task.sim.world;
        let mut lo = Vec2::repeat(f64::INFINITY);
        let mut hi = Vec2::repeat(f64::NEG_INFINITY);
        let mut add = |p: Vec2| {
            if p.x.is_finite() && p.y.is_finite() {
                lo = lo.inf(&p);
                hi = hi.sup(&p);
            }
        };
        task.trail.of_all(&mut |p| add(p));
        w.pos.iter().for_each(|p| add(*p));
        let horizon = task.step_limit_now() as f64 * w.spec.dt;
        for o in &w.spec.obstacles {
            let (a, b) = o.bounds(w.t);
            add(a);
            add(b);
        }
        for tg in &w.spec.targets {
            for k in 0..=40 {
                add(tg.position(horizon * k as f64 / 40.0));
            }
        }
        if lo.x > hi.x {
            return (vec2(-1.0, -1.0), vec2(1.0, 1.0));
        }
        let pad = ((hi - lo).max() * 0.06).max(10.0);
        (lo - Vec2::repeat(pad), hi + Vec2::repeat(pad))
    }

    /// Draws the task's current state and writes it as H × W × 3 RGB into `out`.
    pub fn render(&mut self, task: &Task, out: &mut [u8]) {
        let key = task.episode_seed;
        let (lo, hi) = match self.view {
            Some((k, lo, hi)) if k == key && task.sim.world.pos.iter().all(|p| p.x >= lo.x && p.y >= lo.y && p.x <= hi.x && p.y <= hi.y) => (lo, hi),
            _ => {
                let (lo, hi) = Self::bounds(task);
                self.view = Some((key, lo, hi));
                (lo, hi)
            }
        };
        let (wf, hf) = (self.width as f64, self.height as f64);
        let s = (wf / (hi.x - lo.x)).min(hf / (hi.y - lo.y));
        let (ox, oy) = ((wf - s * (hi.x - lo.x)) / 2.0, (hf - s * (hi.y - lo.y)) / 2.0);
        // World → pixels, y up.
        let px = |p: Vec2| ((ox + (p.x - lo.x) * s) as f32, (hf - oy - (p.y - lo.y) * s) as f32);
        let pm = &mut self.pixmap;
        pm.fill(Color::from_rgba8(BACKGROUND[0], BACKGROUND[1], BACKGROUND[2], 255));
        let id = Transform::identity();
        let w = &task.sim.world;
        let d = &task.sim.diag;

        for o in &w.spec.obstacles {
            let shift = o.velocity * w.t;
            let mut pb = PathBuilder::new();
            match &o.shape {
                Shape::Circle { center, radius } => {
                    let (x, y) = px(center + shift);
                    pb.push_circle(x, y, (*radius * s) as f32);
                }
                Shape::Rectangle { min, max } => {
                    let ((x0, y0), (x1, y1)) = (px(min + shift), px(max + shift));
                    if let Some(r) = Rect::from_ltrb(x0.min(x1), y0.min(y1), x0.max(x1), y0.max(y1)) {
                        pb.push_rect(r);
                    }
                }
                Shape::Polygon { points } => {
                    for (k, q) in points.iter().enumerate() {
                        let (x, y) = px(q + shift);
                        if k == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
                    }
                    pb.close();
                }
                Shape::Segment { a, b } => {
                    let ((x0, y0), (x1, y1)) = (px(a + shift), px(b + shift));
                    pb.move_to(x0, y0);
                    pb.line_to(x1, y1);
                    if let Some(path) = pb.finish() {
                        pm.stroke_path(&path, &paint(OBSTACLE, 255), &Stroke { width: 3.0, ..Stroke::default() }, id, None);
                    }
                    continue;
                }
            }
            if let Some(path) = pb.finish() {
                pm.fill_path(&path, &paint(OBSTACLE, 255), FillRule::Winding, id, None);
            }
        }

        let thin = Stroke { width: 1.5, ..Stroke::default() };
        for i in 0..w.n_robots() {
            let mut pb = PathBuilder::new();
            for (k, (p, _)) in task.trail.of(i).enumerate() {
                let (x, y) = px(p);
                if k == 0 { pb.move_to(x, y) } else { pb.line_to(x, y) }
            }
            if let Some(path) = pb.finish() {
                pm.stroke_path(&path, &paint(TRAIL, 255), &thin, id, None);
            }
        }

        for q in &d.nodes {
            let (x, y) = px(*q);
            if let Some(path) = PathBuilder::from_circle(x, y, 4.0) {
                pm.stroke_path(&path, &paint(NODE, 230), &thin, id, None);
            }
        }

        for t in w.targets.iter().filter(|t| t.present) {
            let (x, y) = px(t.pos);
            if let Some(path) = PathBuilder::from_circle(x, y, 6.0) {
                pm.fill_path(&path, &paint(TARGET, 255), FillRule::Winding, id, None);
            }
            if let Some(path) = PathBuilder::from_circle(x, y, 10.0) {
                pm.stroke_path(&path, &paint(TARGET, 200), &thin, id, None);
            }
        }

        let r_px = ((w.spec.robot_radius * s) as f32).max(3.5);
        for i in 0..w.n_robots() {
            let (x, y) = px(w.pos[i]);
            if !w.alive[i] {
                let mut pb = PathBuilder::new();
                pb.move_to(x - r_px, y - r_px);
                pb.line_to(x + r_px, y + r_px);
                pb.move_to(x - r_px, y + r_px);
                pb.line_to(x + r_px, y - r_px);
                if let Some(path) = pb.finish() {
                    pm.stroke_path(&path, &paint(BROKEN, 255), &Stroke { width: 2.0, ..Stroke::default() }, id, None);
                }
                continue;
            }
            let leader = d.leader == i as i32 || d.group_leader.contains(&(i as i32)) || d.role[i] == Role::Leader;
            let colour = if leader { LEADER } else { GROUPS[(d.group[i].max(0) as usize) % GROUPS.len()] };
            if let Some(path) = PathBuilder::from_circle(x, y, r_px) {
                pm.fill_path(&path, &paint(colour, 255), FillRule::Winding, id, None);
            }
            if leader && let Some(path) = PathBuilder::from_circle(x, y, r_px + 3.0) {
                pm.stroke_path(&path, &paint([0, 0, 0], 255), &thin, id, None);
            }
        }

        // Labels: the task's name and the simulated time at the top, a scale bar below.
        let ink = paint(LABEL, 255);
        let scale = if self.width >= 400 { 2.0 } else { 1.0 };
        let label = format!("{}  t={:.1}s", task.label(), w.t);
        draw_text(pm, &label, 6.0, 6.0, scale, &ink);
        let bar_m = nice_length(0.25 * wf / s);
        let bar_px = (bar_m * s) as f32;
        let (bx, by) = (6.0, hf as f32 - 8.0 - 6.0 * scale);
        if let Some(r) = Rect::from_xywh(bx, by, bar_px, 2.0 * scale) {
            pm.fill_rect(r, &ink, id, None);
        }
        draw_text(pm, &length_label(bar_m), bx + bar_px + 4.0 * scale, by - 2.0 * scale, scale, &ink);

        // Opaque background: premultiplied RGBA equals straight RGBA, drop alpha.
        for (dst, src) in out.chunks_exact_mut(3).zip(pm.data().chunks_exact(4)) {
            dst.copy_from_slice(&src[..3]);
        }
    }
}
