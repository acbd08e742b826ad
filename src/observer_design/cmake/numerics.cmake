# Owned by the numerics part of observer_design (numerics.h): its library and its tests.
# Included from CMakeLists.txt after catkin_package() and the find_package() calls.
add_library(observer_design_numerics
  # src/numerics/<file>.cpp ...
)
target_include_directories(observer_design_numerics PUBLIC include ${EIGEN3_INCLUDE_DIR})
target_link_libraries(observer_design_numerics PUBLIC Ceres::ceres ${SLICOT_LIBRARY} ${LAPACK_LIBRARIES} ${BLAS_LIBRARIES} gfortran)
target_compile_options(observer_design_numerics PRIVATE -Wall -Wextra -Werror)

if(CATKIN_ENABLE_TESTING)
  # catkin_add_gtest(test_numerics_<topic> test/test_numerics_<topic>.cpp)
  # target_link_libraries(test_numerics_<topic> observer_design_numerics)
endif()
