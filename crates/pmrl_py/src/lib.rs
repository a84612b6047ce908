//! PyO3 bindings (placeholder).
