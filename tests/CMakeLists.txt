# One executable per tests/test_<module>_<topic>.cpp. It links the engine module
# named in its file name (vktex_<module>) and tests/support; test_cli_* run the
# built vktex binary. Each test case is registered with CTest.
find_package(GTest REQUIRED)
include(GoogleTest)

file(GLOB VKTEX_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/support/*.cpp)
add_library(vktex_test_support STATIC ${VKTEX_TEST_SUPPORT})
target_include_directories(vktex_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vktex_test_support PUBLIC vktex_core vktex_vk vktex_scene vktex_visibility GTest::gtest PRIVATE vktex_warnings)
target_compile_definitions(vktex_test_support PUBLIC
  VKTEX_TEST_DATA_DIR="${CMAKE_CURRENT_SOURCE_DIR}/data"
  VKTEX_SHARED_SCENES_DIR="${PROJECT_SOURCE_DIR}/../shared/scenes"
  VKTEX_CLI_PATH="$<TARGET_FILE:vktex>")

# The test files themselves are mostly assertions: optimising them costs build time (half of a
# CI build) and buys nothing. tests/support (the test renderers) keeps the build type's flags.
if(VKTEX_SANITIZE)
  set(VKTEX_TEST_OPT -O0)
else()
  set(VKTEX_TEST_OPT -O1)
endif()

file(GLOB VKTEX_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src ${VKTEX_TEST_SOURCES})
  get_filename_component(name ${src} NAME_WE)
  string(REGEX MATCH "^test_([a-z0-9]+)_" _ ${name})
  set(module ${CMAKE_MATCH_1})
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE vktex_test_support GTest::gtest GTest::gtest_main vktex_warnings)
  target_compile_options(${name} PRIVATE ${VKTEX_TEST_OPT})
  if(module STREQUAL "cli")
    add_dependencies(${name} vktex)
    target_link_libraries(${name} PRIVATE vktex_engine)
  else()
    target_link_libraries(${name} PRIVATE vktex_${module} vktex_shader_headers)
  endif()
  # The heap the vktex binary gives itself (apps/vktex/main.cpp), for the
  # engine tests that run in this process too.
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300
    ENVIRONMENT "VKTEX_TEST=1;GLIBC_TUNABLES=glibc.malloc.hugetlb=1")
endforeach()

# The photo tests compare the engine's JPEG decoder with OpenImageIO's reader.
target_link_libraries(test_scene_photo PRIVATE OpenImageIO::OpenImageIO)

# The image codec tests compare with OpenImageIO's readers, write PNG layouts
# with libpng itself, and load the OpenImageIO module by path (libpng stands in
# for a shared library that is not the module).
target_link_libraries(test_image_codecs PRIVATE OpenImageIO::OpenImageIO PNG::PNG)
target_compile_definitions(test_image_codecs PRIVATE VKTEX_TEST_OIIO_MODULE="$<TARGET_FILE:vktex_oiio>"
  VKTEX_TEST_NOT_A_MODULE="$<TARGET_FILE:PNG::PNG>")
