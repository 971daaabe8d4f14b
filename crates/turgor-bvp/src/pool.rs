//! A per-thread pool of `f64` buffers.
//!
//! A pressure sweep creates a Newton workspace, a Newton matrix and its LU factors for every
//! Newton solve and every linearization; allocating and zero-filling them afresh cost ~10 %
//! of its time. Buffers taken from the pool keep stale values: every user writes each entry
//! before reading it.
//!
//! Buffers are kept in size classes (capacity in `[2^c, 2^{c+1})`), so taking one is a pop
//! from the first non-empty class that is large enough, not a search of the whole pool.

use std::cell::RefCell;

/// Buffers kept per size class at most.
const PER_CLASS: usize = 12;
/// Entries a size class may hold (`2^18`, 2 MB): 12 buffers of the small classes, fewer of the
/// large ones, none from `2^19` entries up (large meshes allocate afresh rather than pin
/// memory after the solve). Each class has its own limit, so large buffers never crowd out
/// the small ones every solve needs; a thread holds at most ~20 MB.
const CLASS_BUDGET: usize = 1 << 18;
/// Classes above the smallest sufficient one that are searched (a buffer at most 8× too
/// large is taken; larger ones are left for larger requests).
const REACH: usize = 3;
/// Size classes (capacities in `[2^c, 2^{c+1})`) that can hold a buffer.
const CLASSES: usize = 19;

/// How many buffers class `c` keeps.
fn class_limit(c: usize) -> usize {
    (CLASS_BUDGET >> c).min(PER_CLASS)
}

#[derive(Default)]
struct Pool {
    classes: Vec<Vec<Vec<f64>>>,
}

thread_local! {
    static POOL: RefCell<Pool> = RefCell::new(Pool::default());
}

/// `⌊log₂ c⌋` for `c ≥ 1`.
fn floor_log2(c: usize) -> usize {
    (usize::BITS - 1 - c.leading_zeros()) as usize
}

/// A pooled buffer with capacity at least `len`, else a new one.
fn take(len: usize) -> Vec<f64> {
    if len == 0 {
        return Vec::new();
    }
    // Every buffer of class c has capacity ≥ 2^c: classes from ⌈log₂ len⌉ up suffice.
    let need = floor_log2(len) + usize::from(!len.is_power_of_two());
    POOL.with(|p| {
        let mut p = p.borrow_mut();
        let top = (need + REACH).min(p.classes.len());
        (need..top).find_map(|c| p.classes[c].pop())
    })
    // New buffers get a power-of-two capacity, the smallest their class serves again.
    .unwrap_or_else(|| Vec::with_capacity(1 << need))
}

/// Resize `v` to `len`, taking a pooled buffer first if `v` has none. Entries kept from an
/// earlier use are stale (only entries beyond the buffer's previous length are zeroed).
pub(crate) fn resize(v: &mut Vec<f64>, len: usize) {
    if v.capacity() == 0 {
        *v = take(len);
    }
    v.resize(len, 0.0);
}

/// An empty pooled buffer with room for `capacity` entries.
pub(crate) fn empty(capacity: usize) -> Vec<f64> {
    let mut v = take(capacity);
    v.clear();
    v.reserve(capacity);
    v
}

/// Give a buffer back to the pool.
pub(crate) fn give(v: &mut Vec<f64>) {
    let cap = v.capacity();
    if cap == 0 {
        return;
    }
    let c = floor_log2(cap);
    if c >= CLASSES {
        return;
    }
    POOL.with(|p| {
        let mut p = p.borrow_mut();
        if p.classes.is_empty() {
            p.classes.resize_with(CLASSES, Vec::new);
        }
        if p.classes[c].len() < class_limit(c) {
            p.classes[c].push(std::mem::take(v));
        }
    });
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn taken_buffers_are_large_enough_and_come_back() {
        for len in [1, 2, 3, 7, 8, 9, 1000, 1024, 1025] {
            let mut v = empty(len);
            assert!(v.capacity() >= len && v.is_empty());
            v.resize(len, 1.0);
            let ptr = v.as_ptr();
            give(&mut v);
            assert_eq!(v.capacity(), 0);
            let mut w = Vec::new();
            resize(&mut w, len);
            assert_eq!(w.len(), len);
            assert_eq!(w.as_ptr(), ptr, "len {len}: the pooled buffer is reused");
            give(&mut w);
        }
    }

    #[test]
    fn large_buffers_do_not_crowd_out_small_ones() {
        // Many large buffers given back (as after a stiff, fine-mesh solve) ...
        let mut big: Vec<Vec<f64>> = (0..100).map(|_| Vec::with_capacity(1 << 17)).collect();
        for b in &mut big {
            give(b);
        }
        // ... leave room for the small ones, and every class stays within its limit.
        let mut small = empty(1000);
        let ptr = small.as_ptr();
        give(&mut small);
        assert_eq!(empty(1000).as_ptr(), ptr);
        POOL.with(|p| {
            let p = p.borrow();
            let held: usize = p.classes.iter().flatten().map(Vec::capacity).sum();
            assert!(held <= 20 << 20, "{held} entries");
            for (c, class) in p.classes.iter().enumerate() {
                assert!(class.len() <= class_limit(c));
            }
        });
        let mut huge = Vec::with_capacity(1 << 20);
        give(&mut huge);
        assert_eq!(
            huge.capacity(),
            1 << 20,
            "buffers of 8 MB and more are not kept"
        );
    }
}
