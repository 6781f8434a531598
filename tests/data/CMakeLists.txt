# The dataset layer: HDF5 round trips, streaming memory, atomic commits, bad files, mp4.
find_package(HDF5 REQUIRED COMPONENTS C)

demogen_add_test(dataset_test SOURCES dataset_test.cc LINK demogen::data ${HDF5_C_LIBRARIES})
target_include_directories(dataset_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})

# one process of its own, so the peak RSS it measures is its own
demogen_add_test(dataset_streaming_test SOURCES dataset_streaming_test.cc LINK demogen::data)

demogen_add_test(video_writer_test SOURCES video_writer_test.cc LINK demogen::data)

# Debian's interpreter first: python3-h5py installs into it, while a pyenv or venv python3
# earlier on PATH usually lacks h5py
find_program(DEMOGEN_H5PY_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
if(NOT DEMOGEN_H5PY_PYTHON)
  find_program(DEMOGEN_H5PY_PYTHON NAMES python3)
endif()
if(NOT DEMOGEN_H5PY_PYTHON)
  set(DEMOGEN_H5PY_PYTHON python3)
endif()
demogen_add_test(robomimic_layout_test SOURCES robomimic_layout_test.cc LINK demogen::data)
target_compile_definitions(robomimic_layout_test PRIVATE DEMOGEN_PYTHON3="${DEMOGEN_H5PY_PYTHON}")

# frames-only files of generated demos (FramesWriter / FramesReader)
demogen_add_test(frames_file_test SOURCES frames_file_test.cc LINK demogen::data ${HDF5_C_LIBRARIES})
target_include_directories(frames_file_test SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
