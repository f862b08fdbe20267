# ElastoSPH: very-weak-form SPH and a deal.II FEM reference for linear elastic
# waves. Release build by default; hot loops compiled for the host CPU.
cmake_minimum_required(VERSION 3.13)

find_package(deal.II 9.4 REQUIRED
  HINTS ${deal.II_DIR} ${DEAL_II_DIR} $ENV{DEAL_II_DIR} /usr/share/cmake/deal.II)

if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Release or Debug" FORCE)
endif()
deal_ii_initialize_cached_variables()
project(ElastoSPH VERSION 0.1 LANGUAGES CXX)

option(ELASTOSPH_NATIVE "Compile with -march=native (AVX-512 on Zen 5)" ON)
option(ELASTOSPH_TESTS "Build the test suite" ON)
option(ELASTOSPH_BENCHMARKS "Build the Google Benchmark programs" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(OpenMP REQUIRED)

set(ELASTOSPH_FLAGS -Wall -Wextra -Wno-unused-parameter)
if(ELASTOSPH_NATIVE)
  list(APPEND ELASTOSPH_FLAGS -march=native)
endif()

# The library: every source/<area>/*.cc except the application mains.
file(GLOB ELASTOSPH_LIB_SOURCES CONFIGURE_DEPENDS
  ${CMAKE_SOURCE_DIR}/source/*/*.cc)
list(FILTER ELASTOSPH_LIB_SOURCES EXCLUDE REGEX "/source/apps/")
add_library(elastosph_lib SHARED ${ELASTOSPH_LIB_SOURCES})
set_target_properties(elastosph_lib PROPERTIES OUTPUT_NAME elastosph)
target_include_directories(elastosph_lib PUBLIC ${CMAKE_SOURCE_DIR}/include)
target_compile_options(elastosph_lib PRIVATE ${ELASTOSPH_FLAGS})
# The SIMD matrix-free FEM operator (source/fem/simd_width.h) instantiates
# deal.II's kernels of every degree: hidden, so that the dynamic loader
# neither exports nor looks up their symbols at every start of the program.
set_source_files_properties(
  ${CMAKE_SOURCE_DIR}/source/fem/matrix_free_operator.cc
  ${CMAKE_SOURCE_DIR}/source/fem/matrix_free_kernels_2d.cc
  ${CMAKE_SOURCE_DIR}/source/fem/matrix_free_kernels_3d.cc
  PROPERTIES COMPILE_OPTIONS "-fvisibility=hidden;-fvisibility-inlines-hidden")
target_compile_definitions(elastosph_lib PUBLIC
  ELASTOSPH_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
target_link_libraries(elastosph_lib Eigen3::Eigen OpenMP::OpenMP_CXX)
deal_ii_setup_target(elastosph_lib)

function(elastosph_app name source)
  add_executable(${name} ${source})
  target_compile_options(${name} PRIVATE ${ELASTOSPH_FLAGS})
  target_link_libraries(${name} elastosph_lib)
  target_compile_definitions(${name} PRIVATE
    ELASTOSPH_VERSION="${PROJECT_VERSION}"
    ELASTOSPH_NATIVE_BUILD=$<BOOL:${ELASTOSPH_NATIVE}>)
  deal_ii_setup_target(${name})
endfunction()

elastosph_app(elastosph source/apps/elastosph.cc)
if(EXISTS ${CMAKE_SOURCE_DIR}/source/apps/elastosph_lamb.cc)
  elastosph_app(elastosph-lamb source/apps/elastosph_lamb.cc)
endif()

if(ELASTOSPH_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
