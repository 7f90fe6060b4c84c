//! Formation logic: virtual-node shapes, node assignment, leader selection (ch. 3),
//! energy levels, membership and splitting (ch. 5).

pub mod assign;
pub mod leader;
pub mod node_index;
pub mod nodes;
pub mod ray_index;

pub mod energy;
pub mod groups;
pub mod split;
