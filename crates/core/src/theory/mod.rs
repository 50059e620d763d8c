//! Averaged theory: per-revolution (secular) drifts of the elements under J2 and the sail
//! (the paper's eqs. 4-5 and sec. 4), and the quadrature behind them. Below the control layer
//! that uses it to choose profiles; above the forces it averages.

pub mod averaged;
