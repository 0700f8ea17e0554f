//! A lock-free triple buffer: one writer, one reader, the latest value wins.
//!
//! Between the async skills and the arm's real-time loop only the newest goal and the newest
//! progress report matter, and neither side may ever wait for the other: the loop must not block
//! on a lock a tokio task holds across an await, nor allocate. A triple buffer gives exactly
//! that: three slots, one owned by the writer, one by the reader, one in the middle; publishing
//! and picking up are one atomic swap each, wait-free, and a value is dropped (deallocated) only
//! on the writer's side, when its slot is overwritten — so a goal carrying `Vec`s of repellers
//! never frees memory on the real-time thread that reads it.

use std::cell::UnsafeCell;
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, Ordering};

const INDEX: u8 = 0b011;
const FRESH: u8 = 0b100;

struct Shared<T> {
    slots: [UnsafeCell<T>; 3],
    /// Index of the middle slot, with `FRESH` set when it holds a value the reader has not
    /// picked up.
    middle: AtomicU8,
}

// SAFETY: each slot is accessed by exactly one side at a time: the writer's and the reader's
// indices are private to them and always differ from each other and from `middle`; ownership of
// a slot moves only through the atomic swap on `middle` (AcqRel, so the slot's contents written
// before the swap are visible after it).
unsafe impl<T: Send> Sync for Shared<T> {}

/// The writing end.
pub struct TripleWriter<T> {
    shared: Arc<Shared<T>>,
    index: u8,
}

/// The reading end.
pub struct TripleReader<T> {
    shared: Arc<Shared<T>>,
    index: u8,
}

/// A triple buffer whose three slots start as `initial`.
pub fn triple_buffer<T: Clone + Send>(initial: T) -> (TripleWriter<T>, TripleReader<T>) {
    let shared = Arc::new(Shared {
        slots: [
            UnsafeCell::new(initial.clone()),
            UnsafeCell::new(initial.clone()),
            UnsafeCell::new(initial),
        ],
        middle: AtomicU8::new(1),
    });
    (
        TripleWriter {
            shared: shared.clone(),
            index: 0,
        },
        TripleReader { shared, index: 2 },
    )
}

impl<T: Send> TripleWriter<T> {
    /// Publish `value`; the reader sees it at its next `read`. Never blocks. The value it
    /// replaces in the writer's slot is dropped here, on the writer's thread.
    pub fn write(&mut self, value: T) {
        // SAFETY: the writer's slot is owned by the writer alone (see `Shared`).
        unsafe { *self.shared.slots[self.index as usize].get() = value };
        let old = self
            .shared
            .middle
            .swap(self.index | FRESH, Ordering::AcqRel);
        self.index = old & INDEX;
    }
}

impl<T: Send> TripleReader<T> {
    /// The newest published value, and whether it is new since the last `read`. Never blocks,
    /// never allocates.
    pub fn read(&mut self) -> (&T, bool) {
        let fresh = self.shared.middle.load(Ordering::Relaxed) & FRESH != 0;
        if fresh {
            let old = self.shared.middle.swap(self.index, Ordering::AcqRel);
            self.index = old & INDEX;
        }
        // SAFETY: the reader's slot is owned by the reader alone (see `Shared`).
        (
            unsafe { &*self.shared.slots[self.index as usize].get() },
            fresh,
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reader_sees_the_latest_value_once_as_fresh() {
        let (mut w, mut r) = triple_buffer(0u64);
        assert_eq!(r.read(), (&0, false));
        w.write(1);
        w.write(2);
        assert_eq!(r.read(), (&2, true));
        assert_eq!(r.read(), (&2, false));
        w.write(3);
        assert_eq!(r.read(), (&3, true));
    }

    #[test]
    fn values_stay_consistent_across_threads() {
        // Each value is a pair whose halves must match: a torn read would show.
        let (mut w, mut r) = triple_buffer((0u64, 0u64));
        let writer = std::thread::spawn(move || {
            for i in 1..=200_000u64 {
                w.write((i, i.wrapping_mul(7)));
            }
        });
        let mut last = 0;
        loop {
            let (&(a, b), _) = r.read();
            assert_eq!(b, a.wrapping_mul(7));
            assert!(a >= last, "values never go back in time");
            last = a;
            if a == 200_000 {
                break;
            }
            std::hint::spin_loop();
        }
        writer.join().unwrap();
    }
}
