cmake_minimum_required(VERSION 3.18)
if(NOT DEFINED SKBUILD_PROJECT_VERSION)  # a plain CMake build (e.g. the sanitizer job)
  file(STRINGS "${CMAKE_CURRENT_SOURCE_DIR}/pyproject.toml" _v REGEX "^version = ")
  string(REGEX REPLACE "^version = \"([^\"]+)\".*" "\\1" SKBUILD_PROJECT_VERSION "${_v}")
endif()
project(wetdem LANGUAGES CXX VERSION ${SKBUILD_PROJECT_VERSION})

option(WETDEM_OPENMP "Build with OpenMP threading" ON)
option(WETDEM_NATIVE "Tune for the build machine (-march=native); not portable" OFF)
option(WETDEM_SANITIZE "Build with AddressSanitizer + UndefinedBehaviorSanitizer" OFF)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

find_package(Python REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 CONFIG REQUIRED)

# Eigen: the system's if present, else the one from PyPI (cmeel-eigen), whose CMake config
# lies under <site-packages>/cmeel.prefix of whichever environment runs the build.
execute_process(
  COMMAND "${Python_EXECUTABLE}" -c
    "import os, sys; print(';'.join(p + '/cmeel.prefix' for p in sys.path if os.path.isdir(p + '/cmeel.prefix')))"
  OUTPUT_VARIABLE WETDEM_CMEEL_PREFIX OUTPUT_STRIP_TRAILING_WHITESPACE)
find_package(Eigen3 3.3 CONFIG REQUIRED HINTS ${WETDEM_CMEEL_PREFIX})
message(STATUS "wetdem: Eigen ${Eigen3_VERSION} from ${Eigen3_DIR}")

file(GLOB WETDEM_CORE_SOURCES CONFIGURE_DEPENDS cpp/wetdem/*.cpp cpp/wetdem/*/*.cpp)
file(GLOB WETDEM_BIND_SOURCES CONFIGURE_DEPENDS cpp/bindings/*.cpp)

pybind11_add_module(_core ${WETDEM_CORE_SOURCES} ${WETDEM_BIND_SOURCES})
target_include_directories(_core PRIVATE cpp)
target_link_libraries(_core PRIVATE Eigen3::Eigen)
target_compile_definitions(_core PRIVATE WETDEM_VERSION="${PROJECT_VERSION}" EIGEN_MPL2_ONLY)
target_compile_options(_core PRIVATE -Wall -Wextra -Wpedantic)
# sqrt without errno, and floating-point operations that do not trap (no program here reads
# errno or FP exception flags): the same results, and the batched contact loop
# (contact/batch.hpp) vectorises, its square roots and divisions computed for every lane
target_compile_options(_core PRIVATE -fno-math-errno -fno-trapping-math)
# no fused multiply-adds anywhere: the AVX2 clone of the contact batch, the baseline one and a
# WETDEM_NATIVE build all round every product and sum alone, so all give the same bits
target_compile_options(_core PRIVATE -ffp-contract=off)
if(WETDEM_NATIVE)
  target_compile_options(_core PRIVATE -march=native)
  # -ffp-contract does not reach intrinsics: where the target has FMA, Eigen's packet products
  # call fused multiply-adds themselves (a sheared cell's state hash differed from the baseline
  # build's; -march=x86-64-v3 -mno-fma gave the baseline's bits). Eigen refuses AVX-512 without
  # FMA, so that goes too.
  if(CMAKE_SYSTEM_PROCESSOR MATCHES "^(x86_64|AMD64|amd64)$")
    target_compile_options(_core PRIVATE -mno-fma -mno-avx512f)
  endif()
endif()
if(WETDEM_OPENMP)
  find_package(OpenMP REQUIRED COMPONENTS CXX)
  target_link_libraries(_core PRIVATE OpenMP::OpenMP_CXX)
  target_compile_definitions(_core PRIVATE WETDEM_HAVE_OPENMP=1)
endif()
if(WETDEM_SANITIZE)
  target_compile_options(_core PRIVATE -fsanitize=address,undefined -fno-omit-frame-pointer
                                       -fno-sanitize-recover=undefined)
  target_link_options(_core PRIVATE -fsanitize=address,undefined)
endif()

install(TARGETS _core LIBRARY DESTINATION wetdem)
