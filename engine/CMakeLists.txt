# The engine: one static library per pipeline stage folder, each linking only the
# stages before it, so the data flow (scene I/O -> visibility -> ... -> output)
# is enforced by the linker and not just by convention.
function(vktex_engine_module name)
  cmake_parse_arguments(ARG "STRICT_FP" "" "PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/${name}/*.cpp)
  if(NOT sources)
    # A stage that is only headers so far.
    add_library(vktex_${name} INTERFACE)
    target_include_directories(vktex_${name} INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_libraries(vktex_${name} INTERFACE ${ARG_PUBLIC_DEPS})
    return()
  endif()
  add_library(vktex_${name} STATIC ${sources})
  target_include_directories(vktex_${name} PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(vktex_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE vktex_warnings ${ARG_PRIVATE_DEPS})
  if(ARG_STRICT_FP)
    # Code that must round exactly like the shaders: no fused multiply-add
    # contraction (GLSL side: `precise`).
    target_compile_options(vktex_${name} PRIVATE -ffp-contract=off)
  endif()
endfunction()

vktex_engine_module(core PUBLIC_DEPS glm::glm)
target_compile_definitions(vktex_core PUBLIC GLM_FORCE_XYZW_ONLY VKTEX_VERSION="${PROJECT_VERSION}")
vktex_engine_module(vk PUBLIC_DEPS vktex_core Vulkan::Vulkan PRIVATE_DEPS vktex_shader_headers)
# Image files: PNG (libpng, zlib) and JPEG (libjpeg-turbo) codecs of its own,
# every other format through libvktex_oiio.so, an OpenImageIO module opened
# only when such a file comes along (image/oiio_plugin_api.h says why).
vktex_engine_module(image PUBLIC_DEPS vktex_core PRIVATE_DEPS PNG::PNG ZLIB::ZLIB JPEG::JPEG ${CMAKE_DL_LIBS})
add_library(vktex_oiio MODULE oiio_plugin/oiio_module.cpp)
target_include_directories(vktex_oiio PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(vktex_oiio PRIVATE vktex_warnings OpenImageIO::OpenImageIO)
set_target_properties(vktex_oiio PROPERTIES CXX_VISIBILITY_PRESET hidden LIBRARY_OUTPUT_DIRECTORY
  ${CMAKE_BINARY_DIR}/lib)
# Found in the build tree by absolute path (image/oiio_plugin.h has the search
# order), and built whenever anything that may open it is.
target_compile_definitions(vktex_image PRIVATE VKTEX_OIIO_PLUGIN_BUILD_PATH="$<TARGET_FILE:vktex_oiio>")
add_dependencies(vktex_image vktex_oiio)

vktex_engine_module(scene PUBLIC_DEPS vktex_core vktex_image PRIVATE_DEPS TinyGLTF::TinyGLTF Eigen3::Eigen)

# The CPU reference rasterizer must round exactly like the shaders.
vktex_engine_module(visibility STRICT_FP PUBLIC_DEPS vktex_scene vktex_vk PRIVATE_DEPS vktex_shader_headers)
# The host Sobel (photoGradientCpu) vectorizes only when sqrt need not set
# errno; its argument is a sum of squares, never negative.
set_source_files_properties(visibility/face_stats_cpu.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)

# View selection: per face, which photo textures it (from the visibility statistics).
vktex_engine_module(selection PUBLIC_DEPS vktex_visibility PRIVATE_DEPS Eigen3::Eigen)
# Charts and atlas: faces grouped into charts, charts packed into atlas pages.
vktex_engine_module(atlas PUBLIC_DEPS vktex_selection vktex_scene)
# Texel sampling (GPU) and the atlas post-processing (hole fill, gutters).
vktex_engine_module(texturing STRICT_FP PUBLIC_DEPS vktex_atlas vktex_visibility vktex_vk
  PRIVATE_DEPS vktex_shader_headers)
# Colour adjustment of the sampled atlas (seam levelling).
vktex_engine_module(colour PUBLIC_DEPS vktex_texturing vktex_atlas PRIVATE_DEPS Eigen3::Eigen vktex_shader_headers)
# Files out: visibility images, textured models (glTF, OBJ), reports.
vktex_engine_module(output PUBLIC_DEPS vktex_visibility vktex_scene vktex_image PRIVATE_DEPS TinyGLTF::TinyGLTF)
# The whole texturing job, stage after stage.
vktex_engine_module(pipeline PUBLIC_DEPS vktex_texturing vktex_colour vktex_output vktex_selection vktex_atlas)
# Rendering a textured model from a photo's camera (virtual rephotography).
vktex_engine_module(render PUBLIC_DEPS vktex_visibility vktex_scene)

# Everything, for the CLI.
add_library(vktex_engine INTERFACE)
target_link_libraries(vktex_engine INTERFACE vktex_core vktex_vk vktex_image vktex_scene vktex_visibility
  vktex_selection vktex_atlas vktex_texturing vktex_colour vktex_output vktex_pipeline vktex_render)
