//! Integration tests of dexplan-assembly: learners on the point mass, policy
//! files, and the Lego task wiring.

mod learners;
mod policy_files;
mod guided;
mod supervisor;
mod trajopt;
