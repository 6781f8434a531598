// demogen/core/data/dataset_reader.h: reads and validates a robomimic-layout HDF5 dataset.
//
// Low-dimensional arrays are read a demo at a time; image frames one at a time, so training
// code can stream a dataset far larger than memory. Every error names the file, the demo and
// the key ("out.hdf5: demo_3: 'rewards' has 120 rows but 'actions' has 121").
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "demogen/status.h"
#include "demogen/types.h"

namespace demogen::core::data {

/// A demo's attributes and shape, without its arrays.
struct DemoSummary {
  std::string name;             // "demo_3"
  int64_t num_samples = 0;      // rows of `actions`
  TaskInfo task;
  uint64_t seed = 0;
  std::string provenance;
  bool success = false;         // the `success` attribute (false when absent)
  std::vector<std::string> cameras;  // cameras with an obs/<camera>_image dataset, sorted
  int64_t action_dim = 0;       // columns of `actions` (0 when it is not (N, A))
  int64_t state_dim = 0;        // columns of `obs/state` (0 when it is not (N, D))
};

/// The shape of one camera's frames.
struct FrameShape {
  int64_t frames = 0;
  int height = 0;
  int width = 0;
  int channels = 0;
};

/// One open dataset file. Move-only; use one reader per thread.
class DatasetReader {
 public:
  /// Opens `path` read-only. Refuses a file without the root attribute `complete` = 1 (a write
  /// that never committed), a file without the `data` group, and `data` attributes a reader
  /// relies on that are missing or malformed (`env_args` must be robomimic's JSON object with
  /// env_name, type and env_kwargs; `total` a number).
  static Expected<DatasetReader> Open(const std::filesystem::path& path);

  DatasetReader(DatasetReader&&) noexcept;
  DatasetReader& operator=(DatasetReader&&) noexcept;
  DatasetReader(const DatasetReader&) = delete;
  DatasetReader& operator=(const DatasetReader&) = delete;
  ~DatasetReader();

  const std::filesystem::path& path() const;
  /// Demo names sorted by index: demo_0, demo_1, ..., demo_10.
  const std::vector<std::string>& demos() const;
  /// `data.attrs['env_args']` (JSON text).
  const std::string& env_args() const;
  /// `data.attrs['total']`.
  int64_t total() const;
  /// `data.attrs['fps']` (0 when absent).
  double fps() const;
  /// Root string attributes (provenance, demogen_version, created and the free ones).
  const std::map<std::string, std::string>& attributes() const;

  /// Attributes, length and cameras of one demo.
  Expected<DemoSummary> Summary(std::string_view demo) const;

  /// Checks one demo: required keys present (actions, obs/state, rewards, dones); the demo's
  /// attributes of the kinds readers take them as (task, task_group, instruction, provenance
  /// strings; seed, success, num_samples integers); actions (N, A) and obs/state (N, D); every
  /// per-step dataset (obs/*, next_obs/*, rewards, dones, successes, states) numeric, (N,) or
  /// (N, D) (frames uint8 (N, H, W, C)), as long as `actions` and `num_samples`; and no NaN or
  /// infinite value in any of them. Every error names the file, the demo and the key.
  Status ValidateDemo(std::string_view demo) const;
  /// ValidateDemo() for every demo, and `total` equal to the sum of their lengths.
  Status Validate() const;

  /// A demo's low-dimensional arrays and attributes (validated first): states from obs/state,
  /// actions, rewards, successes (from `successes`, or from `dones` when the file lacks it).
  /// The video is left empty; frames are read with ReadFrame().
  Expected<Episode> ReadEpisode(std::string_view demo) const;

  /// Shape of a camera's frames in a demo.
  Expected<FrameShape> Frames(std::string_view demo, std::string_view camera) const;
  /// Frame `t` of a camera (obs/<camera>_image[t]), RGB rows top-first.
  Expected<Image> ReadFrame(std::string_view demo, std::string_view camera, int64_t t) const;

  /// The demo names of filter key `mask/<name>`.
  Expected<std::vector<std::string>> FilterKey(std::string_view name) const;
  /// Names of the filter keys in `mask` (empty when the file has none).
  std::vector<std::string> FilterKeys() const;

 private:
  struct Impl;
  explicit DatasetReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

}  // namespace demogen::core::data
