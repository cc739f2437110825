# The MPI executor and `mpirun -np N fopid tune` (fopid/tuner/mpi.hpp, docs/scaling.md), run on
# localhost with OpenMPI's mpirun. The flags let it run as root (CI containers), with more ranks
# than cores, unbound, and over shared memory only (no network in a container): btl self,vader
# without the single-copy mechanism, which needs ptrace rights a container may not grant.
set(MPI_CXX_SKIP_MPICXX TRUE)
find_package(MPI REQUIRED COMPONENTS CXX)  # MPIEXEC_EXECUTABLE
set(FOPID_MPIRUN_FLAGS --allow-run-as-root --oversubscribe --bind-to none --mca btl self,vader
    --mca btl_vader_single_copy_mechanism none)
# OpenMPI keeps its runtime's allocations until exit, in plugins it has unloaded by then, so
# LeakSanitizer (scripts/test.sh --sanitize) reports them with unknown modules that no
# suppression can name: the processes these tests start run with detect_leaks=0 (ASan's other
# checks and UBSan stay on; the leak check covers fopid tune without mpirun in tests/tuner and
# tests/exit_codes).
set(FOPID_MPI_TEST_ENV "ASAN_OPTIONS=abort_on_error=1:detect_leaks=0")

# The executor alone: run() against a ThreadExecutor, collective errors (1 and 2 ranks).
add_executable(test_mpi_executor test_mpi_executor.cpp)
target_link_libraries(test_mpi_executor PRIVATE GTest::gtest fopid_tuner)
fopid_project_warnings(test_mpi_executor)
foreach(np 1 2)
  add_test(NAME mpi.Executor.np${np}
           COMMAND ${MPIEXEC_EXECUTABLE} ${MPIEXEC_NUMPROC_FLAG} ${np} ${FOPID_MPIRUN_FLAGS}
                   $<TARGET_FILE:test_mpi_executor>)
  set_tests_properties(mpi.Executor.np${np} PROPERTIES TIMEOUT 60
                       ENVIRONMENT "${FOPID_MPI_TEST_ENV}")
endforeach()

# `mpirun -np N fopid tune`: the same result for any rank and thread count, a wrong launch and a
# rank dying mid-run end with an error on every rank, never a hang (each command has a deadline).
fopid_add_gtest(test_mpi_tune SOURCES test_mpi_tune.cpp LIBS nlohmann_json::nlohmann_json)
list(JOIN FOPID_MPIRUN_FLAGS "|" mpirun_flags)
target_compile_definitions(test_mpi_tune PRIVATE
  "FOPID_MPIRUN=\"${MPIEXEC_EXECUTABLE}|${mpirun_flags}\"")
add_dependencies(test_mpi_tune fopid)
