# A sweep through a single-node Slurm (slurmctld, slurmd, munge) started on this machine:
# the same digests as the local run. Skipped (77) only if the daemons cannot start here.
add_test(NAME records.slurm_sweep
  COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/slurm_sweep_test.sh $<TARGET_FILE:scole> ${SCOLE_SOURCE_DIR})
set_tests_properties(records.slurm_sweep PROPERTIES TIMEOUT 400 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
