//! Grasp wrench space and the Ferrari-Canny epsilon metric.
//!
//! The L1 grasp wrench space of Ferrari & Canny (1992, thesis ref. [30], used in
//! ch. 4 Fig. 4.9(d) and as the regression target of eq. 6.13) is the convex hull
//! of the union of the contacts' primitive wrenches (see [`super::contact`]): the
//! wrenches a grasp can resist when the normal forces sum to at most one.
//! Epsilon is the radius of the largest origin-centred ball inside it,
//! `min_f -offset_f` over the hull facets, if the origin is strictly inside, and
//! 0 otherwise. Lower-dimensional wrench sets (no interior) give 0.

use nalgebra::Point3;

use super::contact::{Contact, WrenchSettings, primitive_wrenches};
use super::hull::{WrenchHull, summarize_depth};
use super::hull6::Hull6;
use crate::error::Result;

/// Caller-owned buffers of the wrench-space metrics ([`ferrari_canny_epsilon_with`],
/// [`super::gsp::gsp_quality_with`]): repeated evaluations do not allocate once
/// the buffers have grown.
#[derive(Debug, Clone, Default)]
pub struct QualityScratch {
    pub(crate) wrenches: Vec<[f64; 6]>,
    pub(crate) hull: Hull6,
}

impl QualityScratch {
    /// Empty buffers.
    pub fn new() -> Self {
        Self::default()
    }
}

/// The primitive wrenches of a grasp and their convex hull.
#[derive(Debug, Clone, PartialEq)]
pub struct WrenchSpace {
    wrenches: Vec<[f64; 6]>,
    hull: Option<WrenchHull>,
}

impl WrenchSpace {
    /// Builds the wrench space of `contacts`. Errors only on malformed input
    /// (see [`Contact::validate`], [`WrenchSettings::validate`]).
    ///
    /// ```
    /// use dexplan_grasp::quality::{Contact, WrenchSettings, WrenchSpace};
    /// use nalgebra::{Point3, Vector3};
    /// // One contact: no interior, epsilon 0.
    /// let c = Contact::with_friction(Point3::new(1.0, 0.0, 0.0), -Vector3::x(), 0.5).unwrap();
    /// let ws = WrenchSpace::new(&[c], &WrenchSettings::default()).unwrap();
    /// assert_eq!(ws.epsilon(), 0.0);
    /// ```
    pub fn new(contacts: &[Contact], settings: &WrenchSettings) -> Result<Self> {
        let mut wrenches = Vec::new();
        primitive_wrenches(contacts, settings, &mut wrenches)?;
        let hull = WrenchHull::build(&wrenches);
        Ok(WrenchSpace { wrenches, hull })
    }

    /// Wrench space of arbitrary 6-D wrenches (e.g. from another cone model).
    /// Non-finite wrenches give a flat (empty) space.
    pub fn from_wrenches(wrenches: Vec<[f64; 6]>) -> Self {
        let hull = WrenchHull::build(&wrenches);
        WrenchSpace { wrenches, hull }
    }

    /// The primitive wrenches (hull input), in contact order.
    pub fn wrenches(&self) -> &[[f64; 6]] {
        &self.wrenches
    }

    /// The hull, `None` if the wrenches do not span 6 dimensions.
    pub fn hull(&self) -> Option<&WrenchHull> {
        self.hull.as_ref()
    }

    /// Ferrari-Canny epsilon (L1): distance from the origin to the hull boundary
    /// when the origin is inside, else 0.
    pub fn epsilon(&self) -> f64 {
        self.hull.as_ref().map_or(0.0, WrenchHull::origin_depth)
    }

    /// Hull volume (6-D), 0 when flat.
    pub fn volume(&self) -> f64 {
        self.hull.as_ref().map_or(0.0, WrenchHull::volume)
    }

    /// Force closure by the hull: the origin lies inside with margin `tol`
    /// (every facet plane farther than `tol` from the origin).
    pub fn contains_origin(&self, tol: f64) -> bool {
        self.hull.as_ref().is_some_and(|h| h.contains_origin(tol))
    }
}

/// Ferrari-Canny epsilon of `contacts` (convenience for [`WrenchSpace::epsilon`]).
///
/// ```
/// use dexplan_grasp::quality::{Contact, WrenchSettings, ferrari_canny_epsilon};
/// use nalgebra::{Point3, Vector3};
/// // Four contacts on a regular tetrahedron inscribed in the unit sphere.
/// let s = 1.0 / 3f64.sqrt();
/// let contacts: Vec<Contact> = [[s, s, s], [s, -s, -s], [-s, s, -s], [-s, -s, s]].iter()
///     .map(|p| { let p = Point3::new(p[0], p[1], p[2]);
///                Contact::with_friction(p, -p.coords, 0.5).unwrap() }).collect();
/// let eps = ferrari_canny_epsilon(&contacts, &WrenchSettings::default()).unwrap();
/// assert!(eps > 0.0);
/// ```
pub fn ferrari_canny_epsilon(contacts: &[Contact], settings: &WrenchSettings) -> Result<f64> {
    ferrari_canny_epsilon_with(contacts, settings, &mut QualityScratch::new())
}

/// [`ferrari_canny_epsilon`] with caller-owned buffers (no facet list is
/// materialised; allocation-free once `scratch` has grown).
pub fn ferrari_canny_epsilon_with(
    contacts: &[Contact],
    settings: &WrenchSettings,
    scratch: &mut QualityScratch,
) -> Result<f64> {
    primitive_wrenches(contacts, settings, &mut scratch.wrenches)?;
    Ok(summarize_depth(&scratch.wrenches, &mut scratch.hull).map_or(0.0, |h| (-h.max_offset()).max(0.0)))
}

/// Centroid of the contact positions (origin for no contacts); a common default
/// torque reference when the object's centre of mass is unknown.
pub fn contact_centroid(contacts: &[Contact]) -> Point3<f64> {
    if contacts.is_empty() {
        return Point3::origin();
    }
    let sum = contacts.iter().fold(nalgebra::Vector3::zeros(), |acc, c| acc + c.position.coords);
    Point3::from(sum / contacts.len() as f64)
}
