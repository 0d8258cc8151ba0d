//! The layer's boundary tests (fmu_export::testing::boundary), run on this FMU: the life
//! cycle (Co-Simulation only: no states), call sequences against the standard's state
//! machine, NaN refused, 16 instances on 16 threads, flat memory.
fmu_export::boundary_tests!(steering_generator::ExportedModel, steering_generator::exports::FUNCTIONS);
