//! Integration tests of the ISF planner (thesis ch. 2): one test binary (one link)
//! for every ISF module.

mod explorer;
mod fit;
mod gto;
mod guided;
mod plan;
mod precision;
mod register;
mod repair;
mod revolute;
mod splitting;
mod trace;
