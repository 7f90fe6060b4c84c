//! Gains: flat structs of named `f64`s whose `Default` is the dissertation's table.
//! `gains!` generates the struct, its defaults, the source symbol and meaning of every
//! field (for the docs' gains tables and the `gains` action mode) and indexed access.

use crate::error::{CoreError, Result};

/// Each robot's effective gains, indexed by robot: one row that every robot shares (the
/// scenario's gains, or them scaled by one set of multipliers) or one row per robot.
/// Sharing a row keeps a batch task's state small: a step reads it for every robot.
#[derive(Clone, Copy, Debug)]
pub struct RobotGains<'a, G> {
    rows: &'a [G],
}

impl<'a, G> RobotGains<'a, G> {
    /// `rows`: one row for all robots, or one per robot.
    pub fn new(rows: &'a [G]) -> Self {
        debug_assert!(!rows.is_empty());
        Self { rows }
    }
}

impl<G> std::ops::Index<usize> for RobotGains<'_, G> {
    type Output = G;

    #[inline]
    fn index(&self, robot: usize) -> &G {
        if self.rows.len() == 1 { &self.rows[0] } else { &self.rows[robot] }
    }
}

/// Whether a field is a gain (scaled in the `gains` action mode) or a geometric
/// parameter such as a radius (kept fixed there).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum GainKind {
    Gain,
    Param,
}

pub trait GainSet: Clone + Copy + Default + std::fmt::Debug + Send + Sync + 'static {
    /// snake_case names as written in `[gains]`.
    const NAMES: &'static [&'static str];
    /// The dissertation's symbols, e.g. `k_rp^t`.
    const SYMBOLS: &'static [&'static str];
    const DOCS: &'static [&'static str];
    const KINDS: &'static [GainKind];

    fn get(&self, i: usize) -> f64;
    fn set(&mut self, i: usize, v: f64);

    fn index_of(name: &str) -> Option<usize> {
        Self::NAMES.iter().position(|n| *n == name)
    }

    /// Defaults overridden by a `[gains]` table; unknown names and non-numbers are
    /// errors naming the key and listing the allowed names.
    fn from_table(table: &toml::Table, controller: &str) -> Result<Self> {
        let mut g = Self::default();
        for (k, v) in table {
            let Some(i) = Self::index_of(k) else {
                return Err(CoreError::config(
                    format!("gains.{k}"),
                    format!("unknown gain for controller \"{controller}\"; allowed: {}", Self::NAMES.join(", ")),
                ));
            };
            let x = match v {
                toml::Value::Float(f) => *f,
                toml::Value::Integer(n) => *n as f64,
                other => {
                    return Err(CoreError::bad_value(format!("gains.{k}"), other, "must be a number"));
                }
            };
            if !x.is_finite() {
                return Err(CoreError::bad_value(format!("gains.{k}"), x, "must be a finite number"));
            }
            if x < 0.0 {
                return Err(CoreError::bad_value(format!("gains.{k}"), x, "must be >= 0"));
            }
            g.set(i, x);
        }
        Ok(g)
    }

    /// Indices of the fields of kind `Gain` (the ones the `gains` action mode scales).
    fn tunable() -> Vec<usize> {
        (0..Self::NAMES.len()).filter(|&i| Self::KINDS[i] == GainKind::Gain).collect()
    }
}

/// Declares a gains struct: `name: default, "symbol", Gain|Param, "meaning";`.
#[macro_export]
macro_rules! gains {
    ($(#[$meta:meta])* $vis:vis struct $name:ident {
        $( $field:ident : $default:expr, $symbol:literal, $kind:ident, $doc:literal; )*
    }) => {
        $(#[$meta])*
        #[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
        $vis struct $name { $( #[doc = $doc] pub $field: f64, )* }

        impl Default for $name {
            fn default() -> Self { Self { $( $field: $default, )* } }
        }

        impl $crate::controller::gains::GainSet for $name {
            const NAMES: &'static [&'static str] = &[$(stringify!($field)),*];
            const SYMBOLS: &'static [&'static str] = &[$($symbol),*];
            const DOCS: &'static [&'static str] = &[$($doc),*];
            const KINDS: &'static [$crate::controller::gains::GainKind] =
                &[$($crate::controller::gains::GainKind::$kind),*];

            fn get(&self, i: usize) -> f64 {
                let v: &[f64] = &[$(self.$field),*];
                v[i]
            }

            #[allow(unused_mut, unused_variables)]
            fn set(&mut self, i: usize, v: f64) {
                let mut k = 0usize;
                $( if k == i { self.$field = v; return; } k += 1; )*
                let _ = k;
                panic!("gain index {i} out of range");
            }
        }
    };
}

#[cfg(test)]
mod tests {
    use super::*;

    gains! {
        struct Demo {
            k_a: 3.0, "k_a", Gain, "a gain";
            r_b: 20.0, "r_b", Param, "a radius";
        }
    }

    #[test]
    fn defaults_and_override() {
        let mut t = toml::Table::new();
        t.insert("k_a".into(), toml::Value::Integer(4));
        let g = Demo::from_table(&t, "demo").unwrap();
        assert_eq!(g.k_a, 4.0);
        assert_eq!(g.r_b, 20.0);
        assert_eq!(Demo::tunable(), vec![0]);
    }

    #[test]
    fn unknown_gain_lists_allowed() {
        let mut t = toml::Table::new();
        t.insert("k_z".into(), toml::Value::Float(1.0));
        let e = Demo::from_table(&t, "demo").unwrap_err().to_string();
        assert_eq!(e, "gains.k_z: unknown gain for controller \"demo\"; allowed: k_a, r_b");
    }

    #[test]
    fn non_number_rejected() {
        let mut t = toml::Table::new();
        t.insert("k_a".into(), toml::Value::String("x".into()));
        assert!(Demo::from_table(&t, "demo").unwrap_err().to_string().contains("must be a number"));
    }
}
