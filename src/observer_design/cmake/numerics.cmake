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
target_link_libraries(${PROJECT_NAME}_numerics PUBLIC Ceres::ceres ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES} gfortran)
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
