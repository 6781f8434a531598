# generator-render: the physics-grounded VideoGenerator. It executes a motion plan in the
# request's simulator with a tracking controller and renders the demonstration; the pose
# video (the gripper alone) is drawn with the SDK's camera model and the plugin's rasteriser.
demogen_add_plugin(generator-render
  SOURCES
    src/pose_drawing.cc
    src/render_generator.cc
  LINK nlohmann_json::nlohmann_json)
target_include_directories(generator-render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
