//! A Mersenne Twister stream whose position can be saved and restored
//! exactly, for checkpoints (MODEL.md "Random numbers").
//!
//! `rand_mt` keeps its state private, but it can rebuild a generator from the
//! 312 outputs that came before it (`Mt64::from([u64; 312])`, the untempering
//! recovery). So a stream is saved as the next 312 outputs, drawn from a
//! clone (the stream itself does not move), and restored as a generator
//! rebuilt from them that first replays them. The restored stream then
//! yields exactly the numbers the saved one would have: a resumed run is the
//! same run, and saving costs 312 draws and 2.5 KB per stream.

use rand_mt::Mt64;

/// Outputs that determine an `Mt64`'s state.
pub const STATE_WORDS: usize = 312;

/// One Mersenne Twister 19937-64 stream, with a replay buffer after a restore.
#[derive(Clone, Debug)]
pub struct RandomStream {
    generator: Mt64,
    /// Outputs still to replay, last first (empty but after a restore).
    replay: Vec<u64>,
}

impl RandomStream {
    /// The stream of `Mt64::new(seed)`.
    pub fn seeded(seed: u64) -> Self {
        Self {
            generator: Mt64::new(seed),
            replay: Vec::new(),
        }
    }

    /// The next 64 random bits.
    #[inline]
    pub fn next_u64(&mut self) -> u64 {
        match self.replay.pop() {
            Some(bits) => bits,
            None => self.generator.next_u64(),
        }
    }

    /// The stream's position: its next [`STATE_WORDS`] outputs (the stream
    /// itself is left where it is).
    pub fn save(&self) -> Vec<u64> {
        let mut ahead = self.clone();
        (0..STATE_WORDS).map(|_| ahead.next_u64()).collect()
    }

    /// The stream saved as `words` by [`Self::save`]; `None` unless there are
    /// exactly [`STATE_WORDS`] of them.
    pub fn restore(words: &[u64]) -> Option<Self> {
        let key: [u64; STATE_WORDS] = words.try_into().ok()?;
        Some(Self {
            generator: Mt64::from(key),
            replay: words.iter().rev().copied().collect(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn draws(stream: &mut RandomStream, n: usize) -> Vec<u64> {
        (0..n).map(|_| stream.next_u64()).collect()
    }

    #[test]
    fn a_restored_stream_continues_exactly_where_the_saved_one_was() {
        for already_drawn in [0, 1, 311, 312, 313, 1000] {
            let mut original = RandomStream::seeded(42);
            draws(&mut original, already_drawn);
            let saved = original.save();
            let mut restored = RandomStream::restore(&saved).unwrap();
            // Saving does not move the stream.
            assert_eq!(draws(&mut original, 2000), draws(&mut restored, 2000));
            // A restored stream saves and restores as well (mid-replay).
            let mut again = RandomStream::restore(&restored.save()).unwrap();
            assert_eq!(draws(&mut restored, 700), draws(&mut again, 700));
        }
    }

    #[test]
    fn the_stream_is_the_plain_mersenne_twister() {
        let mut plain = Mt64::new(7);
        let mut stream = RandomStream::seeded(7);
        for _ in 0..1000 {
            assert_eq!(plain.next_u64(), stream.next_u64());
        }
    }

    #[test]
    fn a_wrong_length_is_refused() {
        assert!(RandomStream::restore(&[1, 2, 3]).is_none());
        assert!(RandomStream::restore(&[0; STATE_WORDS + 1]).is_none());
    }
}
