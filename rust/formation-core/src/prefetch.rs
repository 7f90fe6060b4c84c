//! Software prefetch for batch steps: while one task steps, the next task's state (a
//! few KB in some fifty heap blocks, scattered, which the hardware prefetcher does not
//! follow) is pulled into the cache. A hint only: it never faults and changes no result.

/// Prefetches every cache line of the `len` bytes from `p` into all cache levels.
#[inline(always)]
fn bytes(p: *const u8, len: usize) {
    #[cfg(target_arch = "x86_64")]
    {
        const LINE: usize = 64;
        // From the line holding the first byte.
        let (mut at, end) = ((p as usize) & !(LINE - 1), p as usize + len);
        while at < end {
            // SAFETY: a prefetch reads nothing into the program and cannot fault on any address.
            unsafe { std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(at as *const i8) }
            at += LINE;
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (p, len);
}

/// A value's own bytes (not what it points to).
#[inline(always)]
pub(crate) fn value<T>(x: &T) {
    bytes((x as *const T).cast(), std::mem::size_of::<T>());
}

/// A slice's elements.
#[inline(always)]
pub(crate) fn slice<T>(s: &[T]) {
    bytes(s.as_ptr().cast(), std::mem::size_of_val(s));
}

/// Prefetches the elements of each slice (or `Vec`) given.
macro_rules! slices {
    ($($s:expr),+ $(,)?) => {
        $($crate::prefetch::slice(&$s);)+
    };
}
pub(crate) use slices;
