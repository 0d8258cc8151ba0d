//! FMI 2.0 Co-Simulation FMU of an electric-vehicle chassis whose battery pack swings in yaw.
pub mod model;
