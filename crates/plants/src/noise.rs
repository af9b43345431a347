//! The sensor-noise normals of [`super::PerturbedPlant`], drawn once per process and read by
//! every episode that needs them.
//!
//! Episode `e` of a robustness profile draws its noise from `Stream::Perturbed(e)` of the
//! profile seed, the same draws at every σ (common random numbers). So every test of the noise
//! axis, every checkpoint `compare` profiles and every controller of the leaderboard redrew the
//! same normals: Box–Muller's `ln`, `cos` and `sqrt` and two ChaCha words per normal were a
//! sixth of `compare`. Here each stream's normals are drawn once, in order, into blocks that
//! every later reader shares; a reader gets exactly the numbers it would have drawn, so no
//! figure changes (tested against direct draws).
//!
//! A stream is identified by its seed, its episode and the word position its normals start at
//! (a push draws its time and sign first, which moves that position). The table is a memo of a
//! pure function of that identity, not a source of randomness: which thread fills a block, and
//! when, cannot change a number in it.

use polebench_core::rng::standard_normal;
use rand_chacha::ChaCha8Rng;
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};

/// Normals per block: 64 steps of four observed components.
const BLOCK: usize = 256;

/// Streams remembered at most (a profile's noise axis uses 200; each stream holds at most
/// `max_steps · 4` normals, 16 KB for a 500-step episode). Past this the memo starts afresh; a
/// reader already holding a stream keeps it.
const MAX_STREAMS: usize = 1024;

/// `(seed, episode, word position of the first normal)`.
type Key = (u64, u32, u128);

/// One stream's normals drawn so far, and the generator positioned after them.
#[derive(Debug)]
struct Drawn {
    rng: ChaCha8Rng,
    blocks: Vec<Arc<[f64]>>,
}

impl Drawn {
    /// Block `i`, drawing the blocks up to it that nobody has needed yet.
    fn block(&mut self, i: usize) -> Arc<[f64]> {
        while self.blocks.len() <= i {
            let b: Arc<[f64]> = (0..BLOCK).map(|_| standard_normal(&mut self.rng)).collect();
            self.blocks.push(b);
        }
        Arc::clone(&self.blocks[i])
    }
}

type Shared = Arc<Mutex<Drawn>>;

/// Every stream drawn in this process.
fn memo() -> &'static Mutex<HashMap<Key, Shared>> {
    static MEMO: OnceLock<Mutex<HashMap<Key, Shared>>> = OnceLock::new();
    MEMO.get_or_init(Mutex::default)
}

/// A poisoned lock only means another thread panicked while holding it; the data is whole
/// (blocks are pushed complete), so reading on is safe.
fn lock<T>(m: &Mutex<T>) -> std::sync::MutexGuard<'_, T> {
    m.lock().unwrap_or_else(|e| e.into_inner())
}

/// One reader of a stream of standard normals: the numbers `standard_normal(&mut rng)` would
/// return, one after another, for the generator `rng` it was made from.
#[derive(Clone, Debug)]
pub struct Normals {
    stream: Shared,
    block: Arc<[f64]>,
    /// Index of `block` in the stream and of the next number in it.
    at_block: usize,
    at: usize,
}

impl Normals {
    /// The normals `rng` (stream `Perturbed(episode)` of `seed`, at its current position) would
    /// draw.
    pub fn of(seed: u64, episode: u32, rng: &ChaCha8Rng) -> Self {
        let key = (seed, episode, rng.get_word_pos());
        let stream = {
            let mut memo = lock(memo());
            if memo.len() >= MAX_STREAMS && !memo.contains_key(&key) {
                memo.clear();
            }
            let s = memo
                .entry(key)
                .or_insert_with(|| Arc::new(Mutex::new(Drawn { rng: rng.clone(), blocks: Vec::new() })));
            Arc::clone(s)
        };
        let block = lock(&stream).block(0);
        Normals { stream, block, at_block: 0, at: 0 }
    }

    /// The next normal.
    #[inline]
    pub fn draw(&mut self) -> f64 {
        if self.at == BLOCK {
            self.at_block += 1;
            self.block = lock(&self.stream).block(self.at_block);
            self.at = 0;
        }
        let z = self.block[self.at];
        self.at += 1;
        z
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use polebench_core::rng::{stream, Stream};
    use rand::Rng;

    /// Direct draws, as `PerturbedPlant` made them before the table.
    fn direct(seed: u64, episode: u32, skip: u32, n: usize) -> Vec<f64> {
        let mut r = stream(seed, Stream::Perturbed(episode));
        for _ in 0..skip {
            let _: u32 = r.random();
        }
        (0..n).map(|_| standard_normal(&mut r)).collect()
    }

    /// Readers of the same streams, interleaved and on several threads, each starting where its
    /// generator stands: every number bit-identical to drawing it directly, across block ends.
    #[test]
    fn normals_are_the_direct_draws() {
        let n = 3 * BLOCK + 17;
        let cases: Vec<(u64, u32, u32)> =
            vec![(0, 0, 0), (0, 1, 0), (7, 3, 0), (7, 3, 1), (7, 3, 5), (u64::MAX, 199, 2)];
        std::thread::scope(|scope| {
            for _ in 0..3 {
                scope.spawn(|| {
                    for &(seed, e, skip) in &cases {
                        let want = direct(seed, e, skip, n);
                        let mut r = stream(seed, Stream::Perturbed(e));
                        for _ in 0..skip {
                            let _: u32 = r.random();
                        }
                        // Two readers of one stream, the second starting late and cloned midway.
                        let mut a = Normals::of(seed, e, &r);
                        let mut b = Normals::of(seed, e, &r);
                        let got_a: Vec<f64> = (0..n).map(|_| a.draw()).collect();
                        let mut got_b: Vec<f64> = (0..n / 2).map(|_| b.draw()).collect();
                        let mut c = b.clone();
                        got_b.extend((n / 2..n).map(|_| c.draw()));
                        for (i, w) in want.iter().enumerate() {
                            assert_eq!(w.to_bits(), got_a[i].to_bits(), "{seed} {e} {skip} #{i}");
                            assert_eq!(w.to_bits(), got_b[i].to_bits(), "{seed} {e} {skip} #{i}");
                        }
                    }
                });
            }
        });
    }
}
