"""The demonstration's library: the paper reproduced through the packaged FMU with fmpy.

Modules: driver (the FMU through FMU2Slave), frequency_response, iso7401, step_steer,
pack_design, equivalent_inertia, paper (the paper's numbers), plots, report, sweep (parameter
studies on Dask). See demo/README.md.
"""
