# bpm2d_render: off-screen drawing of Snapshots (OSMesa + OpenGL 3.3 core), PNG and MP4 output,
# Dear ImGui overlays. Linked only against libOSMesa for GL: libGL / OpenGL::GL would route gl*
# calls to GLVND's no-op dispatch stubs, so FindOpenGL is deliberately not used.
find_package(PkgConfig REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(LIBPNG REQUIRED IMPORTED_TARGET libpng)
pkg_check_modules(FFMPEG REQUIRED IMPORTED_TARGET libavcodec libavformat libswscale libavutil)

# Shaders are read at run time (env BPM2D_SHADER_DIR first, then this directory), so editing a
# shader needs no rebuild. Resolved relative to this file so a standalone build finds them too.
get_filename_component(BPM2D_SHADER_DIR_DEFAULT "${CMAKE_CURRENT_SOURCE_DIR}/../../shaders"
                       ABSOLUTE)

add_library(bpm2d_render STATIC
  colormap.cpp
  gl_context.cpp
  imgui_layer.cpp
  layers.cpp
  png_io.cpp
  renderer.cpp
  renderer_overlay.cpp
  video_writer.cpp)
target_include_directories(bpm2d_render PUBLIC ${PROJECT_SOURCE_DIR}/src
                           ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_compile_definitions(bpm2d_render PRIVATE
  BPM2D_SHADER_DIR="${BPM2D_SHADER_DIR_DEFAULT}"
  BPM2D_DEFAULT_FONT="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
target_link_libraries(bpm2d_render
  PRIVATE PkgConfig::IMGUI PkgConfig::OSMESA PkgConfig::LIBPNG PkgConfig::FFMPEG)
