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
        }
    }
}

impl std::error::Error for EngineError {}
