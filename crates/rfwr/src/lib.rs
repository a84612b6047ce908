//! Receptive Field Weighted Regression (RFWR) with recursive least squares.
