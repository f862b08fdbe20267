# Command-line tests are in tests/unit/test_cli.cc.

# FEM rank-count invariance: the same scene with 1 and 2 MPI ranks; the
# 2-rank run compares its receiver traces with the 1-rank ones (1e-10
# relative, see FEMParallel.RankInvariance in tests/unit/test_fem.cc).
find_program(MPIEXEC_PROGRAM NAMES mpirun mpiexec)
if(MPIEXEC_PROGRAM)
  set(FEM_MPI_DIR ${CMAKE_BINARY_DIR}/tests/fem_mpi)
  set(FEM_MPI_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    ELASTOSPH_FEM_MPI_DIR=${FEM_MPI_DIR})
  foreach(np 1 2)
    add_test(NAME fem_mpi_np${np}
      COMMAND ${MPIEXEC_PROGRAM} -np ${np} --oversubscribe
        $<TARGET_FILE:elastosph_unit_tests>
        --gtest_filter=FEMParallel.RankInvariance)
    set_tests_properties(fem_mpi_np${np} PROPERTIES
      ENVIRONMENT "${FEM_MPI_ENV}" LABELS "regression;mpi" TIMEOUT 300)
  endforeach()
  set_tests_properties(fem_mpi_np1 PROPERTIES FIXTURES_SETUP fem_mpi_reference)
  set_tests_properties(fem_mpi_np2 PROPERTIES FIXTURES_REQUIRED fem_mpi_reference)

  # Fixed faces and free-surface points on the L-shaped Gmsh mesh
  # (tests/data/l_shape.msh) on 2 and 3 ranks: the corner receivers equal
  # the prescribed displacement, the surface has all its points; and a
  # failure on one rank stops the others (a hang before: hence the short
  # timeout).
  foreach(np 2 3)
    add_test(NAME fem_mpi_fixed_np${np}
      COMMAND ${MPIEXEC_PROGRAM} -np ${np} --oversubscribe
        $<TARGET_FILE:elastosph_unit_tests>
        --gtest_filter=FEMParallel.FixedFacesOnEveryRank:FEMParallel.FailureStopsEveryRank)
    set_tests_properties(fem_mpi_fixed_np${np} PROPERTIES
      ENVIRONMENT "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
      LABELS "regression;mpi" TIMEOUT 120)
  endforeach()
endif()

# The scene from standard input under mpirun: only rank 0 has the standard
# input, so it hands the text to the others (before, they parsed an empty
# scene, left, and rank 0 waited for them in the FEM forever). The same
# scene is run from a file first (fixture), on as many ranks, and
# FEMParallel.StdinMatchesFile compares the receiver traces (1e-10 of their
# largest value). Each run first removes its old output, so a run that
# writes nothing cannot pass on a previous one's files.
if(MPIEXEC_PROGRAM)
  set(STDIN_DIR ${CMAKE_BINARY_DIR}/tests/fem_mpi_stdin)
  set(STDIN_SCENE "cat '${CMAKE_SOURCE_DIR}/prm/lamb_3d_fem.prm'; printf 'subsection FEM\\n set Cell size = 1\\nend\\nsubsection Time\\n set End time = 1\\nend\\nsubsection Output\\n set Plot = false\\n set Directory = ${STDIN_DIR}/'")
  set(STDIN_ENV
    OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1
    ELASTOSPH_FEM_STDIN_DIR=${STDIN_DIR})
  add_test(NAME fem_mpi_stdin_file
    COMMAND sh -c "rm -rf '${STDIN_DIR}' && mkdir -p '${STDIN_DIR}' && { ${STDIN_SCENE}; printf 'file\\nend\\n'; } > '${STDIN_DIR}/scene.prm' && '${MPIEXEC_PROGRAM}' -np 2 --oversubscribe '$<TARGET_FILE:elastosph>' '${STDIN_DIR}/scene.prm'")
  add_test(NAME fem_mpi_stdin
    COMMAND sh -c "rm -rf '${STDIN_DIR}/stdin' && { ${STDIN_SCENE}; printf 'stdin\\nend\\n'; } | '${MPIEXEC_PROGRAM}' -np 2 --oversubscribe '$<TARGET_FILE:elastosph>' - && '$<TARGET_FILE:elastosph_unit_tests>' --gtest_filter=FEMParallel.StdinMatchesFile")
  set_tests_properties(fem_mpi_stdin_file fem_mpi_stdin PROPERTIES
    ENVIRONMENT "${STDIN_ENV}" TIMEOUT 120 LABELS "regression;mpi")
  set_tests_properties(fem_mpi_stdin_file PROPERTIES
    FIXTURES_SETUP fem_mpi_stdin_reference)
  set_tests_properties(fem_mpi_stdin PROPERTIES
    FIXTURES_REQUIRED fem_mpi_stdin_reference)
endif()
