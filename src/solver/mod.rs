//! Runge–Kutta integrators.
