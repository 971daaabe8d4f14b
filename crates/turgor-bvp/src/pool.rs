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
/// Size classes: capacities below `2^CLASSES` entries are pooled.
const CLASSES: usize = 40;
/// Classes above the smallest sufficient one that are searched (a buffer at most 8× too
/// large is taken; larger ones are left for larger requests).
const REACH: usize = 3;
/// Entries kept per thread at most (32 MB): larger meshes allocate afresh rather than pin
/// memory after the solve.
const BUDGET: usize = 4 << 20;

#[derive(Default)]
struct Pool {
    classes: Vec<Vec<Vec<f64>>>,
    held: usize,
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
        for c in need..top {
            if let Some(v) = p.classes[c].pop() {
                p.held -= v.capacity();
                return Some(v);
            }
        }
        None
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
        if p.classes[c].len() < PER_CLASS && p.held + cap <= BUDGET {
            p.held += cap;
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
    fn the_pool_holds_a_bounded_amount() {
        let mut bufs: Vec<Vec<f64>> = (0..100).map(|_| Vec::with_capacity(1 << 16)).collect();
        for b in &mut bufs {
            give(b);
        }
        POOL.with(|p| {
            let p = p.borrow();
            assert!(p.held <= BUDGET);
            assert!(p.classes.iter().all(|c| c.len() <= PER_CLASS));
        });
    }
}
