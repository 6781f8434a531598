# simulator-mujoco: the plugin through the host's loader, and its scene library directly.
if(TARGET simulator-mujoco)
  demogen_add_test(simulator_mujoco_test
    SOURCES simulator_mujoco_test.cc test_scenes.cc
    LINK demogen::core demogen::sdk)
  add_dependencies(simulator_mujoco_test simulator-mujoco)
  target_include_directories(simulator_mujoco_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

  demogen_add_test(mujoco_scene_test
    SOURCES mujoco_scene_test.cc test_scenes.cc
    LINK demogen_mujoco_scene)
  target_include_directories(mujoco_scene_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

  # MuJoCo binds one GL platform per process: the EGL path gets a process of its own
  demogen_add_test(mujoco_egl_test
    SOURCES mujoco_egl_test.cc test_scenes.cc
    LINK demogen_mujoco_scene)
  target_include_directories(mujoco_egl_test PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# the SDK's conformance kit on the plugin, over every shipped task
if(TARGET simulator-mujoco AND TARGET demogen::plugin-check)
  demogen_add_plugin_conformance_test(TARGET simulator-mujoco PLUGIN simulator-mujoco TIMEOUT 300)
endif()
