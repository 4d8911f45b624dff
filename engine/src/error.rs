//! The engine's error type.

use std::fmt;

/// Why a Plan cannot be flown.
#[derive(Debug, Clone, PartialEq)]
pub enum EngineError {
    /// The vehicle's strategy is not flyable yet; it is refused rather than flown as another.
    Unsupported { vehicle: String, strategy: String },
    /// A team behaviour is not flyable yet.
    UnsupportedTeam { team: String, kind: String },
    /// A `predict` block (Brownian-bridge 4-D prediction) is not computable yet.
    UnsupportedPrediction { name: String },
    /// The Plan violates an invariant the compiler should have enforced.
    InvalidPlan { message: String },
    /// An entity's state stopped being finite: the flight is stopped there (a NaN position would
    /// make every later distance meaningless). `cause` names the law or parameter.
    NotFinite {
        entity: String,
        t_s: f64,
        cause: String,
    },
}

impl fmt::Display for EngineError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EngineError::Unsupported { vehicle, strategy } => write!(
                f,
                "vehicle `{vehicle}`: guidance strategy `{strategy}` is not flyable by this engine yet (flyable: tps, sch, sim, point-search, gradient, virtual-target, standoff, cmommt)"
            ),
            EngineError::UnsupportedTeam { team, kind } => {
                write!(
                    f,
                    "team `{team}`: team behaviour `{kind}` is not flyable by this engine yet"
                )
            }
            EngineError::UnsupportedPrediction { name } => {
                write!(
                    f,
                    "prediction `{name}`: Brownian-bridge 4-D prediction is not flyable by this engine yet"
                )
            }
            EngineError::InvalidPlan { message } => write!(f, "invalid plan: {message}"),
            EngineError::NotFinite { entity, t_s, cause } => write!(
                f,
                "`{entity}`'s state is not finite at t = {t_s} s ({cause}); the flight is stopped there"
            ),
        }
    }
}

impl std::error::Error for EngineError {}
