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

/// Buffers kept per large size class at most.
const PER_CLASS: usize = 12;
/// Classes below this (buffers under `2^15` entries, 256 kB) are the small ones; they have
/// their own budget, so large buffers never crowd out the small ones every solve needs.
const SMALL_CLASSES: usize = 15;
/// Entries the small classes may hold together (32 MB): a multi-segment problem (a chain of a
/// hundred cells) has hundreds of workspaces and matrices of one size class, and without
/// room for them every Newton solve allocated and zero-filled them afresh (13 % of a chain
/// solve's instructions).
const SMALL_BUDGET: usize = 4 << 20;
/// Entries the larger classes may hold together (32 MB): fine meshes reuse their matrices,
/// and a huge solve does not pin more than this after it.
const LARGE_BUDGET: usize = 4 << 20;
/// Classes above the smallest sufficient one that are searched (a buffer at most 8× too
/// large is taken; larger ones are left for larger requests).
const REACH: usize = 3;
/// Size classes (capacities in `[2^c, 2^{c+1})`).
const CLASSES: usize = 40;

#[derive(Default)]
struct Pool {
    classes: Vec<Vec<Vec<f64>>>,
    /// Entries held in the classes from [`SMALL_CLASSES`] up.
    large: usize,
    /// Entries held in the classes below [`SMALL_CLASSES`].
    small: usize,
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
        let v = (need..top).find_map(|c| p.classes[c].pop())?;
        if floor_log2(v.capacity()) >= SMALL_CLASSES {
            p.large -= v.capacity();
        } else {
            p.small -= v.capacity();
        }
        Some(v)
    })
    // New buffers get a power-of-two capacity, the smallest their class serves again.
    .unwrap_or_else(|| Vec::with_capacity(1 << need))
}

/// Resize `v` to `len` with every entry 0, taking a pooled buffer first if `v` has none:
/// each entry is written once (where [`resize`] then `fill(0.0)` writes the new ones twice).
pub(crate) fn zeroed(v: &mut Vec<f64>, len: usize) {
    if v.capacity() == 0 {
        *v = take(len);
    }
    let stale = v.len().min(len);
    v[..stale].fill(0.0);
    v.resize(len, 0.0);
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
        if c >= SMALL_CLASSES {
            if p.classes[c].len() >= PER_CLASS || p.large + cap > LARGE_BUDGET {
                return;
            }
            p.large += cap;
        } else {
            if p.small + cap > SMALL_BUDGET {
                return;
            }
            p.small += cap;
        }
        p.classes[c].push(std::mem::take(v));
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
            w.fill(2.0);
            give(&mut w);
            zeroed(&mut w, len);
            assert!(
                w.len() == len && w.iter().all(|&x| x == 0.0),
                "len {len}: zeroed"
            );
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
        // ... leave room for the small ones, and the pool stays within its budget.
        let mut small = empty(1000);
        let ptr = small.as_ptr();
        give(&mut small);
        let again = empty(1000);
        assert_eq!(again.as_ptr(), ptr);
        POOL.with(|p| {
            let p = p.borrow();
            let large: usize = p.classes[SMALL_CLASSES..]
                .iter()
                .flatten()
                .map(Vec::capacity)
                .sum();
            assert_eq!(large, p.large);
            assert!(large <= LARGE_BUDGET);
            assert!(p.classes[SMALL_CLASSES..]
                .iter()
                .all(|c| c.len() <= PER_CLASS));
            let small: usize = p.classes[..SMALL_CLASSES]
                .iter()
                .flatten()
                .map(Vec::capacity)
                .sum();
            assert_eq!(small, p.small);
            assert!(small <= SMALL_BUDGET);
        });
        let mut huge = Vec::with_capacity(LARGE_BUDGET + 1);
        give(&mut huge);
        assert_eq!(
            huge.capacity(),
            LARGE_BUDGET + 1,
            "a buffer over the budget is not kept"
        );
    }
}
