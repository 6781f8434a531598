# labeler-oracle: the oracle DynamicsLabeler, for ablations only. It reads the actions the
# generator executed from its metadata (generator-render's "oracle_actions") instead of
# inferring them from the frames.
demogen_add_plugin(labeler-oracle
  SOURCES src/oracle_labeler.cc
  LINK nlohmann_json::nlohmann_json)
