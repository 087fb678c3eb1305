//! Serialisable learner state for checkpoints: generator positions, Adam
//! moments, network parameters. Numbers go through JSON exactly
//! (`float_roundtrip`), so a resumed run continues bit for bit.

use dexplan_nn::Adam;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::error::{AssemblyError, Result};

/// A ChaCha8 stream position.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct RngState {
    seed: [u8; 32],
    stream: u64,
    /// The 128-bit word position as a decimal string (JSON numbers stop at 64 bits).
    word_pos: String,
}

impl RngState {
    /// The state of `rng`.
    pub(crate) fn of(rng: &ChaCha8Rng) -> Self {
        Self { seed: rng.get_seed(), stream: rng.get_stream(), word_pos: rng.get_word_pos().to_string() }
    }

    /// A generator at this state.
    pub(crate) fn restore(&self) -> Result<ChaCha8Rng> {
        use rand::SeedableRng;
        let pos: u128 = self.word_pos.parse().map_err(|_| {
            AssemblyError::invalid(format!("checkpoint: bad generator position '{}'", self.word_pos))
        })?;
        let mut rng = ChaCha8Rng::from_seed(self.seed);
        rng.set_stream(self.stream);
        rng.set_word_pos(pos);
        Ok(rng)
    }
}

/// Adam's moments and step count.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub(crate) struct AdamState {
    m: Vec<f64>,
    v: Vec<f64>,
    t: u64,
}

impl AdamState {
    /// The state of `opt`.
    pub(crate) fn of(opt: &Adam) -> Self {
        let (m, v, t) = opt.moments();
        Self { m: m.to_vec(), v: v.to_vec(), t }
    }

    /// Writes the state into `opt`.
    pub(crate) fn restore(&self, opt: &mut Adam) -> Result<()> {
        Ok(opt.set_moments(&self.m, &self.v, self.t)?)
    }
}

/// Copies saved parameters into a network of the same shape.
pub(crate) fn restore_params(net: &mut dexplan_nn::Mlp, params: &[f64], what: &str) -> Result<()> {
    if net.params().len() != params.len() {
        return Err(AssemblyError::invalid(format!(
            "checkpoint: {what} has {} parameters, the network {}",
            params.len(),
            net.params().len()
        )));
    }
    net.params_mut().copy_from_slice(params);
    Ok(())
}
