//! The learned grasp explorer for heavy clutter (thesis ch. 3, Fan 2019).
//!
//! The thesis trains an R-CNN on rendered depth images of bins to propose regions where
//! ISF (ch. 2) finds grasps quickly, and starts ISF there: baseline ISF needed 17.23 s to a
//! first grasp in heavy clutter, the explorer found seven in 1.52 s. This module does the
//! same with the in-workspace network crate and our own simulated experience:
//!
//! * [`proposals`]: region proposals (centroids of occupied cubes of the cloud, ISF's arms);
//! * [`features`]: a depth patch (orthographic height map) plus geometric features per region;
//! * [`data`]: labels from baseline ISF samples in each region, generated in parallel and
//!   deterministically from a seed;
//! * [`model`]: the scorer (a `dexplan-nn` MLP), its training and its `dexplan.explorer/1` file;
//! * [`infer`]: scores as Alg. 3's initial regrets ([`crate::ArmPrior`]), with a fallback to
//!   unbiased guided sampling when the scorer is not confident.
//!
//! The scenes themselves (bins of procedural objects seen by a depth camera) come from
//! `dexplan-sim`, which this crate does not depend on: callers pass clouds
//! ([`data::ExplorerScene`]).

pub mod data;
pub mod features;
pub mod infer;
pub mod model;
pub mod proposals;

pub use data::{Dataset, ExplorerScene, generate};
pub use infer::Exploration;
pub use model::{
    EXPLORER_SCHEMA, ExplorerModel, ExplorerSettings, Provenance, RegionLabel, TrainSettings, train,
};
