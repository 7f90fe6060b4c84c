//! Per-thread scratch buffers that a nested call on the same thread never finds in use.
//! A pool thread waiting on a large world's parallel jobs may be handed another world's
//! step meanwhile (rayon runs other work while it waits); that step then gets buffers of
//! its own instead of a `RefCell` borrowed further down the same thread's stack.

use std::cell::Cell;
use std::thread::LocalKey;

/// A thread's buffer, out of its slot while a call uses it.
pub(crate) type Slot<T> = Cell<Option<Box<T>>>;

/// Runs `f` with this thread's `T` from `key`, taken out for the call (a fresh one where
/// a call further down the stack holds it) and put back after.
pub(crate) fn with<T: Default, R>(key: &'static LocalKey<Slot<T>>, f: impl FnOnce(&mut T) -> R) -> R {
    let mut s = key.take().unwrap_or_default();
    let r = f(&mut s);
    key.set(Some(s));
    r
}

#[cfg(test)]
mod tests {
    use std::cell::Cell;

    thread_local! {
        static KEY: super::Slot<Vec<u32>> = const { Cell::new(None) };
    }

    /// A nested call gets a buffer of its own; the outer one is kept as it was.
    #[test]
    fn a_nested_call_gets_its_own_buffer() {
        super::with(&KEY, |outer| {
            outer.push(1);
            super::with(&KEY, |inner| {
                assert!(inner.is_empty());
                inner.push(2);
            });
            assert_eq!(outer, &[1]);
        });
        super::with(&KEY, |s| assert_eq!(s, &[1]));
    }
}
