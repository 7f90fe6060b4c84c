//! Force fields: one small pure function per family, each citing its equations.

pub mod adaptive_link;
pub mod attract_leader;
pub mod attract_target;
pub mod hold_heading;
pub mod link_neighbours;
pub mod pass_gap;
pub mod repel;
pub mod rotate_around_obstacle;
