//! Monte Carlo collision engine (placeholder; being written).
