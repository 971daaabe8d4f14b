//! A per-thread pool of `f64` buffers.
//!
//! A pressure sweep creates a Newton workspace, a Newton matrix and its LU factors for every
//! Newton solve and every linearization; allocating and zero-filling them afresh cost ~10 %
//! of its time. Buffers taken from the pool keep stale values: every user writes each entry
//! before reading it.

use std::cell::RefCell;

/// Buffers kept per thread at most.
const CAPACITY: usize = 24;
/// Entries kept per thread at most (32 MB): larger meshes allocate afresh rather than pin
/// memory after the solve.
const BUDGET: usize = 4 << 20;

thread_local! {
    static POOL: RefCell<Vec<Vec<f64>>> = const { RefCell::new(Vec::new()) };
}

/// Entries held by a pool.
fn held(p: &[Vec<f64>]) -> usize {
    p.iter().map(Vec::capacity).sum()
}

/// The pooled buffer that best fits `len`: the shortest already at least `len` long (no
/// zero-filling needed), else the smallest with the capacity, else a new one.
fn take(len: usize) -> Vec<f64> {
    POOL.with(|p| {
        let mut p = p.borrow_mut();
        let long = (0..p.len())
            .filter(|&i| p[i].len() >= len)
            .min_by_key(|&i| p[i].len());
        let roomy = || {
            (0..p.len())
                .filter(|&i| p[i].capacity() >= len)
                .min_by_key(|&i| p[i].capacity())
        };
        long.or_else(roomy).map(|i| p.swap_remove(i))
    })
    .unwrap_or_else(|| Vec::with_capacity(len))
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
    if v.capacity() > 0 {
        POOL.with(|p| {
            let mut p = p.borrow_mut();
            if p.len() < CAPACITY && held(&p) + v.capacity() <= BUDGET {
                p.push(std::mem::take(v));
            }
        });
    }
}
