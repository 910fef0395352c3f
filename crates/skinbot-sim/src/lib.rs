//! skinbot-sim
