//! Series-elastic actuator parameters of a robot, attached to the model's joints by name.
//!
//! Every movable joint of the model is driven by a motor through a spring `K_j` with a
//! physical damper `D_j` beside it (the paper's Fig. 1). The per-robot file gives, for each
//! joint, the parameters of the multi-DOF model (25)-(27):
//!
//! ```text
//! (25)  B θ̈ + τ_j = τ_m + τ_f                    motor side
//! (26)  M(q) q̈ + C(q, q̇) q̇ + g(q) = τ_j + τ_ext   link side (1-DOF form (22): M q̈ + D_l q̇ = τ_j + τ_ext)
//! (27)  τ_j = K_j (θ − q) + D_j (θ̇ − q̇)           joint torque; D_j = 0 is a standard SEA
//! ```
//!
//! (the extracted paper prints `B θ` in (19) and (25); it means `B θ̈`, see docs/paper.md).
//!
//! All motor-side quantities are reflected through the gear to the link side: `θ` is the
//! rotor angle divided by the gear ratio `N`, so `B = J_rotor N²`, the torque limit is the
//! motor torque limit times `N` (at the gear output), friction torques act on `θ` and the
//! Stribeck velocity is in rad/s of `θ̇` (not of the rotor). For a prismatic joint read
//! N/m for N·m/rad, N for N·m, kg for kg·m² and m for rad.
//!
//! [`SeaSpec`] is the raw file; [`SeaSpec::resolve`] checks it against the model's movable
//! joints (in coordinate order) and returns [`SeaJoints`]: the matrices `K_j`, `D_j`, `B`
//! and the per-joint vectors, in that order. Resolution validates everything before it
//! returns anything; every error ([`SeaSpecError`]) names the joint(s) and the field, and
//! the file when the spec was read with [`SeaSpec::from_file`].
//!
//! Which controller needs what:
//! - the damped-SEA torque controller, (20) as corrected in docs/paper.md,
//!   `τ_m = τ_j + B D_j⁻¹ (v − K_j (θ̇ − q̇)) + B q̈`, needs an invertible `D_j`
//!   ([`SeaJoints::damping_inverse`]); a standard SEA (`damping = 0`) resolves but fails
//!   that call with [`SeaSpecError::SingularDamping`] naming the undamped joints;
//! - the standard-SEA controller (29), `τ_m = B K_j⁻¹ (u + u_dob) + τ_j + B q̈`, needs
//!   `K_j⁻¹` ([`SeaJoints::stiffness_inverse`]), which always exists after validation.
//!
//! # File format
//!
//! TOML. Every table rejects unknown keys, so a misspelled field is an error that names it
//! (with toml's line and column). Joint names that are not bare TOML keys (dots, slashes)
//! are quoted: `[joints."arm/joint1"]`.
//!
//! ```toml
//! # Optional: any per-joint field (including the friction and end_stops tables);
//! # used for every joint that omits it.
//! [defaults]
//! motor_torque_limit = 100.0    # ±τ_max [N·m] at the gear output
//! link_damping = 0.01           # D_l [N·m·s/rad]
//!
//! # One table per SEA joint, keyed by the model's joint name.
//! [joints.joint1]
//! stiffness = 500.0             # K_j [N·m/rad], > 0                                  (27)
//! damping = 100.0               # D_j [N·m·s/rad], ≥ 0; 0 for a standard SEA          (27)
//! motor_inertia = 1.62          # B [kg·m²] reflected through the gear (J_rotor·N²), > 0 (25)
//! motor_torque_limit = 100.0    # ±τ_max [N·m] at the gear output, > 0
//! link_damping = 0.01           # D_l [N·m·s/rad], ≥ 0, default 0                     (22)
//!
//! [joints.joint1.friction]      # optional motor-side friction τ_f, all ≥ 0, default 0 (25)
//! coulomb = 0.5                 # τ_c [N·m]
//! static = 0.8                  # τ_s ≥ τ_c [N·m], Stribeck peak; default = coulomb
//! stribeck_velocity = 0.05      # ω_s [rad/s of θ̇], > 0 when static > coulomb
//! viscous = 0.1                 # b [N·m·s/rad]
//!
//! [joints.joint1.end_stops]     # optional link-side end stops, spring-dampers
//! lower = -1.0                  # [rad], < upper
//! upper = 0.0                   # [rad]
//! stiffness = 10000.0           # [N·m/rad], ≥ 0
//! damping = 10.0                # [N·m·s/rad], ≥ 0, default 0
//!
//! [joints.joint2]
//! stiffness = 800.0
//! damping = 0.0                 # standard SEA: resolves, but has no D_j⁻¹
//! motor_inertia = 0.9
//!
//! # Optional full (coupled) matrices. Each one given replaces the diagonal built from
//! # the per-joint entries of that field, which may then be omitted.
//! [matrices]
//! joints = ["joint2", "joint1"] # row/column order below; every model joint exactly once
//! stiffness = [[800.0, -50.0],
//!              [-50.0, 500.0]]  # K_j: symmetric positive definite
//! damping = [[0.0, 0.0],
//!            [0.0, 100.0]]      # D_j: symmetric positive semi-definite
//! motor_inertia = [[0.9, 0.0],
//!                  [0.0, 1.62]] # B: symmetric positive definite
//! ```
//!
//! # Rules
//!
//! - `[joints]` may only name movable joints of the model ([`SeaSpecError::UnknownJoint`]);
//!   a model joint needs no table of its own if `[defaults]` supplies everything.
//! - After defaults, every model joint needs `stiffness`, `damping` and `motor_inertia`
//!   (unless the matching full matrix is given) and `motor_torque_limit`
//!   ([`SeaSpecError::MissingJoints`]).
//! - Defaults merge field by field, also inside `friction` and `end_stops`: a joint has
//!   friction (end stops) if it or `[defaults]` has that table, and each of its omitted
//!   fields comes from the `[defaults]` table. So `[defaults.end_stops]` gives *every*
//!   joint end stops; give them per joint if only some joints have them. End stops need
//!   `lower`, `upper` and `stiffness` after merging.
//! - All numbers must be finite. Signs: see each field. A per-joint value that a full matrix
//!   overrides is ignored (not validated).
//! - Matrices must be n×n in `matrices.joints` order; they are symmetric when
//!   `|A_ij − A_ji| ≤ 1e-9 · max |A|` ([`SYMMETRY_TOLERANCE`]) and are stored symmetrized.
//!   Definiteness is checked on each block of joints coupled by non-zero off-diagonal
//!   entries, so an error names the joints of the offending block: positive definite means
//!   `λ_min > 1e-12 · λ_max` ([`SINGULARITY_TOLERANCE`]), positive semi-definite means
//!   `λ_min ≥ −1e-9 · λ_max`.
//!
//! The 1-DOF rig of the paper's Table I (`K_j` = 500 N·m/rad, `D_j` = 100 N·m·s/rad or 0
//! for the standard SEA, `B` = 1.62 kg·m², motor saturation ±100 N·m, `D_l` = 0.01
//! N·m·s/rad, end stop 10000 N·m/rad and 10 N·m·s/rad; the link inertia `M` = 0.5 kg·m²
//! belongs to the URDF) is `robots/sea_1dof/sea_damped.toml` and `sea_standard.toml`;
//! `docs/sea-spec.md` is the full reference.

// The data flows from the file as written (`format`) through its resolution against the
// model's joints (`resolve`, with the matrix checks of `matrices`) to the result with its
// physics (`joints`). The error type lives with the crate's others, in `crate::error`.
mod format;
mod joints;
mod matrices;
mod resolve;

pub use crate::error::SeaSpecError;
pub use format::{EndStopSpec, FrictionSpec, JointSpec, MatricesSpec, SeaSpec};
pub use joints::{EndStop, MotorFriction, SeaJoints};
pub use matrices::{SINGULARITY_TOLERANCE, SYMMETRY_TOLERANCE};
