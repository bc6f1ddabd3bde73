cmake_minimum_required(VERSION 3.25)
project(chuteflow VERSION 0.1.0 LANGUAGES CXX)

# chuteflow: a DEM workflow pipeline for granular chute-flow rheology.
# Libraries, one per folder: dem (engine), db (catalog), fit (rheology laws, fits,
# predictions), pipeline (stages, workflows, report). Executables are thin mains.

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(CHUTEFLOW_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(CHUTEFLOW_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(CHUTEFLOW_BUILD_TESTS "Build the GoogleTest suite" ON)
option(CHUTEFLOW_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(CHUTEFLOW_FUZZ "Build the libFuzzer targets in fuzz/ (clang; ASan + UBSan)" OFF)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

# Dependencies: Debian packages only, nothing fetched.
find_package(SQLite3 REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(Ceres REQUIRED)
find_package(CLI11 CONFIG REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(Threads REQUIRED)
# Boost.Math (header-only): bracketing root finders (TOMS 748) for the restitution calibration
# and for predict's inertial-number roots.
find_package(Boost 1.74 REQUIRED)
# OpenSSL's EVP: SHA-256, the hash of run identity and of the artifact store.
find_package(OpenSSL REQUIRED)
find_package(ZLIB REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)

# Warnings and sanitizers apply to chuteflow's own targets through this interface target.
add_library(chuteflow_options INTERFACE)
add_library(chuteflow::options ALIAS chuteflow_options)
target_compile_options(chuteflow_options INTERFACE -Wall -Wextra -Wpedantic)
if(CHUTEFLOW_WERROR)
  target_compile_options(chuteflow_options INTERFACE -Werror)
endif()
if(CHUTEFLOW_SANITIZE)
  target_compile_options(chuteflow_options INTERFACE -fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  target_link_options(chuteflow_options INTERFACE -fsanitize=address,undefined)
endif()
if(CHUTEFLOW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "CHUTEFLOW_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++)")
  endif()
  target_compile_options(chuteflow_options INTERFACE
    -fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
    -fno-sanitize-recover=undefined)
  target_link_options(chuteflow_options INTERFACE -fsanitize=address,undefined)
endif()
# Headers are included as "dem/...", "db/...", "fit/...", "pipeline/...".
target_include_directories(chuteflow_options INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(chuteflow_options INTERFACE Boost::headers)
target_compile_definitions(chuteflow_options INTERFACE CHUTEFLOW_VERSION="${PROJECT_VERSION}")

add_subdirectory(core)
add_subdirectory(dem)
add_subdirectory(db)
add_subdirectory(fit)
add_subdirectory(pipeline)

if(CHUTEFLOW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_subdirectory(tests)
endif()
if(CHUTEFLOW_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(CHUTEFLOW_FUZZ)
  add_subdirectory(fuzz)
endif()
