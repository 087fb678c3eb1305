//! Solver substeps for a squeezed object: a light object between fingers
//! that push far harder than its weight needs more substeps than a heavy one.
//!
//! rapier's sequential-impulse solver balances the fingers' opposing
//! impulses on the object iteratively; what is left unbalanced after the
//! iterations of a substep accelerates the object by about
//! `F_grip h / m`. With the default 3 substeps, a 5 g object squeezed with
//! 200 N was shaken loose or ejected in about half of the lift tests of a
//! 2F-85-class gripper, although the same grasps held at 20 g, held at 5 g
//! with a 10-30 N grip, and held with 6-12 substeps (`dexplan bench grasp`
//! objects, issue 25). So the substeps grow with the square root of the
//! grip-to-weight ratio `r = F_grip / (m g)` above [`BALANCED_RATIO`], up to
//! [`MAX_SUBSTEPS`]: `n = ceil(n0 sqrt(r / r0))`. A parallel-jaw gripper with
//! 40 N on a 100 g object (`r` = 41) keeps the base substeps.

/// Grip-to-weight ratio up to which the base substeps suffice.
pub const BALANCED_RATIO: f64 = 250.0;

/// Largest number of substeps the rule chooses.
pub const MAX_SUBSTEPS: usize = 12;

/// Substeps for an object of weight `weight` (N) squeezed with a total
/// fingertip force `grip_force` (N), starting from `base` substeps.
pub fn grip_substeps(base: usize, grip_force: f64, weight: f64, max: usize) -> usize {
    let base = base.max(1);
    if !(grip_force.is_finite() && weight.is_finite() && grip_force > 0.0 && weight > 0.0) {
        return base;
    }
    let ratio = grip_force / weight;
    if ratio <= BALANCED_RATIO {
        return base;
    }
    let n = (base as f64 * (ratio / BALANCED_RATIO).sqrt()).ceil() as usize;
    n.clamp(base, max.max(base))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn heavy_objects_keep_the_base_substeps() {
        // 40 N on 100 g.
        assert_eq!(grip_substeps(3, 40.0, 0.1 * 9.81, MAX_SUBSTEPS), 3);
        // No grip or no weight (gravity off): nothing to balance against.
        assert_eq!(grip_substeps(3, 0.0, 1.0, MAX_SUBSTEPS), 3);
        assert_eq!(grip_substeps(3, 200.0, 0.0, MAX_SUBSTEPS), 3);
    }

    #[test]
    fn substeps_grow_with_the_square_root_of_the_grip_to_weight_ratio() {
        let w = 0.02 * 9.81;
        // r = 1019: 3 sqrt(4.08) = 6.06 -> 7.
        assert_eq!(grip_substeps(3, 200.0, w, MAX_SUBSTEPS), 7);
        // Four times the ratio doubles them, up to the cap.
        assert_eq!(grip_substeps(3, 800.0, w, 100), 13);
        assert_eq!(grip_substeps(3, 800.0, w, MAX_SUBSTEPS), MAX_SUBSTEPS);
        // Monotone in the grip force.
        let mut last = 0;
        for f in [10.0, 50.0, 100.0, 200.0, 400.0, 1000.0] {
            let n = grip_substeps(3, f, w, MAX_SUBSTEPS);
            assert!(n >= last);
            last = n;
        }
    }
}
