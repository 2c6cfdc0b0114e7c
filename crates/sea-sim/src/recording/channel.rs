//! The recorded channels of a run: every name and unit is defined here, once.
//!
//! A row of a recording is, in this order: `time`; each [`JointSignal`] for every joint
//! (`q[joint_a1]`, …, `q[joint_a7]`, `theta[joint_a1]`, …); the contact force of every
//! link that can touch an obstacle (`contact_force[link]`); with a free-flying base, its
//! pose and twist in the world ([`BASE_CHANNELS`]: `base_position[x]`, …,
//! `base_orientation[qw]`, `base_velocity[x]`, …, `base_angular_velocity[z]`); then the
//! channels a controller or an experiment adds ([`Channels::with_custom`]).

use std::fmt;

/// A per-joint signal of a run, recorded at the control rate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum JointSignal {
    /// Link position q (after the step of the previous cycle).
    LinkPosition,
    /// Motor position θ behind the gear.
    MotorPosition,
    /// Link velocity q̇.
    LinkVelocity,
    /// Motor velocity θ̇.
    MotorVelocity,
    /// Joint torque τ_j the spring-damper (27) transmits (the true value).
    JointTorque,
    /// τ_j as the torque sensor reports it (noise, delay).
    MeasuredJointTorque,
    /// The desired joint torque τ_d of the outer loop (τ_m for a controller without one).
    DesiredTorque,
    /// The motor torque command τ_m, after the controller's saturation.
    MotorTorque,
    /// 1 when the joint's motor command was beyond ±τ_max this cycle, else 0.
    Saturated,
    /// Motor-side friction τ_f at the start of the last physics step.
    FrictionTorque,
    /// External joint torque τ_ext (the scenario's disturbance).
    ExternalTorque,
}

/// What a channel measures, which with the joint type gives its unit.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Quantity {
    /// Time \[s\].
    Time,
    /// Joint position \[rad\] or \[m\].
    Position,
    /// Joint velocity [rad/s] or [m/s].
    Velocity,
    /// Joint torque [N·m] or force \[N\].
    Torque,
    /// A 0/1 flag.
    Flag,
    /// A force \[N\].
    Force,
}

impl Quantity {
    /// The SI unit, for a rotational (revolute, continuous) or a translational (prismatic)
    /// joint.
    pub fn unit(self, rotational: bool) -> &'static str {
        match (self, rotational) {
            (Quantity::Time, _) => "s",
            (Quantity::Position, true) => "rad",
            (Quantity::Position, false) => "m",
            (Quantity::Velocity, true) => "rad/s",
            (Quantity::Velocity, false) => "m/s",
            (Quantity::Torque, true) => "N·m",
            (Quantity::Torque, false) => "N",
            (Quantity::Flag, _) => "1",
            (Quantity::Force, _) => "N",
        }
    }
}

impl JointSignal {
    /// Every joint signal, in recording order.
    pub const ALL: [JointSignal; 11] = [
        JointSignal::LinkPosition,
        JointSignal::MotorPosition,
        JointSignal::LinkVelocity,
        JointSignal::MotorVelocity,
        JointSignal::JointTorque,
        JointSignal::MeasuredJointTorque,
        JointSignal::DesiredTorque,
        JointSignal::MotorTorque,
        JointSignal::Saturated,
        JointSignal::FrictionTorque,
        JointSignal::ExternalTorque,
    ];

    /// The key of the column names, `KEY[joint]` (`q`, `theta`, `tau_j`, …).
    pub const fn key(self) -> &'static str {
        match self {
            JointSignal::LinkPosition => "q",
            JointSignal::MotorPosition => "theta",
            JointSignal::LinkVelocity => "qd",
            JointSignal::MotorVelocity => "thetad",
            JointSignal::JointTorque => "tau_j",
            JointSignal::MeasuredJointTorque => "tau_j_measured",
            JointSignal::DesiredTorque => "tau_d",
            JointSignal::MotorTorque => "tau_m",
            JointSignal::Saturated => "saturated",
            JointSignal::FrictionTorque => "tau_f",
            JointSignal::ExternalTorque => "tau_ext",
        }
    }

    /// What it measures.
    pub const fn quantity(self) -> Quantity {
        match self {
            JointSignal::LinkPosition | JointSignal::MotorPosition => Quantity::Position,
            JointSignal::LinkVelocity | JointSignal::MotorVelocity => Quantity::Velocity,
            JointSignal::Saturated => Quantity::Flag,
            _ => Quantity::Torque,
        }
    }

    /// The signal whose key is `key`.
    pub fn from_key(key: &str) -> Option<JointSignal> {
        Self::ALL.into_iter().find(|s| s.key() == key)
    }

    fn position(self) -> usize {
        self as usize
    }
}

/// One column of a recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Channel {
    /// Time \[s\].
    Time,
    /// A signal of joint `joint` (coordinate index).
    Joint(JointSignal, usize),
    /// Total contact force magnitude on contact link `link` (index into
    /// [`Channels::contact_links`]) \[N\].
    ContactForce(usize),
    /// Component `index` of a free-flying base's state ([`BASE_CHANNELS`]).
    Base(usize),
    /// Custom channel `index` (into [`Channels::custom`]).
    Custom(usize),
}

/// The columns of a free-flying base, name and unit, in recording order: the position of
/// its frame's origin, its orientation as a unit quaternion (x y z w, base → world), the
/// velocity of its origin and its angular velocity, all in the world frame
/// ([`crate::BaseState`]).
pub const BASE_CHANNELS: [(&str, &str); 13] = [
    ("base_position[x]", "m"),
    ("base_position[y]", "m"),
    ("base_position[z]", "m"),
    ("base_orientation[qx]", "1"),
    ("base_orientation[qy]", "1"),
    ("base_orientation[qz]", "1"),
    ("base_orientation[qw]", "1"),
    ("base_velocity[x]", "m/s"),
    ("base_velocity[y]", "m/s"),
    ("base_velocity[z]", "m/s"),
    ("base_angular_velocity[x]", "rad/s"),
    ("base_angular_velocity[y]", "rad/s"),
    ("base_angular_velocity[z]", "rad/s"),
];

/// A channel added by a controller or an experiment: its name and unit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CustomChannel {
    /// Column name (unique in the recording).
    pub name: String,
    /// SI unit, e.g. `"m"`; `"1"` for a pure number.
    pub unit: String,
}

impl CustomChannel {
    /// A channel `name` in `unit`.
    pub fn new(name: impl Into<String>, unit: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            unit: unit.into(),
        }
    }
}

/// The layout of a recording's rows: joints (with their kind), contact links, a
/// free-flying base and custom channels. Names and units come from here only.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Channels {
    joints: Vec<String>,
    rotational: Vec<bool>,
    contact_links: Vec<String>,
    floating: bool,
    custom: Vec<CustomChannel>,
}

/// A channel a recording does not have.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("the recording has no channel '{name}'")]
pub struct MissingChannel {
    /// The name that was asked for.
    pub name: String,
}

impl Channels {
    /// The channels of a robot's run: `joints` with whether each is rotational (revolute,
    /// continuous) or translational (prismatic), and the links that can touch an obstacle.
    ///
    /// # Panics
    /// If `joints` and `rotational` differ in length.
    pub fn new(joints: Vec<String>, rotational: Vec<bool>, contact_links: Vec<String>) -> Self {
        assert_eq!(joints.len(), rotational.len(), "one joint kind per joint");
        Self {
            joints,
            rotational,
            contact_links,
            floating: false,
            custom: Vec::new(),
        }
    }

    /// The same, with (`true`) or without the columns of a free-flying base
    /// ([`BASE_CHANNELS`]).
    pub fn with_base(mut self, floating: bool) -> Self {
        self.floating = floating;
        self
    }

    /// True when the rows carry a free-flying base's state.
    pub fn has_base(&self) -> bool {
        self.floating
    }

    fn base_len(&self) -> usize {
        if self.floating {
            BASE_CHANNELS.len()
        } else {
            0
        }
    }

    /// Only `time` and `custom` channels (a table derived from a run, say).
    pub fn custom_only(custom: Vec<CustomChannel>) -> Self {
        Self::default().with_custom(custom)
    }

    /// The same, with `custom` channels appended.
    pub fn with_custom(mut self, custom: Vec<CustomChannel>) -> Self {
        self.custom.extend(custom);
        self
    }

    /// Joint names, in coordinate order.
    pub fn joints(&self) -> &[String] {
        &self.joints
    }

    /// Per joint, whether it is rotational (revolute, continuous) rather than prismatic.
    pub fn rotational(&self) -> &[bool] {
        &self.rotational
    }

    /// The links whose contact force is recorded.
    pub fn contact_links(&self) -> &[String] {
        &self.contact_links
    }

    /// The custom channels.
    pub fn custom(&self) -> &[CustomChannel] {
        &self.custom
    }

    /// Number of columns.
    pub fn len(&self) -> usize {
        1 + JointSignal::ALL.len() * self.joints.len()
            + self.contact_links.len()
            + self.base_len()
            + self.custom.len()
    }

    /// True for no columns but time (never: time is always there). Present for the
    /// `len`/`is_empty` pair.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Column index of `channel`, if the layout has it.
    pub fn index(&self, channel: Channel) -> Option<usize> {
        let n = self.joints.len();
        let joint_end = 1 + JointSignal::ALL.len() * n;
        match channel {
            Channel::Time => Some(0),
            Channel::Joint(signal, j) if j < n => Some(1 + signal.position() * n + j),
            Channel::ContactForce(c) if c < self.contact_links.len() => Some(joint_end + c),
            Channel::Base(k) if k < self.base_len() => {
                Some(joint_end + self.contact_links.len() + k)
            }
            Channel::Custom(k) if k < self.custom.len() => {
                Some(joint_end + self.contact_links.len() + self.base_len() + k)
            }
            _ => None,
        }
    }

    /// The channel of column `index`.
    pub fn channel(&self, index: usize) -> Option<Channel> {
        let n = self.joints.len();
        let joint_end = 1 + JointSignal::ALL.len() * n;
        let contact_end = joint_end + self.contact_links.len();
        let base_end = contact_end + self.base_len();
        match index {
            0 => Some(Channel::Time),
            i if i < joint_end => {
                let k = i - 1;
                Some(Channel::Joint(JointSignal::ALL[k / n], k % n))
            }
            i if i < contact_end => Some(Channel::ContactForce(i - joint_end)),
            i if i < base_end => Some(Channel::Base(i - contact_end)),
            i if i < base_end + self.custom.len() => Some(Channel::Custom(i - base_end)),
            _ => None,
        }
    }

    /// The column name of `channel` (`time`, `q[joint]`, `contact_force[link]`, a custom
    /// name).
    pub fn name(&self, channel: Channel) -> String {
        match channel {
            Channel::Time => "time".into(),
            Channel::Joint(signal, j) => format!("{}[{}]", signal.key(), self.joints[j]),
            Channel::ContactForce(c) => format!("contact_force[{}]", self.contact_links[c]),
            Channel::Base(k) => BASE_CHANNELS[k].0.into(),
            Channel::Custom(k) => self.custom[k].name.clone(),
        }
    }

    /// The SI unit of `channel`.
    pub fn unit(&self, channel: Channel) -> &str {
        match channel {
            Channel::Time => Quantity::Time.unit(true),
            Channel::Joint(signal, j) => signal.quantity().unit(self.rotational[j]),
            Channel::ContactForce(_) => Quantity::Force.unit(true),
            Channel::Base(k) => BASE_CHANNELS[k].1,
            Channel::Custom(k) => &self.custom[k].unit,
        }
    }

    /// Every channel, in column order.
    pub fn iter(&self) -> impl Iterator<Item = Channel> + '_ {
        (0..self.len()).filter_map(|i| self.channel(i))
    }

    /// Every column name, in column order.
    pub fn names(&self) -> impl Iterator<Item = String> + '_ {
        self.iter().map(|c| self.name(c))
    }

    /// The channel named `name` (`time`, `KEY[joint]`, `contact_force[link]`, a custom
    /// name).
    pub fn find(&self, name: &str) -> Result<Channel, MissingChannel> {
        let missing = || MissingChannel {
            name: name.to_string(),
        };
        if name == "time" {
            return Ok(Channel::Time);
        }
        if let Some(k) = self.custom.iter().position(|c| c.name == name) {
            return Ok(Channel::Custom(k));
        }
        if let Some(k) = BASE_CHANNELS.iter().position(|(n, _)| *n == name) {
            return match self.floating {
                true => Ok(Channel::Base(k)),
                false => Err(missing()),
            };
        }
        let (key, inner) = name
            .strip_suffix(']')
            .and_then(|s| s.split_once('['))
            .ok_or_else(missing)?;
        if key == "contact_force" {
            return self
                .contact_links
                .iter()
                .position(|l| l == inner)
                .map(Channel::ContactForce)
                .ok_or_else(missing);
        }
        let signal = JointSignal::from_key(key).ok_or_else(missing)?;
        self.joint(signal, inner)
    }

    /// The channel of `signal` for the joint named `joint`.
    pub fn joint(&self, signal: JointSignal, joint: &str) -> Result<Channel, MissingChannel> {
        self.joints
            .iter()
            .position(|j| j == joint)
            .map(|j| Channel::Joint(signal, j))
            .ok_or_else(|| MissingChannel {
                name: format!("{}[{joint}]", signal.key()),
            })
    }
}

impl fmt::Display for JointSignal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.key())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_joints() -> Channels {
        Channels::new(
            vec!["a".into(), "b".into()],
            vec![true, false],
            vec!["tool".into()],
        )
        .with_custom(vec![CustomChannel::new("ee_x", "m")])
    }

    /// Index and channel are inverse over the whole layout, and names resolve back to
    /// their channel: the layout is defined once and read both ways.
    #[test]
    fn layout_round_trips() {
        let c = two_joints();
        assert_eq!(c.len(), 1 + 11 * 2 + 1 + 1);
        for i in 0..c.len() {
            let ch = c.channel(i).unwrap();
            assert_eq!(c.index(ch), Some(i));
            assert_eq!(c.find(&c.name(ch)).unwrap(), ch);
        }
        assert_eq!(c.channel(c.len()), None);
        let names: Vec<String> = c.names().collect();
        assert_eq!(names[..4], ["time", "q[a]", "q[b]", "theta[a]"]);
        assert_eq!(names[names.len() - 2..], ["contact_force[tool]", "ee_x"]);
    }

    /// With a free-flying base the 13 base columns sit between the contact forces and the
    /// custom channels, and the layout still round-trips; without one, their names are
    /// missing channels.
    #[test]
    fn base_columns_round_trip() {
        let fixed = two_joints();
        assert!(fixed.find("base_position[z]").is_err());
        let c = two_joints().with_base(true);
        assert_eq!(c.len(), fixed.len() + 13);
        for i in 0..c.len() {
            let ch = c.channel(i).unwrap();
            assert_eq!(c.index(ch), Some(i));
            assert_eq!(c.find(&c.name(ch)).unwrap(), ch);
        }
        let names: Vec<String> = c.names().collect();
        assert_eq!(names[names.len() - 14], "base_position[x]");
        assert_eq!(names[names.len() - 2], "base_angular_velocity[z]");
        assert_eq!(c.unit(c.find("base_velocity[y]").unwrap()), "m/s");
    }

    /// Units follow the joint type: a prismatic joint's position is in metres and its
    /// torque is a force.
    #[test]
    fn units_follow_the_joint_kind() {
        let c = two_joints();
        let unit = |s, j| c.unit(Channel::Joint(s, j)).to_string();
        assert_eq!(unit(JointSignal::LinkPosition, 0), "rad");
        assert_eq!(unit(JointSignal::LinkPosition, 1), "m");
        assert_eq!(unit(JointSignal::MotorVelocity, 1), "m/s");
        assert_eq!(unit(JointSignal::JointTorque, 0), "N·m");
        assert_eq!(unit(JointSignal::JointTorque, 1), "N");
        assert_eq!(unit(JointSignal::Saturated, 0), "1");
        assert_eq!(c.unit(Channel::ContactForce(0)), "N");
        assert_eq!(c.unit(Channel::Custom(0)), "m");
    }

    /// A name that is not in the layout is an error naming it, never another channel.
    #[test]
    fn unknown_names_are_errors() {
        let c = two_joints();
        for bad in ["tau_j[c]", "tau_x[a]", "contact_force[base]", "q", "q[a"] {
            assert_eq!(c.find(bad).unwrap_err().name, bad);
        }
    }
}
