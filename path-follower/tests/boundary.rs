//! The layer's boundary tests (fmu_export::testing::boundary), run on this FMU: both life
//! cycles (Co-Simulation and Model Exchange: the steering-wheel angle is a state), call
//! sequences against the standard's state machine, NaN refused, 16 instances on 16 threads,
//! flat memory.
fmu_export::boundary_tests!(path_follower::ExportedModel, path_follower::exports::FUNCTIONS);
