# Command-line tools.
add_executable(demogen demogen/main.cc)
target_link_libraries(demogen PRIVATE demogen::core demogen::jobs CLI11::CLI11 nlohmann_json::nlohmann_json)
set_target_properties(demogen PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS demogen RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
