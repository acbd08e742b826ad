# Owned by the numerics part of observer_design (numerics.h): its library and its tests.
# Included from CMakeLists.txt after catkin_package() and the find_package() calls.
add_library(${PROJECT_NAME}_numerics
  src/numerics/closed_loop.cpp
  src/numerics/fixed_modes.cpp
  src/numerics/linear_algebra.cpp
  src/numerics/observer_approximate.cpp
  src/numerics/observer_kronecker.cpp
  src/numerics/observer_polewise.cpp
  src/numerics/slicot_routines.cpp
)
target_include_directories(${PROJECT_NAME}_numerics PUBLIC include ${EIGEN3_INCLUDE_DIR})
# BLAS and LAPACK: Debian's single-threaded OpenBLAS, linked by path (whatever the libblas.so.3 alternative
# points to) and first, so that its symbols come before those of the ATLAS that Ceres' link interface brings.
# It is faster than ATLAS for the large chains (bench/RESULTS.md); single-threaded because the machines have
# 2 cores shared by builds and simulations.
find_library(OPENBLAS_SERIAL_LIBRARY NAMES libopenblas.so.0
             PATHS /usr/lib/${CMAKE_LIBRARY_ARCHITECTURE}/openblas-serial NO_DEFAULT_PATH REQUIRED)
target_link_libraries(${PROJECT_NAME}_numerics PUBLIC ${OPENBLAS_SERIAL_LIBRARY} Ceres::ceres ${SLICOT_LIBRARY} gfortran)
# The devel space finds it through the build RPATH; the install keeps that directory too.
set_target_properties(${PROJECT_NAME}_numerics PROPERTIES INSTALL_RPATH_USE_LINK_PATH TRUE)
target_compile_options(${PROJECT_NAME}_numerics PRIVATE -Wall -Wextra -Werror)

if(CATKIN_ENABLE_TESTING)
  # Small models (the paper's Section 4 example, N-robot chains) are built inline: test/test_numerics_models.h.
  foreach(topic linalg slicot observers chain)
    catkin_add_gtest(test_numerics_${topic} test/test_numerics_${topic}.cpp)
    target_link_libraries(test_numerics_${topic} ${PROJECT_NAME}_numerics)
    target_compile_options(test_numerics_${topic} PRIVATE -Wall -Wextra -Werror)
  endforeach()
  # Timing printout on N-robot chains (prints figures, never fails): built with `tests`, run by hand.
  add_executable(test_numerics_timing EXCLUDE_FROM_ALL test/test_numerics_timing.cpp)
  target_link_libraries(test_numerics_timing ${PROJECT_NAME}_numerics)
  target_compile_options(test_numerics_timing PRIVATE -Wall -Wextra -Werror)
  add_dependencies(tests test_numerics_timing)
endif()
