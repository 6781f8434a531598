# generator-render: the physics-grounded VideoGenerator. It executes a motion plan in the
# request's simulator with a tracking controller and renders the demonstration; the pose
# video (the gripper alone) is drawn by the plugin's own camera model and rasteriser.
demogen_add_plugin(generator-render
  SOURCES
    src/camera_model.cc
    src/pose_drawing.cc
    src/render_generator.cc
  LINK nlohmann_json::nlohmann_json)
target_include_directories(generator-render PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
