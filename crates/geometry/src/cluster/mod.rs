//! Clustering of point clouds: k-means++ and DBSCAN.
//!
//! - [`kmeans`]: k-means with k-means++ seeding (Arthur & Vassilvitskii 2007)
//!   and Lloyd iterations; used to split a scene into a fixed number of parts,
//!   by guided sampling (ch. 2) and by the `Q_gsp` contact extraction (ch. 6).
//! - [`dbscan`]: density-based clustering (Ester et al. 1996); separates the
//!   objects of a cluttered scene after the table is removed (thesis ch. 6)
//!   without knowing how many there are, marking sparse points as noise.
//!
//! Both are deterministic: k-means for a given seed, DBSCAN always (clusters
//! are numbered in order of their lowest-index core point).

pub mod dbscan;
pub mod kmeans;

pub use dbscan::{Dbscan, dbscan};
pub use kmeans::{KMeans, KMeansSettings, kmeans, kmeans_points};
