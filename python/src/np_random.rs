//! numpy's default generator, re-created so that resets stepped in Rust draw exactly what
//! gymnasium draws: `gymnasium.utils.seeding.np_random(seed)` is
//! `np.random.Generator(np.random.PCG64(np.random.SeedSequence(seed)))`, and CartPole-v1's reset is
//! `np_random.uniform(-0.05, 0.05, size=(4,))`. Three pieces: numpy's `SeedSequence` hash (the
//! seed's 32-bit words mixed into a 4-word pool, then expanded into PCG64's 128-bit state and
//! increment), the PCG64 bit generator itself (`rand_pcg`'s `Lcg128Xsl64` is the same XSL-RR
//! 128/64 generator), and `random_uniform` (`low + (high − low)·(u64 >> 11)·2⁻⁵³`). The pytest
//! suite checks each against numpy.

use polebench::cartpole::batch::Starts;
use polebench::cartpole::State;
use rand_core::RngCore;
use rand_pcg::Lcg128Xsl64;

// numpy/random/bit_generator.pyx.
const INIT_A: u32 = 0x43b0_d7e5;
const MULT_A: u32 = 0x931e_8875;
const INIT_B: u32 = 0x8b51_f9dd;
const MULT_B: u32 = 0x58f3_8ded;
const MIX_MULT_L: u32 = 0xca01_f9dd;
const MIX_MULT_R: u32 = 0x4973_f715;
const XSHIFT: u32 = 16;
const POOL_SIZE: usize = 4;

fn hashmix(value: u32, hash_const: &mut u32) -> u32 {
    let mut v = value ^ *hash_const;
    *hash_const = hash_const.wrapping_mul(MULT_A);
    v = v.wrapping_mul(*hash_const);
    v ^ (v >> XSHIFT)
}

fn mix(x: u32, y: u32) -> u32 {
    let r = MIX_MULT_L.wrapping_mul(x).wrapping_sub(MIX_MULT_R.wrapping_mul(y));
    r ^ (r >> XSHIFT)
}

/// `SeedSequence(entropy).pool` for entropy given as its little-endian 32-bit words (numpy's
/// `_coerce_to_uint32_array`: the integer 0 is the one word `[0]`).
fn pool(entropy: &[u32]) -> [u32; POOL_SIZE] {
    let mut h = INIT_A;
    let mut m = [0u32; POOL_SIZE];
    for (i, slot) in m.iter_mut().enumerate() {
        *slot = hashmix(entropy.get(i).copied().unwrap_or(0), &mut h);
    }
    for src in 0..POOL_SIZE {
        for dst in 0..POOL_SIZE {
            if src != dst {
                m[dst] = mix(m[dst], hashmix(m[src], &mut h));
            }
        }
    }
    for &word in entropy.iter().skip(POOL_SIZE) {
        for slot in m.iter_mut() {
            *slot = mix(*slot, hashmix(word, &mut h));
        }
    }
    m
}

/// `SeedSequence(entropy).generate_state(4, np.uint64)`.
fn generate_state(pool: &[u32; POOL_SIZE]) -> [u64; 4] {
    let mut h = INIT_B;
    let mut words = [0u32; 8];
    for (i, w) in words.iter_mut().enumerate() {
        let mut v = pool[i % POOL_SIZE] ^ h;
        h = h.wrapping_mul(MULT_B);
        v = v.wrapping_mul(h);
        *w = v ^ (v >> XSHIFT);
    }
    std::array::from_fn(|k| u64::from(words[2 * k]) | (u64::from(words[2 * k + 1]) << 32))
}

/// `np.random.PCG64(np.random.SeedSequence(entropy))`.
pub fn pcg64(entropy: &[u32]) -> Lcg128Xsl64 {
    let s = generate_state(&pool(entropy));
    let state = (u128::from(s[0]) << 64) | u128::from(s[1]);
    let stream = (u128::from(s[2]) << 64) | u128::from(s[3]);
    // numpy: state = 0; inc = 2·stream + 1; step; state += initstate; step — which is what
    // `Lcg128Xsl64::new` does.
    Lcg128Xsl64::new(state, stream)
}

/// numpy's `next_double`: the top 53 bits as a fraction of 2⁵³.
pub fn next_double(rng: &mut Lcg128Xsl64) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / 9_007_199_254_740_992.0)
}

/// `Generator.uniform(low, high, size=(4,))`, element by element.
pub fn uniform4(rng: &mut Lcg128Xsl64, low: &State, high: &State) -> State {
    std::array::from_fn(|i| low[i] + (high[i] - low[i]) * next_double(rng))
}

/// CartPole-v1's reset bounds.
pub const LOW: State = [-0.05; 4];
pub const HIGH: State = [0.05; 4];

/// Per-environment numpy generators, as gymnasium's sub-environments hold them.
pub struct GymStarts {
    rngs: Vec<Lcg128Xsl64>,
}

/// The 32-bit words numpy's `SeedSequence` reads from the integer whose little-endian words
/// are `words` plus `add`: the fewest words that hold it (`0` is `[0]`), since each extra word
/// beyond the pool changes the hash.
pub fn add_words(words: &[u32], add: u64) -> Vec<u32> {
    let mut out = Vec::with_capacity(words.len() + 2);
    let mut carry = u128::from(add);
    for &w in words {
        let sum = u128::from(w) + carry;
        out.push(sum as u32);
        carry = sum >> 32;
    }
    while carry != 0 {
        out.push(carry as u32);
        carry >>= 32;
    }
    while out.len() > 1 && out.last() == Some(&0) {
        out.pop();
    }
    if out.is_empty() {
        out.push(0);
    }
    out
}

/// One generator per 16 bytes of `entropy`, each as `SeedSequence()` seeds itself from 128 bits
/// of operating-system entropy.
pub fn generators_from_entropy(entropy: &[u8]) -> Vec<Lcg128Xsl64> {
    entropy
        .chunks_exact(16)
        .map(|b| {
            let words: Vec<u32> =
                b.chunks_exact(4).map(|w| u32::from_le_bytes([w[0], w[1], w[2], w[3]])).collect();
            pcg64(&add_words(&words, 0))
        })
        .collect()
}

impl GymStarts {
    /// One generator per 16 bytes of `entropy` (fresh operating-system entropy, 128 bits per
    /// environment), as an unseeded gymnasium environment's `SeedSequence()` draws its own.
    pub fn from_entropy(entropy: &[u8]) -> Self {
        GymStarts { rngs: generators_from_entropy(entropy) }
    }

    /// Reseed environment `env` (gymnasium's `reset(seed=…)`).
    pub fn seed(&mut self, env: usize, entropy: &[u32]) {
        self.rngs[env] = pcg64(entropy);
    }

    /// A start from `U(low, high)` on environment `env`'s generator (`reset(options={"low", "high"})`).
    pub fn draw(&mut self, env: usize, low: &State, high: &State) -> State {
        uniform4(&mut self.rngs[env], low, high)
    }
}

impl Starts for GymStarts {
    fn start(&mut self, env: usize) -> State {
        self.draw(env, &LOW, &HIGH)
    }
}
