//! Wait-free single-producer tap from the step thread to the PAO monitor (issue 8).
//!
//! The step thread `push`es one sample per step: cockpit accelerations in, inceptor
//! deflections out, and the dither the node added (the instrument of the online estimate,
//! see `pao_monitor`). The producer never waits, never allocates and never fails: each slot
//! is a seqlock (odd sequence while it is written), so a reader that falls more than the
//! capacity behind loses the oldest samples and counts them, and a slot overwritten while
//! being read is detected and skipped. All storage is allocated by [`tap`].
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

/// Values per sample: 6 accelerations, 3 deflections, 3 dither values, the input stamp.
pub const WIDTH: usize = 13;

/// One step as the monitor sees it.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TapSample {
    /// accel_x/y/z [m/s^2], ang_accel_x/y/z [rad/s^2] (REP 103), the model input.
    pub accel: [f64; 6],
    /// collective, cyclic_longitudinal, cyclic_lateral [rad], the published output.
    pub deflection: [f64; 3],
    /// The part of `deflection` that is the node's probing dither [rad] (0 when off).
    pub dither: [f64; 3],
    /// Stamp of the input sample the step used, ns (lockstep: simulation time).
    pub stamp_ns: i64,
}

impl TapSample {
    fn to_bits(self) -> [u64; WIDTH] {
        let mut v = [0u64; WIDTH];
        for (i, x) in self
            .accel
            .iter()
            .chain(&self.deflection)
            .chain(&self.dither)
            .enumerate()
        {
            v[i] = x.to_bits();
        }
        v[12] = self.stamp_ns as u64;
        v
    }
    fn from_bits(v: &[u64; WIDTH]) -> Self {
        let f = |i: usize| f64::from_bits(v[i]);
        TapSample {
            accel: std::array::from_fn(f),
            deflection: std::array::from_fn(|i| f(6 + i)),
            dither: std::array::from_fn(|i| f(9 + i)),
            stamp_ns: v[12] as i64,
        }
    }
}

struct Slot {
    seq: AtomicU64,
    data: [AtomicU64; WIDTH],
}

struct Shared {
    slots: Box<[Slot]>,
    /// Number of samples pushed so far.
    head: AtomicU64,
}

/// The step thread's end.
pub struct TapWriter {
    shared: Arc<Shared>,
}

/// The monitor's end.
pub struct TapReader {
    shared: Arc<Shared>,
    next: u64,
    lost: u64,
}

/// A tap holding the last `capacity` samples (>= 2).
pub fn tap(capacity: usize) -> (TapWriter, TapReader) {
    let capacity = capacity.max(2);
    let slots: Box<[Slot]> = (0..capacity)
        .map(|_| Slot {
            seq: AtomicU64::new(0),
            data: std::array::from_fn(|_| AtomicU64::new(0)),
        })
        .collect();
    let shared = Arc::new(Shared {
        slots,
        head: AtomicU64::new(0),
    });
    (
        TapWriter {
            shared: shared.clone(),
        },
        TapReader {
            shared,
            next: 0,
            lost: 0,
        },
    )
}

impl TapWriter {
    /// Records one sample. Wait-free and allocation-free.
    pub fn push(&self, s: &TapSample) {
        let n = self.shared.head.load(Ordering::Relaxed);
        let slot = &self.shared.slots[(n % self.shared.slots.len() as u64) as usize];
        // Sample n owns sequence values 2n+1 (being written) and 2n+2 (complete).
        slot.seq.store(2 * n + 1, Ordering::Relaxed);
        std::sync::atomic::fence(Ordering::Release);
        for (d, v) in slot.data.iter().zip(s.to_bits()) {
            d.store(v, Ordering::Relaxed);
        }
        slot.seq.store(2 * n + 2, Ordering::Release);
        self.shared.head.store(n + 1, Ordering::Release);
    }
}

impl TapReader {
    /// Appends every complete sample not read yet, oldest first, to `out`.
    pub fn drain(&mut self, out: &mut Vec<TapSample>) {
        let head = self.shared.head.load(Ordering::Acquire);
        let cap = self.shared.slots.len() as u64;
        if head > self.next + cap {
            self.lost += head - cap - self.next;
            self.next = head - cap;
        }
        while self.next < head {
            let n = self.next;
            let slot = &self.shared.slots[(n % cap) as usize];
            let s1 = slot.seq.load(Ordering::Acquire);
            let mut bits = [0u64; WIDTH];
            for (b, d) in bits.iter_mut().zip(&slot.data) {
                *b = d.load(Ordering::Relaxed);
            }
            std::sync::atomic::fence(Ordering::Acquire);
            let s2 = slot.seq.load(Ordering::Relaxed);
            if s1 == 2 * n + 2 && s2 == s1 {
                out.push(TapSample::from_bits(&bits));
            } else {
                // Overwritten by a newer sample while we read: lost.
                self.lost += 1;
            }
            self.next += 1;
        }
    }

    /// Samples lost because the reader fell behind.
    pub fn lost(&self) -> u64 {
        self.lost
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(k: u64) -> TapSample {
        let x = k as f64;
        TapSample {
            accel: [x, x + 0.5, -x, 2.0 * x, 0.0, 1.0],
            deflection: [x * 1e-3, -x * 1e-3, 0.25],
            dither: [x, 0.0, -x],
            stamp_ns: -(k as i64),
        }
    }

    #[test]
    fn round_trips_in_order() {
        let (w, mut r) = tap(8);
        let mut out = Vec::new();
        for k in 0..5 {
            w.push(&sample(k));
        }
        r.drain(&mut out);
        assert_eq!(out, (0..5).map(sample).collect::<Vec<_>>());
        assert_eq!(r.lost(), 0);
    }

    #[test]
    fn a_lagging_reader_loses_the_oldest_and_counts_them() {
        let (w, mut r) = tap(4);
        for k in 0..10 {
            w.push(&sample(k));
        }
        let mut out = Vec::new();
        r.drain(&mut out);
        assert_eq!(out, (6..10).map(sample).collect::<Vec<_>>());
        assert_eq!(r.lost(), 6);
    }

    #[test]
    fn concurrent_reader_sees_only_whole_samples_in_order() {
        let (w, mut r) = tap(64);
        let n = 200_000u64;
        let h = std::thread::spawn(move || {
            for k in 0..n {
                w.push(&sample(k));
            }
        });
        let mut out = Vec::new();
        let mut last: Option<f64> = None;
        let mut seen = 0u64;
        loop {
            // Checked before draining: once the writer is done, this drain gets the rest.
            let done = h.is_finished();
            out.clear();
            r.drain(&mut out);
            for s in &out {
                let k = s.accel[0];
                // Whole: every field consistent with the same k.
                assert_eq!(*s, sample(k as u64));
                if let Some(l) = last {
                    assert!(k > l, "out of order: {k} after {l}");
                }
                last = Some(k);
                seen += 1;
            }
            if done && out.is_empty() {
                break;
            }
        }
        h.join().unwrap();
        assert_eq!(seen + r.lost(), n, "every sample read or counted lost");
    }
}
