# Tests of the Bullet simulator plugin, loaded through the host's plugin registry.
if(TARGET simulator-bullet)
  demogen_add_test(simulator_bullet_test
    SOURCES simulator_bullet_test.cc
    LINK demogen::core)
  add_dependencies(simulator_bullet_test simulator-bullet)
endif()

# the SDK's conformance kit on the plugin, over every shipped task
if(TARGET simulator-bullet AND TARGET demogen::plugin-check)
  demogen_add_plugin_conformance_test(TARGET simulator-bullet PLUGIN simulator-bullet TIMEOUT 300)
endif()
