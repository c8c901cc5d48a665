//! Closed-form reference approximations (placeholder; being written).
