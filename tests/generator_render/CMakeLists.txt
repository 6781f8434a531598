# generator-render: the plugin through the real host driving simulator-mujoco on shipped task
# scenes, its camera model and pose drawing directly, and the conformance kit on the library.
if(TARGET generator-render AND TARGET simulator-mujoco)
  set(_gen_src ${PROJECT_SOURCE_DIR}/plugins/generator-render/src)
  demogen_add_test(generator_render_test
    SOURCES generator_render_test.cc camera_model_test.cc ${_gen_src}/pose_drawing.cc
    LINK demogen::core demogen::tasks demogen::sdk nlohmann_json::nlohmann_json)
  target_include_directories(generator_render_test PRIVATE ${_gen_src} ${CMAKE_CURRENT_SOURCE_DIR})
  add_dependencies(generator_render_test generator-render simulator-mujoco)
endif()

# the VideoGenerator suite finds simulator-mujoco in the build's plugin directory
if(TARGET generator-render AND TARGET simulator-mujoco AND TARGET demogen::plugin-check)
  demogen_add_plugin_conformance_test(TARGET generator-render PLUGIN generator-render TIMEOUT 300)
endif()
