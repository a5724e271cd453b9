//! Benchmarks that print tables of ratios measured in one run (`mujoco-train bench ...`).
pub mod checkpoint;
pub mod kernels;
pub mod parallel;
pub mod physics;
pub mod pixels;
pub mod train;
