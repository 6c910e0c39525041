//! Deterministic parallel scatter: particles → grid entities (nodes or cells).
//!
//! Particles are split into chunks of [`CHUNK`] consecutive particles (a constant: the
//! partition never depends on the number of threads). Each chunk first finds the range
//! `lo..hi` of entity indices it touches, then scatters into a private, zeroed window
//! of that range, sequentially in particle order. The windows are then summed entity
//! by entity, in chunk order. Every sum is therefore evaluated in one fixed order,
//! whatever thread ran which chunk, and the result is bit-identical for 1 or N
//! threads. With particles sorted by cell a chunk's window is a few grid rows, so the
//! windows cost about as much memory traffic as the grid fields themselves.

use rayon::prelude::*;

/// Particles per chunk of every parallel transfer (fixed, for determinism).
pub const CHUNK: usize = 4096;

/// Entities per block of the window reduction.
pub(crate) const BLOCK: usize = 512;

/// The range of particles of chunk `c` out of `n`.
#[inline]
pub(crate) fn chunk_range(c: usize, n: usize) -> std::ops::Range<usize> {
    c * CHUNK..((c + 1) * CHUNK).min(n)
}

/// Per-chunk windows of `W` values per grid entity.
#[derive(Debug, Clone, Default)]
pub(crate) struct Scatter<const W: usize> {
    lo: Vec<usize>,
    span: Vec<usize>,
    window: usize,
    /// All chunks share one window, filled sequentially (see `prepare`).
    single: bool,
    pool: Vec<[f64; W]>,
}

impl<const W: usize> Scatter<W> {
    /// Sets up `n_chunks` windows; `bounds(c)` gives chunk `c`'s entity range `lo..hi`
    /// and a count to tally; returns the sum of the counts (integer: exact in any
    /// order). Grows the pool only if the largest window exceeds every earlier one.
    ///
    /// If the windows would need more than `4 n_entities + 65536` slots (particles far
    /// out of cell order, e.g. a caller's random layout before the first sort), all
    /// chunks share one window over their common range instead and are scattered
    /// sequentially in chunk order ([`Scatter::is_single`]): deterministic too (the
    /// choice depends only on the particles), just not parallel, and bounded in memory.
    pub fn prepare(
        &mut self,
        n_chunks: usize,
        n_entities: usize,
        bounds: impl Fn(usize) -> (usize, usize, usize) + Sync,
    ) -> usize {
        self.lo.resize(n_chunks, 0);
        self.span.resize(n_chunks, 0);
        let tally = self
            .lo
            .par_iter_mut()
            .zip(self.span.par_iter_mut())
            .enumerate()
            .map(|(c, (lo, span))| {
                let (a, b, count) = bounds(c);
                *lo = a;
                *span = b.saturating_sub(a);
                count
            })
            .sum();
        self.window = self.span.iter().copied().max().unwrap_or(0).max(1);
        self.single = n_chunks > 1 && n_chunks * self.window > 4 * n_entities + 65536;
        if self.single {
            let lo = self.lo.iter().copied().min().unwrap_or(0);
            let hi = (0..n_chunks)
                .map(|c| self.lo[c] + self.span[c])
                .max()
                .unwrap_or(0);
            self.lo.truncate(1);
            self.span.truncate(1);
            self.lo[0] = lo;
            self.span[0] = hi - lo;
            self.window = (hi - lo).max(1);
        }
        let need = self.lo.len() * self.window;
        if self.pool.len() < need {
            self.pool.resize(need, [0.0; W]);
        }
        tally
    }

    /// Whether `prepare` chose the single shared window.
    pub fn is_single(&self) -> bool {
        self.single
    }

    /// In single mode: the one zeroed window and the entity index of its first slot.
    pub fn single_window(&mut self) -> (usize, &mut [[f64; W]]) {
        debug_assert!(self.single);
        let win = &mut self.pool[..self.span[0]];
        win.fill([0.0; W]);
        (self.lo[0], win)
    }

    /// Runs `deposit(chunk, lo, window)` for every chunk: in parallel on private
    /// windows, or in chunk order on the shared one in single mode.
    pub fn run(&mut self, n_chunks: usize, deposit: impl Fn(usize, usize, &mut [[f64; W]]) + Sync) {
        if self.single {
            let (lo, win) = self.single_window();
            for c in 0..n_chunks {
                deposit(c, lo, win);
            }
        } else {
            self.windows()
                .enumerate()
                .for_each(|(c, (lo, win))| deposit(c, lo, win));
        }
    }

    /// The zeroed window of every chunk, with the entity index of its first slot
    /// (not in single mode).
    pub fn windows(&mut self) -> impl IndexedParallelIterator<Item = (usize, &mut [[f64; W]])> {
        let n = self.lo.len();
        let w = self.window;
        self.pool[..n * w]
            .par_chunks_mut(w)
            .zip(self.lo.par_iter().zip(self.span.par_iter()))
            .map(|(win, (&lo, &span))| {
                let win = &mut win[..span];
                win.fill([0.0; W]);
                (lo, win)
            })
    }

    /// The sums over chunks, in chunk order, for entities `start .. start + acc.len()`.
    pub fn gather_block(&self, start: usize, acc: &mut [[f64; W]]) {
        acc.fill([0.0; W]);
        let end = start + acc.len();
        for c in 0..self.lo.len() {
            let lo = self.lo[c];
            let hi = lo + self.span[c];
            let a = lo.max(start);
            let b = hi.min(end);
            if a >= b {
                continue;
            }
            let off = c * self.window;
            let src = &self.pool[off + a - lo..off + b - lo];
            let dst = &mut acc[a - start..b - start];
            for (d, s) in dst.iter_mut().zip(src) {
                for k in 0..W {
                    d[k] += s[k];
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_sum_in_chunk_order() {
        let mut s = Scatter::<1>::default();
        // Three chunks over 10 entities, overlapping.
        let ranges = [(0usize, 4usize), (3, 8), (7, 10)];
        s.prepare(3, 10, |c| (ranges[c].0, ranges[c].1, 0));
        assert!(!s.is_single());
        s.windows().enumerate().for_each(|(c, (lo, win))| {
            assert_eq!(lo, ranges[c].0);
            for (k, v) in win.iter_mut().enumerate() {
                v[0] = (c * 100 + lo + k) as f64;
            }
        });
        let mut acc = [[0.0; 1]; 10];
        s.gather_block(0, &mut acc);
        let expect = [
            0.0,
            1.0,
            2.0,
            3.0 + 103.0,
            104.0,
            105.0,
            106.0,
            107.0 + 207.0,
            208.0,
            209.0,
        ];
        for k in 0..10 {
            assert_eq!(acc[k][0], expect[k]);
        }
        let mut part = [[0.0; 1]; 3];
        s.gather_block(6, &mut part);
        assert_eq!(part.map(|v| v[0]), [106.0, 314.0, 208.0]);
    }

    #[test]
    fn far_apart_chunks_share_one_window() {
        let mut s = Scatter::<1>::default();
        // Every chunk spans the whole 100 000-entity range: 20 windows would not fit the
        // budget, so one shared window is used, filled in chunk order.
        let n = 100_000;
        s.prepare(20, n, |c| (c, n - c, 0));
        assert!(s.is_single());
        s.run(20, |c, lo, win| {
            win[c - lo][0] += c as f64;
            win[n - 1 - c - lo][0] += 1.0;
        });
        let mut acc = vec![[0.0; 1]; n];
        s.gather_block(0, &mut acc);
        for c in 0..20 {
            assert_eq!(acc[c][0], c as f64);
            assert_eq!(acc[n - 1 - c][0], 1.0);
        }
        assert_eq!(acc.iter().map(|v| v[0]).sum::<f64>(), 190.0 + 20.0);
    }
}
