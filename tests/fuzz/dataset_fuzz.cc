// Fuzz target: an HDF5 file given to `demogen train --datasets` or `demogen label` (a robomimic
// dataset or a frames file). The bytes are written to a file, then read the way the learners
// and the label job read one: opened, validated whole, every episode read, a frame of each
// camera, the filter keys; and opened as a frames file with a frame of each demo.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "demogen/core/data/dataset_reader.h"
#include "demogen/core/data/episode_source.h"
#include "demogen/core/data/frames_file.h"
#include "fuzz_target.h"

namespace {

const std::filesystem::path& InputPath() {
  static const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("demogen-dataset-fuzz-" + std::to_string(getpid()) + ".hdf5");
  return path;
}

}  // namespace

DEMOGEN_FUZZ_TARGET(data, size) {
  namespace d = demogen::core::data;
  const auto& path = InputPath();
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  if (auto reader = d::DatasetReader::Open(path); reader.ok()) {
    (void)reader->Validate();
    for (const auto& name : reader->FilterKeys()) (void)reader->FilterKey(name);
  }
  // as a learner opens it: every demo validated, then read with its frames
  if (auto source = d::DatasetEpisodeSource::Open({path}); source.ok()) {
    for (size_t i = 0; i < source->size(); ++i) (void)source->Read(i, /*with_video=*/true);
  }
  if (auto frames = d::FramesReader::Open(path); frames.ok()) {
    for (const auto& demo : frames->demos()) {
      if (frames->Summary(demo).ok()) {
        (void)frames->ReadFrame(demo, 0, false);
        (void)frames->ReadFrame(demo, 0, true);
      }
    }
  }
  std::error_code ec;
  std::filesystem::remove(path, ec);
  return 0;
}
