//! The layer's boundary tests (fmu_export::testing::boundary), run on this FMU: the life
//! cycle of both interfaces, call sequences against the standard's state machine, NaN refused,
//! 16 instances on 16 threads, flat memory.
fmu_export::boundary_tests!(oscillatable_pack_chassis::ExportedModel, oscillatable_pack_chassis::exports::FUNCTIONS);
