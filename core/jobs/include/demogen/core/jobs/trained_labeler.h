// demogen/core/jobs/trained_labeler.h: the configuration a dynamics labeler checkpoint was
// trained with, so that whoever loads it (the label job, idm-table) builds the same
// architecture.
//
// `demogen train --labeler NAME --out DIR` writes DIR/checkpoint and DIR/config.resolved.toml;
// a labeler's Load refuses a checkpoint of another architecture (bins, window, image size...),
// so loading it with another config fails. TrainedLabelerConfig reads the train run's
// [dynamics_labeler] table back.
#pragma once

#include <filesystem>
#include <string>

#include "demogen/config.h"
#include "demogen/status.h"

namespace demogen::core {

/// The dynamics labeler a train run trained: its plugin name and validated config.
struct TrainedLabeler {
  std::string plugin;
  Config config;
  std::filesystem::path resolved_config;  // the file it was read from
};

/// Reads config.resolved.toml in `checkpoint`'s folder. NotFound when there is no such file,
/// InvalidArgument (naming the file) when it has no [dynamics_labeler] section with a plugin.
Expected<TrainedLabeler> ReadTrainedLabeler(const std::filesystem::path& checkpoint);

}  // namespace demogen::core
