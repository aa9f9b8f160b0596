cmake_minimum_required(VERSION 3.25)
project(vksph VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
option(VKSPH_TESTS "build the GoogleTest suites" ON)

find_package(Vulkan REQUIRED)
find_program(GLSLC glslc REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(ZLIB REQUIRED)
find_package(VTK REQUIRED COMPONENTS CommonCore CommonDataModel IOXML IOXMLParser IOCore)
find_package(Threads REQUIRED)

# ---- shaders: GLSL -> SPIR-V (float32 and float64 variants) -> embedded C++ arrays ----------
file(GLOB VKSPH_SHADERS CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/shaders/*.comp)
set(SPV_DIR ${CMAKE_BINARY_DIR}/spv)
file(MAKE_DIRECTORY ${SPV_DIR})
set(SPV_FILES)
foreach(src ${VKSPH_SHADERS})
  get_filename_component(name ${src} NAME_WE)
  foreach(variant f32 f64)
    set(out ${SPV_DIR}/${name}.${variant}.spv)
    if(variant STREQUAL f64)
      set(def -DVKSPH_FP64=1)
    else()
      set(def -DVKSPH_FP64=0)
    endif()
    add_custom_command(
      OUTPUT ${out}
      COMMAND ${GLSLC} --target-env=vulkan1.2 -Werror -O -I ${CMAKE_SOURCE_DIR} ${def}
              -MD -MF ${out}.d -o ${out} ${src}
      DEPENDS ${src}
      DEPFILE ${out}.d
      COMMENT "glslc ${name} (${variant})"
      VERBATIM)
    list(APPEND SPV_FILES ${out})
  endforeach()
endforeach()
set(EMBED_CPP ${CMAKE_BINARY_DIR}/shaders_embedded.cpp)
add_custom_command(
  OUTPUT ${EMBED_CPP}
  COMMAND ${CMAKE_COMMAND} -DSPV_DIR=${SPV_DIR} -DOUT=${EMBED_CPP} -P ${CMAKE_SOURCE_DIR}/shaders/embed.cmake
  DEPENDS ${SPV_FILES} ${CMAKE_SOURCE_DIR}/shaders/embed.cmake
  COMMENT "embedding SPIR-V"
  VERBATIM)

# ---- the engine and io library ------------------------------------------------------------
file(GLOB_RECURSE VKSPH_LIB_SOURCES CONFIGURE_DEPENDS
     ${CMAKE_SOURCE_DIR}/engine/*.cpp ${CMAKE_SOURCE_DIR}/io/*.cpp)
add_library(vksph_core STATIC ${VKSPH_LIB_SOURCES} ${EMBED_CPP})
target_include_directories(vksph_core PUBLIC ${CMAKE_SOURCE_DIR})
target_compile_definitions(vksph_core PUBLIC VULKAN_HPP_NO_TO_STRING
                           VKSPH_VERSION="${PROJECT_VERSION}")
target_link_libraries(vksph_core PUBLIC Vulkan::Vulkan tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                      ZLIB::ZLIB Threads::Threads ${VTK_LIBRARIES})
target_precompile_headers(vksph_core PUBLIC <vulkan/vulkan_raii.hpp>)
target_compile_options(vksph_core PRIVATE -Wall -Wextra)
vtk_module_autoinit(TARGETS vksph_core MODULES ${VTK_LIBRARIES})

# ---- the command line ----------------------------------------------------------------------
file(GLOB VKSPH_CLI_SOURCES CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tools/vksph/*.cpp)
add_executable(vksph ${VKSPH_CLI_SOURCES})
target_link_libraries(vksph PRIVATE vksph_core CLI11::CLI11)
target_compile_options(vksph PRIVATE -Wall -Wextra)

# ---- tests ---------------------------------------------------------------------------------
if(VKSPH_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # tests/test_*.cpp: default suite; tests/validation/*.cpp and tests/extremes/*.cpp: labelled.
  file(GLOB VKSPH_TEST_SUPPORT CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/support/*.cpp)
  add_library(vksph_test_support STATIC ${VKSPH_TEST_SUPPORT})
  target_link_libraries(vksph_test_support PUBLIC vksph_core GTest::gtest)
  target_compile_definitions(vksph_test_support PUBLIC
      VKSPH_SOURCE_DIR="${CMAKE_SOURCE_DIR}" VKSPH_BINARY="$<TARGET_FILE:vksph>"
      VKSPH_BUILD_DIR="${CMAKE_BINARY_DIR}")
  foreach(group default validation extremes)
    if(group STREQUAL default)
      file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/test_*.cpp)
    else()
      file(GLOB tests CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${group}/*.cpp)
    endif()
    foreach(t ${tests})
      get_filename_component(tname ${t} NAME_WE)
      add_executable(${tname} ${t})
      target_link_libraries(${tname} PRIVATE vksph_test_support GTest::gtest_main)
      add_dependencies(${tname} vksph)
      gtest_discover_tests(${tname} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS ${group}
                           ENVIRONMENT "LP_NUM_THREADS=2")
    endforeach()
  endforeach()
  # test_surface compares marching cubes with VTK's vtkFlyingEdges3D (FiltersCore, Debian's libvtk9-dev)
  if(TARGET test_surface AND TARGET VTK::FiltersCore)
    target_link_libraries(test_surface PRIVATE VTK::FiltersCore)
    target_compile_definitions(test_surface PRIVATE VKSPH_HAVE_VTK_FILTERS=1)
  endif()
endif()
