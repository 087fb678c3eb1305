//! The generalized plant of the robust manipulation controller (thesis Fig. 8.3, eq. (8.15)):
//! after feedback linearisation (8.13) each pose channel is a double integrator driven by
//! u + d, with the mass/inertia uncertainty as an LFT, per channel
//!
//! `v' = w1 + U,  z1 = -r (w1 + U),  w1 = delta z1,  |delta| <= 1,  U = u + W_dis d`,
//!
//! which gives the true dynamics (1 + delta r) v' = U for a relative uncertainty r (40 % mass,
//! 50 % inertia in the thesis). Inputs [w1, r, d, n, u], outputs [z1, w_perf, w_u, e] with
//! `w_perf = W_perf (r - y)`, `w_u = W_u u`, `e = r - y - W_n n` (r optionally weighted by W_r). The presets hold the
//! weights of Table 8.1 (planar hand, continuous) and Table 8.2 (BarrettHand, T_s = 0.033 s).

use std::f64::consts::PI;

use nalgebra::DMatrix;

use super::c2d::{C2dMethod, c2d};
use super::error::LtiError;
use super::hinfsyn::{HinfSynthesis, hinfsyn};
use super::mu::{MuPeak, mu_upper_bound};
use super::statespace::{Domain, StateSpace, blocks};
use super::weights::WeightSpec;

/// A robust-controller design problem: weights, uncertainty levels and sampling.
#[derive(Debug, Clone, PartialEq)]
pub struct RmcPreset {
    /// Name ("table-8.1", "table-8.2").
    pub name: String,
    /// Performance weight W_perf.
    pub perf: WeightSpec,
    /// Action weight W_u.
    pub action: WeightSpec,
    /// Disturbance weight W_dis.
    pub disturbance: WeightSpec,
    /// Noise weight W_n.
    pub noise: WeightSpec,
    /// Reference weight W_r, the size of the pose steps the design expects (`None`: unit
    /// references, the thesis' Fig. 8.3).
    pub reference: Option<WeightSpec>,
    /// Relative uncertainty r of each channel (mass for translations, inertia for rotations).
    pub relative_uncertainty: Vec<f64>,
    /// Sample time (None: continuous design).
    pub ts: Option<f64>,
    /// Robust stability margin reported in the thesis.
    pub thesis_margin: f64,
}

fn spec(wc: f64, gl: f64, gh: f64, a: &[f64], n: u32) -> WeightSpec {
    WeightSpec { low_gain: gl, high_gain: gh, crossover: wc, order: n, channel_gains: a.to_vec() }
}

impl RmcPreset {
    /// Table 8.1: planar two-finger hand, channels (x, y, theta), 40 % mass and 50 % inertia
    /// uncertainty (section 8.5), continuous; thesis margin 1.73.
    pub fn table_8_1() -> Self {
        Self {
            name: "table-8.1".into(),
            perf: spec(2.0 * PI, 1100.0, 0.9, &[1.0, 1.0, 2.0], 2),
            action: spec(1.0, 1e-4, 1e-4, &[1.0, 1.0, 0.5], 1),
            disturbance: spec(200.0 * PI, 80.0, 0.1, &[1.0, 1.0, 10.0], 2),
            noise: spec(20.0 * PI, 0.1, 10.0, &[1.0, 1.0, 1.0], 1),
            reference: None,
            relative_uncertainty: vec![0.4, 0.4, 0.5],
            ts: None,
            thesis_margin: 1.73,
        }
    }

    /// Table 8.2: BarrettHand experiment, 6 pose channels, discretised at T_s = 0.033 s;
    /// thesis margin 1.13. The thesis lists five channel gains for W_perf, W_dis and W_n
    /// and six for W_u; the missing sixth is taken as 1. Its uncertainty levels are not
    /// stated; those of section 8.5 (40 % mass, 50 % inertia) are used.
    pub fn table_8_2() -> Self {
        let ones = [1.0; 6];
        Self {
            name: "table-8.2".into(),
            perf: spec(8.0 * PI, 20.0, 0.9, &ones, 2),
            action: spec(1.0, 3e-4, 3e-4, &[1.0, 1.0, 1.0, 0.1, 0.1, 0.1], 1),
            disturbance: spec(8.0 * PI, 32.0, 0.1, &ones, 2),
            noise: spec(8.0 * PI, 0.1, 10.0, &ones, 1),
            reference: None,
            relative_uncertainty: vec![0.4, 0.4, 0.4, 0.5, 0.5, 0.5],
            ts: Some(0.033),
            thesis_margin: 1.13,
        }
    }

    /// The planar simulation design of this project (channels (x, z, theta), continuous,
    /// 40 % mass and 50 % inertia uncertainty as Table 8.1). Table 8.1's weights, read as the
    /// plant of (8.15) with unit references, cannot reach gamma < 110 (the noise path alone,
    /// W_perf(0) W_n(0) = 1100 x 0.1, bounds it) and give a loop crossover of 3.5 rad/s; here the
    /// references are weighted by the pose steps the task asks for (W_r = 0.01 m and 0.05 rad),
    /// the noise by 1 mm, and W_perf crosses 1 at 30 rad/s (channel gains as Table 8.1:
    /// W_perf (1, 1, 2), W_dis (1, 1, 10)). Measured: gamma 92.5, order 18, margin 1.64.
    pub fn planar() -> Self {
        Self {
            name: "planar".into(),
            perf: spec(30.0, 1000.0, 0.5, &[1.0, 1.0, 2.0], 2),
            action: spec(1.0, 1e-3, 1e-3, &[1.0, 1.0, 1.0], 1),
            disturbance: spec(300.0, 30.0, 0.1, &[1.0, 1.0, 10.0], 2),
            noise: spec(1.0, 1e-3, 1e-3, &[1.0, 1.0, 1.0], 1),
            reference: Some(spec(1.0, 0.01, 0.01, &[1.0, 1.0, 5.0], 1)),
            relative_uncertainty: vec![0.4, 0.4, 0.5],
            ts: None,
            thesis_margin: 1.73,
        }
    }

    /// Preset by name (`table-8.1`, `table-8.2`, `planar`).
    pub fn by_name(name: &str) -> Option<Self> {
        match name {
            "table-8.1" => Some(Self::table_8_1()),
            "table-8.2" => Some(Self::table_8_2()),
            "planar" => Some(Self::planar()),
            _ => None,
        }
    }

    /// Number of pose channels k.
    pub fn channels(&self) -> usize {
        self.relative_uncertainty.len()
    }

    /// The generalized plant: inputs [w1, r, d, n, u] and outputs [z1, w_perf, w_u, e], each k wide.
    pub fn generalized_plant(&self) -> Result<StateSpace, LtiError> {
        let k = self.channels();
        for w in [&self.perf, &self.action, &self.disturbance, &self.noise]
            .into_iter()
            .chain(self.reference.as_ref())
        {
            if w.channel_gains.len() != k {
                return Err(LtiError::Dimension {
                    what: "weight channel gains".into(),
                    expected: k.to_string(),
                    got: w.channel_gains.len().to_string(),
                });
            }
        }
        let dom = match self.ts {
            None => Domain::Continuous,
            Some(ts) => Domain::Discrete(ts),
        };
        let i = |n: usize| StateSpace::gain(DMatrix::identity(n, n), dom);
        let z = |r: usize, c: usize| DMatrix::<f64>::zeros(r, c);
        let id = |n: usize| DMatrix::<f64>::identity(n, n);
        // Core: states [pos; vel], inputs [w1, U], outputs [z1, y].
        let r = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(self.relative_uncertainty.clone()));
        let core = StateSpace::new(
            blocks(&[&[&z(k, k), &id(k)], &[&z(k, k), &z(k, k)]]),
            blocks(&[&[&z(k, k), &z(k, k)], &[&id(k), &id(k)]]),
            blocks(&[&[&z(k, k), &z(k, k)], &[&id(k), &z(k, k)]]),
            blocks(&[&[&(-&r), &(-&r)], &[&z(k, k), &z(k, k)]]),
        )?;
        let core = match self.ts {
            None => core,
            Some(ts) => c2d(&core, ts, C2dMethod::Zoh)?,
        };
        let (wperf, wu, wdis, wn) = (
            self.perf.build(self.ts)?,
            self.action.build(self.ts)?,
            self.disturbance.build(self.ts)?,
            self.noise.build(self.ts)?,
        );
        let wr = match &self.reference {
            Some(w) => w.build(self.ts)?,
            None => i(k)?,
        };
        // [w1, r, d, n, u] -> [w1, W_r r, W_dis d, W_n n, u]
        let s1 = i(k)?.append(&wr)?.append(&wdis)?.append(&wn)?.append(&i(k)?)?;
        // -> [w1, U = W_dis d + u, r, nw, u]
        let m1 = StateSpace::gain(
            blocks(&[
                &[&id(k), &z(k, k), &z(k, k), &z(k, k), &z(k, k)],
                &[&z(k, k), &z(k, k), &id(k), &z(k, k), &id(k)],
                &[&z(k, k), &id(k), &z(k, k), &z(k, k), &z(k, k)],
                &[&z(k, k), &z(k, k), &z(k, k), &id(k), &z(k, k)],
                &[&z(k, k), &z(k, k), &z(k, k), &z(k, k), &id(k)],
            ]),
            dom,
        )?;
        // -> [z1, y, r, nw, u]
        let s2 = core.append(&i(3 * k)?)?;
        // -> [z1, r - y, u, r - y - nw]
        let m2 = StateSpace::gain(
            blocks(&[
                &[&id(k), &z(k, k), &z(k, k), &z(k, k), &z(k, k)],
                &[&z(k, k), &(-id(k)), &id(k), &z(k, k), &z(k, k)],
                &[&z(k, k), &z(k, k), &z(k, k), &z(k, k), &id(k)],
                &[&z(k, k), &(-id(k)), &id(k), &(-id(k)), &z(k, k)],
            ]),
            dom,
        )?;
        let s3 = i(k)?.append(&wperf)?.append(&wu)?.append(&i(k)?)?;
        s1.series(&m1)?.series(&s2)?.series(&m2)?.series(&s3)
    }

    /// H-inf design on the generalized plant (the first D-K step, D = I) and the robust
    /// stability margin of the result.
    pub fn design(&self) -> Result<RmcDesign, LtiError> {
        let p = self.generalized_plant()?;
        let k = self.channels();
        let syn = hinfsyn(&p, k, k)?;
        let m = syn.closed_loop.select(&(0..k).collect::<Vec<_>>(), &(0..k).collect::<Vec<_>>())?;
        let w_max = self.ts.map_or(1e5, |ts| PI / ts);
        let peak = mu_upper_bound(&m, 1e-3, w_max, 300)?;
        Ok(RmcDesign { plant: p, synthesis: syn, mu: peak, robust_margin: 1.0 / peak.mu })
    }
}

/// Result of [`RmcPreset::design`].
#[derive(Debug, Clone)]
pub struct RmcDesign {
    /// The generalized plant.
    pub plant: StateSpace,
    /// The H-inf synthesis result.
    pub synthesis: HinfSynthesis,
    /// Peak of the mu upper bound of the uncertainty channel w1 -> z1 of the closed loop.
    pub mu: MuPeak,
    /// Robust stability margin 1 / mu_peak (a lower bound: the uncertainty can grow by this
    /// factor before the loop can go unstable).
    pub robust_margin: f64,
}
