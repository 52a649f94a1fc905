//! Per-thread scratch space of the read-only passes: visited marks stamped
//! with an epoch and a value buffer indexed by node, both grown to the arena
//! and never cleared, so that a pass over a small sub-DAG of a large arena
//! costs the sub-DAG, not the arena (issue 21: zeroing an arena-sized buffer
//! on every evaluation made small evaluations cost the whole arena).

use std::cell::RefCell;

/// Visited marks: node `i` is marked in the current pass when
/// `stamp[i] == epoch`. Starting a pass is one increment, not a clear.
#[derive(Debug, Default)]
pub(crate) struct Marks {
    stamp: Vec<u32>,
    epoch: u32,
}

impl Marks {
    /// Starts a pass over an arena of `len` nodes: nothing is marked.
    pub(crate) fn begin(&mut self, len: usize) {
        if self.stamp.len() < len {
            self.stamp.resize(len, 0);
        }
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            // After 2^32 passes: clear once so no stale stamp matches.
            self.stamp.fill(0);
            self.epoch = 1;
        }
    }

    /// Marks node `i`; true if it was not marked in this pass.
    #[inline]
    pub(crate) fn insert(&mut self, i: usize) -> bool {
        let s = &mut self.stamp[i];
        if *s == self.epoch {
            false
        } else {
            *s = self.epoch;
            true
        }
    }
}

thread_local! {
    static MARKS: RefCell<Marks> = RefCell::new(Marks::default());
    static VALUES: RefCell<Vec<f64>> = const { RefCell::new(Vec::new()) };
}

/// Runs `f` with this thread's marks begun for an arena of `len` nodes (a
/// fresh set if a caller up the stack holds them).
pub(crate) fn with_marks<R>(len: usize, f: impl FnOnce(&mut Marks) -> R) -> R {
    MARKS.with(|m| match m.try_borrow_mut() {
        Ok(mut marks) => {
            marks.begin(len);
            f(&mut marks)
        }
        Err(_) => {
            let mut marks = Marks::default();
            marks.begin(len);
            f(&mut marks)
        }
    })
}

/// Runs `f` with this thread's value buffer, at least `len` long. Its
/// contents are stale: a pass writes each node's value before reading it.
pub(crate) fn with_values<R>(len: usize, f: impl FnOnce(&mut [f64]) -> R) -> R {
    VALUES.with(|v| match v.try_borrow_mut() {
        Ok(mut values) => {
            if values.len() < len {
                values.resize(len, 0.0);
            }
            f(&mut values[..len])
        }
        Err(_) => f(&mut vec![0.0; len]),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_new_pass_forgets_the_marks_of_the_last() {
        let mut m = Marks::default();
        m.begin(4);
        assert!(m.insert(2));
        assert!(!m.insert(2));
        m.begin(8);
        assert!(m.insert(2));
        assert!(m.insert(7));
        assert!(!m.insert(7));
    }

    #[test]
    fn the_epoch_wraps_without_stale_marks() {
        let mut m = Marks::default();
        m.begin(2);
        m.epoch = u32::MAX;
        assert!(m.insert(1));
        m.begin(2);
        assert_eq!(m.epoch, 1);
        assert!(m.insert(1));
        assert!(m.insert(0));
    }

    #[test]
    fn nested_passes_get_marks_of_their_own() {
        let r = with_marks(3, |outer| {
            assert!(outer.insert(0));
            let inner = with_marks(3, |inner| inner.insert(0));
            (inner, outer.insert(0))
        });
        assert_eq!(r, (true, false));
    }
}
