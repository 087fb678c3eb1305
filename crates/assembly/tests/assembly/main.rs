//! Integration tests of dexplan-assembly: learners on the point mass, policy
//! files, and the Lego task wiring.

mod guided;
mod learners;
mod policy_files;
mod supervisor;
mod trajopt;
