//! The integration tests of the `sea` package, one binary: the `sea` command end to end
//! (check, dynamics, simulate, sweep, identify, analyze, bench), the examples' claims (the
//! paper's 1-DOF rig, the 7-DOF arm, the quadruped landing) as executable inequalities,
//! the published robots, and the documentation (every path it names exists, the README's
//! commands run).

mod arm_7dof;
mod cartesian_scenario;
mod cli;
mod common;
mod docs_paths;
mod identify;
mod iiwa14;
mod paper_1dof;
mod paper_sensitivity;
mod published_robots;
mod quadruped_landing;
mod readme_commands;
mod simulate;
