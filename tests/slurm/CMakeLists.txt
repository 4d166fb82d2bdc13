# `legipulate slurm ... --submit` on a real single-node Slurm started by the test itself
# (slurm_test.sh; label "slurm"). Skipped (exit 77, with the reason) where it cannot run: not
# root, or Debian's slurm-wlm and munge not installed (tools/setup.sh installs them).
add_test(NAME slurm/JobArrayMergedEqualsLocalBatch
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/slurm_test.sh $<TARGET_FILE:legipulate>
                 ${PROJECT_SOURCE_DIR})
set_tests_properties(slurm/JobArrayMergedEqualsLocalBatch PROPERTIES
                     LABELS slurm TIMEOUT 1500 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
