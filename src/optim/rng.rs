//! The optimizer's random number generator: a seeded `ChaCha8Rng` and a serialisable
//! snapshot of its exact position, so a checkpointed run resumes bit for bit.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Builds the run's generator from a user seed: the seed's little-endian bytes followed
/// by zeros, so the stream is the same on every platform.
pub fn seeded(seed: u64) -> ChaCha8Rng {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    ChaCha8Rng::from_seed(bytes)
}

/// The exact position of a `ChaCha8Rng`: key, stream and word position.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    /// The 32-byte key.
    pub seed: [u8; 32],
    /// The stream number.
    pub stream: u64,
    /// The 128-bit word position as `[high, low]` (JSON numbers stop at 64 bits).
    pub word_pos: [u64; 2],
}

impl RngState {
    /// Captures where `rng` is.
    pub fn capture(rng: &ChaCha8Rng) -> RngState {
        let pos = rng.get_word_pos();
        RngState {
            seed: rng.get_seed(),
            stream: rng.get_stream(),
            word_pos: [(pos >> 64) as u64, pos as u64],
        }
    }

    /// A generator positioned exactly where the captured one was.
    pub fn restore(&self) -> ChaCha8Rng {
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos((u128::from(self.word_pos[0]) << 64) | u128::from(self.word_pos[1]));
        rng
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::Rng;

    #[test]
    fn restored_generator_continues_the_same_stream() {
        let mut rng = seeded(7);
        for _ in 0..13 {
            rng.random::<u32>();
        }
        let state = RngState::capture(&rng);
        let json = serde_json::to_string(&state).expect("serialise");
        let mut resumed = serde_json::from_str::<RngState>(&json)
            .expect("parse")
            .restore();
        let expected: Vec<f64> = (0..50).map(|_| rng.random()).collect();
        let got: Vec<f64> = (0..50).map(|_| resumed.random()).collect();
        assert_eq!(expected, got);
    }
}
