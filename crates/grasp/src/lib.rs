//! dexplan-grasp: grasp quality metrics and grasp planners.
//!
//! Status: the grasp-quality layer is implemented ([`quality`]: contact models,
//! grasp map and hand Jacobian, 6-D grasp wrench space, Ferrari-Canny epsilon,
//! force closure by hull and LP, `Q_vol`, isotropy, `Q_o`, `Q_h`, `Q_gsp` with
//! contact extraction, robust quality; thesis ch. 4, 6, 9). The planners
//! (`isf`/`sampling` ch. 2, `explorer` ch. 3, `splitting` ch. 4, `precision`
//! ch. 5, `mdisf`/`gto`/`pipeline` ch. 6; see `DESIGN.md`) are not written yet.
#![warn(missing_docs)]

pub mod error;
pub mod quality;

pub use error::{GraspError, Result};
