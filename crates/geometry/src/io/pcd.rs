//! PCD (placeholder until the reader lands).

use super::{PcdEncoding, Precision, RawGeometry};
use crate::cloud::PointCloud;
use crate::error::{GeometryError, Origin, Result};

pub(crate) fn read(_bytes: &[u8], origin: &Origin) -> Result<RawGeometry> {
    Err(GeometryError::UnsupportedFormat {
        file: origin.file.clone(),
        message: "PCD reading is not implemented yet".into(),
    })
}

pub(crate) fn write(_cloud: &PointCloud, _e: PcdEncoding, _p: Precision) -> Vec<u8> {
    Vec::new()
}
