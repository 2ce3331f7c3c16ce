//! Plant kinds: one file per kind, each one type that checks its fields, builds
//! its plant and the constraint model of a variant for it ([`PlantKind`]), and
//! one registry (`plant_kinds!` below) that names them all.

use serde::Deserialize;

mod cartesian_robot;
mod damped_robot;
mod integrator_chain;
mod kind;
mod models;
pub mod robot;

pub use kind::PlantKind;

/// The registry of plant kinds: `"name" => Variant(module::Type)`, one line per
/// kind. It generates [`PlantSpec`] (read from `kind = "name"`),
/// [`PlantSpec::KINDS`], [`PlantSpec::kind`] and [`PlantSpec::kind_mut`].
macro_rules! plant_kinds {
    ($($name:literal => $variant:ident($module:ident::$kind:ident),)*) => {
        $(pub use $module::$kind;)*

        /// The plant (SPEC 7); `kind = "..."` names one ([`PlantSpec::KINDS`]).
        #[derive(Clone, Debug, PartialEq, Deserialize)]
        pub enum PlantSpec {
            $(
                #[doc = concat!("`kind = \"", $name, "\"`, see [`", stringify!($kind), "`].")]
                #[serde(rename = $name)]
                $variant($kind),
            )*
        }

        impl PlantSpec {
            /// The kinds, as written in `kind = "..."`, in the parser's order.
            pub const KINDS: &'static [&'static str] = &[$($name,)*];

            /// The kind's behaviour.
            pub fn kind(&self) -> &dyn PlantKind {
                match self {
                    $(PlantSpec::$variant(kind) => kind,)*
                }
            }

            /// The kind's behaviour, to load its files ([`PlantKind::load`]).
            pub fn kind_mut(&mut self) -> &mut dyn PlantKind {
                match self {
                    $(PlantSpec::$variant(kind) => kind,)*
                }
            }
        }
    };
}

plant_kinds! {
    "cartesian_robot" => CartesianRobot(cartesian_robot::CartesianRobotSpec),
    "damped_robot" => DampedRobot(damped_robot::DampedRobotSpec),
    "integrator_chain" => IntegratorChain(integrator_chain::IntegratorChainSpec),
    "robot" => Robot(robot::RobotSpec),
}

impl PlantSpec {
    /// The robot arm, for the plant kind `robot`.
    pub fn robot(&self) -> Option<&robot::RobotSpec> {
        match self {
            PlantSpec::Robot(robot) => Some(robot),
            _ => None,
        }
    }

    /// Number of axes `p` (output dimension and input dimension).
    pub fn axes(&self) -> usize {
        self.kind().axes()
    }
}
