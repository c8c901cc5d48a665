//! Gauss quadrature rules (placeholder; being written).
