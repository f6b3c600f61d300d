cmake_minimum_required(VERSION 3.25)
project(vktex VERSION 0.1.0 LANGUAGES CXX)

# Options are prefixed so they never collide with a parent project's.
option(VKTEX_WERROR "Treat compiler warnings as errors (on in CI)" OFF)
option(VKTEX_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(VKTEX_BUILD_TESTS "Build the GoogleTest suite" ON)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

# Every dependency is a Debian 12 package (third_party_notes/debian-packages.txt).
find_package(Vulkan 1.3 REQUIRED)
find_package(glm REQUIRED)
find_package(JPEG REQUIRED)  # libjpeg-turbo: JPEG decoding and encoding (engine/image/jpeg_*.h)
find_package(PNG REQUIRED)   # libpng: PNG decoding (engine/image/png_decode.h)
find_package(ZLIB REQUIRED)  # zlib: PNG encoding (engine/image/png_encode.h)
# OpenImageIO through its pkg-config file, not its CMake package: Debian 12's CMake package
# names the command-line tools (/usr/bin/iconvert, from openimageio-tools, which pulls in Qt)
# and /usr/include/opencv4 (OpenCV is optional), and CMake refuses it when they are missing.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OIIO REQUIRED IMPORTED_TARGET GLOBAL OpenImageIO)
add_library(OpenImageIO::OpenImageIO ALIAS PkgConfig::OIIO)
find_package(TinyGLTF REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_program(GLSLANG_VALIDATOR glslangValidator REQUIRED)

# Warnings live in one INTERFACE target that every vktex target links.
add_library(vktex_warnings INTERFACE)
target_compile_options(vktex_warnings INTERFACE -Wall -Wextra -Wpedantic -Wshadow
  -Wnon-virtual-dtor -Wcast-align -Wunused -Woverloaded-virtual
  -Wdouble-promotion -Wformat=2 -Wimplicit-fallthrough)
# GCC 12 at -O3 reports -Wrestrict inside libstdc++'s std::string operator+
# (GCC bug 105329, a false positive); it is not a finding in our code.
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  target_compile_options(vktex_warnings INTERFACE -Wno-restrict)
endif()
if(VKTEX_WERROR)
  target_compile_options(vktex_warnings INTERFACE -Werror)
endif()

# The sanitizer build exists to find memory and UB errors, not to be fast: -O1 with line tables
# (-g1, enough for ASan's stack traces) compiles in half the time of -O2 -g. These options come
# after the build type's flags on the command line, so they win.
if(VKTEX_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined
    -O1 -g1)
  add_link_options(-fsanitize=address,undefined)
endif()

add_subdirectory(shaders)
add_subdirectory(engine)
add_subdirectory(apps/vktex)

if(VKTEX_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
